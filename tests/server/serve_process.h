#pragma once
// `skywatch serve` (or any sub-command) as a child process with its stderr
// captured, for the tests that run the executable.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/testing/run_command.h"

namespace skywatch::server::testing {

struct ServeProcess {
  pid_t pid = -1;
  int err_fd = -1;
  std::string err;

  explicit ServeProcess(const std::vector<std::string>& args) {
    int pipe_fds[2];
    if (::pipe(pipe_fds) != 0) throw std::runtime_error("pipe");
    pid = ::fork();
    if (pid == 0) {
      ::dup2(pipe_fds[1], 2);
      ::close(pipe_fds[0]);
      ::unsetenv("SKYWATCH_ADMIN_TOKEN");
      skywatch::testing::ExecSkywatch(args);
    }
    ::close(pipe_fds[1]);
    err_fd = pipe_fds[0];
  }

  // Reads stderr until `pattern` matches or the timeout passes.
  std::smatch WaitFor(const std::regex& pattern, int timeout_ms = 10000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    std::smatch match;
    while (!std::regex_search(err, match, pattern) && std::chrono::steady_clock::now() < end) {
      pollfd p{err_fd, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        char buffer[512];
        const auto n = ::read(err_fd, buffer, sizeof(buffer));
        if (n <= 0) break;
        err.append(buffer, static_cast<std::size_t>(n));
      }
    }
    std::regex_search(err, match, pattern);
    return match;
  }

  // Reads stderr until the child closes it (after it exited).
  void ReadToEnd() {
    char buffer[512];
    for (ssize_t n; (n = ::read(err_fd, buffer, sizeof(buffer))) > 0;) {
      err.append(buffer, static_cast<std::size_t>(n));
    }
  }

  int Stop(int signal) {
    ::kill(pid, signal);
    int status = 0;
    for (int i = 0; i < 200 && ::waitpid(pid, &status, WNOHANG) == 0; ++i) ::usleep(25000);
    if (::waitpid(pid, &status, WNOHANG) == 0 && !WIFEXITED(status)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    WaitFor(std::regex("stopped"), 500);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  ~ServeProcess() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (err_fd >= 0) ::close(err_fd);
  }
};

// Runs `skywatch args...` to completion; the exit status (-1: killed) and stderr.
inline std::pair<int, std::string> RunToExit(const std::vector<std::string>& args) {
  ServeProcess process(args);
  int status = 0;
  ::waitpid(process.pid, &status, 0);
  process.pid = -1;
  process.ReadToEnd();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, process.err};
}

}  // namespace skywatch::server::testing
