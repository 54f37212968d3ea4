// `skywatch simulate` end to end: the files it writes are what the other
// commands read (rig.json, gt.csv, observations.csv, videos), the same seed
// gives the same bytes, and bad scenarios are exit 2 with one line naming
// the JSON path.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "engine/core/csv_reader.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

using nlohmann::json;
using testing::MakeTempDir;
using testing::RunSkywatch;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Short and small: 12 frames of two 256x256 cameras, every kind of object.
json SmallScenario() {
  json s = json::parse(sim::PresetJson("weather"));
  s["duration_s"] = 1.2;
  s["frame_rate"] = 10;
  s["rig"]["cameras"].erase(2);
  for (auto& c : s["rig"]["cameras"]) {
    c["width"] = 256;
    c["height"] = 256;
    c["intrinsics"]["fx"] = 90;
    c["intrinsics"]["fy"] = 90;
    c["intrinsics"]["cx"] = 127.5;
    c["intrinsics"]["cy"] = 127.5;
  }
  s["uavs"][1]["path"] = {{"type", "random"}, {"center", {0, 0, 30}}};
  s["lights"] = {{{"position", {20, 20, 10}}}};
  return s;
}

TEST(SimulateCli, ListAndPrintPresets) {
  const auto list = RunSkywatch({"simulate", "--list-presets"});
  EXPECT_EQ(list.exit_code, 0);
  for (const char* n : {"demo", "crossing", "swarm", "calibration-flight", "weather"})
    EXPECT_NE(list.out.find(std::string(n) + "\t"), std::string::npos) << n;
  for (const std::string& n : sim::PresetNames()) {
    const auto r = RunSkywatch({"simulate", "--print-preset", n});
    EXPECT_EQ(r.exit_code, 0);
    // What is printed is a scenario: it parses back, same content.
    const sim::Scenario s = sim::ScenarioFromJson(r.out, "printed");
    EXPECT_EQ(s.name, n);
    EXPECT_EQ(s.uavs.size(), sim::PresetScenario(n).uavs.size());
  }
  const auto bad = RunSkywatch({"simulate", "--print-preset", "nope"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(Lines(bad.err), 1);
}

TEST(SimulateCli, CrossingPresetWritesWhatTheOtherCommandsRead) {
  const std::string dir = MakeTempDir("sim_crossing");
  const auto r = RunSkywatch({"simulate", "--preset", "crossing", "--seed", "7", "--out", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Rig rig = ReadRig(dir + "/rig.json");
  const sim::Scenario scenario = sim::PresetScenario("crossing");
  ASSERT_EQ(rig.cameras.size(), 3u);
  ASSERT_TRUE(rig.HasAllPoses());
  const long frames = scenario.NumFrames();
  const auto gt = ReadGroundTruth(dir + "/gt.csv");
  ASSERT_EQ(gt.size(), static_cast<std::size_t>(2 * frames));
  EXPECT_EQ(gt.back().frame, frames - 1);
  EXPECT_NEAR(gt.back().t, (frames - 1) / scenario.frame_rate, 1e-6);

  // The videos hold exactly what the library renders (lossless), frame count
  // and size right.
  sim::Simulator simulator(scenario, 7);
  std::vector<cv::Mat> rendered;
  simulator.Render(&rendered);
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    cv::VideoCapture cap(dir + "/" + rig.cameras[c].id + ".avi", cv::CAP_FFMPEG);
    ASSERT_TRUE(cap.isOpened());
    EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_COUNT), frames);
    cv::Mat f, grey;
    long n = 0;
    while (cap.read(f)) {
      ASSERT_EQ(f.cols, rig.cameras[c].camera.width());
      ASSERT_EQ(f.rows, rig.cameras[c].camera.height());
      if (n == 0) {
        cv::extractChannel(f, grey, 0);  // mono video, decoded as BGR
        EXPECT_EQ(cv::norm(grey, rendered[c], cv::NORM_INF), 0);
      }
      ++n;
    }
    EXPECT_EQ(n, frames);
  }
  // gt_2d.csv: one row per frame, UAV and camera; pixels as the rig says.
  std::ifstream gt2d(dir + "/gt_2d.csv");
  std::string line;
  std::getline(gt2d, line);
  EXPECT_EQ(line, "frame,t,uav_id,camera,x,y,visible");
  long rows = 0, visible = 0;
  while (std::getline(gt2d, line)) {
    ++rows;
    visible += line.back() == '1';
  }
  EXPECT_EQ(rows, 2 * 3 * frames);
  EXPECT_GT(visible, rows / 2);
  std::filesystem::remove_all(dir);
}

TEST(SimulateCli, ObservationsOnlyAreReadableWithTheRig) {
  const std::string dir = MakeTempDir("sim_obs");
  const auto r = RunSkywatch(
      {"simulate", "--preset", "crossing", "--seed", "3", "--out", dir, "--observations-only"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Rig rig = ReadRig(dir + "/rig.json");
  const auto obs = ReadObservations(dir + "/observations.csv", &rig);
  const auto gt = ReadGroundTruth(dir + "/gt.csv");
  EXPECT_GT(obs.size(), gt.size());  // both UAVs in most cameras, plus clutter
  EXPECT_FALSE(std::filesystem::exists(dir + "/cam1.avi"));
  for (const Observation2d& o : obs) EXPECT_TRUE(o.HasBox());
  // gt_distractors.csv: the preset's bird, every frame, where the library
  // says it is.
  std::vector<sim::FrameTruth> truth;
  sim::GenerateObservations(sim::PresetScenario("crossing"), 3, &truth);
  std::ifstream distractors(dir + "/gt_distractors.csv");
  std::string line;
  std::getline(distractors, line);
  EXPECT_EQ(line, "frame,t,id,kind,x,y,z");
  std::size_t rows = 0;
  while (std::getline(distractors, line)) {
    const auto f = SplitCsvLine(line);
    ASSERT_EQ(f.size(), 7u) << line;
    ASSERT_LT(rows, truth.size());
    const sim::ObjectTruth& bird = truth[rows].birds.at(0);
    EXPECT_EQ(std::stol(f[0]), truth[rows].frame);
    EXPECT_EQ(f[2], "bird1");
    EXPECT_EQ(f[3], "bird");
    EXPECT_NEAR(std::stod(f[4]), bird.state.position.x(), 1e-5);
    EXPECT_NEAR(std::stod(f[6]), bird.state.position.z(), 1e-5);
    ++rows;
  }
  EXPECT_EQ(rows, truth.size());
  std::filesystem::remove_all(dir);
}

TEST(SimulateCli, SameSeedSameBytes) {
  const std::string dir = MakeTempDir("sim_seed");
  Write(dir + "/s.json", SmallScenario().dump(2));
  auto run = [&](const std::string& out, const std::string& seed, bool obs) {
    std::vector<std::string> args = {"simulate", "--scenario", dir + "/s.json", "--seed",
                                     seed,       "--out",      dir + "/" + out};
    if (obs) args.push_back("--observations-only");
    const auto r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  };
  run("a", "5", false);
  run("b", "5", false);
  run("c", "6", false);
  run("oa", "5", true);
  run("ob", "5", true);
  for (const char* f : {"rig.json", "gt.csv", "gt_2d.csv", "cam1.avi", "cam2.avi"}) {
    const std::string a = Slurp(dir + "/a/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, Slurp(dir + "/b/" + f)) << f;
  }
  EXPECT_NE(Slurp(dir + "/a/cam1.avi"), Slurp(dir + "/c/cam1.avi"));
  EXPECT_NE(Slurp(dir + "/a/gt.csv"), Slurp(dir + "/c/gt.csv"));  // a random path
  for (const char* f : {"observations.csv", "gt.csv", "gt_2d.csv"})
    EXPECT_EQ(Slurp(dir + "/oa/" + f), Slurp(dir + "/ob/" + f)) << f;
  // Both modes fly the same paths.
  EXPECT_EQ(Slurp(dir + "/oa/gt.csv"), Slurp(dir + "/a/gt.csv"));
  std::filesystem::remove_all(dir);
}

TEST(SimulateCli, BadScenariosAreExit2WithOneLineNamingThePath) {
  const std::string dir = MakeTempDir("sim_bad");
  struct Case {
    std::string text;
    std::string expect;
  };
  json unknown = SmallScenario();
  unknown["uavs"][0]["colour_rgb"] = {1, 2, 3};
  json wrong_type = SmallScenario();
  wrong_type["weather"]["clouds"]["cover"] = "lots";
  std::string nan_text = SmallScenario().dump(2);
  const std::size_t at = nan_text.find("\"noise_sigma\": 3.0");
  ASSERT_NE(at, std::string::npos);
  nan_text.replace(at, 18, "\"noise_sigma\": NaN");
  json no_rig = SmallScenario();
  no_rig.erase("rig");
  const std::vector<Case> cases = {{unknown.dump(2), "uavs[0].colour_rgb: unknown key"},
                                   {wrong_type.dump(2), "weather.clouds.cover: expected a number"},
                                   {nan_text, "sensor.noise_sigma: invalid JSON"},
                                   {no_rig.dump(2), "missing required key 'rig'"},
                                   {"{\"rig\": ", "invalid JSON"}};
  for (const Case& c : cases) {
    Write(dir + "/bad.json", c.text);
    const auto r = RunSkywatch({"simulate", "--scenario", dir + "/bad.json", "--out", dir + "/o"});
    EXPECT_EQ(r.exit_code, 2) << c.expect;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/o/gt.csv"));
  }
  const auto missing = RunSkywatch({"simulate", "--scenario", dir + "/none.json", "--out", dir});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(Lines(missing.err), 1);
  const auto neither = RunSkywatch({"simulate", "--out", dir});
  EXPECT_EQ(neither.exit_code, 2);
  EXPECT_EQ(Lines(neither.err), 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skywatch
