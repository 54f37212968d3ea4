#include "server/app/edge_node.h"
#include "server/cli/commands.h"

namespace skywatch::cli {

void AddEdgeCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "edge",
      "Run an edge node: capture + detect, candidates published over MQTT (docs/scale-out.md)");
  auto config = std::make_shared<std::string>();
  cmd->add_option("--config", *config, "Edge node configuration (JSON)")->required();
  cmd->callback([run, config] { *run = [config] { return server::RunEdge(*config); }; });
}

}  // namespace skywatch::cli
