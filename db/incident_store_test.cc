// db/: incidents and their media (issue 25): alerts of a track (or of
// tracks close in time and space) grouped, acknowledgements of alerts and
// incidents agreeing,
// media files beside the database with their rows, retention by age and by
// size (oldest unprotected first), the startup check, and kill -9 in the
// middle of media writes.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "db/media_files.h"
#include "db/sha256.h"
#include "db/store.h"
#include "db/test_support.h"
#include "engine/core/atomic_file.h"

namespace skywatch::db {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) { return testing::FreshDir("incidents", name); }

AlertRecord Alert(TrackId track, double t, std::optional<std::array<double, 3>> at = {}) {
  AlertRecord a;
  a.position = at;
  a.t = t;
  a.kind = "zone_entry";
  a.track_id = track;
  a.zone = "north";
  a.message = "entered";
  return a;
}

NewMedia Medium(const std::string& camera, const std::string& kind, std::size_t size,
                char fill = 'x') {
  NewMedia m;
  m.meta.camera = camera;
  m.meta.kind = kind;
  m.meta.content_type = kind == "clip" ? "video/webm" : "image/jpeg";
  m.extension = kind == "clip" ? "webm" : "jpg";
  m.data.assign(size, fill);
  return m;
}

std::unique_ptr<Store> Open(const fs::path& dir) {
  SqliteStoreOptions o;
  o.path = (dir / "sky.db").string();
  o.incidents.gap_s = 60;
  o.incidents.join_window_s = 30;
  o.incidents.join_radius_m = 100;
  return OpenSqliteStore(o);
}

TEST(Incidents, AlertsOfATrackCloseInTimeAreOneIncident) {
  auto store = Open(FreshDir("group"));
  const auto a1 = store->AddAlert(Alert(7, 100));
  const auto a2 = store->AddAlert(Alert(7, 130));
  store->AddAlert(Alert(8, 120));
  const auto a4 = store->AddAlert(Alert(7, 300));  // 170 s after: a new incident
  const auto incidents = store->Incidents({});
  ASSERT_EQ(incidents.size(), 3u);
  EXPECT_EQ(incidents[0].track_id, 7);  // newest first
  EXPECT_DOUBLE_EQ(incidents[0].first_t, 300);
  const auto first = store->GetAlert(a1)->incident_id;
  EXPECT_EQ(store->GetAlert(a2)->incident_id, first);
  EXPECT_NE(store->GetAlert(a4)->incident_id, first);
  const auto incident = store->GetIncident(first);
  ASSERT_TRUE(incident);
  EXPECT_EQ(incident->alert_count, 2);
  EXPECT_DOUBLE_EQ(incident->first_t, 100);
  EXPECT_DOUBLE_EQ(incident->last_t, 130);
  const auto alerts = store->IncidentAlerts(first);
  ASSERT_EQ(alerts.size(), 2u);
  EXPECT_EQ(alerts[0].id, a1);
  IncidentFilter by_track;
  by_track.track_id = 8;
  EXPECT_EQ(store->Incidents(by_track).size(), 1u);
  IncidentFilter window;
  window.from = 200;
  EXPECT_EQ(store->Incidents(window).size(), 1u);
  EXPECT_EQ(store->AcknowledgeIncident(first, "op", 5), AckResult::kAcknowledged);
  EXPECT_EQ(store->AcknowledgeIncident(first, "op", 6), AckResult::kAlreadyAcknowledged);
  EXPECT_EQ(store->AcknowledgeIncident(999, "op", 6), AckResult::kNotFound);
  IncidentFilter acked;
  acked.acknowledged = true;
  ASSERT_EQ(store->Incidents(acked).size(), 1u);
  EXPECT_TRUE(store->SetIncidentNotes(first, "two quadcopters, north fence"));
  EXPECT_EQ(store->GetIncident(first)->notes, "two quadcopters, north fence");
  EXPECT_FALSE(store->SetIncidentNotes(999, "x"));
}

// A swarm: alerts of other tracks within join_window_s (30 s) and
// join_radius_m (100 m) of an open incident's alert join it; further away,
// later, or without a position they open their own.
TEST(Incidents, AlertsOfTracksCloseInTimeAndSpaceAreOneIncident) {
  auto store = Open(FreshDir("swarm"));
  const auto a1 = store->AddAlert(Alert(1, 100, {{0, 0, 50}}));
  const auto a2 = store->AddAlert(Alert(2, 110, {{60, 70, 40}}));      // 93 m, 10 s
  const auto a3 = store->AddAlert(Alert(3, 125, {{130, 70, 40}}));     // 70 m from a2, 15 s
  const auto far = store->AddAlert(Alert(4, 112, {{300, 0, 50}}));     // > 180 m from each
  const auto late = store->AddAlert(Alert(5, 160, {{0, 0, 50}}));      // 35 s after a3
  const auto blind = store->AddAlert(Alert(6, 101));                   // no position
  const auto edge = store->AddAlert(Alert(7, 130, {{130, 170, 40}}));  // 100 m, 5 s from a3
  const auto swarm = store->GetAlert(a1)->incident_id;
  EXPECT_EQ(store->GetAlert(a2)->incident_id, swarm);
  EXPECT_EQ(store->GetAlert(a3)->incident_id, swarm);
  EXPECT_EQ(store->GetAlert(edge)->incident_id, swarm);
  for (const auto alone : {far, late, blind}) {
    const auto id = store->GetAlert(alone)->incident_id;
    EXPECT_NE(id, swarm);
    EXPECT_EQ(store->GetIncident(id)->track_ids.size(), 1u);
  }
  EXPECT_EQ(store->Incidents({}).size(), 4u);
  const auto incident = store->GetIncident(swarm);
  EXPECT_EQ(incident->track_id, 1);
  EXPECT_EQ(incident->track_ids, (std::vector<TrackId>{1, 2, 3, 7}));
  EXPECT_EQ(incident->alert_count, 4);
  EXPECT_DOUBLE_EQ(incident->first_t, 100);
  EXPECT_DOUBLE_EQ(incident->last_t, 130);
  EXPECT_EQ(store->GetAlert(a2)->position, (std::array<double, 3>{60, 70, 40}));
  EXPECT_FALSE(store->GetAlert(blind)->position);
  // Listed by any of its tracks.
  IncidentFilter by_track;
  by_track.track_id = 3;
  const auto found = store->Incidents(by_track);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, swarm);
  // Track 2's next alert goes into its incident by the track (rule 1), far
  // from every alert in space.
  EXPECT_EQ(store->GetAlert(store->AddAlert(Alert(2, 150, {{900, 900, 40}})))->incident_id, swarm);
}

TEST(Incidents, JoinWindowZeroGroupsByTrackOnly) {
  SqliteStoreOptions o;
  o.path = (FreshDir("no_swarm") / "sky.db").string();
  o.incidents.join_window_s = 0;
  auto store = OpenSqliteStore(o);
  const auto a = store->AddAlert(Alert(1, 100, {{0, 0, 50}}));
  const auto b = store->AddAlert(Alert(2, 100, {{1, 0, 50}}));
  EXPECT_NE(store->GetAlert(a)->incident_id, store->GetAlert(b)->incident_id);
  o.incidents.join_radius_m = -1;
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

// Acknowledging an incident acknowledges its alerts; acknowledging the last
// open alert of an incident acknowledges the incident; an acknowledged
// incident takes no new alerts, but its alert's media still go into it.
TEST(Incidents, AcknowledgementsOfAlertsAndTheirIncidentAgree) {
  const fs::path dir = FreshDir("ack");
  auto store = Open(dir);
  const auto a1 = store->AddAlert(Alert(1, 100, {{0, 0, 50}}));
  const auto a2 = store->AddAlert(Alert(2, 105, {{10, 0, 50}}));
  const auto a3 = store->AddAlert(Alert(1, 120, {{20, 0, 50}}));
  const auto swarm = store->GetAlert(a1)->incident_id;
  ASSERT_EQ(store->GetIncident(swarm)->alert_count, 3);
  ASSERT_EQ(store->AcknowledgeAlert(a1, "op1", 200), AckResult::kAcknowledged);
  ASSERT_EQ(store->AcknowledgeAlert(a2, "op1", 201), AckResult::kAcknowledged);
  EXPECT_FALSE(store->GetIncident(swarm)->acknowledged_by) << "a3 is still open";
  ASSERT_EQ(store->AcknowledgeAlert(a3, "op2", 202), AckResult::kAcknowledged);
  auto incident = store->GetIncident(swarm);
  ASSERT_TRUE(incident->acknowledged_by);
  EXPECT_EQ(*incident->acknowledged_by, "op2");
  EXPECT_DOUBLE_EQ(incident->acknowledged_at, 202);

  // Closed: track 1's next alert opens a new incident ...
  const auto b1 = store->AddAlert(Alert(1, 130, {{20, 0, 50}}));
  const auto b2 = store->AddAlert(Alert(3, 131, {{25, 0, 50}}));
  const auto next = store->GetAlert(b1)->incident_id;
  EXPECT_NE(next, swarm);
  EXPECT_EQ(store->GetAlert(b2)->incident_id, next);
  // ... while the evidence of a2 (captured after the acknowledgement) joins a2's.
  EXPECT_EQ(store->AddMedia(2, 105, Medium("cam1", "snapshot", 10), 300).incident_id, swarm);
  EXPECT_EQ(store->AddMedia(3, 131, Medium("cam1", "snapshot", 10), 300).incident_id, next);

  // The incident's acknowledgement acknowledges its open alerts, keeping an
  // earlier one's.
  ASSERT_EQ(store->AcknowledgeAlert(b2, "op1", 400), AckResult::kAcknowledged);
  EXPECT_FALSE(store->GetIncident(next)->acknowledged_by);
  ASSERT_EQ(store->AcknowledgeIncident(next, "op3", 410), AckResult::kAcknowledged);
  EXPECT_EQ(store->GetAlert(b1)->acknowledged_by, "op3");
  EXPECT_DOUBLE_EQ(store->GetAlert(b1)->acknowledged_at, 410);
  EXPECT_EQ(store->GetAlert(b2)->acknowledged_by, "op1");
  for (const auto& alert : store->Alerts(100)) EXPECT_TRUE(alert.acknowledged_by) << alert.id;
  // A refused acknowledgement changes nothing.
  EXPECT_EQ(store->AcknowledgeAlert(a1, "op9", 500), AckResult::kAlreadyAcknowledged);
  EXPECT_EQ(store->GetIncident(swarm)->acknowledged_by, "op2");
}

// Migration 4 makes the acknowledgement rule hold for what schema 3 stored:
// an acknowledged incident's open alerts are acknowledged (an earlier
// acknowledgement kept), an incident whose alerts all were is.
TEST(Incidents, MigrationFourAgreesTheAcknowledgements) {
  const fs::path dir = FreshDir("migration4");
  std::int64_t a1 = 0, a2 = 0, b1 = 0;
  {
    auto store = Open(dir);
    a1 = store->AddAlert(Alert(1, 10));
    a2 = store->AddAlert(Alert(1, 20));
    b1 = store->AddAlert(Alert(2, 5000));
    store->AddAlert(Alert(2, 5010));
  }
  const std::string to_schema3 = R"sql(
DROP INDEX alerts_incident;
DROP INDEX alerts_t;
ALTER TABLE alerts DROP COLUMN x;
ALTER TABLE alerts DROP COLUMN y;
ALTER TABLE alerts DROP COLUMN z;
ALTER TABLE media DROP COLUMN track_id;
DELETE FROM schema_version WHERE version = 4;
UPDATE incidents SET acknowledged_by = 'op', acknowledged_at = 7 WHERE track_id = 1;
UPDATE alerts SET acknowledged_by = 'early', acknowledged_at = 3 WHERE t = 10;
UPDATE alerts SET acknowledged_by = 'op2', acknowledged_at = 8 WHERE track_id = 2;
)sql";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "sky.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, to_schema3.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  auto store = Open(dir);
  EXPECT_EQ(store->SchemaVersion(), LatestSchemaVersion());
  EXPECT_EQ(store->GetAlert(a1)->acknowledged_by, "early");
  EXPECT_EQ(store->GetAlert(a2)->acknowledged_by, "op");
  EXPECT_DOUBLE_EQ(store->GetAlert(a2)->acknowledged_at, 7);
  const auto b = store->GetIncident(store->GetAlert(b1)->incident_id);
  EXPECT_EQ(b->acknowledged_by, "op2");
  EXPECT_DOUBLE_EQ(b->acknowledged_at, 8);
  EXPECT_FALSE(store->GetAlert(b1)->position);  // schema 3 kept none
}

TEST(Incidents, MediaAreFilesBesideTheDatabaseWithTheirRows) {
  const fs::path dir = FreshDir("media");
  auto store = Open(dir);
  const auto alert = store->AddAlert(Alert(3, 50));
  NewMedia m = Medium("cam 1/..", "snapshot", 1000, 'a');
  m.meta.t = 50.5;
  m.meta.width = 640;
  m.meta.box = {10, 20, 30, 40};
  const MediaRecord stored = store->AddMedia(3, 50.5, m, 1000);
  EXPECT_EQ(stored.incident_id, store->GetAlert(alert)->incident_id);
  EXPECT_TRUE(IsPlainFileName(stored.file)) << stored.file;
  const std::string path = store->MediaPath(stored);
  EXPECT_EQ(fs::path(path).parent_path(), dir / "sky.db.media");
  EXPECT_EQ(ReadWholeFile(path), m.data);
  EXPECT_EQ(stored.sha256, Sha256Hex(m.data));
  const auto back = store->GetMedia(stored.id);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->camera, "cam 1/..");
  EXPECT_EQ(back->track_id, 3);
  EXPECT_EQ(back->box[3], 40);
  EXPECT_EQ(back->width, 640);
  EXPECT_EQ(store->IncidentMedia(stored.incident_id).size(), 1u);
  EXPECT_EQ(store->GetIncident(stored.incident_id)->media_bytes, 1000);
  EXPECT_EQ(store->Stats().media_bytes, 1000);
  // Media of a track without an alert yet make its incident.
  const auto lone = store->AddMedia(4, 70, Medium("cam2", "clip", 10), 1000);
  EXPECT_NE(lone.incident_id, stored.incident_id);
  EXPECT_TRUE(store->DeleteIncident(stored.incident_id));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(store->GetIncident(stored.incident_id));
  EXPECT_EQ(store->GetAlert(alert)->incident_id, 0);  // the alert stays
  EXPECT_FALSE(store->DeleteIncident(stored.incident_id));
}

TEST(Incidents, InMemoryStoreWithoutMediaDirectoryRefusesMedia) {
  auto store = OpenSqliteStore({":memory:"});
  EXPECT_THROW(store->AddMedia(1, 1, Medium("cam1", "snapshot", 10), 1), std::runtime_error);
}

TEST(MediaRetention, SizeCapDeletesTheOldestUnprotectedFirst) {
  const fs::path dir = FreshDir("cap");
  auto store = Open(dir);
  // Three incidents (tracks 1, 2, 3), 100 bytes of media each, created at 10, 20, 30.
  std::vector<MediaRecord> media;
  for (int track = 1; track <= 3; ++track)
    media.push_back(
        store->AddMedia(track, track * 1000.0, Medium("cam1", "snapshot", 100), track * 10.0));
  ASSERT_EQ(store->AcknowledgeIncident(media[0].incident_id, "op", 40), AckResult::kAcknowledged);
  MediaRetentionPolicy policy;
  policy.max_age_s = 1000;
  policy.max_bytes = 250;
  auto r = store->ApplyMediaRetention(policy, 50);
  EXPECT_EQ(r.deleted_media, 1);
  EXPECT_EQ(r.freed_bytes, 100);
  EXPECT_TRUE(fs::exists(store->MediaPath(media[0])));   // oldest, but acknowledged
  EXPECT_FALSE(fs::exists(store->MediaPath(media[1])));  // the oldest unprotected
  EXPECT_FALSE(store->GetMedia(media[1].id));
  EXPECT_TRUE(fs::exists(store->MediaPath(media[2])));
  // Under the cap nothing more goes; once exported, the acknowledged one is next.
  policy.max_bytes = 200;
  EXPECT_EQ(store->ApplyMediaRetention(policy, 50).deleted_media, 0);
  policy.max_bytes = 150;
  EXPECT_TRUE(store->MarkIncidentExported(media[0].incident_id, 45));
  r = store->ApplyMediaRetention(policy, 50);
  EXPECT_EQ(r.deleted_media, 1);
  EXPECT_FALSE(fs::exists(store->MediaPath(media[0])));
  EXPECT_TRUE(fs::exists(store->MediaPath(media[2])));
  EXPECT_EQ(store->Stats().media_bytes, 100);
  EXPECT_EQ(ListFiles((dir / "sky.db.media").string()).size(), 1u);
}

// A free-space floor the disk cannot reach takes every unprotected medium
// (the disk stays short of it) and keeps the protected; one the disk has
// takes nothing. Both ends hold whatever else writes to this disk meanwhile.
TEST(MediaRetention, FreeSpaceFloorDeletesUnprotectedMediaOnly) {
  const fs::path dir = FreshDir("floor");
  auto store = Open(dir);
  std::vector<MediaRecord> media;
  for (int track = 1; track <= 3; ++track)
    media.push_back(
        store->AddMedia(track, track * 1000.0, Medium("cam1", "snapshot", 100), track * 10.0));
  ASSERT_EQ(store->AcknowledgeIncident(media[1].incident_id, "op", 40), AckResult::kAcknowledged);
  MediaRetentionPolicy policy;
  policy.max_age_s = 1000;
  policy.min_free_bytes = 1;  // any disk has a byte
  EXPECT_EQ(store->ApplyMediaRetention(policy, 50).deleted_media, 0);
  const std::int64_t free_now = store->Stats().disk_free_bytes;
  ASSERT_GT(free_now, 0);
  policy.min_free_bytes = free_now + (std::int64_t{1} << 50);  // a petabyte more than there is
  const auto r = store->ApplyMediaRetention(policy, 50);
  EXPECT_EQ(r.deleted_media, 2);
  EXPECT_EQ(r.freed_bytes, 200);
  EXPECT_FALSE(fs::exists(store->MediaPath(media[0])));
  EXPECT_TRUE(fs::exists(store->MediaPath(media[1])));  // acknowledged, not exported
  EXPECT_FALSE(fs::exists(store->MediaPath(media[2])));
  policy.min_free_bytes = -1;
  EXPECT_THROW(store->ApplyMediaRetention(policy, 50), std::invalid_argument);
}

TEST(MediaRetention, AgeDeletesEvenProtectedMediaAndEmptiedIncidents) {
  auto store = Open(FreshDir("age"));
  const auto old = store->AddMedia(1, 10, Medium("cam1", "snapshot", 10), 100);
  const auto fresh = store->AddMedia(2, 20, Medium("cam1", "snapshot", 10), 900);
  store->AcknowledgeIncident(old.incident_id, "op", 150);
  MediaRetentionPolicy policy;
  policy.max_age_s = 500;
  const auto r = store->ApplyMediaRetention(policy, 1000);
  EXPECT_EQ(r.deleted_media, 1);
  EXPECT_EQ(r.deleted_incidents, 1);
  EXPECT_FALSE(store->GetIncident(old.incident_id));
  EXPECT_TRUE(store->GetIncident(fresh.incident_id));
}

TEST(MediaReconcile, StartupRemovesOrphanFilesAndRowsWithoutFiles) {
  const fs::path dir = FreshDir("reconcile");
  MediaRecord kept, lost;
  {
    auto store = Open(dir);
    kept = store->AddMedia(1, 1, Medium("cam1", "snapshot", 10), 1);
    lost = store->AddMedia(1, 1, Medium("cam2", "snapshot", 10), 1);
    fs::remove(store->MediaPath(lost));
  }
  std::ofstream(dir / "sky.db.media" / "i1-cam1-snapshot-00.jpg") << "orphan";
  std::ofstream(dir / "sky.db.media" / "i1-cam1-clip-01.webm.tmp-123") << "half written";
  auto store = Open(dir);
  EXPECT_TRUE(store->GetMedia(kept.id));
  EXPECT_FALSE(store->GetMedia(lost.id));
  const auto files = ListFiles((dir / "sky.db.media").string());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0], kept.file);
  const auto again = store->ReconcileMedia();
  EXPECT_EQ(again.orphan_files + again.missing_files, 0);
}

// A medium's file is only ever the plain name the store gave it inside the
// media directory: a row edited to point outside (a path, "..") is refused
// when read and removed by the startup check, never followed.
TEST(MediaReconcile, RowsPointingOutsideTheStoreAreRefusedAndRemoved) {
  const fs::path dir = FreshDir("outside");
  const std::string secret = (dir / "secret.txt").string();
  std::ofstream(secret) << "not evidence";
  MediaRecord kept;
  std::vector<std::int64_t> bad;
  {
    auto store = Open(dir);
    kept = store->AddMedia(1, 1, Medium("cam1", "snapshot", 10), 1);
    for (int i = 0; i < 3; ++i)
      bad.push_back(store->AddMedia(1, 1, Medium("cam2", "snapshot", 10), 1).id);
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir / "sky.db").c_str(), &db), SQLITE_OK);
    const std::vector<std::string> names = {"../secret.txt", secret, "sub/../../secret.txt"};
    for (std::size_t i = 0; i < bad.size(); ++i) {
      const std::string sql =
          "UPDATE media SET file = '" + names[i] + "' WHERE id = " + std::to_string(bad[i]);
      ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
    }
    sqlite3_close(db);
    for (const auto id : bad) {
      const auto m = store->GetMedia(id);
      ASSERT_TRUE(m);
      EXPECT_THROW(store->MediaPath(*m), std::runtime_error) << m->file;
    }
    EXPECT_EQ(store->MediaPath(kept), (dir / "sky.db.media" / kept.file).string());
  }
  auto store = Open(dir);  // the startup check
  for (const auto id : bad) EXPECT_FALSE(store->GetMedia(id));
  EXPECT_TRUE(store->GetMedia(kept.id));
  EXPECT_EQ(ReadWholeFile(secret), "not evidence");
  // The three files the rows had named before are orphans now: removed.
  EXPECT_EQ(ListFiles((dir / "sky.db.media").string()), std::vector<std::string>{kept.file});
}

// The child (re-executed with SKYWATCH_MEDIA_CHILD=<dir>) stores media of
// 200 kB as fast as it can; the parent SIGKILLs it mid-stream. On reopen
// every row has its complete file and no file is without a row.
TEST(MediaDurability, ChildWriter) {
  const char* dir = std::getenv("SKYWATCH_MEDIA_CHILD");
  if (dir == nullptr) GTEST_SKIP() << "only runs as the child of KillDashNine";
  auto store = Open(dir);
  std::cout << "started" << std::endl;
  for (int i = 0;; ++i)
    store->AddMedia(i % 5, i, Medium("cam1", "clip", 200000, static_cast<char>('a' + i % 26)), i);
}

TEST(MediaDurability, KillDashNine) {
  const fs::path dir = FreshDir("kill9");
  ASSERT_TRUE(testing::KillChildMidStream("SKYWATCH_MEDIA_CHILD", dir.string(),
                                          "MediaDurability.ChildWriter", 700));
  const auto before = ListFiles((dir / "sky.db.media").string()).size();
  auto store = Open(dir);
  std::size_t rows = 0;
  for (const auto& incident : store->Incidents({{}, {}, {}, {}, 100000})) {
    for (const auto& m : store->IncidentMedia(incident.id)) {
      ++rows;
      const std::string data = ReadWholeFile(store->MediaPath(m));
      EXPECT_EQ(static_cast<std::int64_t>(data.size()), m.bytes);
      EXPECT_EQ(Sha256Hex(data), m.sha256);
    }
  }
  EXPECT_GT(rows, 0u);
  EXPECT_EQ(ListFiles((dir / "sky.db.media").string()).size(), rows);
  std::cout << "kill -9 during media writes: " << rows << " media stored, " << before
            << " files before the startup check\n";
}

}  // namespace
}  // namespace skywatch::db
