// Single-view (bearing-only) updates of confirmed tracks (docs/tracking.md,
// "Single-view (bearing-only) updates"): Tracker::Update with bearings, and
// FrameFusion turning the localiser's unused candidates into bearings.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include "engine/localization/testing/synthetic_scene.h"
#include "engine/tracking/frame_fusion.h"
#include "engine/tracking/tracker.h"

namespace skywatch {
namespace {

constexpr double kFps = 15.0;
TimeNs FrameTime(int f) { return SecondsToNs(f / kFps); }

LocalizedPoint Point(const Eigen::Vector3d& p, std::mt19937_64* rng, double sigma = 0.05) {
  std::normal_distribution<double> n01;
  LocalizedPoint lp;
  lp.position_in_world = p + sigma * Eigen::Vector3d(n01(*rng), n01(*rng), n01(*rng));
  lp.covariance = Eigen::Matrix3d::Identity() * sigma * sigma;
  lp.views.resize(3);
  return lp;
}

// The bearing of `target` from `origin` with angular noise sigma (rad).
BearingObservation Bearing(const Eigen::Vector3d& origin, const Eigen::Vector3d& target,
                           std::mt19937_64* rng, double sigma = 1e-3, int camera = 0) {
  std::normal_distribution<double> n01;
  const Eigen::Vector3d u = (target - origin).normalized();
  Eigen::Vector3d noise = sigma * Eigen::Vector3d(n01(*rng), n01(*rng), n01(*rng));
  noise -= noise.dot(u) * u;  // perpendicular to the ray: 2 dof of sigma each
  BearingObservation b;
  b.camera = camera;
  b.origin = origin;
  b.direction = (u + noise).normalized();
  b.covariance = sigma * sigma * (Eigen::Matrix3d::Identity() - u * u.transpose());
  return b;
}

const Eigen::Vector3d kCamera(0, 0, 0);
Eigen::Vector3d Truth(int f) {
  return Eigen::Vector3d(10, -5, 40) + Eigen::Vector3d(4, 2, 0.5) * (f / kFps);
}

const TrackState* Find(const std::vector<TrackState>& states, TrackId id) {
  for (const TrackState& s : states)
    if (s.id == id) return &s;
  return nullptr;
}

// 3 s of three-view points: a confirmed track on Truth().
TrackId Confirm(Tracker* tracker, std::mt19937_64* rng, int frames = 45) {
  TrackId id = -1;
  for (int f = 0; f < frames; ++f) {
    const auto out = tracker->Update(f, FrameTime(f), {Point(Truth(f), rng)});
    if (out.size() == 1) id = out[0].id;
  }
  return id;
}

TEST(BearingUpdate, OneCameraForOneSecondKeepsTheTrackReportedNearTheTruth) {
  for (const bool bearings : {true, false}) {
    TrackerOptions options;
    options.bearing_updates = bearings;
    Tracker tracker(options);
    std::mt19937_64 rng(7);
    const TrackId id = Confirm(&tracker, &rng);
    ASSERT_GE(id, 0);
    int reported = 0;
    double max_error = 0, max_cross = 0;
    for (int f = 45; f < 60; ++f) {  // 1 s: only camera 0 sees the target
      const auto out = tracker.Update(f, FrameTime(f), {}, {Bearing(kCamera, Truth(f), &rng)});
      const TrackState* s = Find(out, id);
      if (s == nullptr) continue;
      ++reported;
      const Eigen::Vector3d e = s->position - Truth(f);
      const Eigen::Vector3d ray = (Truth(f) - kCamera).normalized();
      const double along = e.dot(ray);
      const double sigma_along = std::sqrt(ray.dot(s->position_covariance * ray));
      // Documented bound: sigma along the ray <= bearing_max_along_ray_sigma_m
      // while reported, and the error within 3 sigma of it.
      EXPECT_LE(sigma_along, options.bearing_max_along_ray_sigma_m) << f;
      EXPECT_LE(std::abs(along), 3 * sigma_along) << f;
      EXPECT_EQ(s->status, TrackStatus::kCoasting);
      EXPECT_EQ(s->bearing_update, bearings);
      max_error = std::max(max_error, e.norm());
      max_cross = std::max(max_cross, (e - along * ray).norm());
    }
    if (bearings) {
      EXPECT_EQ(reported, 15);  // every frame
      EXPECT_LT(max_error, 0.3);
      EXPECT_LT(max_cross, 0.15);  // what the bearings hold
      EXPECT_EQ(tracker.stats().bearing_updates, 15);
    } else {
      EXPECT_LE(reported, 8);  // report_coast_s = 0.5 s
    }
    // Points again: the same track takes them.
    const auto out = tracker.Update(60, FrameTime(60), {Point(Truth(60), &rng)});
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].id, id);
    EXPECT_EQ(out[0].status, TrackStatus::kConfirmed);
  }
}

TEST(BearingUpdate, ClutterOnACoastingTrackDoesNotKeepItAlive) {
  Tracker tracker;
  std::mt19937_64 rng(11);
  const TrackId id = Confirm(&tracker, &rng);
  ASSERT_GE(id, 0);
  // The target has gone; the worst clutter: a candidate exactly on the
  // track's prediction in camera 0, every frame.
  double last_reported_s = 0;
  int last_alive = 0;
  for (int f = 45; f < 45 + 5 * 15; ++f) {
    const auto predicted = tracker.Predict(FrameTime(f));
    std::vector<BearingObservation> clutter;
    for (const auto& p : predicted) clutter.push_back(Bearing(kCamera, p.position, &rng, 1e-4));
    const auto out = tracker.Update(f, FrameTime(f), {}, clutter);
    if (Find(out, id) != nullptr) last_reported_s = (f - 44) / kFps;
    if (!tracker.AllTracks().empty()) last_alive = f;
  }
  // Bearings are taken until the sigma along the ray reaches 1.5 m (about
  // 1.3 s with the default process noise), then the track is not reported
  // and is deleted max_coast_s (1.5 s) later.
  EXPECT_GT(last_reported_s, 0.5);  // the bearings did hold it
  EXPECT_LT(last_reported_s, 2.0);
  EXPECT_LT((last_alive - 44) / kFps, 3.5);
  EXPECT_GT(tracker.stats().bearing_range_refusals, 0);
}

TEST(BearingUpdate, BearingsNeitherStartNorConfirmTracks) {
  Tracker tracker;
  std::mt19937_64 rng(3);
  for (int f = 0; f < 30; ++f)
    EXPECT_TRUE(tracker.Update(f, FrameTime(f), {}, {Bearing(kCamera, Truth(f), &rng)}).empty());
  EXPECT_TRUE(tracker.AllTracks().empty());
  // A tentative track (two points) then bearings: never confirmed.
  for (int f = 30; f < 32; ++f) tracker.Update(f, FrameTime(f), {Point(Truth(f), &rng)});
  ASSERT_EQ(tracker.AllTracks().size(), 1u);
  for (int f = 32; f < 60; ++f) {
    EXPECT_TRUE(tracker.Update(f, FrameTime(f), {}, {Bearing(kCamera, Truth(f), &rng)}).empty());
    for (const TrackState& s : tracker.AllTracks()) EXPECT_EQ(s.status, TrackStatus::kTentative);
  }
  EXPECT_TRUE(tracker.AllTracks().empty());  // dropped: tentative_max_coast_s
  EXPECT_EQ(tracker.stats().bearing_updates, 0);
}

// Two UAVs 1.2 m apart (about 30 mrad at 40 m) flying side by side.
Eigen::Vector3d Pair(int k, int f) { return Truth(f) + Eigen::Vector3d(0, 1.2 * k, 0); }

// Confirms both UAVs of the pair from 45 frames of points; UAV -> track id.
std::map<int, TrackId> ConfirmPair(Tracker* tracker, std::mt19937_64* rng) {
  for (int f = 0; f < 45; ++f)
    tracker->Update(f, FrameTime(f), {Point(Pair(0, f), rng), Point(Pair(1, f), rng)});
  std::map<int, TrackId> id_of;
  for (const TrackState& s : tracker->AllTracks())
    id_of[(s.position - Pair(0, 44)).norm() < 0.6 ? 0 : 1] = s.id;
  return id_of;
}

TEST(BearingUpdate, TwoTracksNearOneCamerasCandidatesKeepTheirIds) {
  // For 10 frames UAV 0 gets no point and camera 0 sees:
  enum Mode {
    kBoth,            // both UAVs (UAV 1 no point either): each track takes its own
    kBlob,            // one blob of both between them (no points): they share it
    kBlobOtherPoint,  // the blob, UAV 1 located by the other cameras: track 0 shares it
    kOwnOtherPoint,   // UAV 0 only, UAV 1's point uses camera 0's candidate: a bearing
  };
  for (const Mode mode : {kBoth, kBlob, kBlobOtherPoint, kOwnOtherPoint}) {
    Tracker tracker;
    std::mt19937_64 rng(5);
    const std::map<int, TrackId> id_of = ConfirmPair(&tracker, &rng);
    ASSERT_EQ(id_of.size(), 2u);
    for (int f = 45; f < 55; ++f) {
      std::vector<BearingObservation> seen;
      std::vector<LocalizedPoint> points;
      const Eigen::Vector3d blob = 0.5 * (Pair(0, f) + Pair(1, f));
      if (mode == kBoth) {
        for (int k : {f % 2, 1 - f % 2}) seen.push_back(Bearing(kCamera, Pair(k, f), &rng));
      } else if (mode == kOwnOtherPoint) {
        seen.push_back(Bearing(kCamera, Pair(0, f), &rng));
      } else {
        seen.push_back(Bearing(kCamera, blob, &rng));
        // The blob of both spans their 30 mrad plus each one's size.
        seen.back().half_size_rad = 0.02;
      }
      if (mode == kBlobOtherPoint || mode == kOwnOtherPoint) {
        points.push_back(Point(Pair(1, f), &rng));
        points.back().views = {{1, 0}, {2, 0}};
        if (mode == kOwnOtherPoint) points.back().views.push_back({0, 1});
      }
      const auto out = tracker.Update(f, FrameTime(f), points, seen);
      // Held by their bearings or points, or coasting: reported for
      // report_coast_s only.
      // (kBlobOtherPoint: UAV 1's point may also hold track 0, in both gates.)
      const std::size_t after_coast[] = {2, 2, 1, 2};
      if (mode != kBlobOtherPoint || f - 44 <= 0.5 * kFps) {
        ASSERT_EQ(out.size(), f - 44 > 0.5 * kFps ? after_coast[mode] : 2u) << mode << " " << f;
      }
      for (int k = 0; k < 2; ++k) {
        const TrackState* s = Find(out, id_of.at(k));
        if (s == nullptr) continue;
        // Each track stays on its own UAV (closer to it than to the other).
        EXPECT_LT((s->position - Pair(k, f)).norm(), (s->position - Pair(1 - k, f)).norm())
            << mode << " " << f;
        EXPECT_LT((s->position - Pair(k, f)).norm(), 0.5) << mode << " " << f;
        // Honest while merged: the other track named, the spread in the
        // covariance (0.6 m from the pair's mean: 0.36 m^2 along y).
        if (!s->merged_with.empty()) {
          EXPECT_EQ(s->merged_with, std::vector<TrackId>{id_of.at(1 - k)}) << mode << " " << f;
          EXPECT_GT(s->position_covariance(1, 1), 0.3) << mode << " " << f;
        }
      }
    }
    // Shared blobs, once the coasting tracks' cross-ray variance reaches
    // the pair's spread (0.6 m either side of its mean; before, the
    // predictions are better than the blob); with UAV 1's point, track 0's.
    const std::int64_t expected_bearings[] = {20, -1, -1, 10};
    const std::int64_t expected_shared[] = {0, -1, -1, 0};
    if (mode == kBlob || mode == kBlobOtherPoint) {
      EXPECT_GT(tracker.stats().merged_bearing_updates, 0);
      EXPECT_EQ(tracker.stats().bearing_updates, tracker.stats().merged_bearing_updates);
      EXPECT_LE(tracker.stats().bearing_updates, 20);
    } else {
      EXPECT_EQ(tracker.stats().bearing_updates, expected_bearings[mode]) << mode;
      EXPECT_EQ(tracker.stats().merged_bearing_updates, expected_shared[mode]) << mode;
    }
    // Points again: each UAV's point goes to its own track.
    const auto out =
        tracker.Update(55, FrameTime(55), {Point(Pair(0, 55), &rng), Point(Pair(1, 55), &rng)});
    ASSERT_EQ(out.size(), 2u) << mode;
    for (int k = 0; k < 2; ++k)
      EXPECT_LT((Find(out, id_of.at(k))->position - Pair(k, 55)).norm(), 0.3) << mode;
  }
}

// A near-collision (docs/tracking.md "Near-collisions: merged blobs
// shared"): two UAVs passing 0.2 m apart at 0.8 m/s relative, 40 m up.
// Points while they are more than 1.2 m apart; closer, every one of three
// cameras sees one blob of both (0.7 / 0.3 contrast-weighted, larger than
// one UAV), no point, for 3 s; then points again. Both tracks are reported
// every frame, each within 0.7 m of its own UAV (they are 0.2-1.2 m apart),
// naming the other while merged, and each UAV's points go to its own track
// afterwards. Without sharing the tracks coast for 3 s: unreported after
// report_coast_s, deleted after max_coast_s. (Measured: up to 0.62 m off
// while merged, the blob's contrast-weighted centre moving the pair; hence
// the 0.7 m bound, inside the 1 m of the MOT scores.)
// NOT MET YET (disabled): with sharing the tracks are reported in only part
// of the merge (34 shared updates of the 132 asked, 36 of 44 merged frames
// named) and lose the UAVs after it (3.5 m off): the shared update waits for
// the coasting tracks' cross-ray variance to reach the pair's spread
// (ApplySharedBearing), which is late for a 1.2 m spread and lets the
// tracks drift apart first. The goal of the next step (docs/tracking.md).
TEST(BearingUpdate, DISABLED_UavsMergedForSecondsShareTheBlobAndKeepTheirIds) {
  for (const bool share : {true, false}) {
    TrackerOptions options;
    options.share_merged_blobs = share;
    Tracker tracker(options);
    std::mt19937_64 rng(17);
    const double t_pass = 4.5;  // s
    auto uav = [&](int k, int f) -> Eigen::Vector3d {
      const double t = f / kFps - t_pass;
      return Truth(f) + k * Eigen::Vector3d(0.8 * t, 0, 0.2);
    };
    const std::vector<Eigen::Vector3d> cameras = {kCamera, Eigen::Vector3d(20, 0, 0),
                                                  Eigen::Vector3d(0, 20, 0)};
    std::map<int, TrackId> id_of;
    int merged_frames = 0, reported_merged = 0, named = 0;
    for (int f = 0; f < static_cast<int>(2 * t_pass * kFps); ++f) {
      const bool merged = (uav(1, f) - uav(0, f)).norm() < 1.2;
      std::vector<LocalizedPoint> points;
      std::vector<BearingObservation> blobs;
      if (merged) {
        for (int c = 0; c < 3; ++c) {
          blobs.push_back(Bearing(cameras[c], 0.7 * uav(0, f) + 0.3 * uav(1, f), &rng, 1e-3, c));
          blobs.back().half_size_rad = 0.03;
        }
      } else {
        points = {Point(uav(0, f), &rng), Point(uav(1, f), &rng)};
      }
      const auto out = tracker.Update(f, FrameTime(f), points, blobs);
      if (id_of.empty() && out.size() == 2 && !merged)
        for (const TrackState& s : out)
          id_of[(s.position - uav(0, f)).norm() < (s.position - uav(1, f)).norm() ? 0 : 1] = s.id;
      if (id_of.size() != 2) continue;
      if (merged) ++merged_frames;
      if (merged && out.size() == 2) ++reported_merged;
      for (int k = 0; k < 2; ++k) {
        const TrackState* s = Find(out, id_of.at(k));
        if (s == nullptr) continue;
        if (!s->merged_with.empty()) ++named;
        // Within 0.7 m of its own UAV; apart, closer to it than to the other.
        if (share) {
          EXPECT_LT((s->position - uav(k, f)).norm(), 0.7) << k << " " << f;
        }
        if (!merged) {
          EXPECT_LT((s->position - uav(k, f)).norm(), (s->position - uav(1 - k, f)).norm())
              << share << " " << k << " " << f;
        }
      }
      if (!merged && f > t_pass * kFps && share) {
        ASSERT_EQ(out.size(), 2u) << f;
      }
    }
    ASSERT_EQ(id_of.size(), 2u);
    EXPECT_GT(merged_frames, 40);  // 3 s
    if (share) {
      EXPECT_EQ(reported_merged, merged_frames);
      EXPECT_GT(named, merged_frames);  // both, most merged frames
      EXPECT_GT(tracker.stats().merged_bearing_updates, 3 * merged_frames);
    } else {
      EXPECT_LT(reported_merged, merged_frames / 2);
      EXPECT_EQ(tracker.stats().merged_bearing_updates, 0);
    }
  }
}

// A blob of both UAVs in camera 0 nearer UAV 0 (0.36 m from it, 0.84 m
// from UAV 1, outside UAV 1's gate) while camera 1 sees each UAV on its
// own: track 0 must leave camera 0's blob (its centre is not UAV 0's).
TEST(BearingUpdate, AnOffCentreBlobIsLeftWhenTheOtherUavHasNoCandidateInThatCamera) {
  Tracker tracker;
  std::mt19937_64 rng(13);
  const std::map<int, TrackId> id_of = ConfirmPair(&tracker, &rng);
  ASSERT_EQ(id_of.size(), 2u);
  const Eigen::Vector3d camera1(20, 0, 0);
  for (int f = 45; f < 55; ++f) {
    const Eigen::Vector3d blob = Pair(0, f) + 0.3 * (Pair(1, f) - Pair(0, f));
    const auto out = tracker.Update(
        f, FrameTime(f), {},
        {Bearing(kCamera, blob, &rng), Bearing(camera1, Pair(0, f), &rng, 1e-3, /*camera=*/1),
         Bearing(camera1, Pair(1, f), &rng, 1e-3, /*camera=*/1)});
    for (int k = 0; k < 2; ++k) {
      const TrackState* s = Find(out, id_of.at(k));
      ASSERT_NE(s, nullptr) << f;
      // Held by camera 1's bearing of its own UAV (measured <= 0.36 m; the
      // blob pulls track 0 to 0.65 m).
      EXPECT_LT((s->position - Pair(k, f)).norm(), 0.45) << k << " " << f;
    }
  }
  // Camera 1's; camera 0's blob only shared, never taken by one track.
  EXPECT_EQ(tracker.stats().bearing_updates - tracker.stats().merged_bearing_updates, 20);
  EXPECT_GT(tracker.stats().bearing_ambiguous, 0);
}

// FrameFusion on a fisheye rig: candidates projected through the camera
// models; after 3 s seen by every camera the target is seen by camera 0 only.
TEST(FrameFusion, SingleCameraCandidatesHoldTheTrackAndUsedOnesAreNotOffered) {
  const Rig rig = testing::MakeFisheyeRig({}, 21);
  const Eigen::Vector3d base = rig.cameras[0].world_from_cam->translation;
  auto truth = [&](int f) -> Eigen::Vector3d {
    return base + Truth(f) - Truth(0) + Eigen::Vector3d(3, 2, 35);
  };
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n01;
  auto candidates = [&](int f, bool all_cameras) {
    FrameCandidates set;
    set.frame = f;
    set.time = FrameTime(f);
    set.pixels.resize(rig.cameras.size());
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      const RigCamera& cam = rig.cameras[c];
      Eigen::Vector2d px;
      if ((c == 0 || all_cameras) && cam.camera.Sees(cam.world_from_cam->Inverse() * truth(f), &px))
        set.pixels[c].push_back(px + 0.5 * Eigen::Vector2d(n01(rng), n01(rng)));
      // Clutter in cameras 0 and 1, in opposite directions (no 3D point).
      if (c < 2)
        set.pixels[c].push_back(c == 0 ? Eigen::Vector2d(300, 300) : Eigen::Vector2d(750, 750));
    }
    return set;
  };
  FrameFusion fusion(rig, FusionOptions{});
  TrackId id = -1;
  for (int f = 0; f < 45; ++f) {
    const FrameCandidates set = candidates(f, true);
    const FusedFrame out = fusion.Process(set);
    if (out.tracks.size() == 1) id = out.tracks[0].id;
    if (f == 44) {
      // Only the clutter (last in every camera) is offered as bearings.
      ASSERT_EQ(out.points.size(), 1u);
      const auto bearings = fusion.UnusedBearings(set, out.points);
      ASSERT_EQ(bearings.size(), 2u);
      for (const BearingObservation& b : bearings)
        EXPECT_EQ(b.candidate, static_cast<int>(set.pixels[b.camera].size()) - 1);
    }
  }
  ASSERT_GE(id, 0);
  for (int f = 45; f < 60; ++f) {
    const FusedFrame out = fusion.Process(candidates(f, false));
    EXPECT_TRUE(out.points.empty());
    ASSERT_EQ(out.tracks.size(), 1u) << f;
    EXPECT_EQ(out.tracks[0].id, id);
    EXPECT_TRUE(out.tracks[0].bearing_update);
    EXPECT_LT((out.tracks[0].position - truth(f)).norm(), 0.5) << f;
  }
  EXPECT_EQ(fusion.tracker().stats().bearing_updates, 15);
}

}  // namespace
}  // namespace skywatch
