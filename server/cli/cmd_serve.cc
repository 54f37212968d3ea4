#include "server/cli/commands.h"

namespace skywatch::cli {

void AddServeCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "serve", "Run the appliance: pipeline + HTTP/WebSocket server + web console");
  auto config = std::make_shared<std::string>();
  auto db = std::make_shared<std::string>("skywatch.db");
  auto listen = std::make_shared<std::string>("127.0.0.1:8080");
  cmd->add_option("--config", *config,
                  "Site configuration (JSON); without it the built-in demo site runs");
  cmd->add_option("--db", *db, "SQLite database file")->capture_default_str();
  cmd->add_option("--listen", *listen, "Address and port to listen on")->capture_default_str();
  cmd->callback([run] {
    *run = [] { return NotImplemented("serve", "the server is not built yet: issue 9"); };
  });
}

}  // namespace skywatch::cli
