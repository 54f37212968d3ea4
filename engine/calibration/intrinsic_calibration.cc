#include "engine/calibration/intrinsic_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "engine/core/error.h"

namespace skywatch {

void IntrinsicOptions::Check() const {
  if (!(huber_px > 0)) throw std::invalid_argument("IntrinsicOptions.huber_px must be positive");
  if (rounds < 1) throw std::invalid_argument("IntrinsicOptions.rounds must be >= 1");
  if (max_iterations < 1)
    throw std::invalid_argument("IntrinsicOptions.max_iterations must be >= 1");
}

std::optional<BoardView> DetectChessboard(const cv::Mat& image_in, const ChessboardSpec& board,
                                          const std::string& name) {
  cv::Mat image = image_in;
  if (image.channels() == 3) cv::cvtColor(image_in, image, cv::COLOR_BGR2GRAY);
  if (image.depth() != CV_8U) image.convertTo(image, CV_8U);
  const cv::Size size(board.cols, board.rows);
  std::vector<cv::Point2f> corners;
  // The classic detector is fast; the sector-based one finds more boards on
  // strongly distorted views and is the fallback.
  bool found = cv::findChessboardCorners(
      image, size, corners,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (found) {
    cv::cornerSubPix(image, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3));
  } else {
    found = cv::findChessboardCornersSB(image, size, corners, cv::CALIB_CB_ACCURACY);
  }
  if (!found || static_cast<int>(corners.size()) != board.cols * board.rows) return std::nullopt;
  BoardView v;
  v.name = name;
  for (const auto& c : corners) v.corners.emplace_back(c.x, c.y);
  return v;
}

namespace {

using Params = std::array<double, KannalaBrandtModel::kNumParams>;

struct CornerCost {
  CornerCost(const Eigen::Vector2d& pixel, const Eigen::Vector3d& point)
      : pixel_(pixel), point_(point) {}
  template <typename T>
  bool operator()(const T* intr, const T* aa, const T* t, T* r) const {
    const T X[3] = {T(point_.x()), T(point_.y()), T(point_.z())};
    T p[3];
    ceres::AngleAxisRotatePoint(aa, X, p);
    p[0] += t[0];
    p[1] += t[1];
    p[2] += t[2];
    T uv[2];
    if (!KannalaBrandtModel::ImgFromCam(intr, p, uv)) return false;
    r[0] = uv[0] - T(pixel_.x());
    r[1] = uv[1] - T(pixel_.y());
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& pixel, const Eigen::Vector3d& point) {
    return new ceres::AutoDiffCostFunction<CornerCost, 2, KannalaBrandtModel::kNumParams, 3, 3>(
        new CornerCost(pixel, point));
  }
  Eigen::Vector2d pixel_;
  Eigen::Vector3d point_;
};

struct Pose {
  std::array<double, 3> aa{0, 0, 0};
  std::array<double, 3> t{0, 0, 1};
};

std::vector<Eigen::Vector3d> BoardPoints(const ChessboardSpec& b) {
  std::vector<Eigen::Vector3d> pts;
  for (int r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.cols; ++c) pts.emplace_back(c * b.square_m, r * b.square_m, 0.0);
  return pts;
}

// Board pose from the corners' bearings under `intr` (planar PnP on the
// bearings that are less than 85 degrees off the axis).
std::optional<Pose> PoseFromBearings(const Params& intr, int width, int height,
                                     const BoardView& view,
                                     const std::vector<Eigen::Vector3d>& points) {
  const Camera cam(CameraModelId::kKannalaBrandt, width, height,
                   std::vector<double>(intr.begin(), intr.end()));
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (std::size_t i = 0; i < view.corners.size(); ++i) {
    const auto b = cam.CamFromImg(view.corners[i]);
    if (!b || (*b).z() < std::cos(85.0 * M_PI / 180)) continue;
    obj.emplace_back(points[i].x(), points[i].y(), 0.0f);
    img.emplace_back((*b).x() / (*b).z(), (*b).y() / (*b).z());
  }
  if (obj.size() < 4) return std::nullopt;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false,
                    cv::SOLVEPNP_IPPE)) {
    return std::nullopt;
  }
  Pose p;
  for (int k = 0; k < 3; ++k) {
    p.aa[k] = rvec.at<double>(k);
    p.t[k] = tvec.at<double>(k);
  }
  return p;
}

// Reprojection errors (px) of every corner of one view.
std::vector<double> ViewErrors(const Params& intr, const Pose& pose, const BoardView& view,
                               const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> e;
  for (std::size_t i = 0; i < view.corners.size(); ++i) {
    double r[2];
    CornerCost cost(view.corners[i], points[i]);
    if (cost(intr.data(), pose.aa.data(), pose.t.data(), r))
      e.push_back(std::hypot(r[0], r[1]));
    else
      e.push_back(1e3);
  }
  return e;
}

double Rms(const std::vector<double>& e) {
  double s = 0;
  for (double v : e) s += v * v;
  return e.empty() ? kNoValue : std::sqrt(s / e.size());
}

enum class Stage { kFirst, kSecond, kPolish };

void Refine(Params* intr, std::vector<Pose>* poses, const std::vector<BoardView>& views,
            const std::vector<bool>& use, const std::vector<Eigen::Vector3d>& points, Stage stage,
            const IntrinsicOptions& o) {
  ceres::Problem problem;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!use[v]) continue;
    for (std::size_t i = 0; i < points.size(); ++i) {
      problem.AddResidualBlock(CornerCost::Create(views[v].corners[i], points[i]),
                               new ceres::HuberLoss(o.huber_px), intr->data(),
                               (*poses)[v].aa.data(), (*poses)[v].t.data());
    }
  }
  std::vector<int> fixed;
  switch (stage) {
    case Stage::kFirst:
    case Stage::kPolish:
      fixed = {8};  // k2nd
      break;
    case Stage::kSecond:
      fixed = {0, 1, 2, 3, 4, 5, 6, 7};  // all but k2nd
      break;
  }
  problem.SetManifold(intr->data(),
                      new ceres::SubsetManifold(KannalaBrandtModel::kNumParams, fixed));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = o.max_iterations;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
}

}  // namespace

IntrinsicResult CalibrateIntrinsics(const std::vector<BoardView>& views,
                                    const std::vector<ImageReport>& failed, int width, int height,
                                    const ChessboardSpec& board, const IntrinsicOptions& options) {
  options.Check();
  if (board.cols < 2 || board.rows < 2 || !(board.square_m > 0))
    throw InputError("board: needs at least 2x2 inner corners and a positive square size");
  const std::vector<Eigen::Vector3d> points = BoardPoints(board);
  IntrinsicResult result;
  result.images = failed;
  std::vector<Pose> poses(views.size());
  std::vector<bool> use(views.size(), false);

  // Equidistant starting guesses; keep the one whose poses fit best.
  Params best{};
  double best_rms = std::numeric_limits<double>::infinity();
  for (double frac : {0.22, 0.28, 0.35, 0.45, 0.6}) {
    const double f = frac * std::min(width, height);
    Params guess = {f, f, (width - 1) / 2.0, (height - 1) / 2.0, 0, 0, 0, 0, 0};
    std::vector<double> all;
    for (const BoardView& v : views) {
      const auto p = PoseFromBearings(guess, width, height, v, points);
      if (!p) continue;
      const auto e = ViewErrors(guess, *p, v, points);
      all.insert(all.end(), e.begin(), e.end());
    }
    const double rms = all.size() >= 3 * points.size() ? Rms(all) : kNoValue;
    if (std::isfinite(rms) && rms < best_rms) {
      best_rms = rms;
      best = guess;
    }
  }
  if (!std::isfinite(best_rms)) throw InputError("intrinsics: fewer than 3 usable board views");
  Params intr = best;

  auto recompute_poses = [&] {
    int n = 0;
    for (std::size_t v = 0; v < views.size(); ++v) {
      const auto p = PoseFromBearings(intr, width, height, views[v], points);
      use[v] = p.has_value();
      if (p) {
        poses[v] = *p;
        ++n;
      }
    }
    return n;
  };
  for (int round = 0; round < options.rounds; ++round) {
    if (recompute_poses() < 3) throw InputError("intrinsics: fewer than 3 usable board views");
    Refine(&intr, &poses, views, use, points, Stage::kFirst, options);
  }
  // Views that do not fit (a wrong detection) are dropped and the fit redone.
  std::vector<double> view_rms(views.size(), kNoValue);
  std::vector<double> rms_list;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!use[v]) continue;
    view_rms[v] = Rms(ViewErrors(intr, poses[v], views[v], points));
    rms_list.push_back(view_rms[v]);
  }
  std::nth_element(rms_list.begin(), rms_list.begin() + rms_list.size() / 2, rms_list.end());
  const double median_rms = rms_list[rms_list.size() / 2];
  std::vector<std::string> rejected(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (use[v] && view_rms[v] > std::max(1.0, 5 * median_rms)) {
      use[v] = false;
      rejected[v] = "reprojection RMS " + std::to_string(view_rms[v]) + " px: rejected";
    } else if (!use[v]) {
      rejected[v] = "no pose from the corners";
    }
  }
  Refine(&intr, &poses, views, use, points, Stage::kFirst, options);
  std::vector<double> all;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!use[v]) continue;
    const auto e = ViewErrors(intr, poses[v], views[v], points);
    all.insert(all.end(), e.begin(), e.end());
  }
  result.first_stage_rms_px = Rms(all);
  if (options.second_stage) {
    Refine(&intr, &poses, views, use, points, Stage::kSecond, options);
    Refine(&intr, &poses, views, use, points, Stage::kPolish, options);
  }
  all.clear();
  for (std::size_t v = 0; v < views.size(); ++v) {
    ImageReport rep;
    rep.name = views[v].name;
    rep.used = use[v];
    rep.failure = rejected[v];
    if (use[v]) {
      const auto e = ViewErrors(intr, poses[v], views[v], points);
      rep.rms_px = Rms(e);
      all.insert(all.end(), e.begin(), e.end());
    }
    result.images.push_back(rep);
  }
  result.rms_px = Rms(all);
  result.camera = Camera(CameraModelId::kKannalaBrandt, width, height,
                         std::vector<double>(intr.begin(), intr.end()));
  return result;
}

}  // namespace skywatch
