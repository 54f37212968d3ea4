#pragma once
// Chessboard images rendered through a known camera, for tests and for the
// demo site's calibration wizard (the simulator's cameras have no physical
// chessboard to photograph). Inverse mapping: each pixel's bearing is
// intersected with the board plane and the pattern evaluated there,
// anti-aliased over the pixel's footprint on the board, plus Gaussian noise.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "engine/calibration/intrinsic_calibration.h"
#include "engine/camera/camera.h"

namespace skywatch {

class BoardRenderer {
 public:
  BoardRenderer(const Camera& camera, const ChessboardSpec& board);
  // The board at cam_from_board = (R, t): a board point p is at R p + t in
  // the camera frame. 8-bit, one channel.
  cv::Mat Render(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double noise,
                 std::mt19937_64& rng) const;

 private:
  Camera camera_;
  ChessboardSpec board_;
  std::vector<Eigen::Vector3d> bearings_;  // per pixel, zero outside the model
};

struct SyntheticBoardOptions {
  int views = 12;
  double noise = 2.0;  // grey levels
  std::uint64_t seed = 9;
  // The board's centre min_distance_m..max_distance_m away, the first view on
  // the axis, the others spread up to max_off_axis_deg off it, tilted by up
  // to ~45 degrees.
  double min_distance_m = 0.25;
  double max_distance_m = 0.45;
  double max_off_axis_deg = 65.0;
  void Check() const;
};

// A calibration set: `views` images of `board` around the field of `camera`.
std::vector<cv::Mat> RenderBoardViews(const Camera& camera, const ChessboardSpec& board,
                                      const SyntheticBoardOptions& options = {});

}  // namespace skywatch
