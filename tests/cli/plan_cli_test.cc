// skywatch plan (issue 26): the plan of the demo layout, its maps, and bad
// input as exit 2 naming the problem, no output left behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/io/rig_io.h"
#include "engine/sim/presets.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

using testing::RunSkywatch;

class PlanCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("plan_cli");
    rig_ = dir_ + "/rig.json";
    WriteRig(rig_, sim::PresetScenario("demo").rig);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_, rig_;
};

TEST_F(PlanCli, WritesThePlanAndAMapPerAltitude) {
  const std::string out = dir_ + "/plan.json";
  const auto r = RunSkywatch({"plan", "--rig", rig_, "--grid", "20", "--altitudes", "5,50",
                              "--extent", "300", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out);
  const auto plan = nlohmann::json::parse(in);
  EXPECT_EQ(plan["version"], 1);
  EXPECT_EQ(plan["grid"]["n"], 20);
  EXPECT_DOUBLE_EQ(plan["grid"]["step_m"].get<double>(), 15.0);
  ASSERT_EQ(plan["cameras"].size(), 4u);
  EXPECT_GT(plan["cameras"][0]["detection_range_m"]["on_axis"].get<double>(), 10);
  ASSERT_EQ(plan["altitudes"].size(), 2u);
  for (const auto& slice : plan["altitudes"]) {
    ASSERT_EQ(slice["views"].size(), 20u);
    int blind = 0;
    for (int j = 0; j < 20; ++j) {
      ASSERT_EQ(slice["views"][j].size(), 20u);
      for (int i = 0; i < 20; ++i) {
        const bool no_bound = slice["bound_rms_m"][j][i].is_null();
        EXPECT_EQ(no_bound, slice["bound_worst_axis_m"][j][i].is_null());
        if (slice["views"][j][i].get<int>() < 2) {
          EXPECT_TRUE(no_bound);
        }
        blind += no_bound;
      }
    }
    EXPECT_NEAR(slice["blind_fraction"].get<double>(), blind / 400.0, 1e-3);
    const std::string png = dir_ + "/" + slice["map_png"].get<std::string>();
    const cv::Mat map = cv::imread(png);
    ASSERT_FALSE(map.empty()) << png;
    EXPECT_GE(map.cols, 600);
  }
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/plan.alt5m.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/plan.alt50m.png"));
  const auto& s = plan["suggestion"];
  ASSERT_TRUE(s.is_object());
  EXPECT_LT(s["median_bound_rms_m_after"].get<double>(),
            s["median_bound_rms_m_before"].get<double>());
  EXPECT_NE(r.out.find("one more camera"), std::string::npos);
}

TEST_F(PlanCli, HelpListsTheFlags) {
  const auto r = RunSkywatch({"plan", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--rig", "--out", "--altitudes", "--pixel-sigma", "--extent", "--grid"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  EXPECT_NE(RunSkywatch({"--help"}).out.find("plan"), std::string::npos);
}

TEST_F(PlanCli, BadInputIsExit2NamingIt) {
  Rig unposed = sim::PresetScenario("demo").rig;
  unposed.cameras[1].world_from_cam.reset();
  const std::string unposed_rig = dir_ + "/unposed.json";
  WriteRig(unposed_rig, unposed);
  const std::string out = dir_ + "/plan.json";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--rig", unposed_rig}, "cam2"},
      {{"--rig", rig_, "--grid", "0"}, "--grid"},
      {{"--rig", rig_, "--grid", "-4"}, "--grid"},
      {{"--rig", rig_, "--altitudes", "5,x,20"}, "--altitudes"},
      {{"--rig", rig_, "--altitudes", ""}, "--altitudes"},
      {{"--rig", rig_, "--altitudes", "5,"}, "--altitudes"},
      {{"--rig", rig_, "--extent", "-1"}, "--extent"},
      {{"--rig", rig_, "--pixel-sigma", "0"}, "--pixel-sigma"},
      {{"--rig", rig_, "--area", "0,0,-5,10"}, "--area"},
      {{"--rig", dir_ + "/missing.json"}, "missing.json"}};
  for (const auto& [args, named] : cases) {
    std::vector<std::string> argv = {"plan", "--out", out};
    argv.insert(argv.end(), args.begin(), args.end());
    if (std::find(args.begin(), args.end(), "--grid") == args.end()) {
      argv.push_back("--grid");
      argv.push_back("8");
    }
    const auto r = RunSkywatch(argv);
    EXPECT_EQ(r.exit_code, 2) << named << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << named;
  }
}

}  // namespace
}  // namespace skywatch
