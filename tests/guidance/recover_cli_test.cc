// Issue 11 acceptance through the command line: 100 closed-loop landings per seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

TEST(RecoverCli, HundredTrialsLandOnThePadForEverySeed) {
  // The acceptance must hold for any seed, not one lucky draw: seeds 1-5
  // (about 1 s each).
  const std::string dir = testing::MakeTempDir("skywatch_recover");
  for (int seed = 1; seed <= 5; ++seed) {
    const std::string out = dir + "/report" + std::to_string(seed) + ".json";
    const auto r = testing::RunSkywatch(
        {"recover", "--sim", "--trials", "100", "--seed", std::to_string(seed), "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto report = nlohmann::json::parse(std::ifstream(out));
    EXPECT_EQ(report["trials"], 100);
    EXPECT_GE(report["landed"].get<int>(), 99) << "seed " << seed;
    EXPECT_LE(report["median_landing_error_m"].get<double>(), 0.10) << "seed " << seed;
    EXPECT_LE(report["p95_landing_error_m"].get<double>(), 0.25) << "seed " << seed;
    EXPECT_LE(report["max_speed_mps"].get<double>(), report["speed_limit_mps"].get<double>());
    EXPECT_EQ(report["descents_without_track"], 0);
    EXPECT_EQ(report["landing_error_m"].size(), 100u);
  }
  std::filesystem::remove_all(dir);
}

TEST(RecoverCli, BadInputIsExit2) {
  EXPECT_EQ(testing::RunSkywatch({"recover", "--trials", "3", "--out", "/tmp/x.json"}).exit_code,
            2);  // no --sim
  EXPECT_EQ(
      testing::RunSkywatch({"recover", "--sim", "--trials", "0", "--out", "/tmp/x.json"}).exit_code,
      2);
  const auto r = testing::RunSkywatch(
      {"recover", "--sim", "--mavlink", "tcp:1.2.3.4", "--out", "/tmp/x.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("udp:HOST:PORT"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace skywatch
