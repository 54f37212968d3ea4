// The track class fusion (track_class.h): per-camera class evidence and 3D
// evidence (size, speed, height, climb) fused over cameras and frames.
#include "engine/tracking/track_class.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "engine/localization/frame_candidates.h"
#include "engine/localization/testing/synthetic_scene.h"
#include "engine/tracking/frame_fusion.h"

namespace skywatch {
namespace {

constexpr double kFps = 20.0;

std::shared_ptr<const Rig> TestRig(int num_cameras = 4) {
  testing::SyntheticRigOptions options;
  options.num_cameras = num_cameras;
  return std::make_shared<const Rig>(testing::MakeFisheyeRig(options, 1));
}

// The per-camera class of every candidate of a frame: probabilities of
// drone, bird, aircraft, clutter, or none (no classifier).
struct CameraCall {
  bool classified = true;
  ClassVector p{0.25, 0.25, 0.25, 0.25};
};

// The calls of a frame: one for every camera, or one per camera index.
struct Calls {
  std::vector<CameraCall> per_camera;
  Calls(const CameraCall& every) : per_camera{every} {}  // NOLINT: implicit on purpose
  Calls(std::vector<CameraCall> each) : per_camera(std::move(each)) {}
  const CameraCall& Of(int camera) const {
    return per_camera.size() == 1 ? per_camera[0] : per_camera.at(camera);
  }
};

// What a target of `size_m` at `position` gives every camera that sees it:
// a row with its pixel, its box (the angular size through the camera's
// pixel angle) and the call.
Observation2d RowOf(const RigCamera& cam, const Eigen::Vector2d& pixel, double range, double size_m,
                    const CameraCall& call) {
  Observation2d row;
  row.camera = cam.id;
  row.x = pixel.x();
  row.y = pixel.y();
  row.w = row.h = std::max(1.0, size_m / range / cam.camera.PixelAngle());
  if (call.classified) {
    row.class_probabilities = call.p;
    int best = 0;
    for (int k = 1; k < kNumTargetClasses; ++k)
      if (call.p[k] > call.p[best]) best = k;
    row.target_class = static_cast<TargetClass>(best);
    row.class_score = call.p[best];
  }
  return row;
}

// One frame of one target, as the fusion sees it after the tracker: the
// candidates, the target's point (a view in every camera that sees it) and
// the reported track.
struct OneTargetFrame {
  FrameCandidates candidates;
  std::vector<LocalizedPoint> points;
  std::vector<TrackState> tracks;
};

OneTargetFrame MakeFrame(const Rig& rig, int frame, const Eigen::Vector3d& position,
                         const Eigen::Vector3d& velocity, double size_m, const Calls& calls) {
  std::vector<Observation2d> rows;
  LocalizedPoint point;
  for (int c = 0; c < static_cast<int>(rig.cameras.size()); ++c) {
    const RigCamera& cam = rig.cameras[c];
    const Eigen::Vector3d in_cam = cam.world_from_cam->Inverse() * position;
    Eigen::Vector2d pixel;
    if (!cam.camera.Sees(in_cam, &pixel)) continue;
    point.views.push_back({c, 0});
    rows.push_back(RowOf(cam, pixel, in_cam.norm(), size_m, calls.Of(c)));
  }
  OneTargetFrame out;
  const TimeNs time = SecondsToNs(frame / kFps);
  out.candidates = MakeFrameCandidates(frame, time, rig, rows);
  point.position_in_world = position;
  out.points = {point};
  TrackState track;
  track.id = 1;
  track.status = TrackStatus::kConfirmed;
  track.frame = frame;
  track.time = time;
  track.position = position;
  track.velocity = velocity;
  track.position_covariance = 0.05 * Eigen::Matrix3d::Identity();
  track.velocity_covariance = 0.1 * Eigen::Matrix3d::Identity();
  track.assigned_point = 0;
  out.tracks = {track};
  return out;
}

struct Path {
  std::function<Eigen::Vector3d(double)> position, velocity;
  double size_m = 0.5;
};

// A straight path at `speed` m/s along x, `height` m above the rig.
Path Straight(double speed, double height, double size_m) {
  return {[=](double t) { return Eigen::Vector3d(-30 + speed * t, 10, height); },
          [=](double) { return Eigen::Vector3d(speed, 0, 0); }, size_m};
}

// Hovering: a 0.3 m circle at 0.2 Hz (a hovering multirotor wanders).
Path Hover(double height, double size_m) {
  const double w = 2 * M_PI * 0.2;
  return {[=](double t) {
            return Eigen::Vector3d(5 + 0.3 * std::cos(w * t), 0.3 * std::sin(w * t), height);
          },
          [=](double t) {
            return Eigen::Vector3d(-0.3 * w * std::sin(w * t), 0.3 * w * std::cos(w * t), 0);
          },
          size_m};
}

struct Reported {
  TargetClass target_class = TargetClass::kUnknown;
  double class_score = 0;
  ClassVector probabilities{};  // drone, bird, aircraft, other
};

// Runs the fusion for frames [first, last) of `path` with the calls of
// `call(frame)`; returns what it reported at each frame.
std::vector<Reported> RunFusion(TrackClassFusion* fusion, const Rig& rig, const Path& path,
                                int first, int last, const std::function<Calls(int)>& call) {
  std::vector<Reported> out;
  for (int f = first; f < last; ++f) {
    const double t = f / kFps;
    OneTargetFrame frame =
        MakeFrame(rig, f, path.position(t), path.velocity(t), path.size_m, call(f));
    fusion->Update(frame.candidates, frame.points, &frame.tracks);
    out.push_back(
        {frame.tracks[0].target_class, frame.tracks[0].class_score, fusion->Probabilities(1)});
  }
  return out;
}

const CameraCall kDroneCall{true, {0.6, 0.2, 0.1, 0.1}};
const CameraCall kBirdCall{true, {0.2, 0.6, 0.1, 0.1}};
// Settled, no named class preferred (a far airliner's tracklets are called
// unknown): the 3D terms decide.
const CameraCall kNoCall{true, {0.3, 0.3, 0.3, 0.1}};
// The classifier's placeholder for a tracklet with no evidence yet.
const CameraCall kNoEvidence{true, {0.25, 0.25, 0.25, 0.25}};
const CameraCall kUnclassified{false, {}};

TEST(TrackClass, DroneEvidenceMakesADroneThatSettles) {
  const auto rig = TestRig();
  TrackClassFusion fusion(rig);
  const auto r = RunFusion(&fusion, *rig, Straight(6, 40, 0.5), 0, 10 * static_cast<int>(kFps),
                           [](int) { return kDroneCall; });
  // The first frame carries no weight yet: the prior, unknown.
  EXPECT_EQ(r[0].target_class, TargetClass::kUnknown);
  EXPECT_NEAR(r[0].class_score, 0.75, 1e-9);
  // Drone within 1 s, and settled: within 0.01 over the last 3 s, above 0.9.
  int first_drone = -1;
  for (int f = 0; f < static_cast<int>(r.size()); ++f) {
    if (r[f].target_class == TargetClass::kDrone) {
      first_drone = f;
      break;
    }
  }
  ASSERT_GE(first_drone, 0);
  EXPECT_LE(first_drone, static_cast<int>(kFps));
  for (int f = first_drone; f < static_cast<int>(r.size()); ++f)
    EXPECT_EQ(r[f].target_class, TargetClass::kDrone) << f;
  const double settled = r.back().class_score;
  EXPECT_GT(settled, 0.9);
  for (int f = static_cast<int>(r.size()) - 3 * static_cast<int>(kFps);
       f < static_cast<int>(r.size()); ++f)
    EXPECT_NEAR(r[f].class_score, settled, 0.01) << f;
  // Settling is monotone here: the drone's probability never falls.
  const int drone = static_cast<int>(TargetClass::kDrone);
  for (int f = 1; f < static_cast<int>(r.size()); ++f)
    EXPECT_GE(r[f].probabilities[drone] + 1e-12, r[f - 1].probabilities[drone]) << f;
}

TEST(TrackClass, ChangedEvidenceFlipsTheClass) {
  const auto rig = TestRig();
  TrackClassFusion fusion(rig);
  // 12 m/s, 0.4 m, 30 m up: a speed and size both drones and birds have.
  const Path path = Straight(8, 30, 0.4);
  const int switch_frame = 8 * static_cast<int>(kFps);
  const auto r = RunFusion(&fusion, *rig, path, 0, 16 * static_cast<int>(kFps),
                           [&](int f) { return f < switch_frame ? kDroneCall : kBirdCall; });
  EXPECT_EQ(r[switch_frame - 1].target_class, TargetClass::kDrone);
  int first_bird = -1;
  for (int f = switch_frame; f < static_cast<int>(r.size()); ++f) {
    if (r[f].target_class == TargetClass::kBird) {
      first_bird = f;
      break;
    }
  }
  ASSERT_GE(first_bird, 0) << "never became a bird";
  // Not at once (the drone evidence is remembered), within 6 s.
  EXPECT_GT(first_bird, switch_frame + 5);
  EXPECT_LT(first_bird, switch_frame + 6 * static_cast<int>(kFps));
  EXPECT_EQ(r.back().target_class, TargetClass::kBird);
  EXPECT_GT(r.back().class_score, 0.8);
}

TEST(TrackClass, ThreeDEvidenceAloneSeparatesAnAircraftFromAHoveringDrone) {
  const auto rig = TestRig();
  // The cameras do not prefer a named class: the 3D terms decide.
  TrackClassFusion aircraft_fusion(rig), drone_fusion(rig);
  const int frames = 6 * static_cast<int>(kFps);
  const auto aircraft = RunFusion(&aircraft_fusion, *rig, Straight(60, 400, 20), 0, frames,
                                  [](int) { return kNoCall; });
  const auto drone =
      RunFusion(&drone_fusion, *rig, Hover(30, 0.5), 0, frames, [](int) { return kNoCall; });
  EXPECT_EQ(aircraft.back().target_class, TargetClass::kAircraft);
  EXPECT_GT(aircraft.back().class_score, 0.95);
  EXPECT_EQ(drone.back().target_class, TargetClass::kDrone);
  EXPECT_GT(drone.back().class_score, 0.9);
  // Each is nearly certain not to be the other.
  EXPECT_LT(aircraft_fusion.Probabilities(1)[static_cast<int>(TargetClass::kDrone)], 1e-3);
  EXPECT_LT(drone_fusion.Probabilities(1)[static_cast<int>(TargetClass::kAircraft)], 1e-3);
}

TEST(TrackClass, SizeSeparatesWhatSpeedAndHeightDoNot) {
  const auto rig = TestRig();
  // A 20 m object and a 0.5 m one, both at 40 m/s and 150 m up (fast for
  // a drone or a bird, slow and low for an aircraft), uninformative cameras:
  // the one with an aircraft's size is the aircraft.
  TrackClassFusion large(rig), small(rig);
  const int frames = 6 * static_cast<int>(kFps);
  const auto big =
      RunFusion(&large, *rig, Straight(40, 150, 20), 0, frames, [](int) { return kNoCall; });
  const auto little =
      RunFusion(&small, *rig, Straight(40, 150, 0.5), 0, frames, [](int) { return kNoCall; });
  const int aircraft = static_cast<int>(TargetClass::kAircraft);
  EXPECT_GT(large.Probabilities(1)[aircraft], 0.9);
  EXPECT_LT(small.Probabilities(1)[aircraft], 0.01);
  EXPECT_NE(little.back().target_class, TargetClass::kAircraft);
  EXPECT_EQ(big.back().target_class, TargetClass::kAircraft);
}

TEST(TrackClass, NoCameraClassMeansUnknownWithScoreOne) {
  const auto rig = TestRig();
  TrackClassFusion fusion(rig);
  // However aircraft-like the 3D evidence, without a classified candidate
  // the track stays unknown, 1 (a site without classifier, as before).
  const auto r = RunFusion(&fusion, *rig, Straight(60, 400, 20), 0, 5 * static_cast<int>(kFps),
                           [](int) { return kUnclassified; });
  for (const Reported& x : r) {
    EXPECT_EQ(x.target_class, TargetClass::kUnknown);
    EXPECT_EQ(x.class_score, 1.0);
  }
}

TEST(TrackClass, TrackletsWithoutEvidenceYetDoNotClassify) {
  const auto rig = TestRig();
  TrackClassFusion fusion(rig);
  // Every camera's tracklet is new (the classifier's uniform placeholder):
  // nothing speaks for a class yet, whatever the 3D terms say.
  const auto r = RunFusion(&fusion, *rig, Straight(60, 400, 20), 0, 2 * static_cast<int>(kFps),
                           [](int) { return kNoEvidence; });
  for (const Reported& x : r) {
    EXPECT_EQ(x.target_class, TargetClass::kUnknown);
    EXPECT_EQ(x.class_score, 1.0);
  }
}

// Cameras 0 and 1 call one class at 0.7, camera 2 the other at 0.98, on a
// path whose 3D terms hardly separate a drone from a bird (7 m/s, 0.5 m,
// 30 m up). The mean of the cameras' log-likelihoods (the rule before)
// favours the sure camera (drone - bird: (2 x 1.41 - 3.28) / 3 < 0), so
// does their sum; capped at 2 nats a camera the two win by 0.82 / 2.
std::vector<Reported> TwoAgainstOne(const CameraCall& two, const CameraCall& one,
                                    const TrackClassOptions& options = {}) {
  const auto rig = TestRig(3);
  TrackClassFusion fusion(rig, options);
  const Path path = Straight(7, 30, 0.5);
  const OneTargetFrame first = MakeFrame(*rig, 0, path.position(0), path.velocity(0), 0.5, two);
  EXPECT_EQ(first.points[0].views.size(), 3u);  // every camera sees it
  return RunFusion(&fusion, *rig, path, 0, 4 * static_cast<int>(kFps), [&](int) {
    return Calls({two, two, one});
  });
}

TEST(TrackClass, TwoAgreeingCamerasOutweighOneSureCamera) {
  const CameraCall drone{true, {0.7, 0.15, 0.1, 0.05}}, sure_bird{true, {0.01, 0.98, 0.005, 0.005}};
  const CameraCall bird{true, {0.15, 0.7, 0.1, 0.05}}, sure_drone{true, {0.98, 0.01, 0.005, 0.005}};
  const auto drones = TwoAgainstOne(drone, sure_bird);
  const auto birds = TwoAgainstOne(bird, sure_drone);
  // From the first frame with evidence on, never the one camera's class.
  for (std::size_t f = 1; f < drones.size(); ++f) {
    EXPECT_NE(drones[f].target_class, TargetClass::kBird) << f;
    EXPECT_NE(birds[f].target_class, TargetClass::kDrone) << f;
  }
  EXPECT_EQ(drones.back().target_class, TargetClass::kDrone);
  EXPECT_GT(drones.back().class_score, 0.6);
  EXPECT_EQ(birds.back().target_class, TargetClass::kBird);
  EXPECT_GT(birds.back().class_score, 0.6);
  // It is the cap: uncapped, the cameras' mean (correlation 1, the rule
  // before) lets the sure camera win.
  TrackClassOptions uncapped;
  uncapped.camera_max_log_ratio = 1e3;
  uncapped.camera_correlation = 1.0;
  EXPECT_EQ(TwoAgainstOne(drone, sure_bird, uncapped).back().target_class, TargetClass::kBird);
  EXPECT_EQ(TwoAgainstOne(bird, sure_drone, uncapped).back().target_class, TargetClass::kDrone);
}

TEST(TrackClass, ATrackletBreakKeepsTheCamerasEvidence) {
  const auto rig = TestRig(3);
  TrackClassFusion fusion(rig);
  // The crossing preset's far drone: 12 m/s, 0.45 m, 37 m up, where the 3D
  // terms favour a bird by about a nat a sample. Three cameras call it
  // drone for 4 s; then every camera's tracklet breaks and the new ones
  // have no evidence for 2 s (uniform); then they call drone again.
  const Path path = Straight(12, 37, 0.45);
  const int settled = 4 * static_cast<int>(kFps), resumed = 6 * static_cast<int>(kFps);
  const auto r = RunFusion(&fusion, *rig, path, 0, 8 * static_cast<int>(kFps), [&](int f) {
    return f >= settled && f < resumed ? kNoEvidence : kDroneCall;
  });
  ASSERT_EQ(r[settled - 1].target_class, TargetClass::kDrone);
  // Without the cameras' remembered evidence the 3D terms alone would make
  // it a bird within the break (1.5 nats of drone faded by e^(-2/3), 2 s of
  // a nat a second for bird).
  for (int f = settled; f < static_cast<int>(r.size()); ++f)
    EXPECT_EQ(r[f].target_class, TargetClass::kDrone) << f;
}

TEST(TrackClass, ClassAndScoreFromAFileAreUsedWithoutProbabilities) {
  const auto rig = TestRig();
  TrackClassFusion fusion(rig);
  // Rows read from detections.csv have class and class_score only.
  const Path path = Straight(6, 40, 0.5);
  for (int f = 0; f < 4 * static_cast<int>(kFps); ++f) {
    OneTargetFrame frame =
        MakeFrame(*rig, f, path.position(f / kFps), path.velocity(f / kFps), 0.5, kDroneCall);
    for (auto& rows : frame.candidates.rows)
      for (Observation2d& row : rows) row.class_probabilities.fill(kNoValue);
    fusion.Update(frame.candidates, frame.points, &frame.tracks);
    if (f + 1 == 4 * static_cast<int>(kFps)) {
      EXPECT_EQ(frame.tracks[0].target_class, TargetClass::kDrone);
    }
  }
}

TEST(TrackClass, DecideIsThePerCameraRule) {
  TargetClass c;
  double s;
  DecideTrackClass({0.7, 0.1, 0.1, 0.1}, 0.5, &c, &s);
  EXPECT_EQ(c, TargetClass::kDrone);
  EXPECT_DOUBLE_EQ(s, 0.7);
  DecideTrackClass({0.1, 0.1, 0.2, 0.6}, 0.5, &c, &s);  // "other" is not a named class
  EXPECT_EQ(c, TargetClass::kUnknown);
  EXPECT_DOUBLE_EQ(s, 0.8);
  DecideTrackClass({0.3, 0.45, 0.05, 0.2}, 0.5, &c, &s);
  EXPECT_EQ(c, TargetClass::kUnknown);
  EXPECT_DOUBLE_EQ(s, 0.55);
}

TEST(TrackClass, OptionsAreChecked) {
  TrackClassOptions o;
  o.memory_s = 0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = {};
  o.log_speed.sigma[1] = 0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = {};
  o.min_class_probability = 1;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = {};
  o.camera_correlation = 1.5;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = {};
  o.camera_max_log_ratio = 0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  EXPECT_THROW(TrackClassFusion(nullptr), std::invalid_argument);
}

// Through FrameFusion: the rows of MakeFrameCandidates reach the class of
// the track the tracker made of them (point views -> candidate rows).
TEST(TrackClass, FrameFusionGivesTheTrackItsCandidatesClass) {
  const Rig rig = testing::MakeFisheyeRig({}, 1);
  FrameFusion fusion(rig, FusionOptions{});
  const Path path = Straight(6, 40, 0.5);
  TargetClass last = TargetClass::kUnknown;
  int reported = 0;
  for (int f = 0; f < 8 * static_cast<int>(kFps); ++f) {
    OneTargetFrame frame =
        MakeFrame(rig, f, path.position(f / kFps), path.velocity(f / kFps), 0.5, kBirdCall);
    const FusedFrame out = fusion.Process(frame.candidates);
    if (!out.tracks.empty()) {
      ++reported;
      last = out.tracks[0].target_class;
    }
  }
  EXPECT_GT(reported, 100);
  EXPECT_EQ(last, TargetClass::kBird);
}

}  // namespace
}  // namespace skywatch
