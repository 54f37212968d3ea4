#pragma once
// `skywatch serve`: the store, the event bus, the engine and the server, run
// until SIGINT or SIGTERM.
#include <optional>
#include <string>

#include "server/app/site_config.h"

namespace skywatch::server {

struct ServeOptions {
  std::string config;  // site configuration; empty: the demo site
  std::string db = "skywatch.db";
  std::string listen = "127.0.0.1:8080";
  std::string web;          // console static files; empty: none
  std::string token_file;   // where a first-start admin token goes; empty: <db>.admin-token
  double demo_speed = 1.0;  // the demo site's simulated seconds per second
  // The built-in demo's cameras (no config only; a config says it in its
  // demo source's "cameras"); none: simulated.
  std::optional<DemoCameras> demo_cameras;
};

// Blocks until SIGINT/SIGTERM; returns the exit status. Throws InputError for
// bad flags, an unusable database or address.
int RunServe(const ServeOptions& options);

}  // namespace skywatch::server
