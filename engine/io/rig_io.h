#pragma once
// rig.json reading and writing (spec: "Rig file"). Strict: every error names
// the file and the JSON path (e.g. "rig.json: cameras[1].intrinsics.fx: expected
// a number"). Fields this version does not know are kept and written back.
#include <string>
#include <vector>

#include "engine/camera/rig.h"

namespace skywatch {
namespace io {
class StrictObject;
}  // namespace io

// Parses rig JSON text; `source` names it in errors. Throws InputError.
Rig ParseRig(const std::string& json_text, const std::string& source);
Rig ReadRig(const std::string& path);

// Parts of a rig camera shared with the scenario's inline rig
// (engine/sim/scenario.cc). A row-major 3x3 rotation under `key`, checked
// orthonormal with determinant +1 (to 1e-6) and re-orthonormalised.
Eigen::Matrix3d ReadRotation(io::StrictObject& o, const std::string& key);
// The model's parameter vector from an `intrinsics` object (Camera's order).
std::vector<double> ReadIntrinsicParams(io::StrictObject& in, CameraModelId model);

std::string RigToJson(const Rig& rig);
// Atomic (temporary file + rename).
void WriteRig(const std::string& path, const Rig& rig);

}  // namespace skywatch
