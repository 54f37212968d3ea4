#pragma once
// The demo site's calibration flight for the browser wizard: the simulator's
// `calibration-flight` preset (four 160 degree fisheyes 12 m apart, a lamp on
// a lawn-mower at 25 m, a street light and a blinking beacon), shortened,
// rendered in the server's process frame set by frame set and handed to the
// spot extraction as frame sources (no video files: the rendered frames are
// what `skywatch simulate` would have written losslessly).
#include <cstdint>

#include "engine/sim/scenario.h"
#include "server/calibration_session.h"

namespace skywatch::server {

struct DemoFlightOptions {
  double frame_rate = 2.0;  // frame sets per second of flight
  double duration_s = 30.0;
  std::uint64_t seed = 1;
  int target_correspondences = 40;  // "enough spots" (60 frame sets are flown)
};

// The shortened preset; its rig (with poses) is the truth the wizard should find.
sim::Scenario DemoFlightScenario(const DemoFlightOptions& options = {});
CalibrationSite DemoCalibrationSite(const DemoFlightOptions& options = {});

}  // namespace skywatch::server
