#pragma once
// The preset data files (engine/sim/presets/*.json), embedded at build time
// by engine/sim/embed_presets.cmake: the generated preset_files.cc defines
// PresetFiles(). Read through presets.h, which resolves "@include".
#include <string>
#include <vector>

namespace skywatch::sim {

struct PresetFile {
  std::string name;  // path below engine/sim/presets/ without ".json"
  std::string text;  // the file's content
};

// Presets first, in PresetNames() order, then the parts (names with a '/').
const std::vector<PresetFile>& PresetFiles();

}  // namespace skywatch::sim
