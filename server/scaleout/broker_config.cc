#include "server/scaleout/broker_config.h"

#include <filesystem>
#include <fstream>

#include "engine/core/error.h"

namespace skywatch::scaleout {

namespace fs = std::filesystem;

namespace {

// A file the config names, relative to the config's folder; it must be
// readable now (a typo is exit 2 at start-up, not a silent reconnect loop).
std::string ReadableFile(io::StrictObject& o, const std::string& key, const std::string& base_dir) {
  fs::path file(o.String(key));
  if (!file.is_absolute() && !base_dir.empty()) file = fs::path(base_dir) / file;
  if (!std::ifstream(file)) o.Fail(key, "cannot read " + file.string());
  return file.string();
}

}  // namespace

BrokerSettings ParseBroker(io::StrictObject& parent, const std::string& key,
                           const std::string& base_dir) {
  BrokerSettings b;
  io::StrictObject o = parent.Object(key);
  b.host = o.String("host", b.host);
  if (b.host.empty()) o.Fail("host", "must not be empty");
  b.port = o.Int("port", b.port, 1, 65535);
  b.username = o.String("username", "");
  b.keepalive_s = o.Int("keepalive_s", b.keepalive_s, 5, 3600);  // libmosquitto: >= 5
  if (o.Has("password_file")) {
    if (b.username.empty()) o.Fail("password_file", "only with a username");
    fs::path file(o.String("password_file"));
    if (!file.is_absolute() && !base_dir.empty()) file = fs::path(base_dir) / file;
    std::ifstream in(file);
    if (!in || !std::getline(in, b.password))
      o.Fail("password_file", "cannot read " + file.string());
    if (!b.password.empty() && b.password.back() == '\r') b.password.pop_back();
  }
  if (o.Has("tls")) {
    io::StrictObject tls = o.Object("tls");
    b.ca_file = ReadableFile(tls, "ca_file", base_dir);
    if (tls.Has("cert_file") != tls.Has("key_file"))
      tls.Fail(tls.Has("cert_file") ? "key_file" : "cert_file",
               "cert_file and key_file go together (the client's certificate and its key)");
    if (tls.Has("cert_file")) {
      b.cert_file = ReadableFile(tls, "cert_file", base_dir);
      b.key_file = ReadableFile(tls, "key_file", base_dir);
    }
    tls.Done();
  }
  o.Done();
  return b;
}

}  // namespace skywatch::scaleout
