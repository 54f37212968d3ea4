#pragma once
// rig.json reading and writing (spec: "Rig file"). Strict: every error names
// the file and the JSON path (e.g. "rig.json: cameras[1].intrinsics.fx: expected
// a number"). Fields this version does not know are kept and written back.
#include <string>

#include "engine/camera/rig.h"

namespace skywatch {

// Parses rig JSON text; `source` names it in errors. Throws InputError.
Rig ParseRig(const std::string& json_text, const std::string& source);
Rig ReadRig(const std::string& path);

std::string RigToJson(const Rig& rig);
// Atomic (temporary file + rename).
void WriteRig(const std::string& path, const Rig& rig);

}  // namespace skywatch
