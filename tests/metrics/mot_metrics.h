#pragma once
// Standard multi-object tracking metrics for the tests:
// - CLEAR MOT (Bernardin & Stiefelhagen 2008): per frame, correspondences of
//   the previous frame are kept while still within the distance threshold,
//   the rest are matched by minimum total distance (Hungarian); an identity
//   switch is counted when a ground-truth object is matched to a different
//   hypothesis than the one it was last matched to.
//   MOTA = 1 - (FN + FP + IDSW) / GT, MOTP = mean matched distance.
// - Identity metrics (Ristani et al. 2016): one global one-to-one matching
//   of ground-truth trajectories to hypothesis trajectories maximising the
//   number of frames they coincide (IDTP); IDF1 = 2 IDTP / (GT + HYP).
// Distances are Euclidean in metres; a pair counts only if closer than
// the threshold.
// "Don't care" objects (distractors such as birds, as in the MOT16/KITTI
// ignore classes): each frame's hypotheses are first matched jointly to the
// truth and the don't-care objects (minimum total distance within the
// threshold); a hypothesis matched to a don't-care object is dropped before
// scoring, so a track on a bird is neither a false positive nor a match.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace skywatch::metrics {

struct MotObject {
  std::int64_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct MotFrame {
  std::vector<MotObject> truth;
  std::vector<MotObject> hypotheses;
  std::vector<MotObject> dont_care;  // distractors: positions only (ids unused)
};

// The frames with every hypothesis matched to a don't-care object removed
// (dont_care emptied). Both metrics below apply it first.
std::vector<MotFrame> WithoutDontCare(const std::vector<MotFrame>& frames, double threshold_m);
// Hypotheses removed by WithoutDontCare, summed over frames.
std::int64_t CountDontCareHypotheses(const std::vector<MotFrame>& frames, double threshold_m);

struct ClearMotResult {
  std::int64_t num_truth = 0;  // ground-truth objects summed over frames
  std::int64_t num_hypotheses = 0;
  std::int64_t matches = 0;
  std::int64_t false_negatives = 0;
  std::int64_t false_positives = 0;
  std::int64_t id_switches = 0;
  double mota = 0.0;
  double motp_m = 0.0;  // mean distance of the matches
  double rmse_m = 0.0;  // root mean square distance of the matches
};

struct IdentityResult {
  std::int64_t idtp = 0, idfp = 0, idfn = 0;
  double idf1 = 0.0, idp = 0.0, idr = 0.0;
};

// Ids must be unique within a frame (throws std::invalid_argument).
ClearMotResult ComputeClearMot(const std::vector<MotFrame>& frames, double threshold_m);
IdentityResult ComputeIdentityMetrics(const std::vector<MotFrame>& frames, double threshold_m);

// Root mean square of the given errors (0 for none).
double Rmse(const std::vector<double>& errors);

}  // namespace skywatch::metrics
