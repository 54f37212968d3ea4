#pragma once
// Built-in scenarios (`skywatch simulate --preset NAME`). Each is kept as
// scenario JSON text, so `--print-preset` prints exactly what PresetScenario
// parses (docs/simulator.md describes each).
#include <string>
#include <vector>

#include "engine/sim/scenario.h"

namespace skywatch::sim {

std::vector<std::string> PresetNames();
// One-line description of a preset.
std::string PresetDescription(const std::string& name);
// Throws InputError naming the preset and listing the known ones.
const std::string& PresetJson(const std::string& name);
Scenario PresetScenario(const std::string& name);

}  // namespace skywatch::sim
