// End to end on rendered video: `skywatch simulate` of the calibration-flight
// preset (shortened: 2 frame sets per second for 30 s, so the lamp still
// sweeps three lanes of the lawn-mower pattern, a 24 x 60 m patch of sky) -> `calibrate spots` on
// the four NIR videos -> `calibrate extrinsics` with the rig's intrinsics only and two measured
// baselines -> the simulator's true rig.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/camera/rigid.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using testing::RunSkywatch;

constexpr double kFrameRate = 2.0;
constexpr double kDuration = 30.0;

class CalibrationFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("calib_flight"));
    const auto preset = RunSkywatch({"simulate", "--print-preset", "calibration-flight"});
    ASSERT_EQ(preset.exit_code, 0) << preset.err;
    scenario_ = new nlohmann::json(nlohmann::json::parse(preset.out));
    (*scenario_)["frame_rate"] = kFrameRate;
    (*scenario_)["duration_s"] = kDuration;
    std::ofstream(*dir_ + "/scenario.json") << scenario_->dump(1);
    const auto sim =
        RunSkywatch({"simulate", "--scenario", *dir_ + "/scenario.json", "--out", *dir_ + "/sim"});
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    std::vector<std::string> args = {"calibrate", "spots", "--out", *dir_ + "/spots.csv"};
    for (const char* id : {"cam1", "cam2", "cam3", "cam4"}) {
      args.push_back("--video");
      args.push_back(std::string(id) + "=" + *dir_ + "/sim/" + id + ".avi");
    }
    spots_run_ = new testing::CommandResult(RunSkywatch(args));
    // The videos are large (noise does not compress): drop them at once.
    for (const char* id : {"cam1", "cam2", "cam3", "cam4"})
      fs::remove(*dir_ + "/sim/" + id + ".avi");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scenario_;
    delete spots_run_;
  }

  // gt_2d.csv: (frame, camera) -> true pixel of the lamp, visible rows only.
  static std::map<std::pair<FrameIndex, std::string>, Eigen::Vector2d> LampTruth() {
    std::ifstream in(*dir_ + "/sim/gt_2d.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "frame,t,uav_id,camera,x,y,visible");
    std::map<std::pair<FrameIndex, std::string>, Eigen::Vector2d> out;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::vector<std::string> f;
      for (std::string s; std::getline(ss, s, ',');) f.push_back(s);
      if (f.size() == 7 && f[6] == "1")
        out[{std::stoll(f[0]), f[3]}] = Eigen::Vector2d(std::stod(f[4]), std::stod(f[5]));
    }
    return out;
  }

  static std::string* dir_;
  static nlohmann::json* scenario_;
  static testing::CommandResult* spots_run_;
};
std::string* CalibrationFlight::dir_ = nullptr;
nlohmann::json* CalibrationFlight::scenario_ = nullptr;
testing::CommandResult* CalibrationFlight::spots_run_ = nullptr;

// Spot centres against the simulator's projection of the lamp. Bound: the
// lamp peaks near saturation (~250 grey levels above a dark sky) with 1.5
// grey levels of noise, a cone 3-6 px in radius: the Cramer-Rao bound of
// its centre is ~0.005 px, measured errors are ~0.01 px (median) and
// 0.03 px (max, 1600 spots of the full preset). Every spot within 0.05 px
// and an RMS below 0.025 px leaves room for motion blur at the turns while
// staying an order of magnitude below the 0.3 px the extrinsic acceptance
// assumes. Interfering lights (a street light and a blinking beacon, in the
// field of view of some cameras) must never be returned as the lamp.
TEST_F(CalibrationFlight, SpotsMatchTheLampsTrueProjectionAndRejectLights) {
  ASSERT_EQ(spots_run_->exit_code, 0) << spots_run_->err;
  const auto truth = LampTruth();
  const Rig rig = ReadRig(*dir_ + "/sim/rig.json");
  const auto spots = ReadObservations(*dir_ + "/spots.csv", &rig);
  const int frames = static_cast<int>(kFrameRate * kDuration);
  // The lights' true pixels, and the premise that some camera sees them.
  std::vector<std::pair<std::string, Eigen::Vector2d>> light_px;
  for (const auto& l : (*scenario_)["lights"]) {
    const Eigen::Vector3d X(l["position"][0], l["position"][1], l["position"][2]);
    for (const RigCamera& rc : rig.cameras) {
      const Eigen::Vector3d ray = rc.world_from_cam->Inverse() * X;
      if (Camera::FieldAngle(ray.normalized()) > rc.camera.MaxFieldAngle()) continue;
      const auto px = rc.camera.ImgFromCam(ray);
      if (px && rc.camera.InImage(*px)) light_px.emplace_back(rc.id, *px);
    }
  }
  EXPECT_GE(light_px.size(), 2u) << "the interfering lights should be in view";
  std::map<std::string, int> per_cam;
  double sq = 0, worst = 0;
  for (const Observation2d& s : spots) {
    const auto it = truth.find({s.frame, s.camera});
    ASSERT_NE(it, truth.end()) << "spot in frame " << s.frame << " " << s.camera
                               << " where the lamp is not visible";
    const double e = (Eigen::Vector2d(s.x, s.y) - it->second).norm();
    EXPECT_LT(e, 0.05) << "frame " << s.frame << " " << s.camera;
    sq += e * e;
    worst = std::max(worst, e);
    ++per_cam[s.camera];
    for (const auto& [cam, px] : light_px) {
      if (cam == s.camera) {
        EXPECT_GT((Eigen::Vector2d(s.x, s.y) - px).norm(), 3.0);
      }
    }
  }
  ASSERT_FALSE(spots.empty());
  const double rms = std::sqrt(sq / spots.size());
  EXPECT_LT(rms, 0.025);
  // The lamp is found whenever it is visible.
  for (const char* id : {"cam1", "cam2", "cam3", "cam4"}) {
    int visible = 0;
    for (const auto& [key, px] : truth) visible += key.second == id;
    EXPECT_GE(per_cam[id], visible - 1) << id;
    EXPECT_GT(visible, frames / 2) << id;
  }
  std::printf("rendered flight: %zu spots, RMS error %.4f px, max %.4f px\n", spots.size(), rms,
              worst);
}

TEST_F(CalibrationFlight, ExtrinsicsRecoverTheTrueRig) {
  ASSERT_EQ(spots_run_->exit_code, 0) << spots_run_->err;
  const Rig truth = ReadRig(*dir_ + "/sim/rig.json");
  Rig intrinsics = truth;
  for (RigCamera& rc : intrinsics.cameras) rc.world_from_cam.reset();
  intrinsics.world_from_reference.reset();
  WriteRig(*dir_ + "/rig_intrinsics.json", intrinsics);
  // The preset's mounts are 12 m apart; measured with 1 cm errors.
  const auto r =
      RunSkywatch({"calibrate", "extrinsics", "--rig", *dir_ + "/rig_intrinsics.json",
                   "--observations", *dir_ + "/spots.csv", "--baseline", "cam1:cam2=12.01",
                   "--baseline", "cam1:cam3=11.99", "--out", *dir_ + "/rig.json", "--progress"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // --progress: one stderr line per step, ending with the whole run done.
  EXPECT_NE(r.err.find("progress pairwise"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("progress bundle_adjustment"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("progress done 100 %\n"), std::string::npos) << r.err;
  const Rig rig = ReadRig(*dir_ + "/rig.json");
  ASSERT_EQ(rig.cameras.size(), 4u);
  const Rigid3d ref_from_world = truth.cameras[0].world_from_cam->Inverse();
  double worst_rot = 0, worst_rel = 0;
  for (std::size_t c = 0; c < 4; ++c) {
    ASSERT_TRUE(rig.cameras[c].world_from_cam) << c;
    const Rigid3d expected = ref_from_world * *truth.cameras[c].world_from_cam;
    const Rigid3d& got = *rig.cameras[c].world_from_cam;
    const double rot = RotationAngle(got.rotation, expected.rotation) * 180 / M_PI;
    const double pos = (got.translation - expected.translation).norm();
    EXPECT_LT(rot, 0.05) << rig.cameras[c].id;
    EXPECT_LT(pos, 0.005 * 12.0) << rig.cameras[c].id;
    worst_rot = std::max(worst_rot, rot);
    worst_rel = std::max(worst_rel, pos / 12.0);
  }
  const auto report = nlohmann::json::parse(r.out);
  for (const auto& c : report["cameras"]) {
    EXPECT_TRUE(c["calibrated"].get<bool>());
    EXPECT_LT(c["reprojection_rms_px"].get<double>(), 0.1);
    EXPECT_GT(c["coverage"].get<double>(), 0.05);
  }
  std::printf("rendered flight: max rotation error %.4f deg, max centre error %.3f %% of 12 m\n",
              worst_rot, 100 * worst_rel);
}

}  // namespace
}  // namespace skywatch
