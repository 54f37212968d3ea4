// `skywatch calibrate ...` end to end on synthetic data: files in, files out,
// results checked against the ground truth the data was made from.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/calibration/synthetic_flight.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using testing::RunSkywatch;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

std::string BaselineArg(const MeasuredBaseline& b) {
  std::ostringstream os;
  os.precision(10);
  os << b.a << ":" << b.b << "=" << b.distance_m;
  return os.str();
}

class CalibrateExtrinsicsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("calib_extr");
    SyntheticFlightOptions so;
    so.num_cameras = 3;
    so.seed = 77;
    flight_ = MakeSyntheticFlight(so);
    WriteRig(dir_ + "/rig_intrinsics.json", flight_.intrinsics);
    WriteObservations(dir_ + "/spots.csv", flight_.spots);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
  SyntheticFlight flight_;
};

TEST_F(CalibrateExtrinsicsCli, WritesRigAndReportMatchingTheTruth) {
  std::vector<std::string> args = {
      "calibrate",      "extrinsics",         "--rig", dir_ + "/rig_intrinsics.json",
      "--observations", dir_ + "/spots.csv",  "--out", dir_ + "/rig.json",
      "--report",       dir_ + "/report.json"};
  for (const auto& b : flight_.baselines) {
    args.push_back("--baseline");
    args.push_back(BaselineArg(b));
  }
  const auto r = RunSkywatch(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Rig rig = ReadRig(dir_ + "/rig.json");
  ASSERT_EQ(rig.cameras.size(), 3u);
  // Reference camera: identity.
  ASSERT_TRUE(rig.cameras[0].world_from_cam);
  EXPECT_LT(rig.cameras[0].world_from_cam->translation.norm(), 1e-12);
  for (int c = 1; c < 3; ++c) {
    ASSERT_TRUE(rig.cameras[c].world_from_cam) << c;
    const Rigid3d& truth = *flight_.truth_in_reference.cameras[c].world_from_cam;
    EXPECT_LT(RotationAngle(rig.cameras[c].world_from_cam->rotation, truth.rotation) * 180 / M_PI,
              0.02);
    EXPECT_LT((rig.cameras[c].world_from_cam->translation - truth.translation).norm(),
              0.003 * truth.translation.norm());
  }
  // The printed report and the report file are the same JSON.
  const auto printed = nlohmann::json::parse(r.out);
  std::ifstream in(dir_ + "/report.json");
  const auto written = nlohmann::json::parse(in);
  EXPECT_EQ(printed, written);
  ASSERT_EQ(printed["cameras"].size(), 3u);
  for (const auto& c : printed["cameras"]) {
    EXPECT_TRUE(c["calibrated"].get<bool>());
    EXPECT_LT(c["reprojection_rms_px"].get<double>(), 0.6);
    EXPECT_GT(c["inliers"].get<int>(), 0);
    EXPECT_GT(c["outliers"].get<int>(), 0);  // the injected outliers are found
    EXPECT_GT(c["coverage"].get<double>(), 0.0);
  }
  ASSERT_EQ(printed["baselines"].size(), 2u);
  for (const auto& b : printed["baselines"]) EXPECT_LT(std::abs(b["error_m"].get<double>()), 0.03);
}

TEST_F(CalibrateExtrinsicsCli, BadInputIsExit2WithOneLine) {
  const std::string rig = dir_ + "/rig_intrinsics.json";
  const std::string spots = dir_ + "/spots.csv";
  const std::string out = dir_ + "/rig.json";
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--baseline", "cam1:cam9=3"},
        {"--baseline", "cam1cam2=3"},
        {"--baseline", "cam1:cam2=-3"},
        {"--baseline", "cam1:cam2=abc"}}) {
    std::vector<std::string> args = {"calibrate",      "extrinsics", "--rig", rig,
                                     "--observations", spots,        "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 2) << extra[1];
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  const auto r = RunSkywatch({"calibrate", "extrinsics", "--rig", dir_ + "/missing.json",
                              "--observations", spots, "--out", out, "--baseline", "cam1:cam2=3"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

}  // namespace
}  // namespace skywatch
