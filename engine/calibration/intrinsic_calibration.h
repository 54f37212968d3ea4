#pragma once
// Chessboard intrinsic calibration of a fisheye (Kannala-Brandt) camera with
// the seed's double correction:
//   1. corners: the classic detector + cornerSubPix, falling back to
//      cv::findChessboardCornersSB (better on strongly distorted views); an image where the board
//      is not found is listed, not fatal;
//   2. first stage: fx, fy, cx, cy, k1..k4 and one pose per image, fitted in
//      Ceres on the raw-pixel reprojection error (Huber loss). It starts
//      from an equidistant guess with each pose from a planar PnP on the
//      guessed bearings, and recomputes every pose from the current
//      intrinsics between rounds: this is what keeps the fit from diverging
//      where cv::fisheye::calibrate without CALIB_RECOMPUTE_EXTRINSIC does;
//   3. second stage: the radial correction k2nd applied to the distorted
//      normalised radius (rho = theta_d (1 + k2nd theta_d^2),
//      engine/camera/camera_models.h), fitted with the first stage's
//      distortion held, then a final joint polish of all parameters but k2nd.
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

#include "engine/camera/camera.h"
#include "engine/core/observation.h"

namespace skywatch {

struct ChessboardSpec {
  int cols = 0;  // inner corners per row
  int rows = 0;  // inner corners per column
  double square_m = 0.0;
};

struct IntrinsicOptions {
  bool second_stage = true;
  double huber_px = 2.0;
  int rounds = 4;  // (recompute poses -> refine) rounds
  int max_iterations = 100;
  void Check() const;
};

// The corners of one image, in board order (row-major, cols per row).
struct BoardView {
  std::string name;
  std::vector<Eigen::Vector2d> corners;
};

struct ImageReport {
  std::string name;
  bool used = false;
  std::string failure;       // why not used
  double rms_px = kNoValue;  // reprojection RMS of its corners
};

struct IntrinsicResult {
  Camera camera;
  double rms_px = kNoValue;  // over all corners of the used images
  double first_stage_rms_px = kNoValue;
  std::vector<ImageReport> images;
};

// Detects the board in an 8-bit image; nullopt if not found.
std::optional<BoardView> DetectChessboard(const cv::Mat& image, const ChessboardSpec& board,
                                          const std::string& name);

// Fits the model to detected views. Throws InputError if fewer than three
// views are usable (no calibration is possible from what was given).
IntrinsicResult CalibrateIntrinsics(const std::vector<BoardView>& views,
                                    const std::vector<ImageReport>& failed, int width, int height,
                                    const ChessboardSpec& board,
                                    const IntrinsicOptions& options = {});

}  // namespace skywatch
