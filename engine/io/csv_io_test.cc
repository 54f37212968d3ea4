#include "engine/io/csv_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/rig_io.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;

class CsvIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("skywatch_csv_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

TEST_F(CsvIo, ObservationsRoundTripWithBoxes) {
  std::vector<Observation2d> rows(2);
  rows[0] = {3, 0.1, "cam1", 340.0897, 53.3883, 4, 5, 0.9};
  rows[1] = {3, 0.1, "cam2", 1.5, 2.5};
  const std::string p = (dir_ / "obs.csv").string();
  WriteObservations(p, rows);
  const auto back = ReadObservations(p);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].camera, "cam1");
  EXPECT_NEAR(back[0].x, 340.0897, 1e-9);
  EXPECT_DOUBLE_EQ(back[0].w, 4.0);
  EXPECT_DOUBLE_EQ(back[0].score, 0.9);
}

TEST_F(CsvIo, UnknownCameraIdNamesTheLine) {
  const Rig rig = ParseRig(R"({"cameras":[{"id":"cam1","model":"pinhole","width":10,"height":10,
    "intrinsics":{"fx":1,"fy":1,"cx":5,"cy":5}}]})",
                           "rig");
  const std::string p = Write("o.csv", "frame,t,camera,x,y\n0,0,cam1,1,2\n1,0.1,cam9,1,2\n");
  try {
    ReadObservations(p, &rig);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), p + ":3: unknown camera id 'cam9' (not in the rig)");
  }
}

TEST_F(CsvIo, MalformedFilesAreInputErrors) {
  for (const std::string& text :
       {std::string(""), std::string("frame,t,camera,x\n"),
        std::string("frame,t,camera,x,y\n0,0,cam1,1\n"),
        std::string("frame,t,camera,x,y\n-1,0,cam1,1,2\n"),
        std::string("frame,t,camera,x,y\n0,0,cam1,NaN,2\n"),
        std::string("frame,t,camera,x,y\n0,0,cam1,1e400,2\n"),
        std::string("frame,t,camera,x,y\n0,0,cam1,1e7,2\n"),
        std::string("frame,t,camera,x,y\n99999999999999999999,0,cam1,1,2\n"),
        std::string("frame,t,camera,x,y\n0,0,\"cam1\",1,2\n"),
        std::string("frame,t,camera,x,y\n0,zero,cam1,1,2\n")}) {
    const std::string p = Write("bad.csv", text);
    EXPECT_THROW(ReadObservations(p), InputError) << text;
  }
  EXPECT_THROW(ReadObservations((dir_ / "missing.csv").string()), InputError);
}

TEST_F(CsvIo, TracksPointsAndGroundTruthRoundTrip) {
  const std::string t = (dir_ / "tracks.csv").string();
  WriteTracks(t, {{1, 0.04, 7, 1, 2, 3, 0.1, 0.2, 0.3}});
  const auto tr = ReadTracks(t);
  ASSERT_EQ(tr.size(), 1u);
  EXPECT_EQ(tr[0].track_id, 7);
  EXPECT_DOUBLE_EQ(tr[0].vz, 0.3);
  const std::string p = (dir_ / "points.csv").string();
  WritePoints(p, {{2, 0.08, 4, 5, 6, 3, 0.42}});
  EXPECT_EQ(ReadPoints(p)[0].n_views, 3);
  const std::string g = (dir_ / "gt.csv").string();
  WriteGroundTruth(g, {{0, 0, "uav1", 1, 2, 30}});
  EXPECT_EQ(ReadGroundTruth(g)[0].uav_id, "uav1");
  EXPECT_EQ(ReadWholeFile(g),
            "frame,t,uav_id,x,y,z\n0,0.000000,uav1,1.000000,2.000000,30.000000\n");
}

TEST_F(CsvIo, TracksCarryTheirClass) {
  const std::string t = (dir_ / "tracks.csv").string();
  TrackRow drone{1, 0.04, 7, 1, 2, 3, 0.1, 0.2, 0.3};
  drone.target_class = TargetClass::kDrone;
  drone.class_score = 0.8125;
  TrackRow bird{1, 0.04, 8, 4, 5, 6, 0, 0, 0};
  bird.target_class = TargetClass::kBird;
  bird.class_score = 0.25;
  WriteTracks(t, {drone, bird});
  EXPECT_EQ(ReadWholeFile(t),
            "frame,t,track_id,x,y,z,vx,vy,vz,class,class_score\n"
            "1,0.040000,7,1.000000,2.000000,3.000000,0.100000,0.200000,0.300000,drone,0.8125\n"
            "1,0.040000,8,4.000000,5.000000,6.000000,0.000000,0.000000,0.000000,bird,0.2500\n");
  const auto rows = ReadTracks(t);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].target_class, TargetClass::kDrone);
  EXPECT_DOUBLE_EQ(rows[0].class_score, 0.8125);
  EXPECT_EQ(rows[1].target_class, TargetClass::kBird);
  EXPECT_DOUBLE_EQ(rows[1].class_score, 0.25);
  EXPECT_DOUBLE_EQ(rows[1].z, 6.0);
}

TEST_F(CsvIo, OldTracksWithoutClassReadAsUnknown) {
  const std::string t =
      Write("old_tracks.csv", "frame,t,track_id,x,y,z,vx,vy,vz\n3,0.1,2,1,2,3,4,5,6\n");
  const auto rows = ReadTracks(t);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].track_id, 2);
  EXPECT_EQ(rows[0].target_class, TargetClass::kUnknown);
  EXPECT_EQ(rows[0].class_score, 1.0);
  const std::string head = "frame,t,track_id,x,y,z,vx,vy,vz";
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {head + ",class\n0,0,1,0,0,0,0,0,0,drone\n", "come together"},
           {head + ",class_score\n0,0,1,0,0,0,0,0,0,0.5\n", "come together"},
           {head + ",class,class_score\n0,0,1,0,0,0,0,0,0,plane,0.5\n", "'plane'"},
           {head + ",class,class_score\n0,0,1,0,0,0,0,0,0,bird,1.5\n", "outside [0, 1]"}}) {
    try {
      ReadTracks(Write("bad_tracks.csv", text));
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad_tracks.csv:2: "), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace skywatch
