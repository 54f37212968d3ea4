#pragma once
// A calibrated layout against the simulator's truth, the way the wizard's
// tests score it: the layout is in its first camera's frame, so the truth
// is expressed in truth camera 0's frame; rotation errors in degrees,
// centre errors as a fraction of the baseline.
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/camera/rig.h"
#include "engine/camera/rigid.h"

namespace skywatch::server::testing {

struct LayoutError {
  double max_rotation_deg = 0;
  double max_centre_fraction = 0;  // of `baseline_m`
};

// Cameras matched by position (same order as `truth`); a camera without a
// pose, or a count mismatch, is an infinite error.
inline LayoutError LayoutErrorAgainstTruth(const Rig& rig, const Rig& truth, double baseline_m) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (rig.cameras.size() != truth.cameras.size() || truth.cameras.empty()) return {kInf, kInf};
  const Rigid3d ref_from_world = truth.cameras[0].world_from_cam->Inverse();
  LayoutError e;
  for (std::size_t c = 0; c < truth.cameras.size(); ++c) {
    if (!rig.cameras[c].world_from_cam) return {kInf, kInf};
    const Rigid3d expected = ref_from_world * *truth.cameras[c].world_from_cam;
    const Rigid3d& got = *rig.cameras[c].world_from_cam;
    e.max_rotation_deg =
        std::max(e.max_rotation_deg, RotationAngle(got.rotation, expected.rotation) * 180 / M_PI);
    e.max_centre_fraction = std::max(e.max_centre_fraction,
                                     (got.translation - expected.translation).norm() / baseline_m);
  }
  return e;
}

}  // namespace skywatch::server::testing
