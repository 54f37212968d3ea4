// Distractors that fly like themselves (issue 18): birds whose wing beat
// shows in the rendered blob at the configured frequency, gliding, flocks
// and turns; insects large in one camera only; aircraft high and fast with a
// small angular speed; gt_distractors.csv agreeing with the world; the mixed
// preset deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/sim/presets.h"
#include "engine/sim/renderer.h"
#include "engine/sim/sim_output.h"
#include "engine/sim/simulator.h"

namespace skywatch::sim {
namespace {

using nlohmann::json;

constexpr double kSky = 200;  // flat grey sky of the test scenarios

// Two 400x400 fisheyes 20 m apart, flat sky, no noise: an object's pixels
// are those darker than the sky.
json TwoCameras(double frame_rate, double duration_s) {
  json j = json::parse(R"({
    "sensor": {"noise_sigma": 0, "vignetting": 0},
    "rig": {"cameras": [
      {"id": "c1", "model": "kannala_brandt", "width": 400, "height": 400, "fov_deg": 165,
       "intrinsics": {"fx": 136, "fy": 136, "cx": 199.5, "cy": 199.5, "k": [0.02, 0, 0, 0]},
       "mount": {"position": [0, 0, 0]}},
      {"id": "c2", "model": "kannala_brandt", "width": 400, "height": 400, "fov_deg": 165,
       "intrinsics": {"fx": 136, "fy": 136, "cx": 199.5, "cy": 199.5, "k": [0.02, 0, 0, 0]},
       "mount": {"position": [20, 0, 0]}}]},
    "weather": {"sky": {"zenith": [200, 200, 200], "horizon": [200, 200, 200]}}
  })");
  j["frame_rate"] = frame_rate;
  j["duration_s"] = duration_s;
  return j;
}

Scenario Parse(const json& j) { return ScenarioFromJson(j.dump(), "test"); }

// A bird crossing 15 m overhead eastwards at 3 m/s (a steady heading, so
// the blob changes with the wings only, and slowly with the lens).
json CrossingBird(const std::string& id, double y, double flap_hz) {
  return {{"id", id},
          {"wingspan_m", 1.0},
          {"flap_hz", flap_hz},
          {"path",
           {{"type", "waypoints"},
            {"points", {{-6, y, 15}, {6, y, 15}}},
            {"speed_mps", 3},
            {"loop", false}}}};
}

// The darker-than-sky pixels in a window: how many (contrast > 6), their
// summed contrast (the blob's integrated brightness) and the
// contrast-weighted centroid.
struct Blob {
  int area = 0;
  double contrast = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};
Blob Measure(const cv::Mat& img, const Eigen::Vector2d& around, int half) {
  Blob b;
  double sx = 0, sy = 0;
  const int x0 = std::max(0, int(around.x()) - half),
            x1 = std::min(img.cols - 1, int(around.x()) + half);
  const int y0 = std::max(0, int(around.y()) - half),
            y1 = std::min(img.rows - 1, int(around.y()) + half);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double c = kSky - img.at<uchar>(y, x);
      if (c <= 6) continue;
      ++b.area;
      b.contrast += c;
      sx += c * x;
      sy += c * y;
    }
  if (b.area > 0) b.centroid = Eigen::Vector2d(sx / b.contrast, sy / b.contrast);
  return b;
}

// Power of the series at frequency f (Hz), sampled at fps, after removing
// its linear trend (the slow change of size across the lens).
double Power(const std::vector<double>& x, double fps, double f) {
  const double n = static_cast<double>(x.size());
  double mt = 0, mx = 0, stt = 0, stx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mt += i / n, mx += x[i] / n;
  for (std::size_t i = 0; i < x.size(); ++i)
    stt += (i - mt) * (i - mt), stx += (i - mt) * (x[i] - mx);
  const double slope = stx / stt;
  std::complex<double> s = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    s += (x[i] - mx - slope * (i - mt)) * std::polar(1.0, -2 * M_PI * f * i / fps);
  return std::norm(s) / n;
}

// The frequency of largest power between 1 Hz and Nyquist, in 0.05 Hz steps.
double PeakFrequency(const std::vector<double>& x, double fps) {
  double best_f = 0, best = -1;
  for (double f = 1; f < 0.5 * fps; f += 0.05) {
    const double p = Power(x, fps, f);
    if (p > best) best = p, best_f = f;
  }
  return best_f;
}

struct Series {
  std::vector<double> area, contrast;
};

// Renders the scenario and measures bird i's blob in camera 0 every frame.
std::vector<Series> BirdSeries(const Scenario& s, int frames) {
  Simulator sim(s, 4);
  std::vector<Series> out(s.birds.size());
  std::vector<cv::Mat> images;
  for (int f = 0; f < frames; ++f) {
    const FrameTruth truth = sim.Render(&images);
    for (std::size_t i = 0; i < s.birds.size(); ++i) {
      const Blob b = Measure(images[0], truth.birds[i].cameras[0].pixel, 20);
      out[i].area.push_back(b.area);
      out[i].contrast.push_back(b.contrast);
    }
  }
  return out;
}

TEST(Birds, WingBeatModulatesBlobAreaAndBrightnessAtEachBirdsFrequency) {
  const double fps = 50;
  json j = TwoCameras(fps, 4);
  j["birds"] = {CrossingBird("b1", 2, 6), CrossingBird("b2", -4, 9.5)};
  j["birds"][0]["wingbeat_brightness"] = 0.6;
  const auto series = BirdSeries(Parse(j), 200);
  ASSERT_GT(*std::min_element(series[0].area.begin(), series[0].area.end()), 5);
  EXPECT_NEAR(PeakFrequency(series[0].area, fps), 6, 0.25);
  EXPECT_NEAR(PeakFrequency(series[1].area, fps), 9.5, 0.25);
  EXPECT_NEAR(PeakFrequency(series[0].contrast, fps), 6, 0.25);
  EXPECT_NEAR(PeakFrequency(series[1].contrast, fps), 9.5, 0.25);

  // wingbeat_brightness deepens the brightness beat: without it the same
  // bird's integrated contrast beats less at 6 Hz (only by its area).
  j["birds"][0]["wingbeat_brightness"] = 0;
  const auto plain = BirdSeries(Parse(j), 200);
  EXPECT_GT(Power(series[0].contrast, fps, 6), 1.5 * Power(plain[0].contrast, fps, 6));
}

TEST(Birds, GlidingHoldsTheWingsSpreadBetweenFlappingPhases) {
  const double fps = 50;
  json j = TwoCameras(fps, 4);
  // json::array: clang reads `= {one_json}` as a copy of the element, GCC as an array.
  j["birds"] = json::array({CrossingBird("b1", 1, 6)});
  j["birds"][0]["glide"] = {{"flap_s", 1}, {"glide_s", 1}};
  const auto series = BirdSeries(Parse(j), 200);
  // Frame-to-frame change of the blob's integrated contrast (which sub-pixel
  // motion does not change, unlike the thresholded area of thin wings): the
  // wing beat while flapping, next to nothing while gliding.
  const std::vector<double>& c = series[0].contrast;
  double flapping = 0, gliding = 0, glide_mean = 0, flap_max = 0;
  int nf = 0, ng = 0;
  for (int f = 1; f < 200; ++f) {
    const double phase = std::fmod(f / fps, 2.0);
    const double change = std::abs(c[f] - c[f - 1]);
    if (phase > 0.1 && phase < 0.9) {
      flapping += change, ++nf;
      flap_max = std::max(flap_max, c[f]);
    }
    if (phase > 1.1 && phase < 1.9) gliding += change, glide_mean += c[f], ++ng;
  }
  flapping /= nf, gliding /= ng, glide_mean /= ng;
  EXPECT_GT(flapping, 0.05 * flap_max);
  EXPECT_LT(gliding, 0.2 * flapping);
  // Gliding wings are spread: about as dark as the darkest flapping blob.
  EXPECT_NEAR(glide_mean, flap_max, 0.1 * flap_max);
}

TEST(Birds, AFlockFliesTogetherAndEachMemberBeatsItsOwnWings) {
  json j = TwoCameras(20, 10);
  j["birds"] = {
      {{"id", "f"},
       {"flap_hz", 7},
       {"path", {{"type", "orbit"}, {"center", {0, 0, 30}}, {"radius_m", 25}, {"speed_mps", 10}}},
       {"flock", {{"count", 4}, {"spacing_m", 2}, {"wander_m", 0.3}}}}};
  const Scenario s = Parse(j);
  ASSERT_EQ(s.birds.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s.birds[k].id, "f-" + std::to_string(k + 1));
  EXPECT_NE(s.birds[1].flap_hz, s.birds[2].flap_hz);
  std::vector<FrameTruth> truth;
  GenerateObservations(s, 2, &truth);
  double heading_turned = 0;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    const auto& b = truth[f].birds;
    // The leader circles at its radius (it turns all the time).
    EXPECT_NEAR(b[0].state.position.head<2>().norm(), 25, 2.0) << f;
    for (int k = 1; k < 4; ++k) {
      const double d = (b[k].state.position - b[0].state.position).norm();
      EXPECT_LT(d, 2 * 2 * 1.3 + 1.5) << f;  // two rows of 2 m at the most, plus wander
      EXPECT_GT(d, 0.5) << f;
    }
    if (f > 0) {
      double dy = b[0].state.yaw - truth[f - 1].birds[0].state.yaw;
      dy = std::remainder(dy, 2 * M_PI);
      heading_turned += dy;
    }
  }
  // 10 s at 10 m/s on a 25 m circle: 100 m / (2 pi 25 m) of a turn.
  EXPECT_NEAR(heading_turned, 100.0 / 25.0, 0.3);
}

json InsectScenario() {
  json j = TwoCameras(20, 2);
  // c2 gets the presets' 1024 px lens (0.16 degrees a pixel).
  j["rig"]["cameras"][1]["width"] = 1024;
  j["rig"]["cameras"][1]["height"] = 1024;
  j["rig"]["cameras"][1]["fov_deg"] = 160;
  j["rig"]["cameras"][1]["intrinsics"] = {{"fx", 359.36},
                                          {"fy", 359.72},
                                          {"cx", 512.8},
                                          {"cy", 510.6},
                                          {"k", {0.018, -0.004, 0.0008, 0}}};
  j["observations"] = {{"clutter_per_frame", 0}};
  j["insects"] = {{{"id", "fly"}, {"camera", "c2"}, {"size_m", 0.015}, {"distance_m", {0.3, 1.0}}}};
  return j;
}

TEST(Insects, LargeFastAndErraticInTheirCameraAndAbsentFromTheOthers) {
  const json with = InsectScenario();
  json without = with;
  without.erase("insects");
  const Scenario s = Parse(with);
  Simulator a(s, 9), b(Parse(without), 9);
  std::vector<cv::Mat> ia, ib;
  std::vector<Eigen::Vector2d> track;
  int large = 0;
  const Eigen::Vector3d lens = s.rig.cameras[1].world_from_cam->translation;
  for (int f = 0; f < 40; ++f) {
    const FrameTruth t = a.Render(&ia);
    b.Render(&ib);
    // Camera c1 is 20 m away: pixel for pixel what it shows without the insect.
    EXPECT_EQ(cv::norm(ia[0], ib[0], cv::NORM_INF), 0) << f;
    const double d = (t.insects[0].state.position - lens).norm();
    EXPECT_GT(d, 0.3 - 0.1) << f;
    EXPECT_LT(d, 1.0 + 0.15) << f;
    const Blob blob = Measure(ia[1], t.insects[0].cameras[1].pixel, 80);
    if (blob.area >= 20) ++large;
    track.push_back(blob.centroid);
  }
  // A 1.5 cm insect within a metre of the lens: 7-20 px long, its wing blur
  // wider (a 650 mm drone at 40 m is about 6 px).
  EXPECT_GE(large, 36);
  // Fast: hundreds of pixels a second; erratic: its image direction changes
  // by more than 30 degrees between frames often.
  double path_px = 0;
  int turns = 0;
  for (std::size_t f = 1; f < track.size(); ++f) {
    path_px += (track[f] - track[f - 1]).norm();
    if (f >= 2) {
      const Eigen::Vector2d u = track[f - 1] - track[f - 2], v = track[f] - track[f - 1];
      if (u.norm() > 1 && v.norm() > 1 && u.dot(v) < std::cos(M_PI / 6) * u.norm() * v.norm())
        ++turns;
    }
  }
  EXPECT_GT(path_px / 2.0, 100);
  EXPECT_GE(turns, 8);
}

TEST(Insects, ObservationsComeFromTheirCameraOnlyAndAreLarge) {
  const Scenario s = Parse(InsectScenario());
  const auto rows = GenerateObservations(s, 3);
  int in_c2 = 0;
  for (const Observation2d& o : rows) {
    EXPECT_EQ(o.camera, "c2");
    EXPECT_GE(o.w, 7);  // 2.1 cm of wing blur at 1 m or closer
    ++in_c2;
  }
  EXPECT_GE(in_c2, 35);  // 40 frames, 2 % misses
}

TEST(Aircraft, FliesStraightAtItsAltitudeAndSpeedWithASmallAngularSpeed) {
  json j = TwoCameras(10, 5);
  j["aircraft"] = {
      {{"id", "jet"}, {"position", {100, -800, 3000}}, {"heading_deg", 30}, {"speed_mps", 80}}};
  json without = j;
  without.erase("aircraft");
  const Scenario s = Parse(j);
  Simulator sim(s, 1);
  std::vector<cv::Mat> images;
  std::vector<FrameTruth> truth;
  std::vector<Eigen::Vector2d> centroid;
  for (int f = 0; f < 50; ++f) {
    truth.push_back(sim.Render(&images));
    const Blob b = Measure(images[0], truth.back().aircraft[0].cameras[0].pixel, 10);
    ASSERT_GT(b.area, 0) << f;
    EXPECT_LT((b.centroid - truth.back().aircraft[0].cameras[0].pixel).norm(), 0.7) << f;
    centroid.push_back(b.centroid);
  }
  const double h = 30 * M_PI / 180;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    const Eigen::Vector3d p = truth[f].aircraft[0].state.position;
    EXPECT_NEAR(p.z(), 3000, 1e-6);
    const Eigen::Vector3d expected = Eigen::Vector3d(100, -800, 3000) +
                                     80 * truth[f].t * Eigen::Vector3d(std::sin(h), std::cos(h), 0);
    EXPECT_LT((p - expected).norm(), 1e-6) << f;
  }
  // Angular speed measured in the image: 80 m/s at ~3.1 km is ~0.026 rad/s
  // (a drone at 40 m and 10 m/s: 0.25 rad/s).
  const Camera& cam = s.rig.cameras[0].camera;
  const auto b0 = cam.CamFromImg(centroid.front()), b1 = cam.CamFromImg(centroid.back());
  ASSERT_TRUE(b0 && b1);
  const double rate = std::acos(std::clamp(b0->normalized().dot(b1->normalized()), -1.0, 1.0)) /
                      (truth.back().t - truth.front().t);
  const Eigen::Vector3d p0 = truth.front().aircraft[0].state.position;
  const Eigen::Vector3d p1 = truth.back().aircraft[0].state.position;
  const double expected_rate =
      std::acos(p0.normalized().dot(p1.normalized())) / (truth.back().t - truth.front().t);
  EXPECT_NEAR(rate, expected_rate, 0.15 * expected_rate);
  EXPECT_LT(rate, 0.05);
  // Observation mode: both cameras see it.
  int seen[2] = {0, 0};
  for (const Observation2d& o : GenerateObservations(s, 1)) ++seen[o.camera == "c1" ? 0 : 1];
  EXPECT_GE(seen[0], 45);
  EXPECT_GE(seen[1], 45);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string TempDir(const std::string& name) {
  const std::string dir = std::string(SKYWATCH_TEST_TMP) + "/sim_distractors_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(GtDistractors, RowsAreTheWorldTruthWithTheirKindInBothModes) {
  json j = InsectScenario();
  j["duration_s"] = 0.5;
  j["birds"] = {CrossingBird("solo", 2, 5),
                {{"id", "fl"},
                 {"path", {{"type", "random"}, {"center", {0, 0, 25}}}},
                 {"flock", {{"count", 3}}}}};
  j["aircraft"] = {{{"id", "jet"}, {"position", {0, -500, 2500}}, {"speed_mps", 60}}};
  const Scenario s = Parse(j);
  std::vector<FrameTruth> truth;
  GenerateObservations(s, 7, &truth);
  const std::string dir = TempDir("gt");
  RunSimulation(s, 7, dir + "/obs", true);
  RunSimulation(s, 7, dir + "/render", false);
  const std::string text = Slurp(dir + "/obs/gt_distractors.csv");
  EXPECT_EQ(text, Slurp(dir + "/render/gt_distractors.csv"));  // the same paths
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,t,id,kind,x,y,z");
  std::size_t rows = 0;
  for (const FrameTruth& f : truth) {
    auto expect = [&](const std::vector<ObjectTruth>& objects, const std::string& kind) {
      for (const ObjectTruth& o : objects) {
        ASSERT_TRUE(std::getline(in, line));
        std::vector<std::string> cell;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');) cell.push_back(c);
        ASSERT_EQ(cell.size(), 7u) << line;
        EXPECT_EQ(std::stol(cell[0]), f.frame);
        EXPECT_NEAR(std::stod(cell[1]), f.t, 1e-6);
        EXPECT_EQ(cell[2], o.state.id);
        EXPECT_EQ(cell[3], kind);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(cell[4 + k]), o.state.position[k], 1e-6);
        ++rows;
      }
    };
    ASSERT_EQ(f.birds.size(), 4u);  // solo + a flock of three
    expect(f.birds, "bird");
    expect(f.insects, "insect");
    expect(f.aircraft, "aircraft");
  }
  EXPECT_EQ(rows, truth.size() * 6);
  EXPECT_FALSE(std::getline(in, line));
  std::filesystem::remove_all(dir);
}

TEST(MixedPreset, HasEveryKindAndTheSameSeedGivesTheSameBytes) {
  const Scenario s = PresetScenario("mixed");
  EXPECT_EQ(s.uavs.size(), 3u);
  EXPECT_GE(s.birds.size(), 4u);
  int flock = 0, gliders = 0;
  for (const BirdSpec& b : s.birds) {
    flock += b.follows >= 0 || b.id.find('-') != std::string::npos;
    gliders += b.follows < 0 && b.glide.glide_s > b.glide.flap_s;
  }
  EXPECT_GE(flock, 3);
  EXPECT_LE(flock, 5);
  EXPECT_GE(gliders, 1);
  EXPECT_EQ(s.insects.size(), 1u);
  EXPECT_EQ(s.aircraft.size(), 1u);
  EXPECT_EQ(s.NumFrames(), 200);
  // A short rendered run (its first 8 frames) and the whole observation run, twice.
  json short_json = json::parse(PresetJson("mixed"));
  short_json["duration_s"] = 0.4;
  const Scenario shortened = ScenarioFromJson(short_json.dump(), "short mixed");
  const std::string dir = TempDir("mixed");
  for (const char* run : {"a", "b"}) {
    RunSimulation(shortened, 1, dir + "/render-" + run, false);
    RunSimulation(s, 1, dir + "/obs-" + run, true);
  }
  for (const char* f : {"cam1.avi", "cam2.avi", "cam3.avi", "rig.json", "gt.csv", "gt_2d.csv",
                        "gt_distractors.csv"}) {
    const std::string a = Slurp(dir + "/render-a/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, Slurp(dir + "/render-b/" + f)) << f;
  }
  for (const char* f : {"observations.csv", "gt.csv", "gt_distractors.csv"}) {
    const std::string a = Slurp(dir + "/obs-a/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, Slurp(dir + "/obs-b/" + f)) << f;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skywatch::sim
