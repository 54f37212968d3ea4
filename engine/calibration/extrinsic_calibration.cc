#include "engine/calibration/extrinsic_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "engine/calibration/spot_coverage.h"
#include "engine/core/error.h"
#include "engine/geometry/essential_matrix.h"
#include "engine/geometry/ransac.h"
#include "engine/geometry/triangulation.h"

namespace skywatch {

void ExtrinsicOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("ExtrinsicOptions." + what);
  };
  if (!(inlier_threshold_px > 0)) fail("inlier_threshold_px must be positive");
  if (!(loss_scale_px > 0)) fail("loss_scale_px must be positive");
  if (min_common_frames < 8) fail("min_common_frames must be >= 8");
  if (ransac_max_trials < 1) fail("ransac_max_trials must be >= 1");
  if (!(ransac_confidence > 0 && ransac_confidence < 1))
    fail("ransac_confidence must be in (0, 1)");
  if (ba_rounds < 1) fail("ba_rounds must be >= 1");
  if (ba_max_iterations < 1) fail("ba_max_iterations must be >= 1");
  if (coverage_grid < 1) fail("coverage_grid must be >= 1");
  if (num_threads < 1) fail("num_threads must be >= 1");
}

namespace {

struct Spot {
  int cam = 0;
  Eigen::Vector2d pixel;
  Eigen::Vector3d bearing;
};

// All spots of one synchronised frame set.
struct FrameSpots {
  FrameIndex frame = 0;
  double t = 0.0;
  std::vector<std::vector<int>> by_cam;  // spot indices per camera
  bool has_point = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::vector<int> chosen;  // per camera: spot index used, or -1
};

struct Problem {
  const Rig* rig = nullptr;
  int num_cams = 0;
  std::vector<double> sigma;  // radians per pixel, per camera
  std::vector<Spot> spots;
  std::vector<FrameSpots> frames;
  std::vector<bool> registered;
  std::vector<Rigid3d> cam_from_world;
};

double Median(std::vector<double> v) {
  if (v.empty()) return kNoValue;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

// Angle (radians) between a bearing and the direction to a point.
double AngleTo(const Rigid3d& cam_from_world, const Eigen::Vector3d& point_in_world,
               const Eigen::Vector3d& bearing) {
  const Eigen::Vector3d p = cam_from_world * point_in_world;
  const double n = p.norm();
  if (!(n > 0)) return M_PI;
  return std::acos(std::clamp(p.dot(bearing) / n, -1.0, 1.0));
}

class Calibrator {
 public:
  Calibrator(Problem* p, const ExtrinsicOptions& o) : p_(*p), o_(o) {}

  std::optional<Eigen::Vector3d> Triangulate(const std::vector<std::pair<int, int>>& views) const {
    std::vector<Eigen::Vector3d> c, d;
    for (const auto& [cam, spot] : views) {
      const Rigid3d& T = p_.cam_from_world[cam];
      c.push_back(-(T.rotation.transpose() * T.translation));
      d.push_back(T.rotation.transpose() * p_.spots[spot].bearing);
    }
    return TriangulateBearings(c, d);
  }

  double ErrorPx(int cam, int spot, const Eigen::Vector3d& X) const {
    return AngleTo(p_.cam_from_world[cam], X, p_.spots[spot].bearing) / p_.sigma[cam];
  }

  // Chooses, in one frame, the spot of each registered camera consistent
  // with one lamp position (outliers and false lights rejected) and
  // triangulates it. Two-view hypotheses over all candidate pairs; the one
  // with most consistent cameras wins.
  void ClassifyFrame(FrameSpots& f) const {
    const double thr = o_.inlier_threshold_px;
    f.chosen.assign(p_.num_cams, -1);
    f.has_point = false;
    std::vector<std::pair<int, int>> cands;  // (cam, spot)
    for (int c = 0; c < p_.num_cams; ++c) {
      if (!p_.registered[c]) continue;
      for (int s : f.by_cam[c]) cands.emplace_back(c, s);
    }
    auto assign = [&](const Eigen::Vector3d& X, std::vector<int>* chosen, double* cost) {
      int n = 0;
      *cost = 0;
      chosen->assign(p_.num_cams, -1);
      std::vector<double> best(p_.num_cams, thr);
      for (const auto& [c, s] : cands) {
        const double e = ErrorPx(c, s, X);
        if (e <= best[c]) {
          best[c] = e;
          (*chosen)[c] = s;
        }
      }
      for (int c = 0; c < p_.num_cams; ++c) {
        if ((*chosen)[c] >= 0) {
          ++n;
          *cost += best[c];
        }
      }
      return n;
    };
    auto refine = [&](const std::vector<int>& chosen) {
      std::vector<std::pair<int, int>> views;
      for (int c = 0; c < p_.num_cams; ++c)
        if (chosen[c] >= 0) views.emplace_back(c, chosen[c]);
      return Triangulate(views);
    };
    int best_n = 0;
    double best_cost = 0;
    std::vector<int> best_chosen, chosen;
    // Fast path: one spot per camera, all consistent.
    std::vector<int> counts(p_.num_cams, 0);
    for (const auto& cs : cands) ++counts[cs.first];
    bool unique = cands.size() >= 2;
    for (int c = 0; c < p_.num_cams; ++c) unique = unique && counts[c] <= 1;
    if (unique) {
      if (const auto X = Triangulate(cands)) {
        double cost;
        const int n = assign(*X, &chosen, &cost);
        if (n == static_cast<int>(cands.size())) {
          best_n = n;
          best_chosen = chosen;
        }
      }
    }
    if (best_n == 0) {
      for (std::size_t i = 0; i < cands.size(); ++i) {
        for (std::size_t j = i + 1; j < cands.size(); ++j) {
          if (cands[i].first == cands[j].first) continue;
          const auto X = Triangulate({cands[i], cands[j]});
          if (!X) continue;
          double cost;
          const int n = assign(*X, &chosen, &cost);
          if (n > best_n || (n == best_n && cost < best_cost)) {
            best_n = n;
            best_cost = cost;
            best_chosen = chosen;
          }
        }
      }
    }
    if (best_n < 2) return;
    // Refit on the chosen spots and check them again.
    for (int iter = 0; iter < 2; ++iter) {
      const auto X = refine(best_chosen);
      if (!X) return;
      double cost;
      const int n = assign(*X, &chosen, &cost);
      if (n < 2) return;
      best_chosen = chosen;
      f.point = *X;
    }
    // Cheirality: the point must be in front of the bearings (angle < 90).
    for (int c = 0; c < p_.num_cams; ++c) {
      if (best_chosen[c] < 0) continue;
      if (AngleTo(p_.cam_from_world[c], f.point, p_.spots[best_chosen[c]].bearing) > M_PI / 2)
        return;
    }
    f.chosen = best_chosen;
    f.has_point = true;
  }

  void ClassifyAll() {
    for (FrameSpots& f : p_.frames) ClassifyFrame(f);
  }

  // Frames where both cameras have exactly one spot.
  std::vector<int> CommonUniqueFrames(int a, int b, bool need_point) const {
    std::vector<int> out;
    for (int i = 0; i < static_cast<int>(p_.frames.size()); ++i) {
      const FrameSpots& f = p_.frames[i];
      if (f.by_cam[a].size() != 1 || f.by_cam[b].size() != 1) continue;
      if (need_point && (!f.has_point || f.chosen[a] < 0)) continue;
      out.push_back(i);
    }
    return out;
  }

  // Relative pose of camera `c` to registered camera `j`; sets
  // cam_from_world[c]. Returns "" or why it failed.
  std::string Link(int j, int c, bool first, int* ransac_inliers) {
    const std::vector<int> frames = CommonUniqueFrames(j, c, false);
    std::vector<BearingPair> pairs;
    for (int i : frames) {
      const FrameSpots& f = p_.frames[i];
      pairs.push_back({p_.spots[f.by_cam[j][0]].bearing, p_.spots[f.by_cam[c][0]].bearing});
    }
    RansacOptions ro;
    ro.max_error = o_.inlier_threshold_px * std::max(p_.sigma[j], p_.sigma[c]);
    ro.confidence = o_.ransac_confidence;
    ro.max_num_trials = o_.ransac_max_trials;
    // A floor on the trials: the adaptive count of Ransac<> can end the
    // search at once when the first sample's model has almost no inliers
    // (its required-trials estimate overflows).
    ro.min_num_trials = std::min(o_.ransac_max_trials, 100);
    ro.seed = o_.seed + 7919 * static_cast<std::uint64_t>(c);
    // No linear refit on all inliers: the eight-point least squares is
    // degenerate when the lamp flew at one altitude (planar points); the
    // five-point model is refined by the bundle adjustment instead.
    ro.refit_on_inliers = false;
    Ransac<EssentialMatrixEstimator> ransac(ro);
    const auto report = ransac.Estimate(pairs);
    *ransac_inliers = report.num_inliers;
    if (!report.success || report.num_inliers < o_.min_common_frames) {
      return "essential matrix with " + p_.rig->cameras[j].id + ": only " +
             std::to_string(report.num_inliers) + " inliers";
    }
    std::vector<BearingPair> inl;
    std::vector<int> inl_frames;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      if (report.inlier_mask[i]) {
        inl.push_back(pairs[i]);
        inl_frames.push_back(frames[i]);
      }
    }
    const auto pose = PoseFromEssential(report.model, inl);
    if (!pose || pose->num_in_front < o_.min_common_frames)
      return "no pose with the spots in front of both cameras";
    double scale = 1.0;
    if (!first) {
      // Scale of this link: lamp depths in camera j from the calibrated
      // points against the same depths from this unit-baseline pair.
      std::vector<double> ratios;
      const Rigid3d& Tj = p_.cam_from_world[j];
      for (std::size_t i = 0; i < inl.size(); ++i) {
        const FrameSpots& f = p_.frames[inl_frames[i]];
        if (!f.has_point || f.chosen[j] < 0) continue;
        const auto d = TwoViewDepths(pose->rotation, pose->translation, inl[i].f1, inl[i].f2);
        if (!d || (*d)[0] <= 0 || (*d)[1] <= 0) continue;
        const double depth = (Tj * f.point).dot(inl[i].f1);
        if (depth > 0) ratios.push_back(depth / (*d)[0]);
      }
      if (ratios.size() < 8)
        return "too few triangulated spots shared with " + p_.rig->cameras[j].id +
               " to fix the scale";
      scale = Median(ratios);
    }
    const Rigid3d c_from_j{pose->rotation, scale * pose->translation};
    p_.cam_from_world[c] = c_from_j * p_.cam_from_world[j];
    return "";
  }

  Problem& p_;
  const ExtrinsicOptions& o_;
};

// Angular residual in the tangent plane of the observed bearing, divided by
// the camera's pixel angle (so it reads as pixels).
struct BearingCost {
  BearingCost(const Eigen::Vector3d& bearing, double inv_sigma) : inv_sigma_(inv_sigma) {
    Eigen::Vector3d a =
        std::abs(bearing.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1_ = bearing.cross(a).normalized();
    e2_ = bearing.cross(e1_).normalized();
  }
  template <typename T>
  bool operator()(const T* q, const T* t, const T* X, T* r) const {
    T p[3];
    ceres::QuaternionRotatePoint(q, X, p);
    p[0] += t[0];
    p[1] += t[1];
    p[2] += t[2];
    const T n = ceres::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (!(n > T(0))) return false;
    r[0] = (T(e1_[0]) * p[0] + T(e1_[1]) * p[1] + T(e1_[2]) * p[2]) / n * T(inv_sigma_);
    r[1] = (T(e2_[0]) * p[0] + T(e2_[1]) * p[1] + T(e2_[2]) * p[2]) / n * T(inv_sigma_);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& bearing, double inv_sigma) {
    return new ceres::AutoDiffCostFunction<BearingCost, 2, 4, 3, 3>(
        new BearingCost(bearing, inv_sigma));
  }
  double inv_sigma_;
  Eigen::Vector3d e1_, e2_;
};

// Pixel reprojection residual through the camera model, for the intrinsics
// refinement.
template <typename Model>
struct PixelCost {
  explicit PixelCost(const Eigen::Vector2d& pixel) : pixel_(pixel) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* X, const T* intr, T* r) const {
    T p[3];
    ceres::QuaternionRotatePoint(q, X, p);
    p[0] += t[0];
    p[1] += t[1];
    p[2] += t[2];
    T uv[2];
    if (!Model::ImgFromCam(intr, p, uv)) return false;
    r[0] = uv[0] - T(pixel_.x());
    r[1] = uv[1] - T(pixel_.y());
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& pixel) {
    return new ceres::AutoDiffCostFunction<PixelCost, 2, 4, 3, 3, Model::kNumParams>(
        new PixelCost(pixel));
  }
  Eigen::Vector2d pixel_;
};

ceres::CostFunction* MakePixelCost(CameraModelId model, const Eigen::Vector2d& pixel) {
  switch (model) {
    case CameraModelId::kPinhole:
      return PixelCost<PinholeModel>::Create(pixel);
    case CameraModelId::kPinholeRadTan:
      return PixelCost<PinholeRadTanModel>::Create(pixel);
    case CameraModelId::kKannalaBrandt:
      return PixelCost<KannalaBrandtModel>::Create(pixel);
  }
  return nullptr;
}

// Bundle adjustment of the registered cameras and the frames' points.
// `scale_cam`'s translation stays on its sphere (it is the scale gauge).
void BundleAdjust(Problem& p, const ExtrinsicOptions& o, int ref, int scale_cam,
                  bool refine_intrinsics, std::vector<std::vector<double>>* intrinsics) {
  std::vector<std::array<double, 4>> q(p.num_cams);
  std::vector<std::array<double, 3>> t(p.num_cams);
  for (int c = 0; c < p.num_cams; ++c) {
    if (!p.registered[c]) continue;
    const Eigen::Quaterniond qq(p.cam_from_world[c].rotation);
    q[c] = {qq.w(), qq.x(), qq.y(), qq.z()};
    for (int k = 0; k < 3; ++k) t[c][k] = p.cam_from_world[c].translation[k];
  }
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::LossFunction* loss = new ceres::CauchyLoss(o.loss_scale_px);
  std::set<int> used;
  for (FrameSpots& f : p.frames) {
    if (!f.has_point) continue;
    for (int c = 0; c < p.num_cams; ++c) {
      const int s = f.chosen[c];
      if (s < 0) continue;
      used.insert(c);
      if (refine_intrinsics) {
        problem.AddResidualBlock(MakePixelCost(p.rig->cameras[c].camera.model(), p.spots[s].pixel),
                                 loss, q[c].data(), t[c].data(), f.point.data(),
                                 (*intrinsics)[c].data());
      } else {
        problem.AddResidualBlock(BearingCost::Create(p.spots[s].bearing, 1.0 / p.sigma[c]), loss,
                                 q[c].data(), t[c].data(), f.point.data());
      }
    }
  }
  // One loss shared by all blocks: the problem owns it and deletes it once.
  for (int c : used) {
    problem.SetManifold(q[c].data(), new ceres::QuaternionManifold());
    if (c == ref) {
      problem.SetParameterBlockConstant(q[c].data());
      problem.SetParameterBlockConstant(t[c].data());
    } else if (c == scale_cam) {
      problem.SetManifold(t[c].data(), new ceres::SphereManifold<3>());
    }
    if (refine_intrinsics) {
      const CameraModelId model = p.rig->cameras[c].camera.model();
      if (model == CameraModelId::kKannalaBrandt) {
        problem.SetManifold((*intrinsics)[c].data(),
                            new ceres::SubsetManifold(KannalaBrandtModel::kNumParams, {8}));
      }
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = o.ba_max_iterations;
  so.num_threads = o.num_threads;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (int c : used) {
    const Eigen::Quaterniond qq(q[c][0], q[c][1], q[c][2], q[c][3]);
    p.cam_from_world[c].rotation = qq.normalized().toRotationMatrix();
    p.cam_from_world[c].translation = Eigen::Vector3d(t[c][0], t[c][1], t[c][2]);
  }
}

// Reports a stage and the fraction of the whole run done to
// options.progress, if set. Shares of the run: bearings 5 %, pairwise links
// 45 %, bundle adjustment rounds 45 %, scale and report 5 %.
void ReportProgress(const ExtrinsicOptions& options, const char* stage, double fraction) {
  if (options.progress) options.progress(stage, std::clamp(fraction, 0.0, 1.0));
}

// Throws InputError for fewer than two cameras or a baseline that names an
// unknown camera, one camera twice or a non-positive distance.
void CheckInput(const Rig& rig, const std::vector<MeasuredBaseline>& baselines) {
  if (rig.cameras.size() < 2) throw InputError("rig: self-calibration needs at least two cameras");
  for (const MeasuredBaseline& b : baselines) {
    if (rig.IndexOf(b.a) < 0 || rig.IndexOf(b.b) < 0)
      throw InputError("baseline " + b.a + ":" + b.b + ": unknown camera id");
    if (b.a == b.b) throw InputError("baseline " + b.a + ":" + b.b + ": same camera twice");
    if (!(b.distance_m > 0) || !std::isfinite(b.distance_m))
      throw InputError("baseline " + b.a + ":" + b.b + ": distance must be positive");
  }
}

// Step 1, bearings: every spot through its camera's intrinsics (spots
// outside the model's valid region or field of view dropped), grouped by
// frame in frame order; counts each camera's spots in `reports`. Throws
// InputError for a spot of an unknown camera.
Problem CollectBearings(const Rig& rig, const std::vector<Observation2d>& obs,
                        std::vector<CameraCalibrationReport>* reports) {
  const int n_cams = static_cast<int>(rig.cameras.size());
  Problem p;
  p.rig = &rig;
  p.num_cams = n_cams;
  for (const RigCamera& rc : rig.cameras) p.sigma.push_back(rc.camera.PixelAngle());
  std::map<FrameIndex, int> frame_index;
  for (const Observation2d& o : obs) {
    const int c = rig.IndexOf(o.camera);
    if (c < 0) throw InputError("spots: unknown camera id '" + o.camera + "'");
    ++(*reports)[c].num_spots;
    const auto bearing = rig.cameras[c].camera.CamFromImg(Eigen::Vector2d(o.x, o.y));
    if (!bearing) continue;
    if (Camera::FieldAngle(*bearing) > rig.cameras[c].camera.MaxFieldAngle()) continue;
    auto [it, inserted] = frame_index.emplace(o.frame, static_cast<int>(p.frames.size()));
    if (inserted) {
      FrameSpots f;
      f.frame = o.frame;
      f.t = o.t;
      f.by_cam.resize(n_cams);
      p.frames.push_back(std::move(f));
    }
    p.frames[it->second].by_cam[c].push_back(static_cast<int>(p.spots.size()));
    p.spots.push_back({c, Eigen::Vector2d(o.x, o.y), *bearing});
  }
  std::sort(p.frames.begin(), p.frames.end(),
            [](const FrameSpots& a, const FrameSpots& b) { return a.frame < b.frame; });
  for (FrameSpots& f : p.frames) f.chosen.assign(n_cams, -1);
  p.registered.assign(n_cams, false);
  p.cam_from_world.assign(n_cams, Rigid3d());
  return p;
}

// Step 2, pairwise relative poses: registers the cameras one by one, each
// through the calibrated camera it shares most single-spot frames with
// (essential matrix + RANSAC, Calibrator::Link; the first link fixes the
// unit of length, later ones take their scale from the triangulated lamp),
// re-classifying the spots after each link and bundle-adjusting from the
// third camera on. Sets each camera's status, linked_to and ransac_inliers.
// Returns the first linked camera (the scale gauge), or -1 if none could be.
int LinkCameras(Problem& p, Calibrator& cal, const ExtrinsicOptions& options, int ref,
                std::vector<CameraCalibrationReport>* reports) {
  const int n_cams = p.num_cams;
  const Rig& rig = *p.rig;
  std::vector<bool> failed(n_cams, false);
  auto link_progress = [&] {
    int done = 0;
    for (int c = 0; c < n_cams; ++c) done += p.registered[c] || failed[c];
    ReportProgress(options, "pairwise", 0.05 + 0.45 * (done - 1) / (n_cams - 1));
  };
  link_progress();
  int scale_cam = -1;
  while (true) {
    int best_c = -1, best_j = -1, best_n = 0;
    const bool first = scale_cam < 0;
    for (int c = 0; c < n_cams; ++c) {
      if (p.registered[c] || failed[c]) continue;
      for (int j = 0; j < n_cams; ++j) {
        if (!p.registered[j]) continue;
        const int n = static_cast<int>(cal.CommonUniqueFrames(j, c, !first).size());
        if (n > best_n) {
          best_n = n;
          best_c = c;
          best_j = j;
        }
      }
    }
    if (best_c < 0 || best_n < options.min_common_frames) break;
    CameraCalibrationReport& rep = (*reports)[best_c];
    rep.linked_to = rig.cameras[best_j].id;
    const std::string why = cal.Link(best_j, best_c, first, &rep.ransac_inliers);
    if (!why.empty()) {
      failed[best_c] = true;
      rep.status = why;
      link_progress();
      continue;
    }
    p.registered[best_c] = true;
    link_progress();
    rep.status = "calibrated";
    if (first) scale_cam = best_c;
    cal.ClassifyAll();
    // Refine the poses so far before the next link.
    int n_reg = 0;
    for (bool r : p.registered) n_reg += r;
    if (n_reg >= 3) {
      BundleAdjust(p, options, ref, scale_cam, false, nullptr);
      cal.ClassifyAll();
    }
  }
  for (int c = 0; c < n_cams; ++c) {
    if (!p.registered[c] && !failed[c]) {
      (*reports)[c].status = "too few spots shared with a calibrated camera (needs " +
                             std::to_string(options.min_common_frames) + ")";
    }
  }
  return scale_cam;
}

// Steps 3 and 4, triangulation and bundle adjustment: options.ba_rounds
// rounds of bundle adjustment, each but the last followed by a new
// classification (triangulation) of every frame's spots. With
// refine_intrinsics the last round also fits the intrinsics, which replace
// those of `result_rig`'s calibrated cameras and give the spots new
// bearings.
void RefineByBundleAdjustment(Problem& p, Calibrator& cal, const ExtrinsicOptions& options, int ref,
                              int scale_cam, Rig* result_rig) {
  const Rig& rig = *p.rig;
  const int n_cams = p.num_cams;
  std::vector<std::vector<double>> intrinsics(n_cams);
  for (int c = 0; c < n_cams; ++c) intrinsics[c] = rig.cameras[c].camera.params();
  for (int round = 0; round < options.ba_rounds; ++round) {
    const bool last = round + 1 == options.ba_rounds;
    const bool intr = options.refine_intrinsics && last;
    ReportProgress(options, "bundle_adjustment", 0.5 + 0.45 * round / options.ba_rounds);
    BundleAdjust(p, options, ref, scale_cam, intr, &intrinsics);
    if (intr) {
      // New intrinsics -> new bearings and pixel angles.
      for (int c = 0; c < n_cams; ++c) {
        if (!p.registered[c]) continue;
        const RigCamera& rc = rig.cameras[c];
        result_rig->cameras[c].camera =
            Camera(rc.camera.model(), rc.camera.width(), rc.camera.height(), intrinsics[c],
                   rc.camera.fov_deg());
      }
      for (Spot& s : p.spots) {
        if (const auto b = result_rig->cameras[s.cam].camera.CamFromImg(s.pixel)) s.bearing = *b;
      }
    }
    if (!last) cal.ClassifyAll();
  }
}

Eigen::Vector3d CameraCentre(const Rigid3d& cam_from_world) {
  return Eigen::Vector3d(-(cam_from_world.rotation.transpose() * cam_from_world.translation));
}

// Step 5, metric scale: the least-squares factor s = sum(d_cal d_meas) /
// sum(d_cal^2) over the baselines between calibrated cameras, applied to
// every translation and lamp point; then each baseline's calibrated length
// and their RMS error. Without such a baseline the scale stays 1 and
// metric_scale false.
void ApplyMetricScale(Problem& p, const std::vector<MeasuredBaseline>& baselines,
                      ExtrinsicResult* result) {
  const Rig& rig = *p.rig;
  double num = 0, den = 0;
  for (const MeasuredBaseline& b : baselines) {
    const int a = rig.IndexOf(b.a), bb = rig.IndexOf(b.b);
    if (!p.registered[a] || !p.registered[bb]) continue;
    const double d =
        (CameraCentre(p.cam_from_world[a]) - CameraCentre(p.cam_from_world[bb])).norm();
    num += d * b.distance_m;
    den += d * d;
  }
  double scale = 1.0;
  if (den > 0) {
    scale = num / den;
    result->metric_scale = true;
  }
  for (int c = 0; c < p.num_cams; ++c) p.cam_from_world[c].translation *= scale;
  for (FrameSpots& f : p.frames) f.point *= scale;

  double sq = 0;
  int nb = 0;
  for (const MeasuredBaseline& b : baselines) {
    BaselineReport br{b.a, b.b, b.distance_m, kNoValue};
    const int a = rig.IndexOf(b.a), bb = rig.IndexOf(b.b);
    if (p.registered[a] && p.registered[bb]) {
      br.calibrated_m =
          (CameraCentre(p.cam_from_world[a]) - CameraCentre(p.cam_from_world[bb])).norm();
      sq += (br.calibrated_m - b.distance_m) * (br.calibrated_m - b.distance_m);
      ++nb;
    }
    result->baselines.push_back(br);
  }
  if (nb > 0) result->scale_rms_m = std::sqrt(sq / nb);
}

// Fraction of the in-view cells of a grid x grid split of the image
// (CellsInView) that hold an inlier.
double Coverage(const Camera& cam, const std::vector<char>& covered, int grid) {
  const std::vector<char> in_view = CellsInView(cam, grid);
  int valid = 0, hit = 0;
  for (std::size_t i = 0; i < in_view.size(); ++i) {
    if (!in_view[i]) continue;
    ++valid;
    hit += covered[i];
  }
  return valid > 0 ? static_cast<double>(hit) / valid : 0.0;
}

// The report and the output rig: the lamp points, per camera the inliers,
// outliers, reprojection RMS (pixels, through the model) and coverage, and
// the calibrated cameras' poses (the others' removed).
void FillReport(const Problem& p, const ExtrinsicOptions& options, ExtrinsicResult* result) {
  const int n_cams = p.num_cams;
  const int G = options.coverage_grid;
  std::vector<std::vector<char>> covered(n_cams, std::vector<char>(G * G, 0));
  std::vector<double> sq_err(n_cams, 0.0);
  for (const FrameSpots& f : p.frames) {
    if (!f.has_point) continue;
    LampPoint lp{f.frame, f.t, f.point.x(), f.point.y(), f.point.z(), 0};
    for (int c = 0; c < n_cams; ++c) {
      const int s = f.chosen[c];
      if (s < 0) continue;
      ++lp.n_views;
      const RigCamera& rc = result->rig.cameras[c];
      ++result->cameras[c].inliers;
      const auto uv = rc.camera.ImgFromCam(p.cam_from_world[c] * f.point);
      const Eigen::Vector2d& px = p.spots[s].pixel;
      if (uv) sq_err[c] += (*uv - px).squaredNorm();
      covered[c][CoverageCell(px.y(), rc.camera.height(), G) * G +
                 CoverageCell(px.x(), rc.camera.width(), G)] = 1;
    }
    result->points.push_back(lp);
  }
  for (int c = 0; c < n_cams; ++c) {
    CameraCalibrationReport& rep = result->cameras[c];
    rep.outliers = rep.num_spots - rep.inliers;
    if (!p.registered[c]) {
      result->rig.cameras[c].world_from_cam.reset();
      continue;
    }
    rep.calibrated = true;
    if (rep.inliers > 0) rep.reproj_rms_px = std::sqrt(sq_err[c] / rep.inliers);
    result->rig.cameras[c].world_from_cam = p.cam_from_world[c].Inverse();
    rep.coverage = Coverage(result->rig.cameras[c].camera, covered[c], G);
  }
}

// The result when no camera but the reference could be linked: the
// reference alone, at the identity, and the baselines uncalibrated.
void ReferenceOnly(const std::vector<MeasuredBaseline>& baselines, int ref,
                   ExtrinsicResult* result) {
  result->cameras[ref].status = "reference (no other camera could be calibrated)";
  for (RigCamera& rc : result->rig.cameras) rc.world_from_cam.reset();
  result->rig.cameras[ref].world_from_cam = Rigid3d();
  for (const MeasuredBaseline& b : baselines) result->baselines.push_back({b.a, b.b, b.distance_m});
}

}  // namespace

ExtrinsicResult CalibrateExtrinsics(const Rig& rig, const std::vector<Observation2d>& obs,
                                    const std::vector<MeasuredBaseline>& baselines,
                                    const ExtrinsicOptions& options) {
  options.Check();
  ReportProgress(options, "bearings", 0.0);
  CheckInput(rig, baselines);
  ExtrinsicResult result;
  result.rig = rig;
  result.rig.world_from_reference.reset();  // a new reference frame
  result.cameras.resize(rig.cameras.size());
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) result.cameras[c].id = rig.cameras[c].id;

  Problem p = CollectBearings(rig, obs, &result.cameras);
  const int ref = 0;  // the rig's first camera, at the identity
  p.registered[ref] = true;
  result.cameras[ref].status = "reference";
  Calibrator cal(&p, options);
  const int scale_cam = LinkCameras(p, cal, options, ref, &result.cameras);
  if (scale_cam < 0) {
    ReferenceOnly(baselines, ref, &result);
    ReportProgress(options, "done", 1.0);
    return result;
  }
  RefineByBundleAdjustment(p, cal, options, ref, scale_cam, &result.rig);
  ReportProgress(options, "scale", 0.95);
  ApplyMetricScale(p, baselines, &result);
  FillReport(p, options, &result);
  ReportProgress(options, "done", 1.0);
  return result;
}

}  // namespace skywatch
