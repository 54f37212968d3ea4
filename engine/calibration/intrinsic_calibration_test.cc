#include "engine/calibration/intrinsic_calibration.h"
#include "engine/calibration/synthetic_boards.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

namespace skywatch {
namespace {

TEST(IntrinsicCalibration, RecoversAKannalaBrandtFisheyeFromRenderedBoards) {
  // ~160 degree fisheye, 640 x 640, with a second-stage correction.
  const Camera truth(CameraModelId::kKannalaBrandt, 640, 640,
                     {212.0, 212.3, 321.2, 318.7, 0.03, -0.01, 0.002, 0.0, 0.004}, 160.0);
  const ChessboardSpec board{9, 6, 0.05};
  std::vector<BoardView> views;
  std::vector<ImageReport> failed;
  // 12 views, the board 0.25-0.45 m away, spread over the field (up to ~65
  // degrees off the axis), tilted by up to ~45 degrees.
  const std::vector<cv::Mat> images = RenderBoardViews(truth, board);
  const int rendered = static_cast<int>(images.size());
  for (int i = 0; i < rendered; ++i) {
    const std::string name = "view" + std::to_string(i);
    if (auto v = DetectChessboard(images[i], board, name))
      views.push_back(*v);
    else
      failed.push_back({name, false, "board not found", kNoValue});
  }
  // One image with no board at all: listed as failed, not fatal.
  cv::Mat blank(640, 640, CV_8U, cv::Scalar(40));
  EXPECT_FALSE(DetectChessboard(blank, board, "blank").has_value());
  failed.push_back({"blank", false, "board not found", kNoValue});
  ASSERT_GE(views.size(), 7u) << "of " << rendered;

  const IntrinsicResult r = CalibrateIntrinsics(views, failed, 640, 640, board);
  const auto& p = r.camera.params();
  std::printf(
      "views %zu/%d, RMS %.3f px (first stage %.3f), f %.2f %.2f c %.2f %.2f k %.4f %.4f %.4f %.4f "
      "k2nd %.4f\n",
      views.size(), rendered, r.rms_px, r.first_stage_rms_px, p[0], p[1], p[2], p[3], p[4], p[5],
      p[6], p[7], p[8]);
  // The corner detector's own error on anti-aliased renders is ~0.05-0.1 px.
  EXPECT_LT(r.rms_px, 0.25);
  EXPECT_LE(r.rms_px, r.first_stage_rms_px + 1e-9);
  EXPECT_NEAR(p[2], 321.2, 1.0);
  EXPECT_NEAR(p[3], 318.7, 1.0);
  // The distortion coefficients trade off against each other and against
  // f: compare the projection itself over the field the boards covered.
  double max_px = 0;
  for (double deg = 0; deg <= 70; deg += 2) {
    const double th = deg * M_PI / 180;
    const Eigen::Vector3d ray(std::sin(th) / std::sqrt(2.0), std::sin(th) / std::sqrt(2.0),
                              std::cos(th));
    const auto a = truth.ImgFromCam(ray);
    const auto b = r.camera.ImgFromCam(ray);
    ASSERT_TRUE(a && b);
    max_px = std::max(max_px, (*a - *b).norm());
  }
  std::printf("max projection difference to the truth within 70 deg: %.3f px\n", max_px);
  EXPECT_LT(max_px, 1.0);
  int n_failed = 0;
  for (const auto& im : r.images) n_failed += !im.used;
  EXPECT_GE(n_failed, 1);
}

}  // namespace
}  // namespace skywatch
