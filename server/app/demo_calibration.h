#pragma once
// The demo site's calibration flight for the browser wizard: the simulator's
// `calibration-flight` preset (four 160 degree fisheyes 12 m apart, a lamp on
// a lawn-mower at 25 m, a street light and a blinking beacon), shortened,
// rendered in the server's process frame set by frame set and handed to the
// spot extraction as frame sources (no video files: the rendered frames are
// what `skywatch simulate` would have written losslessly); and, for step 1,
// chessboard images rendered through the simulator's cameras.
#include <cstdint>

#include "engine/sim/scenario.h"
#include "server/wizard/calibration_session.h"

namespace skywatch::server {

struct DemoFlightOptions {
  double frame_rate = 2.0;  // frame sets per second of flight
  double duration_s = 30.0;
  std::uint64_t seed = 1;
  int target_correspondences = 40;  // "enough spots" (60 frame sets are flown)
  // Chessboard images per camera offered for step 1 (DemoChessboard seen
  // through the simulator's true camera, engine/calibration/synthetic_boards.h).
  int board_views = 10;
};

// The board of the demo's chessboard sets: 9 x 6 inner corners, 5 cm squares.
ChessboardSpec DemoChessboard();

// The shortened preset; its rig (with poses) is the truth the wizard should find.
sim::Scenario DemoFlightScenario(const DemoFlightOptions& options = {});
CalibrationSite DemoCalibrationSite(const DemoFlightOptions& options = {});

}  // namespace skywatch::server
