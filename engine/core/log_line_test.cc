#include "engine/core/log_line.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace skywatch {
namespace {

// Restores std::cerr's buffer however the test ends.
class CerrCapture {
 public:
  CerrCapture() : old_(std::cerr.rdbuf(captured_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(old_); }
  std::string Text() const { return captured_.str(); }

 private:
  std::ostringstream captured_;
  std::streambuf* old_;
};

TEST(LogLine, ComposesThePartsAsOneLine) {
  const CerrCapture capture;
  LogLine("skywatch serve: camera ", "cam2", " lost after ", 3, " frames, ", 0.5, " s");
  EXPECT_EQ(capture.Text(), "skywatch serve: camera cam2 lost after 3 frames, 0.5 s\n");
}

TEST(LogLine, LinesFromManyThreadsAreNeverSplit) {
  constexpr int kThreads = 6;
  constexpr int kLines = 5000;
  const CerrCapture capture;
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([t, &ready] {
      // All threads start writing together, so their lines do overlap.
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      for (int i = 0; i < kLines; ++i) LogLine("thread ", t, " line ", i, " end");
    });
  }
  for (auto& thread : threads) thread.join();
  std::istringstream lines(capture.Text());
  std::vector<int> next(kThreads, 0);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    int t = -1;
    int i = -1;
    char end[8] = {};
    ASSERT_EQ(std::sscanf(line.c_str(), "thread %d line %d %3s", &t, &i, end), 3) << line;
    ASSERT_EQ(std::string(end), "end") << line;
    ASSERT_GE(t, 0);
    ASSERT_LT(t, kThreads);
    EXPECT_EQ(i, next[static_cast<std::size_t>(t)]++) << "a thread's lines out of order";
    EXPECT_EQ(line, "thread " + std::to_string(t) + " line " + std::to_string(i) + " end");
    ++count;
  }
  EXPECT_EQ(count, kThreads * kLines);
}

}  // namespace
}  // namespace skywatch
