#pragma once
// The scale-out tests' broker: Debian's mosquitto on 127.0.0.1, its own
// port, config and credentials in the test's folder. Two ways in, as a
// site would run it (docs/scale-out.md "Broker"): a password file
// (user "skywatch"), or TLS with client certificates from a test CA
// (openssl), each client's certificate name being its user name.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "server/scaleout/mosquitto_client.h"
#include "tests/scaleout/child_process.h"

namespace skywatch::scaleout::testing {

inline int FreePort() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(s);
  return ntohs(a.sin_port);
}

inline bool Accepts(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return ok;
}

// A fresh folder for one test's files under the build's test-tmp.
inline std::filesystem::path TestDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(SKYWATCH_TEST_TMP) / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Polls `done` every 20 ms for up to `seconds`; whether it came true.
template <typename F>
bool WaitUntil(F done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

inline void Write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

// openssl in the shell, quiet; true when it succeeded.
inline bool Openssl(const std::filesystem::path& dir, const std::string& args) {
  const std::string command = "cd '" + dir.string() + "' && openssl " + args + " >/dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

// A certificate authority in `dir`: <name>.crt / <name>.key (P-256).
inline bool MakeCa(const std::filesystem::path& dir, const std::string& name) {
  return Openssl(dir, "req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout " +
                          name + ".key -out " + name + ".crt -days 2 -subj /CN=" + name);
}

// <name>.crt / <name>.key signed by the CA `ca`, common name `cn`; `san`
// (e.g. "IP:127.0.0.1") for a server's certificate.
inline bool MakeCertificate(const std::filesystem::path& dir, const std::string& ca,
                            const std::string& name, const std::string& cn,
                            const std::string& san = "") {
  std::string ext;
  if (!san.empty()) {
    Write(dir / (name + ".ext"), "subjectAltName=" + san + "\n");
    ext = " -extfile " + name + ".ext";
  }
  return Openssl(dir, "req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout " +
                          name + ".key -out " + name + ".csr -subj /CN=" + cn) &&
         Openssl(dir, "x509 -req -in " + name + ".csr -CA " + ca + ".crt -CAkey " + ca +
                          ".key -CAcreateserial -out " + name + ".crt -days 2" + ext);
}

enum class BrokerAuth { kPassword, kClientCertificate };

class Broker {
 public:
  // `acl`: the text of a mosquitto ACL file for the broker (none: every
  // authenticated client may do everything).
  Broker(const std::filesystem::path& dir, BrokerAuth auth = BrokerAuth::kPassword,
         const std::string& acl = "")
      : dir_(dir) {
    std::string conf = "listener " + std::to_string(port) + " 127.0.0.1\nallow_anonymous false\n";
    if (auth == BrokerAuth::kPassword) {
      Write(dir / "password", "s3cret-edge\n");
      const std::string passwd = "/usr/bin/mosquitto_passwd -b -c " +
                                 (dir / "mosquitto.passwd").string() +
                                 " skywatch s3cret-edge >/dev/null 2>&1";
      EXPECT_EQ(std::system(passwd.c_str()), 0);
      conf += "password_file " + (dir / "mosquitto.passwd").string() + "\n";
    } else {
      EXPECT_TRUE(MakeCa(dir, "ca"));
      EXPECT_TRUE(MakeCertificate(dir, "ca", "broker", "127.0.0.1", "IP:127.0.0.1"));
      conf += "cafile " + (dir / "ca.crt").string() + "\ncertfile " +
              (dir / "broker.crt").string() + "\nkeyfile " + (dir / "broker.key").string() +
              "\nrequire_certificate true\nuse_identity_as_username true\n";
    }
    if (!acl.empty()) {
      Write(dir / "mosquitto.acl", acl);
      conf += "acl_file " + (dir / "mosquitto.acl").string() + "\n";
    }
    Write(dir / "mosquitto.conf", conf + "persistence false\nuser root\nlog_dest stderr\n");
    Start();
  }
  // (Re)starts the broker on its port and config; waits until it accepts.
  void Start() {
    process = std::make_unique<ChildProcess>(
        std::vector<std::string>{"/usr/sbin/mosquitto", "-c", (dir_ / "mosquitto.conf").string()},
        (dir_ / "broker.log").string());
    for (int i = 0; i < 100 && !Accepts(port); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The settings of a client of it (a password broker only).
  BrokerSettings Settings() const {
    BrokerSettings b;
    b.host = "127.0.0.1";
    b.port = port;
    b.username = "skywatch";
    b.password = "s3cret-edge";
    b.keepalive_s = 5;
    return b;
  }
  // The "broker" section of an edge or fusion config for it (a password
  // broker only).
  std::string BrokerJson() const {
    return "{\"host\": \"127.0.0.1\", \"port\": " + std::to_string(port) +
           ", \"username\": \"skywatch\", \"password_file\": \"" + (dir_ / "password").string() +
           "\", \"keepalive_s\": 5}";
  }

  const int port = FreePort();
  std::unique_ptr<ChildProcess> process;

 private:
  std::filesystem::path dir_;
};

}  // namespace skywatch::scaleout::testing
