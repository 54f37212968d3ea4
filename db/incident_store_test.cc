// db/: incidents and their media (issue 25): alerts of a track grouped,
// media files beside the database with their rows, retention by age and by
// size (oldest unprotected first), the startup check, and kill -9 in the
// middle of media writes.
#include <gtest/gtest.h>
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

AlertRecord Alert(TrackId track, double t) {
  AlertRecord a;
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
  o.incident_gap_s = 60;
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
