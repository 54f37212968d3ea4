#include "engine/calibration/synthetic_boards.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"

namespace skywatch {

BoardRenderer::BoardRenderer(const Camera& camera, const ChessboardSpec& board)
    : camera_(camera), board_(board) {
  bearings_.resize(static_cast<std::size_t>(camera.width()) * camera.height());
  for (int y = 0; y < camera.height(); ++y)
    for (int x = 0; x < camera.width(); ++x) {
      const auto b = camera.CamFromImg(Eigen::Vector2d(x, y));
      bearings_[static_cast<std::size_t>(y) * camera.width() + x] =
          b ? *b : Eigen::Vector3d::Zero();
    }
}

cv::Mat BoardRenderer::Render(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double noise,
                              std::mt19937_64& rng) const {
  std::normal_distribution<double> g(0.0, noise);
  const double sq = board_.square_m;
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d o = -(Rt * t);  // camera centre in board frame
  cv::Mat img(camera_.height(), camera_.width(), CV_8U);
  for (int y = 0; y < camera_.height(); ++y) {
    for (int x = 0; x < camera_.width(); ++x) {
      double v = 40;  // background
      const Eigen::Vector3d& b = bearings_[static_cast<std::size_t>(y) * camera_.width() + x];
      if (b.squaredNorm() > 0) {
        const Eigen::Vector3d d = Rt * b;
        const double s = -o.z() / d.z();
        if (s > 0) {
          const double u = o.x() + s * d.x(), w = o.y() + s * d.y();
          const double foot = s * camera_.PixelAngle() / std::abs(d.z() + 1e-9) * 0.7;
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

void SyntheticBoardOptions::Check() const {
  if (views < 1) throw InputError("SyntheticBoardOptions.views must be >= 1");
  if (!(noise >= 0)) throw InputError("SyntheticBoardOptions.noise must be >= 0");
  if (!(min_distance_m > 0) || !(max_distance_m >= min_distance_m))
    throw InputError("SyntheticBoardOptions: need 0 < min_distance_m <= max_distance_m");
  if (!(max_off_axis_deg >= 0 && max_off_axis_deg < 90))
    throw InputError("SyntheticBoardOptions.max_off_axis_deg must be in [0, 90)");
}

std::vector<cv::Mat> RenderBoardViews(const Camera& camera, const ChessboardSpec& board,
                                      const SyntheticBoardOptions& options) {
  options.Check();
  const BoardRenderer renderer(camera, board);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<cv::Mat> images;
  for (int i = 0; i < options.views; ++i) {
    const double dist = options.min_distance_m +
                        (options.max_distance_m - options.min_distance_m) * std::abs(u(rng));
    const double off =
        (i == 0 ? 0.0 : options.max_off_axis_deg * std::sqrt(std::abs(u(rng)))) * M_PI / 180;
    const double az = 2 * M_PI * i / options.views;
    const Eigen::Vector3d dir(std::sin(off) * std::cos(az), std::sin(off) * std::sin(az),
                              std::cos(off));
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(off, Eigen::Vector3d(-std::sin(az), std::cos(az), 0)) *
         Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const Eigen::Vector3d centre_in_board(0.5 * (board.cols - 1) * board.square_m,
                                          0.5 * (board.rows - 1) * board.square_m, 0);
    const Eigen::Vector3d t = dist * dir - R * centre_in_board;
    images.push_back(renderer.Render(R, t, options.noise, rng));
  }
  return images;
}

}  // namespace skywatch
