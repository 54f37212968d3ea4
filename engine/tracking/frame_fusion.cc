#include "engine/tracking/frame_fusion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/geometry/epipolar.h"

namespace skywatch {
namespace {

// Half the larger side of candidate k's box in camera c as an angle from
// its bearing `b` (0 without a box).
double HalfSizeRad(const Camera& camera, const FrameCandidates& candidates, int c, int k,
                   const Eigen::Vector3d& b) {
  if (c >= static_cast<int>(candidates.rows.size()) ||
      k >= static_cast<int>(candidates.rows[c].size()) || !candidates.rows[c][k].HasBox())
    return 0.0;
  const Observation2d& row = candidates.rows[c][k];
  const double half = 0.5 * std::max(row.w, row.h);
  const auto edge = camera.CamFromImg(candidates.pixels[c][k] + Eigen::Vector2d(half, 0.0));
  if (!edge) return 0.0;
  return std::acos(std::clamp(edge->normalized().dot(b.normalized()), -1.0, 1.0));
}

}  // namespace

FrameFusion::FrameFusion(const Rig& rig, const FusionOptions& options)
    : FrameFusion(std::make_shared<const Rig>(rig), options) {}

FrameFusion::FrameFusion(std::shared_ptr<const Rig> rig, const FusionOptions& options)
    : rig_(std::move(rig)),
      localizer_(rig_, options.localizer),  // null: the localiser throws
      tracker_(options.tracker),
      track_class_(rig_, options.track_class),
      track_aided_(options.track_aided) {}

void FrameFusion::Restart() {
  tracker_.Restart();
  track_class_ = TrackClassFusion(rig_, track_class_.options());
}

std::vector<LocalizedPoint> FrameFusion::Localize(const FrameCandidates& candidates) {
  if (!track_aided_) return localizer_.Localize(candidates);
  return localizer_.Localize(candidates, ToPredictedTargets(tracker_.Predict(candidates.time)));
}

std::vector<BearingObservation> FrameFusion::UnusedBearings(
    const FrameCandidates& candidates, const std::vector<LocalizedPoint>& points) const {
  std::vector<BearingObservation> out;
  const int num_cameras = static_cast<int>(rig_->cameras.size());
  if (static_cast<int>(candidates.pixels.size()) != num_cameras)
    throw std::invalid_argument("FrameFusion: " + std::to_string(candidates.pixels.size()) +
                                " candidate lists for " + std::to_string(num_cameras) + " cameras");
  std::vector<std::vector<char>> used(num_cameras);
  for (int c = 0; c < num_cameras; ++c) used[c].assign(candidates.pixels[c].size(), 0);
  for (const LocalizedPoint& p : points)
    for (const ViewRef& v : p.views)
      if (v.camera_index >= 0 && v.camera_index < num_cameras && v.candidate_index >= 0 &&
          v.candidate_index < static_cast<int>(used[v.camera_index].size()))
        used[v.camera_index][v.candidate_index] = 1;
  // The localiser's current per-camera pixel sigmas (its online estimate,
  // docs/localization.md).
  const std::vector<double> sigma_px = localizer_.PixelSigmas();
  const int max_per_camera = localizer_.options().max_candidates_per_camera;
  for (int c = 0; c < num_cameras; ++c) {
    const RigCamera& cam = rig_->cameras[c];
    if (!cam.world_from_cam) continue;
    const int count = std::min<int>(static_cast<int>(candidates.pixels[c].size()), max_per_camera);
    for (int k = 0; k < count; ++k) {
      if (used[c][k]) continue;
      const auto b = cam.camera.CamFromImg(candidates.pixels[c][k]);
      if (!b) continue;
      const auto cov = BearingCovariance(cam.camera, *b, sigma_px[c]);
      if (!cov) continue;
      const Eigen::Matrix3d& rot = cam.world_from_cam->rotation;
      BearingObservation o;
      o.camera = c;
      o.candidate = k;
      o.origin = cam.world_from_cam->translation;
      o.direction = (rot * *b).normalized();
      o.covariance = rot * *cov * rot.transpose();
      o.half_size_rad = HalfSizeRad(cam.camera, candidates, c, k, *b);
      out.push_back(o);
    }
  }
  return out;
}

std::vector<TrackState> FrameFusion::Track(const FrameCandidates& candidates,
                                           const std::vector<LocalizedPoint>& points,
                                           int* unused_candidates) {
  // Bearings only matter to confirmed tracks: skip the unprojection when
  // there is none.
  std::vector<BearingObservation> bearings;
  if (tracker_.options().bearing_updates && !tracker_.Predict(candidates.time).empty())
    bearings = UnusedBearings(candidates, points);
  if (unused_candidates != nullptr) *unused_candidates = static_cast<int>(bearings.size());
  std::vector<TrackState> tracks =
      tracker_.Update(candidates.frame, candidates.time, points, bearings);
  track_class_.Update(candidates, points, &tracks);
  return tracks;
}

FusedFrame FrameFusion::Process(const FrameCandidates& candidates) {
  FusedFrame out;
  out.points = Localize(candidates);
  out.tracks = Track(candidates, out.points, &out.unused_candidates);
  return out;
}

}  // namespace skywatch
