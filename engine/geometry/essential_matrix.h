#pragma once
// Relative pose of two central cameras from bearing correspondences.
//
// Convention: x2 = R * x1 + t (cam2_from_cam1), E = [t]_x R, so that
// f2^T E f1 = 0 for unit bearings f1 (camera 1) and f2 (camera 2).
//
// The minimal solver is the five-point algorithm (Stewenius, Engels and
// Nister 2006: Groebner basis, 10x10 action matrix), written on bearings, so
// it is valid past 90 degrees where pinhole coordinates do not exist, and it
// is not degenerate when the points lie on a plane (a lamp flown at constant
// altitude), unlike the linear eight-point algorithm, which is kept for the
// least-squares refit of >= 8 correspondences (do not refit on planar data).
// The residual is angular: the larger of the two angles between a bearing
// and the epipolar plane of its partner, in radians.
#include <Eigen/Core>
#include <optional>
#include <vector>

namespace skywatch {

struct BearingPair {
  Eigen::Vector3d f1;  // bearing in camera 1
  Eigen::Vector3d f2;  // bearing in camera 2
};

// An Estimator for Ransac<> (engine/geometry/ransac.h).
class EssentialMatrixEstimator {
 public:
  using Sample = BearingPair;
  using Model = Eigen::Matrix3d;  // essential matrix
  static constexpr int kMinNumSamples = 5;

  // Five correspondences: the up to ten essential matrices of the
  // five-point solver. Eight or more: the linear least-squares essential
  // matrix projected onto the essential manifold (one model). Six or seven:
  // none.
  std::vector<Model> Estimate(const std::vector<Sample>& samples) const;
  // Angular epipolar error of each correspondence (radians).
  void Residuals(const std::vector<Sample>& samples, const Model& E,
                 std::vector<double>* residuals) const;
};

// Angular epipolar error of one correspondence (radians).
double EpipolarAngle(const Eigen::Matrix3d& E, const Eigen::Vector3d& f1,
                     const Eigen::Vector3d& f2);

struct RelativePose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // cam2_from_cam1
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // unit length
  int num_in_front = 0;  // correspondences in front of both cameras
};

// Decomposes E (SVD) into the four (R, t) candidates and keeps the one that
// puts most of the given correspondences in front of both cameras
// (cheirality). nullopt if no candidate has any point in front.
std::optional<RelativePose> PoseFromEssential(const Eigen::Matrix3d& E,
                                              const std::vector<BearingPair>& pairs);

// Depths (d1, d2) along f1 and f2 of the midpoint of the closest points of
// the two rays, for x2 = R x1 + t. nullopt for (near-)parallel rays.
std::optional<Eigen::Vector2d> TwoViewDepths(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                             const Eigen::Vector3d& f1, const Eigen::Vector3d& f2);

}  // namespace skywatch
