#include "server/cli/commands.h"

namespace skywatch::cli {

void AddRecoverCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "recover", "Autonomous recovery (guided landing) in closed loop with the UAV simulator");
  struct Opts {
    bool sim = false;
    int trials = 1;
    unsigned long long seed = 1;
    std::string mavlink, out;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_flag("--sim", o->sim, "Run against the built-in UAV simulator");
  cmd->add_option("--trials", o->trials, "Number of landings")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("--mavlink", o->mavlink, "udp:HOST:PORT, also send every command as MAVLink 2");
  cmd->add_option("--out", o->out, "report.json to write")->required();
  cmd->callback([run] { *run = [] { return NotImplemented("recover", "recovery is issue 11"); }; });
}

}  // namespace skywatch::cli
