// `skywatch serve` on a full disk (issue 20 "faults"): the database and the
// evidence media live on an 8 MiB tmpfs that a filler file then fills. The
// engine goes on at its rate, the API answers, /health says what is lost,
// and once space is freed the track points are stored again; the database
// file is intact afterwards. Needs a tmpfs mount (root): skipped otherwise.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/statvfs.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "tests/server/serve_process.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

// A small tmpfs, unmounted when the test ends.
struct TinyDisk {
  std::filesystem::path dir;
  bool mounted = false;
  explicit TinyDisk(const std::filesystem::path& where) : dir(where) {
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=8m") == 0;
  }
  ~TinyDisk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
  std::int64_t FreeBytes() const {
    struct statvfs s {};
    if (::statvfs(dir.c_str(), &s) != 0) return -1;
    return static_cast<std::int64_t>(s.f_bavail) * static_cast<std::int64_t>(s.f_frsize);
  }
};

// Writes zeros to `file` until the disk is full (ENOSPC).
void FillUp(const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  const std::string block(4096, '\0');
  while (out.write(block.data(), block.size())) out.flush();
}

TEST(ServeFaults, FullDiskKeepsTheEngineRunningWarnsAndRecoversWhenFreed) {
  const auto dir = FreshDir("disk_full");
  const auto mount_point = dir / "disk";
  std::filesystem::create_directories(mount_point);
  TinyDisk disk(mount_point);
  if (!disk.mounted)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): disk-full test skipped";
  const std::string db = (mount_point / "sky.db").string();
  const std::string token_file = (dir / "admin-token").string();  // not on the small disk
  ServeProcess serve({"serve", "--db", db, "--listen", "127.0.0.1:0", "--token-file", token_file,
                      "--demo-cameras", "simulated"});
  const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
  ASSERT_FALSE(listening.empty()) << serve.err;
  ASSERT_FALSE(serve.WaitFor(std::regex("admin token, written to")).empty()) << serve.err;
  std::string token;
  std::ifstream(token_file) >> token;
  HttpClient client(static_cast<unsigned short>(std::stoi(listening[1])));
  const auto health = [&] { return client.Get("/api/v1/health").Json(); };
  ASSERT_TRUE(WaitFor([&] { return health()["store"]["written_points"].get<int>() > 20; },
                      std::chrono::seconds(15)))
      << serve.err;

  // Full: points can no longer be stored; the engine and the API go on.
  FillUp(mount_point / "filler");
  EXPECT_LT(disk.FreeBytes(), 8192);
  ASSERT_TRUE(WaitFor([&] { return health()["store"]["dropped_points"].get<int>() > 50; },
                      std::chrono::seconds(20)))
      << health().dump();
  const auto full = health();
  EXPECT_EQ(full["status"], "warning") << full.dump();
  bool disk_warning = false, store_warning = false;
  for (const auto& w : full["warnings"]) {
    disk_warning |= w.get<std::string>().rfind("disk:", 0) == 0;
    store_warning |= w.get<std::string>().rfind("store:", 0) == 0;
  }
  EXPECT_TRUE(disk_warning) << full.dump();
  EXPECT_TRUE(store_warning) << full.dump();
  EXPECT_EQ(full["engine"], "running");
  EXPECT_GT(full["fps"].get<double>(), 10.0) << "the demo runs at 15 frame sets/s";
  EXPECT_EQ(client.Get("/api/v1/tracks", token).status, 200);
  const int written_while_full = full["store"]["written_points"].get<int>();

  // Freed: storing resumes by itself.
  std::filesystem::remove(mount_point / "filler");
  ASSERT_TRUE(WaitFor(
      [&] { return health()["store"]["written_points"].get<int>() > written_while_full + 50; },
      std::chrono::seconds(20)))
      << health().dump();
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;

  // The database survived the failed writes.
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &handle), SQLITE_OK);
  sqlite3_stmt* check = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(handle, "PRAGMA integrity_check", -1, &check, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(check), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(check, 0)), "ok");
  sqlite3_finalize(check);
  sqlite3_close(handle);
}

}  // namespace
}  // namespace skywatch::server::testing
