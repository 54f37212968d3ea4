// `skywatch serve` as a process: first-start admin token file, 401 without a
// token, SIGTERM stops cleanly (exit 0), a restart reuses the stored token,
// bad flags exit 2.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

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
      std::vector<char*> argv;
      std::string binary = SKYWATCH_BINARY;
      argv.push_back(binary.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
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

TEST(Serve, FirstStartTokenAuthAndCleanStop) {
  const auto dir = FreshDir("serve");
  const std::string db = (dir / "sky.db").string();
  std::string token;
  {
    ServeProcess serve({"serve", "--db", db, "--listen", "127.0.0.1:0"});
    const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
    ASSERT_FALSE(listening.empty()) << serve.err;
    const auto port = static_cast<unsigned short>(std::stoi(listening[1]));
    const auto written = serve.WaitFor(std::regex("admin token, written to (\\S+)"));
    ASSERT_FALSE(written.empty()) << serve.err;
    EXPECT_EQ(written[1].str(), db + ".admin-token");
    std::ifstream(written[1].str()) >> token;
    ASSERT_EQ(token.size(), 64u);
    EXPECT_FALSE(serve.WaitFor(std::regex("demo site running")).empty()) << serve.err;

    HttpClient client(port);
    const auto health = client.Get("/api/v1/health");
    ASSERT_EQ(health.status, 200);
    EXPECT_EQ(client.Get("/api/v1/tracks").status, 401);
    // The demo site: simulated cameras, real association/localisation/tracking.
    // Its three UAVs become confirmed tracks within seconds.
    std::size_t confirmed = 0;
    for (int i = 0; i < 150 && confirmed < 2; ++i) {
      const auto tracks = client.Get("/api/v1/tracks", token);
      ASSERT_EQ(tracks.status, 200);
      confirmed = 0;
      for (const auto& t : tracks.Json()) confirmed += t["state"] == "confirmed";
      if (confirmed < 2) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_GE(confirmed, 2u) << serve.err;
    bool running = false;  // health is published once a second
    for (int i = 0; i < 50 && !running; ++i) {
      running = client.Get("/api/v1/health").Json()["engine"] == "running";
      if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_TRUE(running);
    const auto rig = client.Get("/api/v1/rig", token);
    EXPECT_EQ(rig.status, 200);
    EXPECT_GE(rig.Json()["cameras"].size(), 3u);
    EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
    EXPECT_NE(serve.err.find("SIGTERM, stopping"), std::string::npos) << serve.err;
  }
  {
    // Restart on the same database: no new token, the stored one still works.
    ServeProcess serve({"serve", "--db", db, "--listen", "127.0.0.1:0"});
    const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
    ASSERT_FALSE(listening.empty()) << serve.err;
    EXPECT_EQ(serve.err.find("created an admin token"), std::string::npos) << serve.err;
    HttpClient client(static_cast<unsigned short>(std::stoi(listening[1])));
    EXPECT_EQ(client.Get("/api/v1/tokens", token).status, 200);
    EXPECT_EQ(serve.Stop(SIGINT), 0) << serve.err;
  }
}

TEST(Serve, BadFlagsExitWithStatus2) {
  const auto dir = FreshDir("serve_bad");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"serve", "--db", (dir / "a.db").string(), "--listen", "nonsense"},
        std::vector<std::string>{"serve", "--db", (dir / "b.db").string(), "--config", "site.json"},
        std::vector<std::string>{"serve", "--db", (dir / "no" / "such" / "c.db").string(),
                                 "--listen", "127.0.0.1:0"}}) {
    ServeProcess serve(args);
    int status = 0;
    ::waitpid(serve.pid, &status, 0);
    serve.pid = -1;
    serve.WaitFor(std::regex("\n"), 1000);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << serve.err;
    EXPECT_EQ(std::count(serve.err.begin(), serve.err.end(), '\n'), 1) << serve.err;
  }
}

}  // namespace
}  // namespace skywatch::server::testing
