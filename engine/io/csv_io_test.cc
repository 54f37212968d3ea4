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

}  // namespace
}  // namespace skywatch
