#include "engine/tracking/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

namespace skywatch {
namespace {

constexpr double kFps = 30.0;

TimeNs FrameTime(int f) { return SecondsToNs(f / kFps); }

LocalizedPoint Point(const Eigen::Vector3d& p, double sigma = 0.1) {
  LocalizedPoint lp;
  lp.position_in_world = p;
  lp.covariance = Eigen::Matrix3d::Identity() * sigma * sigma;
  return lp;
}

TEST(TrackerOptions, CheckNamesTheWrongField) {
  auto expect_error = [](TrackerOptions o, const std::string& field) {
    try {
      o.Check();
      FAIL() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(TrackerOptions().Check());
  TrackerOptions o;
  o.confirm_hits = 11;
  expect_error(o, "confirm_hits");
  o = {};
  o.confirm_window = 65;
  expect_error(o, "confirm_window");
  o = {};
  o.gate_chi2 = -1;
  expect_error(o, "gate_chi2");
  o = {};
  o.report_coast_s = 2.0;
  expect_error(o, "report_coast_s");
  o = {};
  o.classes[0].max_speed_mps = 0;
  expect_error(o, "max_speed_mps");
  o = {};
  o.classes.clear();
  expect_error(o, "classes");
  o = {};
  o.default_class = 1;
  expect_error(o, "default_class");
  o = {};
  o.static_window_s = std::numeric_limits<double>::quiet_NaN();
  expect_error(o, "static_window_s");
  o = {};
  o.bearing_gate_chi2 = 0;
  expect_error(o, "bearing_gate_chi2");
  o = {};
  o.bearing_max_along_ray_sigma_m = std::nan("");
  expect_error(o, "bearing_max_along_ray_sigma_m");
  o = {};
  o.min_bearing_sigma_rad = -1;
  expect_error(o, "min_bearing_sigma_rad");
  o = {};
  o.bearing_merge_radius_rad = -0.1;
  expect_error(o, "bearing_merge_radius_rad");
  EXPECT_THROW(Tracker{o}, std::invalid_argument);
}

TEST(Tracker, ConfirmsAfterMOfNAndKeepsTheId) {
  TrackerOptions o;
  o.confirmation = TrackerOptions::Confirmation::kMOfN;
  Tracker tracker(o);
  const Eigen::Vector3d v(5.0, 0.0, 0.0);
  TrackId id = -1;
  // Confirmed after confirm_hits points, once it has measurably moved (the
  // static-ghost test): at 5 m/s with 0.1 m points within 0.3 s.
  for (int f = 0; f < 60; ++f) {
    const auto out = tracker.Update(f, FrameTime(f), {Point(v * (f / kFps))});
    if (f < o.confirm_hits - 1) {
      EXPECT_TRUE(out.empty()) << "tentative track reported at frame " << f;
      continue;
    }
    if (id < 0 && out.empty() && f < 9) continue;
    ASSERT_EQ(out.size(), 1u) << "frame " << f;
    if (id < 0) id = out[0].id;
    EXPECT_EQ(out[0].id, id);
    EXPECT_EQ(out[0].status, TrackStatus::kConfirmed);
    EXPECT_EQ(out[0].assigned_point, 0);
  }
  EXPECT_EQ(id, 1);
  const auto last = tracker.AllTracks();
  ASSERT_EQ(last.size(), 1u);
  EXPECT_LT((last[0].velocity - v).norm(), 0.3);
  EXPECT_EQ(tracker.stats().tracks_confirmed, 1);
}

LocalizedPoint PointWithViews(const Eigen::Vector3d& p, int views, double sigma = 0.05) {
  LocalizedPoint lp = Point(p, sigma);
  for (int c = 0; c < views; ++c) lp.views.push_back({c, 0});
  return lp;
}

// Frame (0-based) at which a 10 m/s target seen in every frame with points
// of `views` views is first reported; -1 if not within `frames` frames.
// `clutter_scale`: the localiser's clutter factor carried by every point.
int FirstReportedFrame(int views, int frames, TrackerOptions o = {}, double clutter_scale = 1.0) {
  Tracker tracker(o);
  const Eigen::Vector3d v(10.0, 0.0, 0.0);
  for (int f = 0; f < frames; ++f) {
    LocalizedPoint p = PointWithViews(v * (f / kFps), views);
    p.clutter_scale = clutter_scale;
    if (!tracker.Update(f, FrameTime(f), {p}).empty()) return f;
  }
  return -1;
}

TEST(Tracker, ScoreConfirmsThreeViewTargetsInFourFramesTwoViewOnesInEightOrMore) {
  // Sequential likelihood-ratio score: a three-view point is strong
  // evidence, a two-view one weak (docs/tracking.md, Life cycle).
  EXPECT_EQ(FirstReportedFrame(3, 30), 3);
  EXPECT_EQ(FirstReportedFrame(4, 30), 3);  // as strong as three (no longer the limit)
  const int two_view = FirstReportedFrame(2, 30);
  EXPECT_GE(two_view, 7);  // 8 noise-free points
  EXPECT_LE(two_view, 11);
  // A target seen in two views for 0.2 s (7 frames) is never confirmed.
  EXPECT_EQ(FirstReportedFrame(2, 7), -1);
  // The M-of-N rule ignores the views.
  TrackerOptions m;
  m.confirmation = TrackerOptions::Confirmation::kMOfN;
  m.confirm_hits = 4;
  m.confirm_window = 5;
  EXPECT_EQ(FirstReportedFrame(2, 30, m), 3);
  EXPECT_EQ(FirstReportedFrame(3, 30, m), 3);
}

TEST(Tracker, TwoViewPointsFromACleanSceneConfirmSoonerDownToTheFloor) {
  // The false-point probability is scaled by the point's clutter_scale (the
  // localiser's false-candidate rates), floored at min_clutter_scale.
  const int as_before = FirstReportedFrame(2, 30);
  EXPECT_EQ(FirstReportedFrame(2, 30, {}, 1.0), as_before);
  EXPECT_EQ(FirstReportedFrame(2, 30, {}, 7.0), as_before);  // above 1: held to 1
  const int clean = FirstReportedFrame(2, 30, {}, 1e-4);     // below the 0.01 floor
  EXPECT_EQ(FirstReportedFrame(2, 30, {}, TrackerOptions().min_clutter_scale), clean);
  // Each hit gains -ln 0.01 = 4.6 over ~5 (noise-free, d^2 = 0): 5 points, not 8.
  std::printf("two-view first report: frame %d, clean scene frame %d\n", as_before, clean);
  EXPECT_LE(clean, as_before - 3);
  EXPECT_GE(clean, 3);
  TrackerOptions off;
  off.min_clutter_scale = 1.0;
  EXPECT_EQ(FirstReportedFrame(2, 30, off, 1e-4), as_before);
  // Still no confirmation of a two-view target seen for 3 frames (a bird's
  // glimpse) even in the cleanest scene.
  EXPECT_EQ(FirstReportedFrame(2, 3, {}, 1e-4), -1);
  // The exact score of a hit: ln(1 / scale) above the unscaled one.
  auto score_after = [](double scale) {
    Tracker tracker;
    for (int f = 0; f < 2; ++f) {
      LocalizedPoint p = PointWithViews(Eigen::Vector3d(10.0 * f / kFps, 0, 30), 2);
      p.clutter_scale = scale;
      tracker.Update(f, FrameTime(f), {p});
    }
    return tracker.AllTracks().at(0).score;
  };
  EXPECT_NEAR(score_after(0.1) - score_after(1.0), std::log(10.0), 1e-9);
  EXPECT_NEAR(score_after(1e-6) - score_after(1.0), std::log(100.0), 1e-9);
}

TEST(Tracker, FirstPointScoresItsViewsBeyondTwo) {
  // A new track starts with what its point's extra views say against a
  // false point: -ln(false_point_view_factor) each; two views start at 0.
  const TrackerOptions o;
  for (int views : {2, 3, 4}) {
    Tracker tracker(o);
    tracker.Update(0, FrameTime(0), {PointWithViews(Eigen::Vector3d(5, 5, 30), views)});
    ASSERT_EQ(tracker.AllTracks().size(), 1u);
    EXPECT_NEAR(tracker.AllTracks()[0].score, -(views - 2) * std::log(o.false_point_view_factor),
                1e-9)
        << views;
  }
}

// A tentative track's hit scores unless something else explains it almost
// as well: a second point in its gate that fits within ambiguity_margin
// (cost d^2 + ln det S) makes it ambiguous, one that fits far worse does not.
// Found from rendered video with a clutter burst at start-up (~110
// candidates a camera for 6 frames, 50 points a frame): ghost points in the
// young tracks' wide gates kept every hit ambiguous and the crossing's UAVs
// unconfirmed for 6 frames.
TEST(Tracker, OnlyAPointThatFitsAlmostAsWellMakesATentativeHitAmbiguous) {
  const Eigen::Vector3d v(10.0, 0.0, 0.0);
  auto score_after_second_point = [&](double rival_offset_m) {
    Tracker tracker;
    tracker.Update(0, FrameTime(0), {PointWithViews(Eigen::Vector3d::Zero(), 3)});
    const Eigen::Vector3d target = v / kFps;
    tracker.Update(1, FrameTime(1),
                   {PointWithViews(target, 3),
                    PointWithViews(target + Eigen::Vector3d(0, rival_offset_m, 0), 2)});
    double score = -1e9;
    for (const auto& t : tracker.AllTracks())
      if ((t.position - target).norm() < 0.1) score = t.score;
    return score;
  };
  const double first = -std::log(TrackerOptions().false_point_view_factor);  // one extra view
  // 0.2 m off (d^2 ~ 0.16 against ~0 for the target's own point): ambiguous.
  EXPECT_NEAR(score_after_second_point(0.2), first, 1e-6);
  // 1.5 m off: still inside the gate (d^2 ~ 9 < 16.27) but 9 worse than the
  // target's own point: the hit scores (~16 for a three-view point).
  EXPECT_GT(score_after_second_point(1.5), first + 14.0);
}

TEST(Tracker, ScoreDeletesATentativeTrackThatStopsGettingPoints) {
  TrackerOptions o;
  o.tentative_max_coast_s = 10.0;  // only the score may delete it
  Tracker tracker(o);
  const Eigen::Vector3d v(10.0, 0.0, 0.0);
  for (int f = 0; f < 3; ++f) tracker.Update(f, FrameTime(f), {PointWithViews(v * (f / kFps), 2)});
  ASSERT_EQ(tracker.AllTracks().size(), 1u);
  const double score = tracker.AllTracks()[0].score;
  EXPECT_GT(score, 0.0);
  // Each miss costs ln(1 - P_D) = -2.3: deleted once below delete_score.
  const int misses_to_delete = static_cast<int>(std::floor((score - o.delete_score) /
                                                           -std::log1p(-o.detection_probability))) +
                               1;
  for (int f = 3; f < 3 + misses_to_delete - 1; ++f) tracker.Update(f, FrameTime(f), {});
  EXPECT_EQ(tracker.AllTracks().size(), 1u);
  tracker.Update(3 + misses_to_delete, FrameTime(3 + misses_to_delete), {});
  EXPECT_TRUE(tracker.AllTracks().empty());
  EXPECT_EQ(tracker.stats().tracks_confirmed, 0);
}

// A drone lost for 0.9 s is re-acquired by a false point 0.8 m off its
// path, which pulls the track off; its own points then start a new track.
// When that one is confirmed it is handed to the coasting track (tested
// against its state before the false point), which keeps its id.
TEST(Tracker, DroneBackAfterAFalseReacquisitionKeepsItsId) {
  for (const auto rule :
       {TrackerOptions::Confirmation::kScore, TrackerOptions::Confirmation::kMOfN}) {
    TrackerOptions o;
    o.confirmation = rule;
    o.confirm_hits = 4;
    o.confirm_window = 5;
    Tracker tracker(o);
    const Eigen::Vector3d v(5.0, 0.0, 0.0);
    auto at = [&](int f) { return PointWithViews(v * (f / kFps), 3); };
    TrackId id = -1;
    for (int f = 0; f < 30; ++f) {
      const auto out = tracker.Update(f, FrameTime(f), {at(f)});
      if (!out.empty()) id = out[0].id;
    }
    ASSERT_EQ(id, 1);
    for (int f = 30; f < 57; ++f) tracker.Update(f, FrameTime(f), {});
    LocalizedPoint false_point = at(57);
    false_point.position_in_world += Eigen::Vector3d(0.0, 0.8, 0.0);
    auto out = tracker.Update(57, FrameTime(57), {false_point});
    ASSERT_EQ(tracker.stats().tracks_started, 1);  // the false point took the track
    std::map<TrackId, int> reports;
    for (int f = 58; f < 90; ++f)
      for (const auto& s : tracker.Update(f, FrameTime(f), {at(f)}))
        if ((s.position - at(f).position_in_world).norm() < 0.5) ++reports[s.id];
    EXPECT_EQ(tracker.stats().tracks_started, 2);  // the drone's own points started one
    EXPECT_EQ(tracker.stats().tracks_continued, 1);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_EQ(reports.begin()->first, id);
    EXPECT_GE(reports.begin()->second, 27);
  }
}

TEST(Tracker, TrackPulledOffByAMergedPointKeepsItsIdWhenItsUavReturnsOutsideItsGate) {
  // The crossing preset from video, seed 3: at the crossing the UAV's only
  // point is the merged blob of both UAVs, 0.5 m beside it; its track takes
  // it, coasts with the wrong velocity, and when the UAV's own points return
  // they are outside its gate (yet well within what the UAV could have
  // flown). Before, they started a second track: the UAV was reported twice
  // (the stale track coasting beside it) and under a new id.
  constexpr double kRate = 20.0;
  auto time = [](int f) { return SecondsToNs(f / kRate); };
  const Eigen::Vector3d v(0.0, 12.0, 0.0);
  auto truth = [&](int f) -> Eigen::Vector3d {
    return Eigen::Vector3d(5.0, -10.0, 35.0) + v * (f / kRate);
  };
  Tracker tracker;
  TrackId id = -1;
  for (int f = 0; f < 38; ++f) {
    const auto out = tracker.Update(f, time(f), {PointWithViews(truth(f), 3)});
    if (!out.empty()) id = out[0].id;
  }
  ASSERT_EQ(id, 1);
  // Two frames held (both UAVs' blobs merging), then the merged point, then
  // three frames without a point.
  for (int f = 38; f < 40; ++f) tracker.Update(f, time(f), {});
  tracker.Update(40, time(40), {PointWithViews(truth(40) + Eigen::Vector3d(0.5, 0.0, 0.0), 3)});
  for (int f = 41; f < 44; ++f) tracker.Update(f, time(f), {});
  std::map<TrackId, int> reports;
  int doubled = 0;
  for (int f = 44; f < 80; ++f) {
    const auto out = tracker.Update(f, time(f), {PointWithViews(truth(f), 3)});
    if (out.size() > 1) ++doubled;
    for (const auto& s : out)
      if ((s.position - truth(f)).norm() < 1.0) ++reports[s.id];
  }
  EXPECT_EQ(doubled, 0);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports.begin()->first, id);
  EXPECT_GE(reports.begin()->second, 33);
  EXPECT_EQ(tracker.stats().tracks_continued, 1);
}

TEST(Tracker, TimeMustNotGoBackwards) {
  Tracker tracker;
  tracker.Update(0, SecondsToNs(1.0), {});
  EXPECT_THROW(tracker.Update(1, SecondsToNs(0.5), {}), std::invalid_argument);
}

TEST(Tracker, RestartDropsTheTracksAcceptsAnyTimeAndNeverReusesAnId) {
  Tracker tracker;
  const Eigen::Vector3d v(0.0, 4.0, 0.0);
  std::vector<TrackState> out;
  for (int f = 0; f < 20; ++f) out = tracker.Update(f, FrameTime(f), {Point(v * (f / kFps))});
  ASSERT_EQ(out.size(), 1u);
  const TrackId first = out[0].id;
  tracker.Restart();
  EXPECT_TRUE(tracker.AllTracks().empty());
  EXPECT_EQ(tracker.stats().restarts, 1);
  // The stream's clock went back: the next frames are at times before the
  // restart's, and a new track starts there with a new id.
  for (int f = 0; f < 20; ++f) out = tracker.Update(100 + f, FrameTime(f), {Point(v * (f / kFps))});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_GT(out[0].id, first);
  EXPECT_EQ(tracker.stats().frames, 40);
}

TEST(Tracker, CoastsThenStopsReportingThenDeletes) {
  TrackerOptions o;
  o.report_coast_s = 0.3;
  o.max_coast_s = 1.0;
  Tracker tracker(o);
  const Eigen::Vector3d v(0.0, 4.0, 0.0);
  int f = 0;
  for (; f < 30; ++f) tracker.Update(f, FrameTime(f), {Point(v * (f / kFps))});
  const int last_seen = f - 1;
  for (; f < 30 + 40; ++f) {
    const auto out = tracker.Update(f, FrameTime(f), {});
    const double since = (f - last_seen) / kFps;
    if (since <= o.report_coast_s - 1e-9) {
      ASSERT_EQ(out.size(), 1u) << "frame " << f;
      EXPECT_EQ(out[0].status, TrackStatus::kCoasting);
      // Coasting reports the prediction.
      EXPECT_LT((out[0].position - v * (f / kFps)).norm(), 0.3);
    } else if (since > o.report_coast_s + 1e-9) {
      EXPECT_TRUE(out.empty()) << "frame " << f;
    }
    if (since > o.max_coast_s + 1e-9) {
      EXPECT_TRUE(tracker.AllTracks().empty()) << "frame " << f;
    }
    if (since < o.max_coast_s - 1e-9) {
      EXPECT_EQ(tracker.AllTracks().size(), 1u) << "frame " << f;
    }
  }
}

TEST(Tracker, StaticGhostIsNeverReported) {
  TrackerOptions o;
  o.static_window_s = 2.0;
  Tracker tracker(o);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.3);
  const Eigen::Vector3d lamp(10.0, 50.0, 6.0);
  for (int f = 0; f < 150; ++f) {
    const auto out = tracker.Update(f, FrameTime(f),
                                    {Point(lamp + Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.3)});
    EXPECT_TRUE(out.empty()) << "frame " << f;
  }
  const auto all = tracker.AllTracks();
  ASSERT_EQ(all.size(), 1u);  // one track absorbs the ghost's points
  EXPECT_EQ(all[0].status, TrackStatus::kStatic);
  EXPECT_EQ(tracker.stats().static_ghosts, 1);
  EXPECT_EQ(tracker.stats().tracks_started, 1);
}

TEST(Tracker, StaticTrackThatStartsMovingIsConfirmed) {
  TrackerOptions o;
  o.static_window_s = 1.0;
  Tracker tracker(o);
  const Eigen::Vector3d start(0.0, 40.0, 10.0);
  bool reported_while_static = false, reported_after = false;
  for (int f = 0; f < 150; ++f) {
    const double t = f / kFps;
    const Eigen::Vector3d p = t < 2.0 ? start : start + Eigen::Vector3d(3.0 * (t - 2.0), 0, 0);
    const auto out = tracker.Update(f, FrameTime(f), {Point(p)});
    if (t < 2.0 && !out.empty()) reported_while_static = true;
    if (t > 3.0 && out.size() == 1) reported_after = true;
  }
  EXPECT_FALSE(reported_while_static);
  EXPECT_TRUE(reported_after);
}

// Points of a target at p, drawn from their covariance (sigma per axis), 10 %
// of frames missed.
std::vector<LocalizedPoint> Seen(const Eigen::Vector3d& p, double sigma, std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, sigma);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(*rng) < 0.1) return {};
  return {Point(p + Eigen::Vector3d(n(*rng), n(*rng), n(*rng)), sigma)};
}

TEST(Tracker, DroneThatFliesInHoversTwentySecondsAndLeavesStaysConfirmed) {
  // 3 s at 5 m/s, then perfectly still (the points' noise only) for 20 s,
  // then away: once confirmed, one track with one id in every frame.
  Tracker tracker;
  std::mt19937_64 rng(11);
  const Eigen::Vector3d hover(15.0, 0.0, 30.0), v(5.0, 0.0, 0.0);
  TrackId id = -1;
  int reported_while_hovering = 0, hovering_frames = 0;
  for (int f = 0; f < 26 * kFps; ++f) {
    const double t = f / kFps;
    const Eigen::Vector3d p = t < 3.0    ? hover + v * (t - 3.0)
                              : t < 23.0 ? hover
                                         : hover + v * (t - 23.0);
    const auto out = tracker.Update(f, FrameTime(f), Seen(p, 0.1, &rng));
    if (t < 1.0) continue;  // confirmation
    ASSERT_EQ(out.size(), 1u) << "t = " << t;
    if (id < 0) id = out[0].id;
    EXPECT_EQ(out[0].id, id) << "t = " << t;
    EXPECT_LT((out[0].position - p).norm(), 0.3) << "t = " << t;
    if (t >= 3.0 && t < 23.0) {
      ++hovering_frames;
      reported_while_hovering += out[0].status != TrackStatus::kStatic;
    }
  }
  EXPECT_EQ(reported_while_hovering, hovering_frames);
  EXPECT_EQ(tracker.stats().static_ghosts, 0);
  EXPECT_EQ(tracker.stats().tracks_confirmed, 1);
}

TEST(Tracker, HoveringDroneSeenFromBirthIsConfirmedOnceItWanders) {
  // Seen first while hovering: it wanders by decimetres (wind, position
  // hold), which a fixed light does not; its points are 5 cm precise.
  Tracker tracker;
  std::mt19937_64 rng(12);
  const Eigen::Vector3d hover(-8.0, 20.0, 25.0);
  double confirmed_at = -1;
  for (int f = 0; f < 10 * kFps; ++f) {
    const double t = f / kFps;
    const Eigen::Vector3d wander(0.3 * std::sin(2 * M_PI * t / 5.0),
                                 0.2 * std::sin(2 * M_PI * t / 7.0 + 1.0),
                                 0.1 * std::sin(2 * M_PI * t / 3.0));
    const auto out = tracker.Update(f, FrameTime(f), Seen(hover + wander, 0.05, &rng));
    if (confirmed_at < 0 && out.size() == 1) confirmed_at = t;
    if (confirmed_at >= 0) {
      EXPECT_EQ(out.size(), 1u) << "t = " << t;
    }
  }
  std::cout << "hovering from birth: confirmed after " << confirmed_at << " s\n";
  EXPECT_GE(confirmed_at, 0.0);
  EXPECT_LT(confirmed_at, 3.0);  // before it could be classified static
  EXPECT_EQ(tracker.stats().static_ghosts, 0);
}

TEST(Tracker, StaticFalsePointFromBirthIsSuppressedForAMinute) {
  // A fixed light, 10 % missed, points 0.05-0.3 m precise (as reported):
  // never confirmed, classified static, its points absorbed.
  for (double sigma : {0.05, 0.3}) {
    Tracker tracker;
    std::mt19937_64 rng(13);
    const Eigen::Vector3d lamp(30.0, 30.0, 12.0);
    for (int f = 0; f < 60 * kFps; ++f) {
      const auto out = tracker.Update(f, FrameTime(f), Seen(lamp, sigma, &rng));
      ASSERT_TRUE(out.empty()) << "sigma " << sigma << " frame " << f;
    }
    EXPECT_EQ(tracker.stats().static_ghosts, 1) << sigma;
    EXPECT_EQ(tracker.stats().tracks_started, 1) << sigma;
  }
  // Also when the localiser understates the light's noise by 30 %.
  Tracker tracker;
  std::mt19937_64 rng(14);
  std::normal_distribution<double> n(0.0, 0.13);
  const Eigen::Vector3d lamp(-20.0, 40.0, 8.0);
  for (int f = 0; f < 60 * kFps; ++f) {
    const auto out = tracker.Update(f, FrameTime(f),
                                    {Point(lamp + Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.1)});
    ASSERT_TRUE(out.empty()) << "understated noise, frame " << f;
  }
  EXPECT_EQ(tracker.stats().static_ghosts, 1);
}

TEST(Tracker, TooFastTargetIsAFalseTarget) {
  // 26 m/s for a class limited to 20 m/s: close enough to pass the gate
  // frame to frame, but the estimated speed exceeds the limit by more than
  // three sigma before the track can be confirmed.
  TrackerOptions o;
  o.classes[0].max_speed_mps = 20.0;
  Tracker tracker(o);
  for (int f = 0; f < 60; ++f) {
    const auto out =
        tracker.Update(f, FrameTime(f), {Point(Eigen::Vector3d(26.0 * f / kFps, 50, 20))});
    EXPECT_TRUE(out.empty()) << "frame " << f;
  }
  EXPECT_GT(tracker.stats().false_targets, 0);
  EXPECT_EQ(tracker.stats().tracks_confirmed, 0);
  // The same at 15 m/s is a drone.
  Tracker slower(o);
  for (int f = 0; f < 60; ++f)
    slower.Update(f, FrameTime(f), {Point(Eigen::Vector3d(15.0 * f / kFps, 50, 20))});
  EXPECT_EQ(slower.stats().false_targets, 0);
  EXPECT_EQ(slower.stats().tracks_confirmed, 1);
}

TEST(Tracker, ImplausibleJumpIsNotAssigned) {
  // With a (deliberately) enormous chi-square gate, a point 8 m off the
  // track after 1/30 s is still refused: neither the speed nor the
  // acceleration limit allows it. The track coasts; the point, inside the
  // track's (huge) gate, does not seed a duplicate track either.
  TrackerOptions o;
  o.gate_chi2 = 1e6;
  Tracker tracker(o);
  const Eigen::Vector3d v(5.0, 0.0, 0.0);
  int f = 0;
  for (; f < 30; ++f) tracker.Update(f, FrameTime(f), {Point(v * (f / kFps))});
  const auto out =
      tracker.Update(f, FrameTime(f), {Point(v * (f / kFps) + Eigen::Vector3d(0, 8.0, 0))});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].status, TrackStatus::kCoasting);
  EXPECT_GT(tracker.stats().kinematic_rejections, 0);
  EXPECT_EQ(tracker.AllTracks().size(), 1u);
  // Without the big gate the same point is simply outside the gate and
  // starts a tentative track of its own.
  Tracker normal;
  for (f = 0; f < 30; ++f) normal.Update(f, FrameTime(f), {Point(v * (f / kFps))});
  normal.Update(f, FrameTime(f), {Point(v * (f / kFps) + Eigen::Vector3d(0, 8.0, 0))});
  EXPECT_EQ(normal.AllTracks().size(), 2u);
}

TEST(Tracker, BadPointsAreIgnored) {
  Tracker tracker;
  LocalizedPoint nan = Point(Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  LocalizedPoint negative = Point(Eigen::Vector3d(1, 2, 3));
  negative.covariance = -Eigen::Matrix3d::Identity();
  tracker.Update(0, 0, {nan, negative});
  EXPECT_EQ(tracker.stats().rejected_points, 2);
  EXPECT_TRUE(tracker.AllTracks().empty());
}

TEST(Tracker, CrossingTracksKeepTheirIdsWithGlobalAssignment) {
  // Two targets crossing at 40 degrees 0.3 m apart, noise-free points: the
  // tracks' velocities carry them through.
  Tracker tracker;
  const double a = 40.0 * 3.14159265358979 / 180.0;
  const Eigen::Vector3d v1(8, 0, 0), v2(8 * std::cos(a), 8 * std::sin(a), 0);
  const Eigen::Vector3d c(0, 60, 20);
  TrackId id1 = -1, id2 = -1;
  for (int f = 0; f < 120; ++f) {
    const double t = f / kFps - 2.0;
    const Eigen::Vector3d p1 = c + v1 * t, p2 = c + v2 * t + Eigen::Vector3d(0, 0, 0.3);
    const auto out = tracker.Update(f, FrameTime(f), {Point(p2, 0.1), Point(p1, 0.1)});
    if (out.size() != 2) continue;
    for (const auto& s : out) {
      const bool near1 = (s.position - p1).norm() < (s.position - p2).norm();
      TrackId& id = near1 ? id1 : id2;
      if (id < 0) id = s.id;
      EXPECT_EQ(s.id, id) << "frame " << f;
    }
  }
  EXPECT_GE(id1, 1);
  EXPECT_GE(id2, 1);
  EXPECT_NE(id1, id2);
}

TEST(Tracker, MergedPointHoldsBothTracksOnTheirPredictions) {
  // Two targets crossing 0.2 m apart; while closer than 0.6 m the
  // localisation gives one point at their midpoint. Neither track is updated
  // with it (both coast on their predictions), and both keep their ids.
  Tracker tracker;
  const double a = 30.0 * 3.14159265358979 / 180.0;
  const Eigen::Vector3d v1(8, 0, 0), v2(8 * std::cos(a), 8 * std::sin(a), 0);
  const Eigen::Vector3d c(0, 60, 20);
  std::map<TrackId, int> nearest_target;  // id -> 1 or 2, fixed once seen
  int merged_frames = 0;
  for (int f = 0; f < 150; ++f) {
    const double t = f / kFps - 2.5;
    const Eigen::Vector3d p1 = c + v1 * t, p2 = c + v2 * t + Eigen::Vector3d(0, 0, 0.2);
    const bool merged = (p1 - p2).norm() < 0.6;
    merged_frames += merged;
    const std::vector<LocalizedPoint> points =
        merged ? std::vector<LocalizedPoint>{Point(0.5 * (p1 + p2), 0.1)}
               : std::vector<LocalizedPoint>{Point(p1, 0.1), Point(p2, 0.1)};
    const auto out = tracker.Update(f, FrameTime(f), points);
    for (const auto& s : out) {
      if (merged) {
        EXPECT_EQ(s.status, TrackStatus::kCoasting) << "frame " << f;
      }
      const int target = (s.position - p1).norm() < (s.position - p2).norm() ? 1 : 2;
      // Far from the crossing the nearest target must never change.
      if ((p1 - p2).norm() < 1.0) continue;
      auto [it, inserted] = nearest_target.emplace(s.id, target);
      EXPECT_EQ(it->second, target) << "track " << s.id << " swapped at frame " << f;
    }
  }
  EXPECT_GT(merged_frames, 2);
  EXPECT_GE(tracker.stats().ambiguous_holds, merged_frames);
  EXPECT_EQ(nearest_target.size(), 2u);
}

// A merged point supports the tracks it holds: their targets are still
// there. Found on the rendered crossing preset (uav2: merged points, then no
// detection for 0.3 s; its track stopped being reported 0.5 s after its last
// update though the UAV had been in the merged point until 0.35 s before).
// Here target 2 is missed for 0.4 s right after the merged frames (0.27 s):
// counting from its last update its track would stop being reported inside
// the gap; counting from the last merged point it is reported throughout,
// on target 2, and keeps its id when the target is seen again.
TEST(Tracker, MergedPointKeepsBothTracksReportedThroughAGapRightAfterIt) {
  Tracker tracker;
  const double a = 30.0 * 3.14159265358979 / 180.0;
  const Eigen::Vector3d v1(8, 0, 0), v2(8 * std::cos(a), 8 * std::sin(a), 0);
  const Eigen::Vector3d c(0, 60, 20);
  int last_merged = -1, merged_frames = 0, gap_frames = 0;
  TrackId id2 = -1;
  for (int f = 0; f < 150; ++f) {
    const double t = f / kFps - 2.5;
    const Eigen::Vector3d p1 = c + v1 * t, p2 = c + v2 * t + Eigen::Vector3d(0, 0, 0.2);
    const bool merged = (p1 - p2).norm() < 0.6;
    if (merged) last_merged = f, ++merged_frames;
    const bool gap = !merged && last_merged >= 0 && (f - last_merged) / kFps <= 0.4;
    std::vector<LocalizedPoint> points{Point(merged ? 0.5 * (p1 + p2) : p1, 0.1)};
    if (!merged && !gap) points.push_back(Point(p2, 0.1));
    const auto out = tracker.Update(f, FrameTime(f), points);
    if (f == 60) {  // before the crossing: the track on target 2
      for (const auto& s : out)
        if ((s.position - p2).norm() < 0.3) id2 = s.id;
      ASSERT_GE(id2, 0);
    }
    if (!gap && !(last_merged >= 0 && f > last_merged && (f - last_merged) / kFps < 0.6)) continue;
    gap_frames += gap;
    bool reported = false;
    for (const auto& s : out) {
      if (s.id != id2) continue;
      reported = true;
      EXPECT_LT((s.position - p2).norm(), 0.5) << "frame " << f;
    }
    EXPECT_TRUE(reported) << "frame " << f << ", " << (f - last_merged) / kFps
                          << " s after the last merged point";
  }
  EXPECT_GT(merged_frames, 5);
  EXPECT_GT(gap_frames, 10);
}

TEST(Tracker, PredictExtrapolatesConfirmedTracks) {
  Tracker tracker;
  const Eigen::Vector3d v(3.0, -2.0, 0.5);
  for (int f = 0; f < 60; ++f) tracker.Update(f, FrameTime(f), {Point(v * (f / kFps))});
  const TimeNs later = FrameTime(59) + SecondsToNs(0.5);
  const auto predictions = tracker.Predict(later);
  ASSERT_EQ(predictions.size(), 1u);
  EXPECT_LT((predictions[0].position - v * NsToSeconds(later)).norm(), 0.2);
  EXPECT_LT((predictions[0].velocity - v).norm(), 0.2);
  // The uncertainty grows with the horizon.
  const auto now = tracker.Predict(FrameTime(59));
  EXPECT_GT(predictions[0].position_covariance.trace(), now[0].position_covariance.trace());
  // A class change is accepted for a live id only.
  EXPECT_TRUE(tracker.SetTrackClass(predictions[0].id, 0));
  EXPECT_FALSE(tracker.SetTrackClass(999, 0));
  EXPECT_THROW(tracker.SetTrackClass(predictions[0].id, 3), std::invalid_argument);
}

TEST(Tracker, ConstantAccelerationModelFollowsAcceleratingTarget) {
  TrackerOptions o;
  o.motion_model = MotionModel::kConstantAcceleration;
  Tracker tracker(o);
  const Eigen::Vector3d a(0.0, 3.0, 0.0);
  std::vector<TrackState> out;
  for (int f = 0; f < 90; ++f) {
    const double t = f / kFps;
    out = tracker.Update(f, FrameTime(f), {Point(0.5 * a * t * t, 0.05)});
  }
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LT((out[0].acceleration - a).norm(), 0.8);
  EXPECT_LT((out[0].velocity - a * (89 / kFps)).norm(), 0.3);
}

TEST(Tracker, TrackRowCarriesTheReportedState) {
  TrackState s;
  s.id = 4;
  s.frame = 12;
  s.time = SecondsToNs(0.4);
  s.position = Eigen::Vector3d(1, 2, 3);
  s.velocity = Eigen::Vector3d(4, 5, 6);
  const TrackRow row = ToTrackRow(s);
  EXPECT_EQ(row.track_id, 4);
  EXPECT_EQ(row.frame, 12);
  EXPECT_DOUBLE_EQ(row.t, 0.4);
  EXPECT_EQ(row.z, 3);
  EXPECT_EQ(row.vx, 4);
  EXPECT_STREQ(TrackStatusName(TrackStatus::kCoasting), "coasting");
}

}  // namespace
}  // namespace skywatch
