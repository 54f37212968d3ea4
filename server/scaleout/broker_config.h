#pragma once
// The "broker" section shared by the edge config and the fusion node's
// "mqtt" source (docs/scale-out.md "Broker"):
//   {"host": "127.0.0.1", "port": 1883, "username": "skywatch",
//    "password_file": "broker.password", "keepalive_s": 5,
//    "tls": {"ca_file": "ca.crt", "cert_file": "node.crt", "key_file": "node.key"}}
// The password is read from its file (first line), never written in the
// config. "tls" (optional): the broker's CA, and the node's certificate and
// key together when the broker requires client certificates; files relative
// to the config's folder, readable at start-up. Strict: InputError naming
// the file and JSON path.
#include <string>

#include "engine/io/strict_json.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::scaleout {

BrokerSettings ParseBroker(io::StrictObject& parent, const std::string& key,
                           const std::string& base_dir);

}  // namespace skywatch::scaleout
