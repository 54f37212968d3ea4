#pragma once
// A small RAII wrapper over libmosquitto's C API (Eclipse Mosquitto 2.0):
// one connection with its network thread (mosquitto_loop_start), automatic
// reconnection with backoff, subscriptions renewed at every (re)connect, an
// optional retained last will. MQTT is the scale-out's transport only
// (docs/scale-out.md); nothing of the engine is in here.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

struct mosquitto;
struct mosquitto_message;

namespace skywatch::scaleout {
class MosquittoClient;
}

namespace skywatch::scaleout {

// Where the broker is and who we are to it.
struct BrokerSettings {
  std::string host = "127.0.0.1";
  int port = 1883;
  std::string username;  // empty: anonymous
  std::string password;
  int keepalive_s = 5;  // the broker declares us lost (the will) after 1.5x this
  // TLS when ca_file is set: the broker's certificate is verified against
  // it, host name included. cert_file + key_file: this client's certificate
  // (PEM), for a broker that requires one; empty: none.
  std::string ca_file;
  std::string cert_file;
  std::string key_file;
};

struct MqttMessage {
  std::string topic;
  std::string payload;
  bool retained = false;
};

struct LastWill {
  std::string topic;
  std::string payload;
  int qos = 1;
  bool retain = true;
};

struct MosquittoClientOptions {
  std::string client_id;
  BrokerSettings broker;
  std::optional<LastWill> will;
  std::vector<std::pair<std::string, int>> subscriptions;  // filter, QoS
  // On the network thread: every message of the subscriptions.
  std::function<void(const MqttMessage&)> on_message;
  // On the network thread, after every successful (re)connect and the
  // subscriptions: e.g. publish the retained "online" status (the client is
  // passed in: it may run before the constructor has returned).
  std::function<void(MosquittoClient&)> on_connect;
};

class MosquittoClient {
 public:
  // Starts connecting (asynchronously: a broker that is down is retried,
  // with 0.1 s to 2 s backoff, for ever). Throws std::runtime_error when
  // libmosquitto refuses the options.
  explicit MosquittoClient(MosquittoClientOptions options);
  ~MosquittoClient();  // disconnects (no will) and joins the network thread
  MosquittoClient(const MosquittoClient&) = delete;
  MosquittoClient& operator=(const MosquittoClient&) = delete;

  // Queues a message (any thread); false when libmosquitto refused it (not
  // connected: QoS 0 is lost, QoS 1 is queued for the reconnection).
  bool Publish(const std::string& topic, const std::string& payload, int qos, bool retain);
  bool connected() const { return connected_.load(); }
  int connects() const { return connects_.load(); }  // successful connections so far

 private:
  static void OnConnect(mosquitto* m, void* self, int rc);
  static void OnDisconnect(mosquitto* m, void* self, int rc);
  static void OnMessage(mosquitto* m, void* self, const mosquitto_message* message);

  MosquittoClientOptions options_;
  mosquitto* handle_ = nullptr;
  std::atomic<bool> connected_{false};
  std::atomic<int> connects_{0};
};

}  // namespace skywatch::scaleout
