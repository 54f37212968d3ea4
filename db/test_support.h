// Helpers shared by db/'s tests: a fresh directory per test and process, and
// the kill -9 harness (this test binary re-executed as a writer child).
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

namespace skywatch::db::testing {

// An empty directory <test tmp>/<prefix>_<name>_<pid>.
inline std::filesystem::path FreshDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(SKYWATCH_TEST_TMP) /
                                    (prefix + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Re-executes this test binary with only `child_test` selected and
// `env`=`value` set, waits for the child to print "started" (it does once its
// store is open), lets it run `run_ms`, SIGKILLs it and reaps it. Returns the
// seconds from "started" to the kill, or nullopt (with a test failure) when
// the child did not start or did not die of the signal.
inline std::optional<double> KillChildMidStream(const char* env, const std::string& value,
                                                const std::string& child_test, int run_ms) {
  int out[2];
  if (::pipe(out) != 0) {
    ADD_FAILURE() << "pipe failed";
    return std::nullopt;
  }
  const pid_t child = ::fork();
  if (child < 0) {
    ADD_FAILURE() << "fork failed";
    return std::nullopt;
  }
  if (child == 0) {
    ::dup2(out[1], 1);
    ::setenv(env, value.c_str(), 1);
    const std::string filter = "--gtest_filter=" + child_test;
    ::execl("/proc/self/exe", "db_test", filter.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string seen;
  char c;
  while (seen.find("started") == std::string::npos && ::read(out[0], &c, 1) == 1) seen += c;
  const auto started = std::chrono::steady_clock::now();
  const bool did_start = seen.find("started") != std::string::npos;
  if (did_start) std::this_thread::sleep_for(std::chrono::milliseconds(run_ms));
  const double ran =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(out[0]);
  if (!did_start) {
    ADD_FAILURE() << child_test << " did not start";
    return std::nullopt;
  }
  if (!WIFSIGNALED(status)) {
    ADD_FAILURE() << child_test << " ended before the kill";
    return std::nullopt;
  }
  return ran;
}

}  // namespace skywatch::db::testing
