#pragma once
// The spec's target classes (../shared/spec/interfaces.md, "Target classes"),
// in core so that every module can carry them (detection rows, tracks);
// engine/classification computes them (docs/classification.md).
#include <string>

namespace skywatch {

enum class TargetClass { kDrone = 0, kBird = 1, kAircraft = 2, kUnknown = 3 };
inline constexpr int kNumTargetClasses = 4;

// "drone", "bird", "aircraft", "unknown".
inline const char* TargetClassName(TargetClass c) {
  switch (c) {
    case TargetClass::kDrone:
      return "drone";
    case TargetClass::kBird:
      return "bird";
    case TargetClass::kAircraft:
      return "aircraft";
    case TargetClass::kUnknown:
      break;
  }
  return "unknown";
}

// The class named `name` (exactly one of TargetClassName's words); false
// for any other text.
inline bool ParseTargetClass(const std::string& name, TargetClass* out) {
  for (TargetClass c :
       {TargetClass::kDrone, TargetClass::kBird, TargetClass::kAircraft, TargetClass::kUnknown}) {
    if (name == TargetClassName(c)) {
      *out = c;
      return true;
    }
  }
  return false;
}

}  // namespace skywatch
