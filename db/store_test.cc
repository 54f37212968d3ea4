#include "db/store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "db/test_support.h"
#include "engine/core/error.h"

namespace skywatch::db {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) { return testing::FreshDir("db", name); }

std::unique_ptr<Store> Memory() { return OpenSqliteStore({}); }

TrackPointRecord Point(TrackId id, double t) {
  TrackPointRecord p;
  p.track_id = id;
  p.t = t;
  p.position = {t, 2 * t, 100.0 + id};
  p.velocity = {1, 2, 0};
  for (int i = 0; i < 9; ++i) p.covariance[i] = i % 4 == 0 ? 0.25 * (id + 1) : 0.01 * i;
  p.state = "confirmed";
  // Classes vary with the id and time: drone, bird, aircraft, unknown.
  p.target_class = static_cast<TargetClass>((id + static_cast<int>(t * 10)) % kNumTargetClasses);
  p.class_score = 0.5 + 0.001 * static_cast<int>(t * 10) / 10.0;
  return p;
}

TEST(Store, FreshDatabaseIsMigratedToLatest) {
  auto store = Memory();
  EXPECT_EQ(store->SchemaVersion(), LatestSchemaVersion());
  EXPECT_GE(LatestSchemaVersion(), 1);
}

TEST(Store, ReopenKeepsDataAndDoesNotRemigrate) {
  const fs::path file = FreshDir("reopen") / "sky.db";
  {
    auto store = OpenSqliteStore({file.string()});
    store->AddRigVersion(R"({"version":1,"cameras":[]})", "alice", 1000.0);
    store->AppendTrackPoints({Point(7, 1.0), Point(7, 1.1)});
  }  // the destructor drains the queue
  EXPECT_TRUE(fs::exists(file.string() + "-wal") || fs::file_size(file) > 0);
  auto store = OpenSqliteStore({file.string()});
  EXPECT_EQ(store->SchemaVersion(), LatestSchemaVersion());
  ASSERT_TRUE(store->ActiveRig());
  EXPECT_EQ(store->ActiveRig()->changed_by, "alice");
  EXPECT_EQ(store->TrackPoints(0, 10, std::nullopt, 100).size(), 2u);
}

TEST(Store, UsesWriteAheadLog) {
  const fs::path file = FreshDir("wal") / "sky.db";
  auto store = OpenSqliteStore({file.string()});
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 0)), "wal");
  sqlite3_finalize(q);
  sqlite3_close(db);
}

TEST(Store, RefusesANewerSchema) {
  const fs::path file = FreshDir("newer") / "sky.db";
  { auto store = OpenSqliteStore({file.string()}); }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "INSERT INTO schema_version(version) VALUES (999)", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  try {
    OpenSqliteStore({file.string()});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("999"), std::string::npos) << e.what();
  }
}

// A database of schema 1 (before track classes): migrated on open, its
// points read as unknown with score 1, new points keep their class.
TEST(Store, SchemaOneTrackPointsReadAsUnknown) {
  const fs::path file = FreshDir("schema1") / "sky.db";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  const char* schema1 = R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL, applied_at REAL NOT NULL DEFAULT 0);
INSERT INTO schema_version(version) VALUES (1);
CREATE TABLE tracks (id INTEGER PRIMARY KEY, first_t REAL NOT NULL, last_t REAL NOT NULL);
CREATE TABLE track_points (track_id INTEGER NOT NULL, t REAL NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  vx REAL NOT NULL, vy REAL NOT NULL, vz REAL NOT NULL,
  covariance BLOB NOT NULL, state TEXT NOT NULL);
INSERT INTO tracks VALUES (3, 1.5, 1.5);
INSERT INTO track_points VALUES (3, 1.5, 1, 2, 30, 4, 0, 0, x'', 'confirmed');
CREATE TABLE alerts (id INTEGER PRIMARY KEY AUTOINCREMENT, t REAL NOT NULL, kind TEXT NOT NULL,
  track_id INTEGER NOT NULL, zone TEXT NOT NULL, message TEXT NOT NULL, acknowledged_by TEXT,
  acknowledged_at REAL);
INSERT INTO alerts(t, kind, track_id, zone, message) VALUES (1.5, 'zone_entry', 3, 'z', 'in');
INSERT INTO alerts(t, kind, track_id, zone, message) VALUES (9.5, 'loiter', 3, 'z', 'still');
)sql";
  ASSERT_EQ(sqlite3_exec(db, schema1, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  auto store = OpenSqliteStore({file.string()});
  EXPECT_EQ(store->SchemaVersion(), LatestSchemaVersion());
  // Migration 3 grouped the alerts stored before into one incident per track.
  const auto incidents = store->Incidents({});
  ASSERT_EQ(incidents.size(), 1u);
  EXPECT_EQ(incidents[0].track_id, 3);
  EXPECT_EQ(incidents[0].alert_count, 2);
  EXPECT_DOUBLE_EQ(incidents[0].first_t, 1.5);
  EXPECT_DOUBLE_EQ(incidents[0].last_t, 9.5);
  TrackPointRecord drone = Point(4, 2.0);
  drone.target_class = TargetClass::kDrone;
  drone.class_score = 0.875;
  store->AppendTrackPoints({drone});
  store->Flush();
  const auto points = store->TrackPoints(0, 10, std::nullopt, 10);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].track_id, 3);
  EXPECT_EQ(points[0].position[2], 30.0);
  EXPECT_EQ(points[0].target_class, TargetClass::kUnknown);
  EXPECT_EQ(points[0].class_score, 1.0);
  EXPECT_EQ(points[1].target_class, TargetClass::kDrone);
  EXPECT_EQ(points[1].class_score, 0.875);
}

TEST(Store, NotADatabaseIsInputError) {
  const fs::path file = FreshDir("garbage") / "sky.db";
  std::ofstream(file) << std::string(5000, 'z');
  try {
    OpenSqliteStore({file.string()});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sky.db"), std::string::npos) << what;
    EXPECT_NE(what.find("not a database"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;  // one line
  }
}

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Another program's SQLite database (here with a table named like ours) is
// refused in one line, and the file is left byte for byte as it was: no
// journal mode, no schema_version, no migration written into it.
TEST(Store, ForeignDatabaseIsRefusedAndLeftUnchanged) {
  const fs::path file = FreshDir("foreign") / "other.db";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE tracks(a, b); CREATE TABLE users(name);", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const std::string before = Bytes(file);
  try {
    OpenSqliteStore({file.string()});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("other.db: not a Skywatch database (tables tracks, users"),
              std::string::npos)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_EQ(Bytes(file), before);
  EXPECT_FALSE(fs::exists(file.string() + "-wal"));
  // An empty SQLite file (created by someone else, no tables) is a new
  // database: migrated.
  const fs::path empty = FreshDir("foreign") / "empty.db";
  ASSERT_EQ(sqlite3_open(empty.c_str(), &db), SQLITE_OK);
  sqlite3_close(db);
  EXPECT_EQ(OpenSqliteStore({empty.string()})->SchemaVersion(), LatestSchemaVersion());
}

TEST(Store, RigVersionsKeepHistoryAndOneActive) {
  auto store = Memory();
  EXPECT_FALSE(store->ActiveRig());
  const auto first = store->AddRigVersion("{\"a\":1}", "alice", 10.0);
  const auto second = store->AddRigVersion("{\"a\":2}", "bob", 20.0);
  EXPECT_LT(first, second);
  ASSERT_TRUE(store->ActiveRig());
  EXPECT_EQ(store->ActiveRig()->id, second);
  EXPECT_EQ(store->ActiveRig()->json, "{\"a\":2}");
  const auto all = store->RigVersions();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_FALSE(all[0].active);
  EXPECT_EQ(all[0].changed_by, "alice");
  EXPECT_DOUBLE_EQ(all[0].changed_at, 10.0);
  EXPECT_TRUE(all[1].active);
}

TEST(Store, AlertsAndAcknowledgement) {
  auto store = Memory();
  AlertRecord alert;
  alert.t = 12.5;
  alert.kind = "zone_entry";
  alert.track_id = 3;
  alert.zone = "runway";
  alert.message = "track 3 entered runway";
  const auto id = store->AddAlert(alert);
  const auto other = store->AddAlert(alert);
  EXPECT_EQ(store->Alerts(10).front().id, other);  // newest first
  EXPECT_EQ(store->AcknowledgeAlert(id, "op1", 99.0), AckResult::kAcknowledged);
  EXPECT_EQ(store->AcknowledgeAlert(id, "op2", 100.0), AckResult::kAlreadyAcknowledged);
  EXPECT_EQ(store->AcknowledgeAlert(12345, "op1", 99.0), AckResult::kNotFound);
  const auto stored = store->GetAlert(id);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->acknowledged_by.value_or(""), "op1");
  EXPECT_DOUBLE_EQ(stored->acknowledged_at, 99.0);
  EXPECT_EQ(stored->zone, "runway");
  EXPECT_FALSE(store->GetAlert(other)->acknowledged_by);
}

TEST(Store, TokensAreFoundByHashAndRevoked) {
  auto store = Memory();
  const auto id = store->AddToken("abc123", "operator", "console", 5.0);
  ASSERT_TRUE(store->FindToken("abc123"));
  EXPECT_EQ(store->FindToken("abc123")->role, "operator");
  EXPECT_FALSE(store->FindToken("other"));
  EXPECT_THROW(store->AddToken("def", "root", "x", 5.0), std::runtime_error);  // role CHECK
  EXPECT_THROW(store->AddToken("abc123", "viewer", "dup", 5.0), std::runtime_error);
  EXPECT_TRUE(store->RevokeToken(id, 6.0));
  EXPECT_FALSE(store->RevokeToken(id, 7.0));
  EXPECT_FALSE(store->FindToken("abc123"));
  ASSERT_EQ(store->Tokens().size(), 1u);
  EXPECT_TRUE(store->Tokens()[0].revoked);
}

TEST(Store, ZonesCalibrationAndAudit) {
  auto store = Memory();
  store->PutZone({"runway", "{\"type\":\"cylinder\"}", "alice", 1.0});
  store->PutZone({"runway", "{\"type\":\"prism\"}", "bob", 2.0});
  store->PutZone({"tower", "{}", "bob", 3.0});
  auto zones = store->Zones();
  ASSERT_EQ(zones.size(), 2u);
  EXPECT_EQ(zones[0].json, "{\"type\":\"prism\"}");
  EXPECT_TRUE(store->DeleteZone("tower"));
  EXPECT_FALSE(store->DeleteZone("tower"));
  EXPECT_EQ(store->AddCalibrationReport({0, 4.0, "extrinsics", "{\"rms_px\":0.4}"}), 1);
  EXPECT_EQ(store->CalibrationReports().at(0).kind, "extrinsics");
  store->Audit("alice", "rig.put", "version 1", 10.0);
  store->Audit("bob", "alert.ack", "alert 4", 11.0);
  const auto log = store->AuditLog(10);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].actor, "bob");
  EXPECT_EQ(log[1].action, "rig.put");
}

TEST(Store, TrackPointsRoundTripAndFilter) {
  auto store = Memory();
  std::vector<TrackPointRecord> points;
  for (int i = 0; i < 500; ++i) points.push_back(Point(1 + i % 2, i / 10.0));
  store->AppendTrackPoints(points);
  store->Flush();
  const auto all = store->TrackPoints(0, 1000, std::nullopt, 100000);
  ASSERT_EQ(all.size(), 500u);
  const auto one = store->TrackPoints(10.0, 20.0, TrackId{2}, 100000);
  ASSERT_EQ(one.size(), 50u);  // t = 10.1, 10.3, ... 19.9 of track 2
  for (const auto& p : one) {
    EXPECT_EQ(p.track_id, 2);
    EXPECT_GE(p.t, 10.0);
    EXPECT_LE(p.t, 20.0);
    EXPECT_EQ(p.position, Point(2, p.t).position);
    EXPECT_EQ(p.covariance, Point(2, p.t).covariance);
    EXPECT_EQ(p.state, "confirmed");
    EXPECT_EQ(p.target_class, Point(2, p.t).target_class);
    EXPECT_DOUBLE_EQ(p.class_score, Point(2, p.t).class_score);
  }
  EXPECT_EQ(store->TrackPoints(0, 1000, std::nullopt, 7).size(), 7u);
  const auto stats = store->Stats();
  EXPECT_EQ(stats.written_points, 500);
  EXPECT_EQ(stats.queued_points, 0);
  EXPECT_GE(stats.batches, 1);
}

TEST(Store, ConcurrentWritersAndReaders) {
  auto store = Memory();
  std::vector<std::thread> writers;
  for (int w = 0; w < 4; ++w) {
    writers.emplace_back([&store, w] {
      for (int i = 0; i < 250; ++i) store->AppendTrackPoints({Point(w, i * 0.01)});
    });
  }
  std::thread reader([&store] {
    for (int i = 0; i < 50; ++i) store->TrackPoints(0, 100, std::nullopt, 10);
  });
  for (auto& w : writers) w.join();
  reader.join();
  store->Flush();
  EXPECT_EQ(store->TrackPoints(0, 100, std::nullopt, 100000).size(), 1000u);
}

TEST(Store, QueueLimitDropsAndCounts) {
  SqliteStoreOptions options;
  options.max_queued_points = 10;
  options.flush_interval_s = 10;  // nothing is written while we fill it
  options.max_batch = 1000;
  auto store = OpenSqliteStore(options);
  std::vector<TrackPointRecord> eight(8, Point(1, 1.0));
  store->AppendTrackPoints(eight);
  store->AppendTrackPoints(eight);  // 16 > 10: refused
  store->Flush();
  const auto stats = store->Stats();
  EXPECT_EQ(stats.written_points, 8);
  EXPECT_EQ(stats.dropped_points, 8);
}

// Synthetic timeline: two tracks at 10 Hz over t in [0, 100) s; an alert on
// track 2. At now = 100 with thin after 50 s (1 s buckets) and delete after
// 80 s, track 1 keeps every point of [50, 100) (500), one per second of
// [20, 50) (30) and nothing before 20 s; track 2 is protected and keeps 1000.
TEST(Store, RetentionThinsDeletesAndProtectsAlertedTracks) {
  auto store = Memory();
  std::vector<TrackPointRecord> points;
  for (int i = 0; i < 1000; ++i) {
    points.push_back(Point(1, i / 10.0));
    points.push_back(Point(2, i / 10.0));
  }
  store->AppendTrackPoints(points);
  AlertRecord alert;
  alert.kind = "zone_entry";
  alert.track_id = 2;
  store->AddAlert(alert);
  store->Flush();
  RetentionPolicy policy;
  policy.thin_after_s = 50;
  policy.thin_interval_s = 1;
  policy.delete_after_s = 80;
  const auto result = store->ApplyRetention(policy, 100.0);
  EXPECT_EQ(result.thinned, 450);
  EXPECT_EQ(result.deleted, 20);
  const auto track1 = store->TrackPoints(-1, 1000, TrackId{1}, 100000);
  EXPECT_EQ(track1.size(), 530u);
  EXPECT_DOUBLE_EQ(track1.front().t, 20.0);
  EXPECT_DOUBLE_EQ(track1[1].t, 21.0);
  EXPECT_DOUBLE_EQ(track1[29].t, 49.0);
  EXPECT_DOUBLE_EQ(track1[30].t, 50.0);
  EXPECT_DOUBLE_EQ(track1[31].t, 50.1);
  EXPECT_EQ(store->TrackPoints(-1, 1000, TrackId{2}, 100000).size(), 1000u);
  const auto again = store->ApplyRetention(policy, 100.0);
  EXPECT_EQ(again.thinned, 0);
  EXPECT_EQ(again.deleted, 0);
  RetentionPolicy bad;
  bad.thin_interval_s = 0;
  EXPECT_THROW(store->ApplyRetention(bad, 1.0), std::invalid_argument);
}

TEST(Store, ReportsDiskSpaceForFiles) {
  auto memory = Memory();
  EXPECT_EQ(memory->Stats().disk_free_bytes, -1);
  auto file = OpenSqliteStore({(FreshDir("disk") / "sky.db").string()});
  EXPECT_GT(file->Stats().disk_free_bytes, 0);
  EXPECT_GT(file->Stats().db_bytes, 0);
}

// ---- kill -9 durability ----------------------------------------------------
// The child (this binary re-executed with SKYWATCH_STORE_CHILD=<file>) appends
// one point every millisecond with t = seconds since it started, forever. The
// parent SIGKILLs it after ~1.5 s; on reopen the store must open and hold a
// gap-free prefix that ends at most 1 s before the kill.
TEST(StoreDurability, ChildWriter) {
  const char* file = std::getenv("SKYWATCH_STORE_CHILD");
  if (file == nullptr) GTEST_SKIP() << "only runs as the child of KillDashNine";
  auto store = OpenSqliteStore({file});
  const auto start = std::chrono::steady_clock::now();
  std::cout << "started" << std::endl;
  for (int i = 0;; ++i) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    auto p = Point(1, t);
    p.position[0] = i;  // the sequence number, to check for gaps
    store->AppendTrackPoints({p});
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TEST(StoreDurability, KillDashNine) {
  const fs::path file = FreshDir("kill9") / "sky.db";
  const auto ran = testing::KillChildMidStream("SKYWATCH_STORE_CHILD", file.string(),
                                               "StoreDurability.ChildWriter", 1500);
  ASSERT_TRUE(ran.has_value());
  const double killed_at = *ran;

  auto store = OpenSqliteStore({file.string()});
  const auto points = store->TrackPoints(-1, 1e9, std::nullopt, 10000000);
  ASSERT_FALSE(points.empty());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(points[i].position[0], static_cast<double>(i)) << "gap at " << i;
  }
  // The child's clock started before "started" reached us, so its t at the
  // kill is >= killed_at: the check below is conservative.
  std::cout << "kill -9: " << points.size() << " points stored, last t " << points.back().t
            << " s, killed at >= " << killed_at << " s\n";
  EXPECT_GE(points.back().t, killed_at - 1.0)
      << "last stored t " << points.back().t << ", killed at " << killed_at;
}

}  // namespace
}  // namespace skywatch::db
