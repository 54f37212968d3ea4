// `skywatch bench`: the JSON it prints has the documented shape and values
// that agree with what was asked (not the speed: that is measured by hand,
// docs/pipeline.md).
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

TEST(BenchCli, PrintsOneJsonObjectWithStagesRatesAndLatency) {
  const auto r = testing::RunSkywatch({"bench", "--cameras", "3", "--size", "256", "--frames", "24",
                                       "--rendered", "8", "--rate", "60"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cameras"], 3);
  EXPECT_EQ(j["size"], 256);
  EXPECT_EQ(j["rendered_sets"], 8);
  // Throughput run: every set processed, complete, nothing dropped.
  const auto& t = j["throughput"];
  EXPECT_EQ(t["frame_sets"], 24);
  EXPECT_EQ(t["complete_sets"], 24);
  EXPECT_EQ(t["dropped_sets"], 0);
  EXPECT_GT(j["frame_sets_per_s"].get<double>(), 0.0);
  std::set<std::string> stages;
  for (const auto& s : j["stages"]) {
    stages.insert(s["stage"].get<std::string>());
    EXPECT_GE(s["p99_ms"].get<double>(), 0.0) << s;
    EXPECT_GE(s["mean_ms"].get<double>(), 0.0) << s;
    EXPECT_LT(s["mean_ms"].get<double>(), 10000.0) << s;
  }
  for (const char* name :
       {"capture[cam1]", "detect[cam1]", "detect[cam3]", "fusion", "localize", "track", "sink"})
    EXPECT_TRUE(stages.count(name)) << name << " missing in " << j["stages"];
  for (const auto& s : j["stages"]) {
    if (s["stage"].get<std::string>().rfind("detect[", 0) == 0) {
      EXPECT_EQ(s["items"], 24) << s;
      // CPU time of the detection thread per frame: real work, at most its wall time.
      EXPECT_GT(s["cpu_mean_ms"].get<double>(), 0.0) << s;
      EXPECT_LE(s["cpu_mean_ms"].get<double>(), s["mean_ms"].get<double>() * 1.05 + 0.1) << s;
    }
  }
  // Real-time run: paced, so it cannot be faster than the rate; every set
  // is delivered or counted as dropped.
  const auto& rt = j["realtime"];
  EXPECT_EQ(rt["rate_hz"], 60.0);
  EXPECT_LE(rt["frame_sets_per_s"].get<double>(), 60.0 * 1.1);
  EXPECT_EQ(rt["frame_sets"].get<int>() + rt["dropped_sets"].get<int>(), 24);
  EXPECT_GT(j["latency_p99_ms"].get<double>(), 0.0);
  EXPECT_GE(rt["latency_ms"]["p99_ms"].get<double>(), rt["latency_ms"]["mean_ms"].get<double>());
  EXPECT_GE(j["drops"].get<int>(), 0);
  // Memory: the rendered input is 3 cameras x 8 sets of 256 x 256 mono
  // frames; while the pipeline runs, each camera holds at least its ViBe
  // model's 20 samples a pixel.
  EXPECT_DOUBLE_EQ(j["memory"]["rendered_input_mb"].get<double>(), 3 * 8 * 256 * 256 / 1048576.0);
  EXPECT_GE(j["memory"]["peak_resident_mb"].get<double>(),
            t["memory"]["resident_max_mb"].get<double>() - 1e-9);
  EXPECT_GT(t["memory"]["per_camera_mb"].get<double>(), 20 * 256 * 256 / 1048576.0);
}

TEST(BenchCli, TakesWidthByHeight) {
  const auto r = testing::RunSkywatch({"bench", "--cameras", "1", "--size", "320x256", "--frames",
                                       "4", "--rendered", "2", "--rate", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["size"], "320x256");
  EXPECT_EQ(j["width"], 320);
  EXPECT_EQ(j["height"], 256);
  EXPECT_EQ(j["throughput"]["frame_sets"], 4);
  EXPECT_DOUBLE_EQ(j["memory"]["rendered_input_mb"].get<double>(), 2 * 320 * 256 / 1048576.0);
  // The bench's rig is the simulator's: its grey renders are mono-visible.
  EXPECT_EQ(j["modality"]["cam1"], "mono-visible");
}

// --modality over the rig's: what each camera ran with is in the JSON.
TEST(BenchCli, ModalityOptionOverridesTheRigs) {
  const auto r = testing::RunSkywatch({"bench", "--cameras", "2", "--size", "128", "--frames", "2",
                                       "--rendered", "1", "--rate", "0", "--modality", "thermal",
                                       "--modality", "cam2=visible"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["modality"]["cam1"], "thermal");
  EXPECT_EQ(j["modality"]["cam2"], "visible");
  const auto bad = testing::RunSkywatch({"bench", "--modality", "cam9=thermal"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--modality cam9=thermal: no camera 'cam9'"), std::string::npos)
      << bad.err;
}

// Every bench thread runs at the requested nice value (default 10), read
// back from /proc for all its threads while each run delivers its first set;
// in the realtime run the cameras' background starts, when still running,
// 10 steps below it (kBackgroundStartNiceIncrement, camera_detect_stage.h).
TEST(BenchCli, ThreadsRunAtTheRequestedPriority) {
  for (auto [args, nice] :
       std::vector<std::pair<std::vector<std::string>, int>>{{{}, 10}, {{"--nice", "17"}, 17}}) {
    std::vector<std::string> command = {"bench", "--cameras",  "2", "--size", "128", "--frames",
                                        "6",     "--rendered", "2", "--rate", "50"};
    command.insert(command.end(), args.begin(), args.end());
    const auto r = testing::RunSkywatch(command);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    // The bench never raises its priority: a test run niced higher keeps it.
    errno = 0;
    const int own = getpriority(PRIO_PROCESS, 0);
    ASSERT_EQ(errno, 0);
    nice = std::max(nice, own);
    EXPECT_EQ(j["nice"], nice);
    for (const char* run : {"throughput", "realtime"}) {
      const auto& t = j[run]["threads"];
      // main and the pipeline's threads (3-4 offline, ~11 live here)
      EXPECT_GE(t["count"].get<int>(), 3) << run;
      EXPECT_EQ(t["nice_min"], nice) << run;
      if (std::string(run) == "realtime" && t["nice_max"] != nice) {
        EXPECT_EQ(t["nice_max"], std::min(19, nice + 10)) << run;
      } else {
        EXPECT_EQ(t["nice_max"], nice) << run;
      }
    }
  }
}

TEST(BenchCli, BadValuesExitTwo) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"bench", "--cameras", "0"},
                                                                {"bench", "--size", "8"},
                                                                {"bench", "--frames", "0"},
                                                                {"bench", "--size", "640x"},
                                                                {"bench", "--size", "64x64x2"},
                                                                {"bench", "--nice", "20"},
                                                                {"bench", "--nice", "-1"}}) {
    const auto r = testing::RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 2) << args[1];
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace skywatch
