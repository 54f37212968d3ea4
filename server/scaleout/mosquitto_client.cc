#include "server/scaleout/mosquitto_client.h"

#include <mosquitto.h>

#include <mutex>
#include <stdexcept>

#include "engine/core/log_line.h"

namespace skywatch::scaleout {
namespace {

void InitLibrary() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });  // never cleaned up: process lifetime
}

void Check(int rc, const std::string& what) {
  if (rc != MOSQ_ERR_SUCCESS)
    throw std::runtime_error("mosquitto: " + what + ": " + mosquitto_strerror(rc));
}

}  // namespace

MosquittoClient::MosquittoClient(MosquittoClientOptions options) : options_(std::move(options)) {
  InitLibrary();
  handle_ = mosquitto_new(options_.client_id.c_str(), /*clean_session=*/true, this);
  if (handle_ == nullptr) throw std::runtime_error("mosquitto: cannot create a client");
  try {
    Check(mosquitto_int_option(handle_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311), "protocol");
    if (!options_.broker.username.empty())
      Check(mosquitto_username_pw_set(handle_, options_.broker.username.c_str(),
                                      options_.broker.password.c_str()),
            "credentials");
    const BrokerSettings& b = options_.broker;
    if (!b.ca_file.empty()) {
      const auto or_null = [](const std::string& file) {
        return file.empty() ? nullptr : file.c_str();
      };
      // Peer verification and host-name check are libmosquitto's defaults
      // once a CA is given; the TLS version is the library's (1.2 or 1.3).
      Check(mosquitto_tls_set(handle_, b.ca_file.c_str(), nullptr, or_null(b.cert_file),
                              or_null(b.key_file), nullptr),
            "TLS files");
    }
    if (options_.will) {
      const LastWill& w = *options_.will;
      Check(mosquitto_will_set(handle_, w.topic.c_str(), static_cast<int>(w.payload.size()),
                               w.payload.data(), w.qos, w.retain),
            "last will");
    }
    Check(mosquitto_reconnect_delay_set(handle_, 1, 2, false), "reconnect delay");
    mosquitto_connect_callback_set(handle_, &MosquittoClient::OnConnect);
    mosquitto_disconnect_callback_set(handle_, &MosquittoClient::OnDisconnect);
    mosquitto_message_callback_set(handle_, &MosquittoClient::OnMessage);
    // Asynchronous: a broker that is down now is retried by the loop thread.
    // So is one whose TLS handshake fails (a certificate being replaced, or
    // one the node refuses): the handshake may complete inside this call or
    // on the loop thread, depending on timing, and both must behave alike:
    // not connected, retried (mqtt_tls_test saw the throw 1 run in 5).
    const int rc = mosquitto_connect_async(handle_, options_.broker.host.c_str(),
                                           options_.broker.port, options_.broker.keepalive_s);
    if (rc != MOSQ_ERR_SUCCESS && rc != MOSQ_ERR_ERRNO && rc != MOSQ_ERR_CONN_REFUSED &&
        rc != MOSQ_ERR_TLS)
      Check(rc, "connect to " + options_.broker.host + ":" + std::to_string(options_.broker.port));
    Check(mosquitto_loop_start(handle_), "network thread");
  } catch (...) {
    mosquitto_destroy(handle_);
    throw;
  }
}

MosquittoClient::~MosquittoClient() {
  mosquitto_disconnect(handle_);                  // a clean disconnect: no will
  mosquitto_loop_stop(handle_, /*force=*/false);  // the thread ends with the disconnect
  mosquitto_destroy(handle_);
}

bool MosquittoClient::Publish(const std::string& topic, const std::string& payload, int qos,
                              bool retain) {
  return mosquitto_publish(handle_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                           payload.data(), qos, retain) == MOSQ_ERR_SUCCESS;
}

void MosquittoClient::OnConnect(mosquitto* m, void* self, int rc) {
  auto* client = static_cast<MosquittoClient*>(self);
  if (rc != 0) {
    LogLine("mqtt: broker ", client->options_.broker.host, ":", client->options_.broker.port,
            " refused the connection: ", mosquitto_connack_string(rc));
    return;
  }
  for (const auto& [filter, qos] : client->options_.subscriptions)
    mosquitto_subscribe(m, nullptr, filter.c_str(), qos);
  client->connected_ = true;
  ++client->connects_;
  if (client->options_.on_connect) client->options_.on_connect(*client);
}

void MosquittoClient::OnDisconnect(mosquitto*, void* self, int) {
  static_cast<MosquittoClient*>(self)->connected_ = false;
}

void MosquittoClient::OnMessage(mosquitto*, void* self, const mosquitto_message* message) {
  auto* client = static_cast<MosquittoClient*>(self);
  if (!client->options_.on_message || message == nullptr || message->topic == nullptr) return;
  MqttMessage m;
  m.topic = message->topic;
  if (message->payload != nullptr && message->payloadlen > 0)
    m.payload.assign(static_cast<const char*>(message->payload),
                     static_cast<std::size_t>(message->payloadlen));
  m.retained = message->retain;
  client->options_.on_message(m);
}

}  // namespace skywatch::scaleout
