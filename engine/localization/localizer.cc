#include "engine/localization/localizer.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "engine/geometry/assignment.h"
#include "engine/geometry/epipolar.h"
#include "engine/geometry/triangulation.h"

namespace skywatch {

void LocalizerOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("LocalizerOptions." + what);
  };
  if (!(pixel_sigma_px > 0) || !std::isfinite(pixel_sigma_px))
    fail("pixel_sigma_px must be positive and finite");
  if (!(pair_gate_probability > 0 && pair_gate_probability < 1))
    fail("pair_gate_probability must be in (0, 1)");
  if (!(point_gate_probability > 0 && point_gate_probability < 1))
    fail("point_gate_probability must be in (0, 1)");
  if (!(max_reproj_rms_px > 0)) fail("max_reproj_rms_px must be positive");
  for (int i = 0; i < 3; ++i) {
    if (std::isnan(airspace_min[i]) || std::isnan(airspace_max[i]) ||
        !(airspace_min[i] < airspace_max[i]))
      fail("airspace_min must be below airspace_max on every axis");
  }
  if (std::isnan(ground_z) || ground_z == std::numeric_limits<double>::infinity())
    fail("ground_z must be finite or -inf");
  if (!std::isfinite(min_height_above_ground_m)) fail("min_height_above_ground_m must be finite");
  if (!(min_range_m >= 0) || !(max_range_m > min_range_m))
    fail("min_range_m must be >= 0 and below max_range_m");
  if (!(miss_probability >= 0 && miss_probability <= 1)) fail("miss_probability must be in [0, 1]");
  if (!(min_two_view_miss_likelihood >= 0 && min_two_view_miss_likelihood <= 1))
    fail("min_two_view_miss_likelihood must be in [0, 1]");
  if (!(false_candidate_rate > 0) || !std::isfinite(false_candidate_rate))
    fail("false_candidate_rate must be positive and finite");
  if (!(track_prior_odds >= 1) || !std::isfinite(track_prior_odds))
    fail("track_prior_odds must be finite and >= 1");
  if (max_candidates_per_camera < 1) fail("max_candidates_per_camera must be >= 1");
  if (!(prediction_gate_probability > 0 && prediction_gate_probability < 1))
    fail("prediction_gate_probability must be in (0, 1)");
  if (!(merged_blob_radius_rad >= 0 && merged_blob_radius_rad < M_PI))
    fail("merged_blob_radius_rad must be in [0, pi)");
  try {
    miss_rate.Check();
    pixel_noise.Check();
    false_candidates.Check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("LocalizerOptions.") + e.what());
  }
}

namespace {

struct Candidate {
  int camera = -1;
  int index = -1;  // in that camera's input list
  Eigen::Vector2d pixel;
  Eigen::Vector3d bearing;     // unit, world frame
  Eigen::Matrix3d covariance;  // of the bearing, world frame
  double half_size_rad = 0.0;  // half the larger side of its box as an angle (0: no box)
};

struct Hypothesis {
  std::vector<int> members;  // candidate ids, one per camera, sorted by camera
  TriangulatedPoint point;
  bool predicted = false;  // consistent with a prediction (track-aided)
};

}  // namespace

// Per-frame working state and the steps of the algorithm.
struct Localizer::Impl {
  const Localizer& self;
  std::vector<Candidate> candidates;
  std::vector<std::vector<int>> by_camera;  // candidate ids per camera
  Eigen::MatrixXd edge;                     // pairwise epipolar chi2, +inf if gated out
  std::vector<char> used;
  const std::vector<PredictedTarget>* predictions = nullptr;
  std::vector<double> sigma_px;          // per camera, for this frame set
  std::vector<double> false_candidates;  // per camera, for this frame set

  explicit Impl(const Localizer& s)
      : self(s), sigma_px(s.PixelSigmas()), false_candidates(s.FalseCandidateRates()) {}

  const Camera& CameraOf(int id) const { return self.rig_->cameras[candidates[id].camera].camera; }
  const Rigid3d& PoseOf(int id) const { return self.world_from_cam_[candidates[id].camera]; }

  void Unproject(const FrameCandidates& input) {
    const LocalizerOptions& o = self.options_;
    by_camera.assign(input.pixels.size(), {});
    for (std::size_t c = 0; c < input.pixels.size(); ++c) {
      const Camera& camera = self.rig_->cameras[c].camera;
      const Rigid3d& pose = self.world_from_cam_[c];
      const int count =
          std::min<int>(static_cast<int>(input.pixels[c].size()), o.max_candidates_per_camera);
      for (int k = 0; k < count; ++k) {
        const Eigen::Vector2d& px = input.pixels[c][k];
        const auto b = camera.CamFromImg(px);
        if (!b) continue;
        const auto cov = BearingCovariance(camera, *b, sigma_px[c]);
        if (!cov) continue;
        Candidate cand;
        cand.camera = static_cast<int>(c);
        cand.index = k;
        cand.pixel = px;
        cand.bearing = pose.rotation * *b;
        cand.covariance = pose.rotation * *cov * pose.rotation.transpose();
        if (c < input.rows.size() && k < static_cast<int>(input.rows[c].size()) &&
            input.rows[c][k].HasBox()) {
          const double half = 0.5 * std::max(input.rows[c][k].w, input.rows[c][k].h);
          const auto edge = camera.CamFromImg(px + Eigen::Vector2d(half, 0.0));
          if (edge)
            cand.half_size_rad =
                std::acos(std::clamp(edge->normalized().dot(b->normalized()), -1.0, 1.0));
        }
        by_camera[c].push_back(static_cast<int>(candidates.size()));
        candidates.push_back(cand);
      }
    }
    used.assign(candidates.size(), 0);
  }

  void BuildEdges() {
    const int n = static_cast<int>(candidates.size());
    edge = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
    const int num_cameras = static_cast<int>(by_camera.size());
    for (int a = 0; a < num_cameras; ++a) {
      for (int b = a + 1; b < num_cameras; ++b) {
        const Eigen::Vector3d& ca = self.world_from_cam_[a].translation;
        const Eigen::Vector3d& cb = self.world_from_cam_[b].translation;
        for (int i : by_camera[a]) {
          for (int j : by_camera[b]) {
            const Candidate& x = candidates[i];
            const Candidate& y = candidates[j];
            // The chi2 gate first (most pairs fail it), then the full test.
            if (!(EpipolarChi2(ca, x.bearing, x.covariance, cb, y.bearing, y.covariance) <=
                  self.pair_gate_chi2_))
              continue;
            const EpipolarError e =
                AngularEpipolarError(ca, x.bearing, x.covariance, cb, y.bearing, y.covariance);
            if (e.InFront()) edge(i, j) = edge(j, i) = e.chi2;
          }
        }
      }
    }
  }

  // Triangulates and checks a group of candidates; on a failed residual test
  // the worst view is dropped while >= 3 remain.
  std::optional<Hypothesis> Evaluate(std::vector<int> members) const {
    std::vector<Eigen::Vector3d> centers, bearings;
    std::vector<PixelObservation> views;
    while (members.size() >= 2) {
      centers.clear();
      bearings.clear();
      views.clear();
      for (int id : members) {
        centers.push_back(PoseOf(id).translation);
        bearings.push_back(candidates[id].bearing);
        PixelObservation v;
        v.camera = &CameraOf(id);
        v.world_from_cam = PoseOf(id);
        v.pixel = candidates[id].pixel;
        v.sigma_px = sigma_px[candidates[id].camera];
        views.push_back(v);
      }
      const auto linear = TriangulateBearings(centers, bearings);
      if (!linear) return std::nullopt;
      const auto point = RefinePoint(views, *linear);
      if (!point) return std::nullopt;
      if (point->chi2 <= self.point_gate_chi2_[members.size()]) {
        if (!Plausible(*point, views)) return std::nullopt;
        return Hypothesis{members, *point, MatchesPrediction(*point)};
      }
      if (members.size() == 2) return std::nullopt;
      std::size_t worst = 0;
      for (std::size_t v = 1; v < members.size(); ++v)
        if (point->residuals_px[v].squaredNorm() > point->residuals_px[worst].squaredNorm())
          worst = v;
      members.erase(members.begin() + static_cast<long>(worst));
    }
    return std::nullopt;
  }

  // False-target checks: airspace, ground, range, residual, field of view.
  bool Plausible(const TriangulatedPoint& p, const std::vector<PixelObservation>& views) const {
    const LocalizerOptions& o = self.options_;
    const Eigen::Vector3d& x = p.position_in_world;
    for (int i = 0; i < 3; ++i)
      if (!(x[i] >= o.airspace_min[i] && x[i] <= o.airspace_max[i])) return false;
    if (!(x.z() >= o.ground_z + o.min_height_above_ground_m)) return false;
    if (!(p.reproj_rms_px <= o.max_reproj_rms_px)) return false;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& v : views) {
      const Eigen::Vector3d ray =
          v.world_from_cam.rotation.transpose() * (x - v.world_from_cam.translation);
      if (!v.camera->InFieldOfView(ray)) return false;
      nearest = std::min(nearest, ray.norm());
    }
    return nearest >= o.min_range_m && nearest <= o.max_range_m;
  }

  // Track-aided association. A point within a prediction's 3D gate.
  bool MatchesPrediction(const TriangulatedPoint& p) const {
    if (!predictions) return false;
    for (const PredictedTarget& t : *predictions) {
      const Eigen::Vector3d d = p.position_in_world - t.position_in_world;
      const Eigen::Matrix3d S = p.covariance + t.covariance;
      if (d.dot(S.ldlt().solve(d)) <= self.prediction_point_chi2_) return true;
    }
    return false;
  }

  // Camera c's candidate whose bearing is closest to prediction t's
  // (chi-square, 2 dof, in the tangent plane of the predicted bearing, with
  // the candidate's bearing covariance plus the prediction's covariance seen
  // from the camera) within the gate; -1 if none.
  int NearestInGate(const PredictedTarget& t, std::size_t c) const {
    const Eigen::Vector3d ray = t.position_in_world - self.world_from_cam_[c].translation;
    const double range = ray.norm();
    if (!(range > 0)) return -1;
    const Eigen::Vector3d u = ray / range;
    const Eigen::Matrix3d J = (Eigen::Matrix3d::Identity() - u * u.transpose()) / range;
    const Eigen::Matrix3d predicted_cov = J * t.covariance * J.transpose();
    Eigen::Matrix<double, 3, 2> E;  // tangent basis at u
    E.col(0) = u.unitOrthogonal();
    E.col(1) = u.cross(E.col(0));
    int best = -1;
    double best_chi2 = self.prediction_bearing_chi2_;
    for (int k : by_camera[c]) {
      const Candidate& cand = candidates[k];
      if (cand.bearing.dot(u) <= 0) continue;
      const Eigen::Vector2d d = E.transpose() * (cand.bearing - u);
      const Eigen::Matrix2d S = E.transpose() * (cand.covariance + predicted_cov) * E;
      const double chi2 = d.dot(S.ldlt().solve(d));
      if (chi2 < best_chi2) {
        best_chi2 = chi2;
        best = k;
      }
    }
    return best;
  }

  // nearest[p][c] = NearestInGate(prediction p, camera c).
  std::vector<std::vector<int>> nearest;
  void GatePredictions() {
    nearest.clear();
    if (!predictions) return;
    for (const PredictedTarget& t : *predictions) {
      std::vector<int> row(by_camera.size(), -1);
      for (std::size_t c = 0; c < by_camera.size(); ++c) row[c] = NearestInGate(t, c);
      nearest.push_back(std::move(row));
    }
  }

  // Merged blobs: where the bearings of two predictions from camera c are
  // within merged_blob_radius_rad plus the half size of the candidate
  // nearest to one of them (a blob as large as the pair covers both), that
  // candidate is used by no point (marked used, and no longer its nearest)
  // unless the other has a candidate of its own there: one blob for both
  // UAVs, its centre between them (and often outside the gate of one). The
  // miss-rate evidence still counts it as a detection (detected).
  std::vector<std::vector<int>> detected;
  void LeaveOutMergedBlobs() {
    detected = nearest;
    const double radius = self.options_.merged_blob_radius_rad;
    if (!predictions || radius <= 0) return;
    const std::size_t n = predictions->size();
    for (std::size_t c = 0; c < by_camera.size(); ++c) {
      const Eigen::Vector3d& center = self.world_from_cam_[c].translation;
      for (std::size_t p = 0; p < n; ++p) {
        const int k = detected[p][c];
        if (k < 0) continue;
        const Eigen::Vector3d a = (*predictions)[p].position_in_world - center;
        for (std::size_t q = 0; q < n; ++q) {
          if (q == p || (detected[q][c] >= 0 && detected[q][c] != k)) continue;
          const Eigen::Vector3d b = (*predictions)[q].position_in_world - center;
          if (std::atan2(a.cross(b).norm(), a.dot(b)) > radius + candidates[k].half_size_rad)
            continue;
          used[k] = 1;
          nearest[p][c] = -1;
          if (detected[q][c] == k) nearest[q][c] = -1;
        }
      }
    }
  }

  // Miss-rate evidence: for every prediction that some camera detected (a
  // candidate in its gate; a track whose target is gone is no evidence),
  // each camera that sees the predicted position scores a hit if it has a
  // candidate in the gate, else a miss.
  void ObserveMisses(MissRateEstimator* estimator) const {
    if (!predictions) return;
    std::vector<int> seeing;
    for (std::size_t p = 0; p < predictions->size(); ++p) {
      const Eigen::Vector3d& x = (*predictions)[p].position_in_world;
      seeing.clear();
      bool any = false;
      for (std::size_t c = 0; c < by_camera.size(); ++c) {
        const Rigid3d& pose = self.world_from_cam_[c];
        if (!self.rig_->cameras[c].camera.Sees(pose.rotation.transpose() * (x - pose.translation)))
          continue;
        seeing.push_back(static_cast<int>(c));
        any = any || detected[p][c] >= 0;
      }
      if (!any) continue;
      for (int c : seeing) estimator->Observe(c, detected[p][c] >= 0);
    }
  }

  // False-candidate evidence: per camera, the candidates that no accepted
  // point used and that are epipolar-consistent with no candidate of another
  // camera (a merged blob left out counts as used: it is explained). Not
  // "every unused candidate": the two candidates of a two-view point the
  // negative-evidence test refused would then raise the rate that refused
  // them.
  void ObserveUnexplained(FalseCandidateRateEstimator* estimator) const {
    std::vector<int> unexplained(by_camera.size(), 0);
    const int n = static_cast<int>(candidates.size());
    for (int i = 0; i < n; ++i) {
      if (used[i]) continue;
      bool paired = false;
      for (int j = 0; j < n && !paired; ++j) paired = std::isfinite(edge(i, j));
      if (!paired) ++unexplained[candidates[i].camera];
    }
    estimator->Observe(unexplained);
  }

  // Pixel-noise evidence: every view of every accepted point, its squared
  // residual and degrees of freedom.
  void ObserveResiduals(const std::vector<Hypothesis>& accepted,
                        PixelNoiseEstimator* estimator) const {
    for (const Hypothesis& h : accepted)
      for (std::size_t v = 0; v < h.members.size(); ++v)
        estimator->Observe(candidates[h.members[v]].camera, h.point.residuals_px[v].squaredNorm(),
                           h.point.residual_dof[v]);
  }

  // One hypothesis per prediction: in every camera, the nearest candidate in
  // the gate (GatePredictions).
  std::vector<Hypothesis> PredictedHypotheses() const {
    std::vector<Hypothesis> out;
    if (!predictions) return out;
    std::set<std::vector<int>> seen;
    for (std::size_t p = 0; p < predictions->size(); ++p) {
      std::vector<int> members;
      for (std::size_t c = 0; c < by_camera.size(); ++c)
        if (nearest[p][c] >= 0) members.push_back(nearest[p][c]);
      // (Evaluate drops an inconsistent view while >= 3 remain.)
      if (members.size() < 2 || !seen.insert(members).second) continue;
      if (auto h = Evaluate(members); h && h->predicted) out.push_back(std::move(*h));
    }
    return out;
  }

  // Groups of >= 3 views: grown from every pairwise edge by adding, camera
  // by camera, the candidate consistent with every member (least total
  // epipolar cost).
  std::vector<Hypothesis> MultiViewHypotheses() const {
    const int n = static_cast<int>(candidates.size());
    const int num_cameras = static_cast<int>(by_camera.size());
    std::set<std::vector<int>> seen;
    std::vector<Hypothesis> out;
    if (num_cameras < 3) return out;
    std::vector<int> members;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (!std::isfinite(edge(i, j))) continue;
        members = {i, j};
        for (int c = 0; c < num_cameras; ++c) {
          if (c == candidates[i].camera || c == candidates[j].camera) continue;
          int best = -1;
          double best_cost = std::numeric_limits<double>::infinity();
          for (int k : by_camera[c]) {
            // Edge costs are >= 0 (infinite: no edge), so a partial sum that
            // reaches the best so far cannot win: stop summing there (most
            // candidates have no edge to the first member). The same choice
            // as the full sum, bit for bit, at a fraction of the cost with
            // many cameras.
            double cost = 0.0;
            for (int m : members) {
              cost += edge(k, m);  // = edge(m, k); contiguous in k (column-major)
              if (!(cost < best_cost)) break;
            }
            if (cost < best_cost) {
              best_cost = cost;
              best = k;
            }
          }
          if (best >= 0) members.push_back(best);
        }
        if (members.size() < 3) continue;
        std::sort(members.begin(), members.end(),
                  [&](int a, int b) { return candidates[a].camera < candidates[b].camera; });
        if (!seen.insert(members).second) continue;
        if (auto h = Evaluate(members); h && h->members.size() >= 3) out.push_back(std::move(*h));
      }
    }
    return out;
  }

  // Greedy selection, most views first, then lowest chi2 (with predictions:
  // those consistent with one first); a group that lost candidates to an
  // accepted one is re-evaluated without them.
  void SelectMultiView(std::vector<Hypothesis> pool, std::vector<Hypothesis>* accepted) {
    auto better = [](const Hypothesis& a, const Hypothesis& b) {
      if (a.predicted != b.predicted) return a.predicted;
      if (a.members.size() != b.members.size()) return a.members.size() > b.members.size();
      return a.point.chi2 < b.point.chi2;
    };
    while (!pool.empty()) {
      auto best_it = std::min_element(pool.begin(), pool.end(), better);
      Hypothesis h = std::move(*best_it);
      pool.erase(best_it);
      std::vector<int> free;
      for (int id : h.members)
        if (!used[id]) free.push_back(id);
      if (free.size() == h.members.size()) {
        for (int id : h.members) used[id] = 1;
        accepted->push_back(std::move(h));
      } else if (free.size() >= 3) {
        if (auto r = Evaluate(free); r && r->members.size() >= 3) pool.push_back(std::move(*r));
      }
    }
  }

  // Negative evidence: how likely is it that every other camera which sees
  // the point missed it? Weighed by the prior odds of a target there: higher
  // inside a predicted track's gate (track_prior_odds).
  bool SupportedTwoView(const Hypothesis& h) const {
    const LocalizerOptions& o = self.options_;
    if (o.min_two_view_miss_likelihood <= 0) return true;
    double likelihood = 1.0;
    for (std::size_t c = 0; c < by_camera.size(); ++c) {
      if (static_cast<int>(c) == candidates[h.members[0]].camera ||
          static_cast<int>(c) == candidates[h.members[1]].camera)
        continue;
      const Rigid3d& pose = self.world_from_cam_[c];
      const Eigen::Vector3d ray =
          pose.rotation.transpose() * (h.point.position_in_world - pose.translation);
      if (self.rig_->cameras[c].camera.Sees(ray))
        likelihood *= self.miss_rate_.MissProbability(static_cast<int>(c));
    }
    const double prior_odds = h.predicted ? o.track_prior_odds : 1.0;
    return prior_odds * likelihood >= o.min_two_view_miss_likelihood * ClutterScale(h);
  }

  // A chance coincidence needs a free candidate in two cameras: the two
  // highest false-candidate rates among the members, relative to the
  // configured rate, bounded by 1 (LocalizedPoint::clutter_scale).
  double ClutterScale(const Hypothesis& h) const {
    double first = 0.0, second = 0.0;
    for (int id : h.members) {
      const double f = false_candidates[candidates[id].camera];
      if (f > first) {
        second = first;
        first = f;
      } else if (f > second) {
        second = f;
      }
    }
    const double f0 = self.options_.false_candidate_rate;
    return std::min(1.0, first * second / (f0 * f0));
  }

  // Two-view hypotheses seeded by predictions, lowest chi2 first, on free
  // candidates only.
  void SelectPredictedTwoView(std::vector<Hypothesis> seeds, std::vector<Hypothesis>* accepted) {
    std::sort(seeds.begin(), seeds.end(),
              [](const Hypothesis& a, const Hypothesis& b) { return a.point.chi2 < b.point.chi2; });
    for (Hypothesis& h : seeds) {
      if (h.members.size() != 2 || used[h.members[0]] || used[h.members[1]]) continue;
      if (!SupportedTwoView(h)) continue;
      used[h.members[0]] = used[h.members[1]] = 1;
      accepted->push_back(std::move(h));
    }
  }

  // Two-view points among the remaining candidates: per camera pair, a
  // global assignment on the two-view reprojection chi2.
  void SelectTwoView(std::vector<Hypothesis>* accepted) {
    const int num_cameras = static_cast<int>(by_camera.size());
    const double gate = self.point_gate_chi2_[2];
    const double kInf = std::numeric_limits<double>::infinity();
    for (int a = 0; a < num_cameras; ++a) {
      for (int b = a + 1; b < num_cameras; ++b) {
        std::vector<int> rows, cols;
        for (int i : by_camera[a])
          if (!used[i]) rows.push_back(i);
        for (int j : by_camera[b])
          if (!used[j]) cols.push_back(j);
        if (rows.empty() || cols.empty()) continue;
        Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(rows.size(), cols.size(), kInf);
        std::vector<std::optional<Hypothesis>> hyps(rows.size() * cols.size());
        bool any = false;
        for (std::size_t r = 0; r < rows.size(); ++r) {
          for (std::size_t c = 0; c < cols.size(); ++c) {
            if (!std::isfinite(edge(rows[r], cols[c]))) continue;
            auto h = Evaluate({rows[r], cols[c]});
            if (!h || !SupportedTwoView(*h)) continue;
            cost(r, c) = h->point.chi2;
            hyps[r * cols.size() + c] = std::move(h);
            any = true;
          }
        }
        if (!any) continue;
        const AssignmentResult assignment = SolveAssignment(cost, gate / 2, gate / 2);
        for (std::size_t r = 0; r < rows.size(); ++r) {
          const int c = assignment.row_to_col[r];
          if (c < 0) continue;
          auto& h = hyps[r * cols.size() + c];
          used[rows[r]] = used[cols[c]] = 1;
          accepted->push_back(std::move(*h));
        }
      }
    }
  }
};

Localizer::Localizer(const Rig& rig, const LocalizerOptions& options)
    : Localizer(std::make_shared<const Rig>(rig), options) {}

Localizer::Localizer(std::shared_ptr<const Rig> rig, const LocalizerOptions& options)
    : rig_(std::move(rig)), options_(options) {
  if (!rig_) throw std::invalid_argument("Localizer: no rig");
  options_.Check();
  for (const RigCamera& cam : rig_->cameras) {
    if (!cam.world_from_cam)
      throw std::invalid_argument("Localizer: camera '" + cam.id + "' has no pose");
    world_from_cam_.push_back(*cam.world_from_cam);
  }
  pair_gate_chi2_ = ChiSquareQuantile(options_.pair_gate_probability, 1);
  point_gate_chi2_.assign(rig_->cameras.size() + 1, 0.0);
  for (std::size_t n = 2; n <= rig_->cameras.size(); ++n)
    point_gate_chi2_[n] = ChiSquareQuantile(options_.point_gate_probability, 2 * n - 3);
  prediction_bearing_chi2_ = ChiSquareQuantile(options_.prediction_gate_probability, 2);
  prediction_point_chi2_ = ChiSquareQuantile(options_.prediction_gate_probability, 3);
  miss_rate_ = MissRateEstimator(static_cast<int>(rig_->cameras.size()), options_.miss_probability,
                                 options_.miss_rate);
  false_candidates_ =
      FalseCandidateRateEstimator(static_cast<int>(rig_->cameras.size()),
                                  options_.false_candidate_rate, options_.false_candidates);
  PixelNoiseOptions noise = options_.pixel_noise;
  if (options_.pixel_sigma_is_floor) {
    noise.min_sigma_px = std::max(noise.min_sigma_px, options_.pixel_sigma_px);
    noise.max_sigma_px = std::max(noise.max_sigma_px, noise.min_sigma_px);
  }
  pixel_noise_ =
      PixelNoiseEstimator(static_cast<int>(rig_->cameras.size()), options_.pixel_sigma_px, noise);
}

std::vector<double> Localizer::FalseCandidateRates() const {
  if (!options_.estimate_false_candidate_rate)
    return std::vector<double>(rig_->cameras.size(), options_.false_candidate_rate);
  return false_candidates_.Rates();
}

std::vector<double> Localizer::PixelSigmas() const {
  if (!options_.estimate_pixel_sigma)
    return std::vector<double>(rig_->cameras.size(), options_.pixel_sigma_px);
  return pixel_noise_.SigmasPx();
}

std::vector<LocalizedPoint> Localizer::Localize(const FrameCandidates& input) const {
  return Localize(input, {});
}

std::vector<LocalizedPoint> Localizer::Localize(
    const FrameCandidates& input, const std::vector<PredictedTarget>& predictions) const {
  if (input.pixels.size() != rig_->cameras.size())
    throw std::invalid_argument("Localizer::Localize: " + std::to_string(input.pixels.size()) +
                                " candidate lists for " + std::to_string(rig_->cameras.size()) +
                                " cameras");
  Impl impl(*this);
  if (!predictions.empty()) impl.predictions = &predictions;
  impl.Unproject(input);
  impl.BuildEdges();
  impl.GatePredictions();
  impl.LeaveOutMergedBlobs();
  std::vector<Hypothesis> accepted;
  std::vector<Hypothesis> pool = impl.MultiViewHypotheses();
  std::vector<Hypothesis> two_view_seeds;
  for (Hypothesis& h : impl.PredictedHypotheses())
    (h.members.size() >= 3 ? pool : two_view_seeds).push_back(std::move(h));
  impl.SelectMultiView(std::move(pool), &accepted);
  impl.SelectPredictedTwoView(std::move(two_view_seeds), &accepted);
  impl.SelectTwoView(&accepted);
  if (options_.estimate_miss_probability) impl.ObserveMisses(&miss_rate_);
  if (options_.estimate_pixel_sigma) impl.ObserveResiduals(accepted, &pixel_noise_);
  if (options_.estimate_false_candidate_rate) impl.ObserveUnexplained(&false_candidates_);

  std::vector<LocalizedPoint> points;
  points.reserve(accepted.size());
  for (const Hypothesis& h : accepted) {
    LocalizedPoint p;
    p.frame = input.frame;
    p.time = input.time;
    p.position_in_world = h.point.position_in_world;
    p.covariance = h.point.covariance;
    p.reproj_rms_px = h.point.reproj_rms_px;
    p.clutter_scale = impl.ClutterScale(h);
    for (int id : h.members)
      p.views.push_back({impl.candidates[id].camera, impl.candidates[id].index});
    points.push_back(std::move(p));
  }
  return points;
}

}  // namespace skywatch
