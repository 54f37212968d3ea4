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

#include "tests/server/serve_process.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

TEST(Serve, FirstStartTokenAuthAndCleanStop) {
  const auto dir = FreshDir("serve");
  const std::string db = (dir / "sky.db").string();
  std::string token;
  {
    ServeProcess serve(
        {"serve", "--db", db, "--listen", "127.0.0.1:0", "--demo-cameras", "simulated"});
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
    // The demo site (simulated cameras: real association, localisation, tracking).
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
    ServeProcess serve(
        {"serve", "--db", db, "--listen", "127.0.0.1:0", "--demo-cameras", "simulated"});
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
