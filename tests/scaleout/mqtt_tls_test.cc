// The broker link over TLS with client certificates (docs/scale-out.md
// "Broker"): the "broker" section's "tls" files are checked at start-up, a
// node with a certificate of the site's CA connects and carries messages,
// one without a certificate or with another CA's never connects, the
// example ACL (deploy/systemd/mosquitto-skywatch.acl) keeps a node off
// another node's topics, and a broker whose certificate is not for the
// host is refused by the node.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/error.h"
#include "server/scaleout/broker_config.h"
#include "server/scaleout/mosquitto_client.h"
#include "tests/scaleout/test_broker.h"

namespace skywatch::scaleout {
namespace {

namespace fs = std::filesystem;
using testing::Broker;
using testing::BrokerAuth;
using testing::TestDir;
using testing::WaitUntil;

// The settings a node's "broker" section gives (parsed as the edge does).
BrokerSettings Parse(const std::string& json_text, const fs::path& base_dir) {
  const std::string source = "edge.json";
  const nlohmann::json doc = nlohmann::json::parse("{\"broker\": " + json_text + "}");
  io::StrictObject root(doc, "", &source);
  BrokerSettings b = ParseBroker(root, "broker", base_dir.string());
  root.Done();
  return b;
}

std::string TlsJson(int port, const std::string& ca, const std::string& cert = "",
                    const std::string& key = "") {
  std::string tls = "{\"ca_file\": \"" + ca + "\"";
  if (!cert.empty()) tls += ", \"cert_file\": \"" + cert + "\"";
  if (!key.empty()) tls += ", \"key_file\": \"" + key + "\"";
  return "{\"host\": \"127.0.0.1\", \"port\": " + std::to_string(port) + ", \"tls\": " + tls + "}}";
}

std::string ParseError(const std::string& json_text, const fs::path& base_dir) {
  try {
    Parse(json_text, base_dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MqttTls, BrokerSectionChecksItsTlsFilesAtStartUp) {
  const fs::path dir = TestDir("mqtt-tls-config");
  ASSERT_TRUE(testing::MakeCa(dir, "ca"));
  ASSERT_TRUE(testing::MakeCertificate(dir, "ca", "e1", "e1"));
  const BrokerSettings b = Parse(TlsJson(8883, "ca.crt", "e1.crt", "e1.key"), dir);
  EXPECT_EQ(b.ca_file, (dir / "ca.crt").string());  // relative to the config's folder
  EXPECT_EQ(b.cert_file, (dir / "e1.crt").string());
  EXPECT_EQ(b.key_file, (dir / "e1.key").string());
  EXPECT_TRUE(Parse(TlsJson(8883, (dir / "ca.crt").string()), "/").cert_file.empty());
  EXPECT_TRUE(Parse("{\"port\": 1883}", dir).ca_file.empty());  // plain TCP

  std::string e = ParseError(TlsJson(8883, "nope.crt"), dir);
  EXPECT_NE(e.find("edge.json: broker.tls.ca_file: cannot read"), std::string::npos) << e;
  e = ParseError(TlsJson(8883, "ca.crt", "e1.crt"), dir);
  EXPECT_NE(e.find("broker.tls.key_file: cert_file and key_file go together"), std::string::npos)
      << e;
  e = ParseError("{\"tls\": {\"cert_file\": \"e1.crt\", \"key_file\": \"e1.key\"}}", dir);
  EXPECT_NE(e.find("broker.tls: missing required key 'ca_file'"), std::string::npos) << e;
  e = ParseError("{\"tls\": {\"ca_file\": \"ca.crt\", \"cafile\": \"ca.crt\"}}", dir);
  EXPECT_NE(e.find("broker.tls.cafile"), std::string::npos) << e;
}

struct Received {
  std::mutex mutex;
  std::vector<std::string> payloads;
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return payloads.size();
  }
};

MosquittoClientOptions Client(const std::string& id, const BrokerSettings& broker) {
  MosquittoClientOptions o;
  o.client_id = id;
  o.broker = broker;
  return o;
}

TEST(MqttTls, ClientCertificatesOfTheSiteCaConnectOthersNever) {
  const fs::path dir = TestDir("mqtt-tls");
  // The shipped example ACL, for the test's site "t" instead of "north".
  std::ifstream example(SKYWATCH_EXAMPLE_ACL);
  std::string acl((std::istreambuf_iterator<char>(example)), std::istreambuf_iterator<char>());
  ASSERT_NE(acl.find("skywatch/v1/north/"), std::string::npos) << SKYWATCH_EXAMPLE_ACL;
  for (std::size_t at; (at = acl.find("/north/")) != std::string::npos;) acl.replace(at, 7, "/t/");
  Broker broker(dir, BrokerAuth::kClientCertificate, acl);
  ASSERT_TRUE(testing::Accepts(broker.port)) << broker.process->Log();
  ASSERT_TRUE(testing::MakeCertificate(dir, "ca", "fusion", "fusion"));
  ASSERT_TRUE(testing::MakeCertificate(dir, "ca", "e1", "e1"));
  ASSERT_TRUE(testing::MakeCa(dir, "other-ca"));
  ASSERT_TRUE(testing::MakeCertificate(dir, "other-ca", "intruder", "e1"));
  // A broker certificate of the right CA for another host name.
  ASSERT_TRUE(testing::MakeCertificate(dir, "ca", "elsewhere", "elsewhere", "DNS:elsewhere"));

  // The fusion node subscribes, the edge publishes; both with certificates
  // of the site's CA.
  Received got;
  MosquittoClientOptions fusion =
      Client("fusion", Parse(TlsJson(broker.port, "ca.crt", "fusion.crt", "fusion.key"), dir));
  fusion.subscriptions = {{"skywatch/v1/t/+/candidates", 1}};
  fusion.on_message = [&](const MqttMessage& m) {
    std::lock_guard<std::mutex> lock(got.mutex);
    got.payloads.push_back(m.payload);
  };
  MosquittoClient subscriber(std::move(fusion));
  MosquittoClient edge(
      Client("e1", Parse(TlsJson(broker.port, "ca.crt", "e1.crt", "e1.key"), dir)));
  ASSERT_TRUE(WaitUntil([&] { return subscriber.connected() && edge.connected(); }, 10.0))
      << broker.process->Log();
  // Refused ones, tried side by side for as long as the good ones took and
  // then some: no client certificate, another CA's certificate.
  MosquittoClient anonymous(Client("anon", Parse(TlsJson(broker.port, "ca.crt"), dir)));
  MosquittoClient intruder(Client(
      "intruder", Parse(TlsJson(broker.port, "ca.crt", "intruder.crt", "intruder.key"), dir)));
  // e1 writing as e2 is dropped by the broker (the ACL), its own go through.
  EXPECT_TRUE(edge.Publish("skywatch/v1/t/e2/candidates", "spoofed", 1, false));
  for (int i = 0; i < 20; ++i) {
    EXPECT_TRUE(edge.Publish("skywatch/v1/t/e1/candidates", "m" + std::to_string(i), 1, false));
  }
  EXPECT_TRUE(WaitUntil([&] { return got.size() == 20; }, 10.0)) << got.size();
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    for (int i = 0; i < static_cast<int>(got.payloads.size()); ++i)
      EXPECT_EQ(got.payloads[i], "m" + std::to_string(i));
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_FALSE(anonymous.connected());
  EXPECT_EQ(anonymous.connects(), 0);
  EXPECT_FALSE(intruder.connected());
  EXPECT_EQ(intruder.connects(), 0);
  EXPECT_EQ(edge.connects(), 1);

  // The node checks the broker too: a certificate of the site's CA but not
  // for 127.0.0.1 is refused (host-name verification).
  const fs::path other = dir / "impostor";
  fs::create_directories(other);
  const int port = testing::FreePort();
  testing::Write(other / "mosquitto.conf",
                 "listener " + std::to_string(port) + " 127.0.0.1\nallow_anonymous true\ncafile " +
                     (dir / "ca.crt").string() + "\ncertfile " + (dir / "elsewhere.crt").string() +
                     "\nkeyfile " + (dir / "elsewhere.key").string() +
                     "\npersistence false\nuser root\nlog_dest stderr\n");
  testing::ChildProcess impostor({"/usr/sbin/mosquitto", "-c", (other / "mosquitto.conf").string()},
                                 (other / "broker.log").string());
  ASSERT_TRUE(WaitUntil([&] { return testing::Accepts(port); }, 5.0));
  MosquittoClient fooled(Client("e1", Parse(TlsJson(port, "ca.crt", "e1.crt", "e1.key"), dir)));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_EQ(fooled.connects(), 0) << impostor.Log();
}

}  // namespace
}  // namespace skywatch::scaleout
