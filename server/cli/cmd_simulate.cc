#include "server/cli/commands.h"

namespace skywatch::cli {

void AddSimulateCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "simulate", "Render a synthetic scenario (videos or observations + ground truth)");
  struct Opts {
    std::string scenario, preset, out, print_preset;
    unsigned long long seed = 1;
    bool observations_only = false, list_presets = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--scenario", o->scenario, "Scenario JSON file");
  cmd->add_option("--preset", o->preset,
                  "Built-in scenario: demo, crossing, swarm, calibration-flight, weather");
  cmd->add_option("--seed", o->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder");
  cmd->add_flag("--observations-only", o->observations_only,
                "Write 2D candidates (observations.csv), no video");
  cmd->add_flag("--list-presets", o->list_presets, "List the built-in presets");
  cmd->add_option("--print-preset", o->print_preset, "Print a preset's scenario JSON");
  cmd->callback(
      [run] { *run = [] { return NotImplemented("simulate", "the simulator is issue 3"); }; });
}

}  // namespace skywatch::cli
