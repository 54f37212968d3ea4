#include "server/app/serve.h"
#include "server/cli/commands.h"

namespace skywatch::cli {

void AddServeCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "serve", "Run the appliance: pipeline + HTTP/WebSocket server + web console");
  auto options = std::make_shared<server::ServeOptions>();
  cmd->add_option("--config", options->config,
                  "Site configuration (JSON); without it the built-in demo site runs");
  cmd->add_option("--db", options->db, "SQLite database file")->capture_default_str();
  cmd->add_option("--listen", options->listen, "Address and port to listen on")
      ->capture_default_str();
  cmd->add_option("--web", options->web, "Folder with the web console's static files");
  cmd->add_option("--token-file", options->token_file,
                  "Where the first start writes the admin token (default: <db>.admin-token)");
  cmd->add_option("--demo-speed", options->demo_speed,
                  "The demo site's simulated time per real second (tests: > 1)")
      ->check(CLI::Range(0.1, 20.0))
      ->capture_default_str();
  auto demo_cameras = std::make_shared<std::string>();
  cmd->add_option("--demo-cameras", *demo_cameras,
                  "The built-in demo's cameras: simulated (the default: the simulator's "
                  "candidates, a few percent of a core) or rendered (frames rendered live, the "
                  "real detector and classifier, about a core)")
      ->check(CLI::IsMember({"rendered", "simulated"}));
  cmd->callback([run, options, demo_cameras] {
    if (!demo_cameras->empty()) options->demo_cameras = server::ParseDemoCameras(*demo_cameras);
    *run = [options] { return server::RunServe(*options); };
  });
}

}  // namespace skywatch::cli
