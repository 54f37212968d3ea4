// skywatch track --observations: outputs against ground truth on a
// synthetic scene, and bad inputs (exit 2, one stderr line, no output file).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "engine/localization/testing/synthetic_scene.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::RunSkywatch;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

class TrackCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("skywatch-track-cli");
    localization_testing_rig_.num_cameras = 3;
    rig_ = ::skywatch::testing::MakeFisheyeRig(localization_testing_rig_, 4);
    WriteRig(Path("rig.json"), rig_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }

  // Runs track on observations text; expects exit 2 with one stderr line
  // containing `needle`, and no output written.
  void ExpectBadInput(const std::vector<std::string>& args, const std::string& needle) {
    const CommandResult r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(Path("tracks.csv")));
    EXPECT_FALSE(fs::exists(Path("points.csv")));
  }
  std::vector<std::string> Track(const std::string& rig, const std::string& obs) const {
    return {
        "track",        "--rig",           rig, "--observations", obs, "--out", Path("tracks.csv"),
        "--points-out", Path("points.csv")};
  }

  std::string dir_;
  ::skywatch::testing::SyntheticRigOptions localization_testing_rig_;
  Rig rig_;
};

TEST_F(TrackCli, LocalisesASyntheticSceneAndWritesSpecFiles) {
  ::skywatch::testing::SyntheticSceneOptions scene;
  scene.min_targets = 3;
  scene.max_targets = 6;
  std::mt19937_64 rng(8);
  std::vector<Observation2d> rows;
  std::vector<std::vector<Eigen::Vector3d>> truth;
  const int kFrames = 30;
  for (int f = 0; f < kFrames; ++f) {
    const auto frame = ::skywatch::testing::MakeFrame(rig_, scene, &rng);
    std::vector<Eigen::Vector3d> seen;
    for (std::size_t t = 0; t < frame.targets.size(); ++t)
      if (frame.detected_in[t].size() >= 2) seen.push_back(frame.targets[t]);
    truth.push_back(seen);
    for (std::size_t c = 0; c < frame.candidates.pixels.size(); ++c) {
      for (const auto& px : frame.candidates.pixels[c]) {
        Observation2d o;
        o.frame = f;
        o.t = 0.1 * f;
        o.camera = rig_.cameras[c].id;
        o.x = px.x();
        o.y = px.y();
        rows.push_back(o);
      }
    }
  }
  WriteObservations(Path("obs.csv"), rows);
  const CommandResult r = RunSkywatch(Track(Path("rig.json"), Path("obs.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const auto points = ReadPoints(Path("points.csv"));
  int expected = 0, close = 0;
  for (const auto& t : truth) expected += static_cast<int>(t.size());
  for (const PointRow& p : points) {
    ASSERT_GE(p.frame, 0);
    ASSERT_LT(p.frame, kFrames);
    EXPECT_NEAR(p.t, 0.1 * p.frame, 1e-6);
    EXPECT_GE(p.n_views, 2);
    EXPECT_LT(p.reproj_rms_px, 3.0);
    // Within 6 % of the range: > 4 sigma of the depth error at 120 m with
    // 0.5 px and 10-40 m baselines; a wrong association is far off.
    bool near = false;
    for (const auto& x : truth[p.frame]) {
      const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - x;
      near = near || d.norm() < std::max(1.0, 0.06 * x.norm());
    }
    close += near;
  }
  EXPECT_GE(close, 0.9 * expected);
  EXPECT_LE(static_cast<int>(points.size()) - close, 3);
  // The targets of this scene are drawn afresh every frame (no motion
  // continuity), so the tracker must not confirm any track from them.
  EXPECT_TRUE(ReadTracks(Path("tracks.csv")).empty());
}

TEST_F(TrackCli, EmptyObservationFileGivesEmptyOutputs) {
  WriteText(Path("obs.csv"), "frame,t,camera,x,y\n");
  const CommandResult r = RunSkywatch(Track(Path("rig.json"), Path("obs.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(ReadPoints(Path("points.csv")).empty());
  EXPECT_TRUE(ReadTracks(Path("tracks.csv")).empty());
}

TEST_F(TrackCli, MissingFiles) {
  WriteText(Path("obs.csv"), "frame,t,camera,x,y\n0,0.0,cam1,10,10\n");
  ExpectBadInput(Track(Path("nope.json"), Path("obs.csv")), "nope.json");
  ExpectBadInput(Track(Path("rig.json"), Path("nope.csv")), "nope.csv");
  ExpectBadInput({"track", "--rig", Path("rig.json"), "--out", Path("tracks.csv")},
                 "--observations");
}

TEST_F(TrackCli, MalformedObservations) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"frame,t,camera,x\n0,0.0,cam1,10\n", "obs.csv"},                         // missing column
      {"frame,t,camera,x,y\n0,0.0,cam1,10,abc\n", "obs.csv:2"},                 // not a number
      {"frame,t,camera,x,y\n0,0.0,cam1,10\n", "obs.csv:2"},                     // short row
      {"frame,t,camera,x,y\n0,0.0,cam1,nan,5\n", "obs.csv:2"},                  // NaN
      {"frame,t,camera,x,y\n0,0.0,cam1,1e300,5\n", "obs.csv:2"},                // huge
      {"frame,t,camera,x,y\n0,0.0,cam1,5,inf\n", "obs.csv:2"},                  // infinite
      {"frame,t,camera,x,y\n0,0.0,camX,10,10\n", "camX"},                       // unknown camera
      {"frame,t,camera,x,y\n-1,0.0,cam1,10,10\n", "obs.csv:2"},                 // negative frame
      {"frame,t,camera,x,y\n0,0.0,cam1,10,10\n0,5.0,cam2,10,10\n", "frame 0"},  // two times
      {std::string("frame,t,camera,x,y\n0,0.0,cam1,10,10\x00\x01\n", 38), "obs.csv"},
  };
  for (const auto& [text, needle] : cases) {
    SCOPED_TRACE(text);
    WriteText(Path("obs.csv"), text);
    ExpectBadInput(Track(Path("rig.json"), Path("obs.csv")), needle);
  }
}

TEST_F(TrackCli, BadRigsAndFlags) {
  WriteText(Path("obs.csv"), "frame,t,camera,x,y\n0,0.0,cam1,10,10\n");
  Rig no_pose = rig_;
  no_pose.cameras[1].world_from_cam.reset();
  WriteRig(Path("rig_nopose.json"), no_pose);
  ExpectBadInput(Track(Path("rig_nopose.json"), Path("obs.csv")), "has no pose");
  WriteText(Path("bad.json"), "{\"version\": 1, \"cameras\": [");
  ExpectBadInput(Track(Path("bad.json"), Path("obs.csv")), "bad.json");
  WriteText(Path("empty.json"), "{\"version\": 1, \"cameras\": []}");
  ExpectBadInput(Track(Path("empty.json"), Path("obs.csv")), "empty.json");

  auto with = [&](std::vector<std::string> extra) {
    auto args = Track(Path("rig.json"), Path("obs.csv"));
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  ExpectBadInput(with({"--pixel-sigma", "-1"}), "pixel_sigma_px");
  ExpectBadInput(with({"--pixel-sigma", "nan"}), "pixel");
  ExpectBadInput(with({"--airspace", "0,0,0,1,1"}), "--airspace");
  ExpectBadInput(with({"--airspace", "0,0,0,1,1,x"}), "--airspace");
  ExpectBadInput(with({"--airspace", "5,0,0,1,1,1"}), "airspace");
  ExpectBadInput(with({"--miss-probability", "2"}), "miss_probability");
}

}  // namespace
}  // namespace skywatch
