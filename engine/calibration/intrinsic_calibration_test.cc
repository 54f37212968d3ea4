#include "engine/calibration/intrinsic_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

namespace skywatch {
namespace {

// Chessboard images rendered through a known Kannala-Brandt camera by
// inverse mapping: each pixel's bearing is intersected with the board plane
// and the pattern is evaluated there, anti-aliased over the pixel's
// footprint on the board.
class BoardRenderer {
 public:
  BoardRenderer(const Camera& cam, const ChessboardSpec& board) : cam_(cam), board_(board) {
    bearings_.resize(static_cast<std::size_t>(cam.width()) * cam.height());
    for (int y = 0; y < cam.height(); ++y)
      for (int x = 0; x < cam.width(); ++x) {
        const auto b = cam.CamFromImg(Eigen::Vector2d(x, y));
        bearings_[y * cam.width() + x] = b ? *b : Eigen::Vector3d::Zero();
      }
  }

  cv::Mat Render(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double noise,
                 std::mt19937_64& rng) const {
    std::normal_distribution<double> g(0.0, noise);
    const double sq = board_.square_m;
    const Eigen::Matrix3d Rt = R.transpose();
    const Eigen::Vector3d o = -(Rt * t);  // camera centre in board frame
    cv::Mat img(cam_.height(), cam_.width(), CV_8U);
    for (int y = 0; y < cam_.height(); ++y) {
      for (int x = 0; x < cam_.width(); ++x) {
        double v = 40;  // background
        const Eigen::Vector3d& b = bearings_[y * cam_.width() + x];
        if (b.squaredNorm() > 0) {
          const Eigen::Vector3d d = Rt * b;
          const double s = -o.z() / d.z();
          if (s > 0) {
            const double u = o.x() + s * d.x(), w = o.y() + s * d.y();
            const double foot = s * cam_.PixelAngle() / std::abs(d.z() + 1e-9) * 0.7;
            if (u > -2 * sq && u < (board_.cols + 1) * sq && w > -2 * sq &&
                w < (board_.rows + 1) * sq) {
              v = 230;  // white margin
              if (u > -sq && u < board_.cols * sq && w > -sq && w < board_.rows * sq) {
                const double c = std::sin(M_PI * u / sq) * std::sin(M_PI * w / sq);
                const double gain = sq / (M_PI * std::max(foot, 1e-6));
                v = 130 + 100 * std::clamp(c * gain, -1.0, 1.0);
              }
            }
          }
        }
        img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v + g(rng));
      }
    }
    return img;
  }

 private:
  Camera cam_;
  ChessboardSpec board_;
  std::vector<Eigen::Vector3d> bearings_;
};

TEST(IntrinsicCalibration, RecoversAKannalaBrandtFisheyeFromRenderedBoards) {
  // ~160 degree fisheye, 640 x 640, with a second-stage correction.
  const Camera truth(CameraModelId::kKannalaBrandt, 640, 640,
                     {212.0, 212.3, 321.2, 318.7, 0.03, -0.01, 0.002, 0.0, 0.004}, 160.0);
  const ChessboardSpec board{9, 6, 0.05};
  const BoardRenderer renderer(truth, board);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<BoardView> views;
  std::vector<ImageReport> failed;
  int rendered = 0;
  for (int i = 0; i < 12; ++i) {
    // The board 0.25-0.45 m away, spread over the field (up to ~65 degrees
    // off the axis), tilted by up to ~45 degrees.
    const double dist = 0.25 + 0.2 * std::abs(u(rng));
    const double off = (i == 0 ? 0.0 : 65.0 * std::sqrt(std::abs(u(rng)))) * M_PI / 180;
    const double az = 2 * M_PI * i / 12;
    const Eigen::Vector3d dir(std::sin(off) * std::cos(az), std::sin(off) * std::sin(az),
                              std::cos(off));
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(off, Eigen::Vector3d(-std::sin(az), std::cos(az), 0)) *
         Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const Eigen::Vector3d centre_in_board(4 * board.square_m, 2.5 * board.square_m, 0);
    const Eigen::Vector3d t = dist * dir - R * centre_in_board;
    const cv::Mat img = renderer.Render(R, t, 2.0, rng);
    ++rendered;
    const std::string name = "view" + std::to_string(i);
    if (auto v = DetectChessboard(img, board, name))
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
