#include <iostream>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/sim/presets.h"
#include "engine/sim/sim_output.h"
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
  auto* scenario = cmd->add_option("--scenario", o->scenario, "Scenario JSON file");
  std::string preset_names;
  for (const auto& name : sim::PresetNames()) {
    preset_names += (preset_names.empty() ? "" : ", ") + name;
  }
  auto* preset = cmd->add_option("--preset", o->preset, "Built-in scenario: " + preset_names);
  scenario->excludes(preset);
  cmd->add_option("--seed", o->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder");
  cmd->add_flag("--observations-only", o->observations_only,
                "Write 2D candidates (observations.csv), no video");
  cmd->add_flag("--list-presets", o->list_presets, "List the built-in presets");
  cmd->add_option("--print-preset", o->print_preset, "Print a preset's scenario JSON");
  cmd->callback([run, o] {
    *run = [o] {
      if (o->list_presets) {
        for (const std::string& name : sim::PresetNames())
          std::cout << name << "\t" << sim::PresetDescription(name) << "\n";
        return kExitOk;
      }
      if (!o->print_preset.empty()) {
        std::cout << sim::PresetJson(o->print_preset);
        return kExitOk;
      }
      if (o->scenario.empty() == o->preset.empty())
        throw InputError("simulate: give exactly one of --scenario or --preset");
      if (o->out.empty()) throw InputError("simulate: --out DIR is required");
      const sim::Scenario scenario =
          o->scenario.empty() ? sim::PresetScenario(o->preset) : sim::ReadScenario(o->scenario);
      const auto summary = sim::RunSimulation(scenario, o->seed, o->out, o->observations_only);
      std::cout << DumpJson(nlohmann::json({{"frames", summary.frames}, {"files", summary.files}}))
                << "\n";
      return kExitOk;
    };
  });
}

}  // namespace skywatch::cli
