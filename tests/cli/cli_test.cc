// The command line's contract: sub-commands listed, --help everywhere, bad
// input -> exit 2 and exactly one line on stderr, never a crash.
#include <gtest/gtest.h>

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
  for (const char* c : {"serve", "simulate", "track", "detect", "calibrate", "recover", "bench"}) {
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
                                     {"bench"}}) {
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

}  // namespace
}  // namespace skywatch
