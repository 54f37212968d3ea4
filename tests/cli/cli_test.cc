// The command line's contract: sub-commands listed, --help everywhere, bad
// input -> exit 2 and exactly one line on stderr, never a crash.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

using testing::RunSkywatch;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(Cli, HelpListsEverySubcommand) {
  const auto r = RunSkywatch({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c :
       {"serve", "simulate", "track", "detect", "calibrate", "recover", "bench", "export"}) {
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
  }
}

TEST(Cli, EverySubcommandHasHelp) {
  for (std::vector<std::string> c : {std::vector<std::string>{"serve"},
                                     {"simulate"},
                                     {"track"},
                                     {"detect"},
                                     {"calibrate"},
                                     {"calibrate", "intrinsics"},
                                     {"calibrate", "spots"},
                                     {"calibrate", "extrinsics"},
                                     {"recover"},
                                     {"bench"},
                                     {"export"}}) {
    c.push_back("--help");
    const auto r = RunSkywatch(c);
    EXPECT_EQ(r.exit_code, 0) << c[0];
    EXPECT_NE(r.out.find("--"), std::string::npos) << c[0];
  }
}

TEST(Cli, UnknownCommandOrFlagIsExit2WithOneLine) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"fly"},
                                               {"track", "--bogus"},
                                               {},
                                               {"track", "--rig"},
                                               {"bench", "--cameras", "x"}}) {
    const auto r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 2) << (args.empty() ? "" : args[0]);
    EXPECT_EQ(Lines(r.err), 1) << r.err;
  }
}

TEST(Cli, IdPairsAreValidated) {
  const auto r = RunSkywatch({"detect", "--video", "novalue", "--out", "/tmp/x.csv"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

// Invalid UTF-8 in a rig, scenario or site config file is exit 2 and one line
// naming the file and the byte (issue 20), never an uncaught exception.
TEST(Cli, InvalidUtf8InAnInputFileIsExit2NamingIt) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("cli_utf8_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream((dir / name).string(), std::ios::binary) << text;
    return (dir / name).string();
  };
  const std::string bad = "{\"version\": 1, \"cameras\": [{\"id\": \"cam\xff\"}]}";
  const std::string rig = write("rig.json", bad);
  const std::string obs = write("obs.csv", "frame,t,camera,x,y,w,h,score\n");
  const std::string scenario = write("scenario.json", bad);
  const std::string site = write("site.json", "{\"rig\": \"r\xc0\xafig.json\"}");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"track", "--rig", rig, "--observations", obs, "--out",
                                 (dir / "t.csv").string()},
        {"simulate", "--scenario", scenario, "--out", (dir / "sim").string()},
        {"serve", "--config", site, "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0"}}) {
    const auto r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("not valid UTF-8"), std::string::npos) << args[0] << ": " << r.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skywatch
