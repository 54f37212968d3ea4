#include "db/store.h"

#include <sqlite3.h>
#include <sys/statvfs.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "db/media_files.h"
#include "db/sha256.h"
#include "engine/core/atomic_file.h"
#include "engine/core/error.h"

namespace skywatch::db {
namespace {

// Numbered, forward-only migrations: entry i brings the schema to version i+1.
// Never edit a released entry; append a new one.
const std::vector<const char*> kMigrations = {
    // 1: the initial schema.
    R"sql(
CREATE TABLE rig_versions (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  json TEXT NOT NULL,
  active INTEGER NOT NULL DEFAULT 0,
  changed_by TEXT NOT NULL,
  changed_at REAL NOT NULL);
CREATE TABLE calibration_reports (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  created_at REAL NOT NULL,
  kind TEXT NOT NULL,
  json TEXT NOT NULL);
CREATE TABLE tracks (
  id INTEGER PRIMARY KEY,
  first_t REAL NOT NULL,
  last_t REAL NOT NULL);
CREATE TABLE track_points (
  track_id INTEGER NOT NULL,
  t REAL NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  vx REAL NOT NULL, vy REAL NOT NULL, vz REAL NOT NULL,
  covariance BLOB NOT NULL,
  state TEXT NOT NULL);
CREATE INDEX track_points_t ON track_points(t);
CREATE INDEX track_points_track_t ON track_points(track_id, t);
CREATE TABLE alerts (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  t REAL NOT NULL,
  kind TEXT NOT NULL,
  track_id INTEGER NOT NULL,
  zone TEXT NOT NULL,
  message TEXT NOT NULL,
  acknowledged_by TEXT,
  acknowledged_at REAL);
CREATE INDEX alerts_track ON alerts(track_id);
CREATE TABLE zones (
  id TEXT PRIMARY KEY,
  json TEXT NOT NULL,
  updated_by TEXT NOT NULL,
  updated_at REAL NOT NULL);
CREATE TABLE tokens (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  hash TEXT NOT NULL UNIQUE,
  role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'admin')),
  label TEXT NOT NULL,
  created_at REAL NOT NULL,
  revoked_at REAL);
CREATE TABLE audit_log (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  at REAL NOT NULL,
  actor TEXT NOT NULL,
  action TEXT NOT NULL,
  detail TEXT NOT NULL);
)sql",
    // 2: the track's class at each point (issue 18); older points are
    // unknown with score 1, as a track without class evidence.
    R"sql(
ALTER TABLE track_points ADD COLUMN class TEXT NOT NULL DEFAULT 'unknown';
ALTER TABLE track_points ADD COLUMN class_score REAL NOT NULL DEFAULT 1;
)sql",
    // 3: incidents and their media (issue 25, docs/evidence.md); the alerts
    // stored before are grouped one incident per track.
    R"sql(
CREATE TABLE incidents (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  track_id INTEGER NOT NULL,
  first_t REAL NOT NULL,
  last_t REAL NOT NULL,
  created_at REAL NOT NULL,
  acknowledged_by TEXT,
  acknowledged_at REAL,
  notes TEXT NOT NULL DEFAULT '',
  exported_at REAL);
CREATE INDEX incidents_track ON incidents(track_id, last_t);
CREATE TABLE media (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  incident_id INTEGER NOT NULL,
  camera TEXT NOT NULL,
  kind TEXT NOT NULL,
  content_type TEXT NOT NULL,
  file TEXT NOT NULL UNIQUE,
  bytes INTEGER NOT NULL,
  sha256 TEXT NOT NULL,
  t REAL NOT NULL,
  duration_s REAL NOT NULL,
  frames INTEGER NOT NULL,
  width INTEGER NOT NULL,
  height INTEGER NOT NULL,
  box TEXT NOT NULL,
  created_at REAL NOT NULL);
CREATE INDEX media_incident ON media(incident_id);
ALTER TABLE alerts ADD COLUMN incident_id INTEGER;
INSERT INTO incidents(track_id, first_t, last_t, created_at)
  SELECT track_id, MIN(t), MAX(t), 0 FROM alerts GROUP BY track_id ORDER BY MIN(id);
UPDATE alerts SET incident_id = (SELECT id FROM incidents WHERE incidents.track_id = alerts.track_id);
)sql",
    // 4: where the track was at each alert (incidents group tracks close in
    // time and space), which track each medium shows, and the
    // acknowledgement rule both ways: an acknowledged
    // incident's alerts are acknowledged, an incident whose alerts all are
    // is (docs/evidence.md "Incidents").
    R"sql(
ALTER TABLE alerts ADD COLUMN x REAL;
ALTER TABLE alerts ADD COLUMN y REAL;
ALTER TABLE alerts ADD COLUMN z REAL;
ALTER TABLE media ADD COLUMN track_id INTEGER;
CREATE INDEX alerts_incident ON alerts(incident_id);
CREATE INDEX alerts_t ON alerts(t);
UPDATE alerts SET
  acknowledged_by = (SELECT i.acknowledged_by FROM incidents i WHERE i.id = alerts.incident_id),
  acknowledged_at = (SELECT i.acknowledged_at FROM incidents i WHERE i.id = alerts.incident_id)
  WHERE acknowledged_by IS NULL AND incident_id IN
    (SELECT id FROM incidents WHERE acknowledged_by IS NOT NULL);
UPDATE incidents SET
  acknowledged_by = (SELECT a.acknowledged_by FROM alerts a WHERE a.incident_id = incidents.id
                     ORDER BY a.acknowledged_at DESC LIMIT 1),
  acknowledged_at = (SELECT MAX(a.acknowledged_at) FROM alerts a WHERE a.incident_id = incidents.id)
  WHERE acknowledged_by IS NULL
    AND EXISTS (SELECT 1 FROM alerts a WHERE a.incident_id = incidents.id)
    AND NOT EXISTS (SELECT 1 FROM alerts a WHERE a.incident_id = incidents.id
                    AND a.acknowledged_by IS NULL);
)sql",
};

// "x,y,w,h" <-> the box.
std::string BoxText(const std::array<double, 4>& b) {
  char text[128];
  std::snprintf(text, sizeof(text), "%.3f,%.3f,%.3f,%.3f", b[0], b[1], b[2], b[3]);
  return text;
}
std::array<double, 4> ParseBox(const std::string& text) {
  std::array<double, 4> b{};
  std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf", &b[0], &b[1], &b[2], &b[3]);
  return b;
}

[[noreturn]] void Fail(sqlite3* db, const std::string& what) {
  throw std::runtime_error("sqlite: " + what + ": " + (db ? sqlite3_errmsg(db) : "no database"));
}

// Free space for an unprivileged writer on the file system holding `dir`,
// bytes; -1 when it cannot be told (no directory: an in-memory store).
std::int64_t FreeBytes(const std::string& dir) {
  struct statvfs fs {};
  if (dir.empty() || statvfs(dir.c_str(), &fs) != 0) return -1;
  return static_cast<std::int64_t>(fs.f_bavail) * static_cast<std::int64_t>(fs.f_frsize);
}

void Exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    std::string text = message ? message : "unknown error";
    sqlite3_free(message);
    // One line of the statement: an error message stays one line.
    std::string statement(sql);
    const std::size_t eol = statement.find('\n');
    if (eol != std::string::npos) statement = statement.substr(0, eol) + " ...";
    throw std::runtime_error(std::string("sqlite: ") + text + " in: " + statement);
  }
}

// A prepared statement with positional binds (1-based, as SQLite).
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) Fail(db, sql);
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() { sqlite3_finalize(stmt_); }

  Statement& Bind(int i, double v) { return Check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& Bind(int i, std::int64_t v) { return Check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& Bind(int i, int v) { return Check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& Bind(int i, const std::string& v) {
    return Check(
        sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& BindBlob(int i, const void* data, int size) {
    return Check(sqlite3_bind_blob(stmt_, i, data, size, SQLITE_TRANSIENT));
  }
  Statement& BindNull(int i) { return Check(sqlite3_bind_null(stmt_, i)); }

  // True while there is a row.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail(db_, sqlite3_sql(stmt_));
  }
  void Run() {
    while (Step()) {
    }
  }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  double Double(int c) const { return sqlite3_column_double(stmt_, c); }
  std::int64_t Int(int c) const { return sqlite3_column_int64(stmt_, c); }
  bool IsNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  std::string Text(int c) const {
    const auto* p = sqlite3_column_text(stmt_, c);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)))
             : std::string();
  }
  const void* Blob(int c, int* size) const {
    *size = sqlite3_column_bytes(stmt_, c);
    return sqlite3_column_blob(stmt_, c);
  }

 private:
  Statement& Check(int rc) {
    if (rc != SQLITE_OK) Fail(db_, "bind");
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back when an exception leaves the scope.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { Exec(db_, "BEGIN IMMEDIATE"); }
  void Commit() {
    Exec(db_, "COMMIT");
    done_ = true;
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

class SqliteStore final : public Store {
 public:
  explicit SqliteStore(const SqliteStoreOptions& options) : options_(options) {
    options_.Check();
    const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX;
    if (sqlite3_open_v2(options_.path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw InputError(options_.path + ": cannot open database: " + message);
    }
    try {
      sqlite3_busy_timeout(db_, 5000);
      RefuseForeignDatabase();  // before anything writes to the file
      Exec(db_, "PRAGMA journal_mode=WAL");
      // NORMAL in WAL mode: a committed transaction survives a killed process;
      // only a power loss may lose the last commits.
      Exec(db_, "PRAGMA synchronous=NORMAL");
      Exec(db_, "PRAGMA foreign_keys=ON");
      Migrate();
    } catch (const std::runtime_error& e) {
      sqlite3_close(db_);
      throw InputError(options_.path + ": " + e.what());
    }
    if (options_.media_dir.empty() && options_.path != ":memory:")
      options_.media_dir = options_.path + ".media";
    if (!options_.media_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(options_.media_dir, ec);
      if (ec) {
        sqlite3_close(db_);
        throw InputError(options_.media_dir +
                         ": cannot create the media directory: " + ec.message());
      }
    }
    writer_ = std::thread([this] { WriterLoop(); });
    if (!options_.media_dir.empty()) ReconcileMedia();
  }

  ~SqliteStore() override {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      stop_ = true;
    }
    queue_cv_.notify_all();
    writer_.join();
    sqlite3_close(db_);
  }

  // ---- track points ------------------------------------------------------
  void AppendTrackPoints(std::vector<TrackPointRecord> points) override {
    if (points.empty()) return;
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (queued_points_ + points.size() > options_.max_queued_points) {
        dropped_points_ += static_cast<std::int64_t>(points.size());
        return;
      }
      queued_points_ += points.size();
      wake = queued_points_ >= options_.max_batch;
      pending_points_.push_back(std::move(points));
    }
    if (wake) queue_cv_.notify_one();
  }

  void Flush() override {
    Write([](sqlite3*) {});
  }

  std::vector<TrackPointRecord> TrackPoints(double from, double to, std::optional<TrackId> track_id,
                                            std::size_t limit) override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_,
                "SELECT track_id, t, x, y, z, vx, vy, vz, covariance, state, class, class_score "
                "FROM track_points "
                "WHERE t >= ?1 AND t <= ?2 AND (?3 IS NULL OR track_id = ?3) "
                "ORDER BY t, track_id LIMIT ?4");
    q.Bind(1, from).Bind(2, to).Bind(4, static_cast<std::int64_t>(limit));
    if (track_id) {
      q.Bind(3, static_cast<std::int64_t>(*track_id));
    } else {
      q.BindNull(3);
    }
    std::vector<TrackPointRecord> points;
    while (q.Step()) {
      TrackPointRecord p;
      p.track_id = q.Int(0);
      p.t = q.Double(1);
      for (int i = 0; i < 3; ++i) p.position[i] = q.Double(2 + i);
      for (int i = 0; i < 3; ++i) p.velocity[i] = q.Double(5 + i);
      int size = 0;
      const void* blob = q.Blob(8, &size);
      if (size == static_cast<int>(sizeof(p.covariance))) {
        std::memcpy(p.covariance.data(), blob, sizeof(p.covariance));
      }
      p.state = q.Text(9);
      if (!ParseTargetClass(q.Text(10), &p.target_class)) p.target_class = TargetClass::kUnknown;
      p.class_score = q.Double(11);
      points.push_back(std::move(p));
    }
    return points;
  }

  // ---- rig ---------------------------------------------------------------
  std::int64_t AddRigVersion(const std::string& json, const std::string& changed_by,
                             double at) override {
    std::int64_t id = 0;
    Write([&](sqlite3* db) {
      Exec(db, "UPDATE rig_versions SET active = 0 WHERE active = 1");
      Statement(db,
                "INSERT INTO rig_versions(json, active, changed_by, changed_at) "
                "VALUES (?1, 1, ?2, ?3)")
          .Bind(1, json)
          .Bind(2, changed_by)
          .Bind(3, at)
          .Run();
      id = sqlite3_last_insert_rowid(db);
    });
    return id;
  }

  std::optional<RigVersion> ActiveRig() override {
    auto all = QueryRigs("WHERE active = 1");
    if (all.empty()) return std::nullopt;
    return all.front();
  }
  std::vector<RigVersion> RigVersions() override { return QueryRigs(""); }

  // ---- calibration reports -------------------------------------------------
  std::int64_t AddCalibrationReport(const CalibrationReport& report) override {
    std::int64_t id = 0;
    Write([&](sqlite3* db) {
      Statement(db, "INSERT INTO calibration_reports(created_at, kind, json) VALUES (?1,?2,?3)")
          .Bind(1, report.created_at)
          .Bind(2, report.kind)
          .Bind(3, report.json)
          .Run();
      id = sqlite3_last_insert_rowid(db);
    });
    return id;
  }

  std::vector<CalibrationReport> CalibrationReports() override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_, "SELECT id, created_at, kind, json FROM calibration_reports ORDER BY id");
    std::vector<CalibrationReport> reports;
    while (q.Step()) reports.push_back({q.Int(0), q.Double(1), q.Text(2), q.Text(3)});
    return reports;
  }

  // ---- alerts --------------------------------------------------------------
  std::int64_t AddAlert(const AlertRecord& alert) override {
    std::int64_t id = 0;
    Write([&](sqlite3* db) {
      const std::int64_t incident = IncidentForAlert(db, alert, WallNow());
      Statement insert(db,
                       "INSERT INTO alerts(t, kind, track_id, zone, message, incident_id, x, y, z) "
                       "VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9)");
      insert.Bind(1, alert.t)
          .Bind(2, alert.kind)
          .Bind(3, static_cast<std::int64_t>(alert.track_id))
          .Bind(4, alert.zone)
          .Bind(5, alert.message)
          .Bind(6, incident);
      for (int k = 0; k < 3; ++k) {
        if (alert.position)
          insert.Bind(7 + k, (*alert.position)[k]);
        else
          insert.BindNull(7 + k);
      }
      insert.Run();
      id = sqlite3_last_insert_rowid(db);
    });
    return id;
  }

  std::optional<AlertRecord> GetAlert(std::int64_t id) override {
    auto alerts = QueryAlerts("WHERE id = ?1", id, 1);
    if (alerts.empty()) return std::nullopt;
    return alerts.front();
  }

  std::vector<AlertRecord> Alerts(std::size_t limit) override {
    return QueryAlerts("WHERE ?1 IS NOT NULL", 0, limit);
  }

  AckResult AcknowledgeAlert(std::int64_t id, const std::string& by, double at) override {
    // The incident of the last open alert is acknowledged with it.
    return AcknowledgeRow(
        "alerts", id, by, at,
        "UPDATE incidents SET acknowledged_by = ?2, acknowledged_at = ?3 "
        "WHERE id = (SELECT incident_id FROM alerts WHERE id = ?1) AND acknowledged_by IS NULL "
        "AND NOT EXISTS (SELECT 1 FROM alerts a WHERE a.incident_id = incidents.id "
        "AND a.acknowledged_by IS NULL)");
  }

  // ---- zones ---------------------------------------------------------------
  void PutZone(const ZoneRecord& zone) override {
    Write([&](sqlite3* db) {
      Statement(db,
                "INSERT OR REPLACE INTO zones(id, json, updated_by, updated_at) "
                "VALUES (?1,?2,?3,?4)")
          .Bind(1, zone.id)
          .Bind(2, zone.json)
          .Bind(3, zone.updated_by)
          .Bind(4, zone.updated_at)
          .Run();
    });
  }

  std::vector<ZoneRecord> Zones() override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_, "SELECT id, json, updated_by, updated_at FROM zones ORDER BY id");
    std::vector<ZoneRecord> zones;
    while (q.Step()) zones.push_back({q.Text(0), q.Text(1), q.Text(2), q.Double(3)});
    return zones;
  }

  bool DeleteZone(const std::string& id) override {
    return ChangeRow("DELETE FROM zones WHERE id = ?1", id);
  }

  // ---- tokens --------------------------------------------------------------
  std::int64_t AddToken(const std::string& hash_hex, const std::string& role,
                        const std::string& label, double at) override {
    std::int64_t id = 0;
    Write([&](sqlite3* db) {
      Statement(db, "INSERT INTO tokens(hash, role, label, created_at) VALUES (?1,?2,?3,?4)")
          .Bind(1, hash_hex)
          .Bind(2, role)
          .Bind(3, label)
          .Bind(4, at)
          .Run();
      id = sqlite3_last_insert_rowid(db);
    });
    return id;
  }

  std::optional<TokenRecord> FindToken(const std::string& hash_hex) override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_,
                "SELECT id, role, label, created_at FROM tokens "
                "WHERE hash = ?1 AND revoked_at IS NULL");
    q.Bind(1, hash_hex);
    if (!q.Step()) return std::nullopt;
    return TokenRecord{q.Int(0), q.Text(1), q.Text(2), q.Double(3), false};
  }

  std::vector<TokenRecord> Tokens() override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_,
                "SELECT id, role, label, created_at, revoked_at IS NOT NULL FROM tokens "
                "ORDER BY id");
    std::vector<TokenRecord> tokens;
    while (q.Step()) tokens.push_back({q.Int(0), q.Text(1), q.Text(2), q.Double(3), q.Int(4) != 0});
    return tokens;
  }

  bool RevokeToken(std::int64_t id, double at) override {
    return ChangeRow("UPDATE tokens SET revoked_at = ?2 WHERE id = ?1 AND revoked_at IS NULL", id,
                     at);
  }

  // ---- audit ---------------------------------------------------------------
  void Audit(const std::string& actor, const std::string& action, const std::string& detail,
             double at) override {
    Write([&](sqlite3* db) {
      Statement(db, "INSERT INTO audit_log(at, actor, action, detail) VALUES (?1,?2,?3,?4)")
          .Bind(1, at)
          .Bind(2, actor)
          .Bind(3, action)
          .Bind(4, detail)
          .Run();
    });
  }

  std::vector<AuditEntry> AuditLog(std::size_t limit) override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_,
                "SELECT id, at, actor, action, detail FROM audit_log ORDER BY id DESC LIMIT ?1");
    q.Bind(1, static_cast<std::int64_t>(limit));
    std::vector<AuditEntry> entries;
    while (q.Step()) entries.push_back({q.Int(0), q.Double(1), q.Text(2), q.Text(3), q.Text(4)});
    return entries;
  }

  // ---- incidents and media -------------------------------------------------
  MediaRecord AddMedia(TrackId track_id, double t, const NewMedia& media, double at) override {
    if (options_.media_dir.empty())
      throw std::runtime_error("store: no media directory (an in-memory database without one)");
    MediaRecord record = media.meta;
    record.bytes = static_cast<std::int64_t>(media.data.size());
    record.sha256 = Sha256Hex(media.data);
    record.created_at = at;
    record.track_id = track_id;
    std::string written;  // removed again when the row is not committed
    try {
      Write([&](sqlite3* db) {
        record.incident_id = IncidentForMedia(db, track_id, t, at);
        record.file =
            MediaFileName(record.incident_id, record.camera, record.kind, media.extension);
        written = MediaPathOf(record.file);
        // The file first (temporary name, fsync, rename), then its row: a
        // crash in between leaves a file without a row, which the startup
        // check removes; never a row without a file.
        WriteFileAtomically(written, [&](std::ostream& out) {
          out.write(media.data.data(), static_cast<std::streamsize>(media.data.size()));
        });
        Statement(db,
                  "INSERT INTO media(incident_id, camera, kind, content_type, file, bytes, sha256, "
                  "t, duration_s, frames, width, height, box, created_at, track_id) "
                  "VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15)")
            .Bind(1, record.incident_id)
            .Bind(2, record.camera)
            .Bind(3, record.kind)
            .Bind(4, record.content_type)
            .Bind(5, record.file)
            .Bind(6, record.bytes)
            .Bind(7, record.sha256)
            .Bind(8, record.t)
            .Bind(9, record.duration_s)
            .Bind(10, record.frames)
            .Bind(11, record.width)
            .Bind(12, record.height)
            .Bind(13, BoxText(record.box))
            .Bind(14, at)
            .Bind(15, static_cast<std::int64_t>(track_id))
            .Run();
        record.id = sqlite3_last_insert_rowid(db);
      });
    } catch (...) {
      if (!written.empty()) {
        std::error_code ec;
        std::filesystem::remove(written, ec);
      }
      throw;
    }
    return record;
  }

  std::vector<IncidentRecord> Incidents(const IncidentFilter& filter) override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_, (std::string(kIncidentSelect) +
                      "WHERE (?1 IS NULL OR i.track_id = ?1 OR EXISTS (SELECT 1 FROM alerts a "
                      "WHERE a.incident_id = i.id AND a.track_id = ?1)) "
                      "AND (?2 IS NULL OR i.last_t >= ?2) "
                      "AND (?3 IS NULL OR i.first_t <= ?3) "
                      "AND (?4 IS NULL OR (i.acknowledged_by IS NOT NULL) = ?4) "
                      "ORDER BY i.last_t DESC, i.id DESC LIMIT ?5")
                         .c_str());
    if (filter.track_id) q.Bind(1, static_cast<std::int64_t>(*filter.track_id));
    if (filter.from) q.Bind(2, *filter.from);
    if (filter.to) q.Bind(3, *filter.to);
    if (filter.acknowledged) q.Bind(4, *filter.acknowledged ? 1 : 0);
    q.Bind(5, static_cast<std::int64_t>(filter.limit));
    std::vector<IncidentRecord> out;
    while (q.Step()) out.push_back(ReadIncident(q));
    return out;
  }

  std::optional<IncidentRecord> GetIncident(std::int64_t id) override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement q(db_, (std::string(kIncidentSelect) + "WHERE i.id = ?1").c_str());
    q.Bind(1, id);
    if (!q.Step()) return std::nullopt;
    return ReadIncident(q);
  }

  std::vector<AlertRecord> IncidentAlerts(std::int64_t id) override {
    return QueryAlerts("WHERE incident_id = ?1", id, 100000, true);
  }

  std::vector<MediaRecord> IncidentMedia(std::int64_t id) override {
    return QueryMedia("WHERE incident_id = ?1 ORDER BY camera, kind, id", id);
  }

  std::optional<MediaRecord> GetMedia(std::int64_t id) override {
    auto media = QueryMedia("WHERE id = ?1", id);
    if (media.empty()) return std::nullopt;
    return media.front();
  }

  std::string MediaPath(const MediaRecord& media) override {
    if (options_.media_dir.empty() || !IsPlainFileName(media.file))
      throw std::runtime_error("store: medium " + std::to_string(media.id) + " has no valid file");
    return MediaPathOf(media.file);
  }

  AckResult AcknowledgeIncident(std::int64_t id, const std::string& by, double at) override {
    // Its open alerts with it.
    return AcknowledgeRow("incidents", id, by, at,
                          "UPDATE alerts SET acknowledged_by = ?2, acknowledged_at = ?3 "
                          "WHERE incident_id = ?1 AND acknowledged_by IS NULL");
  }

  bool SetIncidentNotes(std::int64_t id, const std::string& notes) override {
    return ChangeRow("UPDATE incidents SET notes = ?2 WHERE id = ?1", id, notes);
  }

  bool MarkIncidentExported(std::int64_t id, double at) override {
    return ChangeRow("UPDATE incidents SET exported_at = ?2 WHERE id = ?1", id, at);
  }

  bool DeleteIncident(std::int64_t id) override {
    bool deleted = false;
    std::vector<std::string> files;
    Write([&](sqlite3* db) {
      files = MediaFiles(db, "WHERE incident_id = ?1", id);
      Statement(db, "DELETE FROM media WHERE incident_id = ?1").Bind(1, id).Run();
      Statement(db, "UPDATE alerts SET incident_id = NULL WHERE incident_id = ?1")
          .Bind(1, id)
          .Run();
      Statement(db, "DELETE FROM incidents WHERE id = ?1").Bind(1, id).Run();
      deleted = sqlite3_changes(db) > 0;
    });
    RemoveFiles(files);  // after the commit: a crash leaves orphans, never missing files
    return deleted;
  }

  MediaRetentionResult ApplyMediaRetention(const MediaRetentionPolicy& policy,
                                           double now) override {
    policy.Check();
    MediaRetentionResult result;
    std::vector<std::string> files;
    Write([&](sqlite3* db) {
      std::vector<std::int64_t> doomed;
      {
        Statement q(db, "SELECT id, bytes FROM media WHERE created_at < ?1");
        q.Bind(1, now - policy.max_age_s);
        while (q.Step()) {
          doomed.push_back(q.Int(0));
          result.freed_bytes += q.Int(1);
        }
      }
      std::int64_t total = 0;
      {
        Statement q(db, "SELECT COALESCE(SUM(bytes), 0) FROM media");
        if (q.Step()) total = q.Int(0) - result.freed_bytes;
      }
      // What must go beyond the aged: the media above the size cap, or what
      // the disk lacks to its free-space floor, whichever is more.
      std::int64_t excess = total - policy.max_bytes;
      if (policy.min_free_bytes > 0) {
        const std::int64_t free_bytes = FreeBytes(options_.media_dir);
        if (free_bytes >= 0)
          excess = std::max(excess, policy.min_free_bytes - free_bytes - result.freed_bytes);
      }
      if (excess > 0) {
        // Oldest first, skipping the protected: acknowledged, not exported since.
        Statement q(db,
                    "SELECT m.id, m.bytes FROM media m JOIN incidents i ON i.id = m.incident_id "
                    "WHERE m.created_at >= ?1 AND NOT (i.acknowledged_by IS NOT NULL AND "
                    "(i.exported_at IS NULL OR i.exported_at < i.acknowledged_at)) "
                    "ORDER BY m.created_at, m.id");
        q.Bind(1, now - policy.max_age_s);
        while (excess > 0 && q.Step()) {
          doomed.push_back(q.Int(0));
          excess -= q.Int(1);
          result.freed_bytes += q.Int(1);
        }
      }
      Statement file(db, "SELECT file FROM media WHERE id = ?1");
      Statement drop(db, "DELETE FROM media WHERE id = ?1");
      for (std::int64_t id : doomed) {
        file.Bind(1, id);
        if (file.Step()) files.push_back(file.Text(0));
        file.Reset();
        drop.Bind(1, id).Run();
        drop.Reset();
      }
      result.deleted_media = static_cast<std::int64_t>(doomed.size());
      // An incident whose last medium went, and that is past the age limit.
      Statement(db,
                "UPDATE alerts SET incident_id = NULL WHERE incident_id IN (SELECT id FROM "
                "incidents WHERE created_at < ?1 AND id NOT IN (SELECT incident_id FROM media))")
          .Bind(1, now - policy.max_age_s)
          .Run();
      Statement(db,
                "DELETE FROM incidents WHERE created_at < ?1 AND "
                "id NOT IN (SELECT incident_id FROM media)")
          .Bind(1, now - policy.max_age_s)
          .Run();
      result.deleted_incidents = sqlite3_changes(db);
    });
    RemoveFiles(files);
    return result;
  }

  MediaReconcileResult ReconcileMedia() override {
    MediaReconcileResult result;
    if (options_.media_dir.empty()) return result;
    std::vector<std::string> orphans;
    Write([&](sqlite3* db) {
      std::set<std::string> known;
      std::vector<std::int64_t> missing;
      Statement q(db, "SELECT id, file FROM media");
      while (q.Step()) {
        known.insert(q.Text(1));
        std::error_code ec;
        if (!IsPlainFileName(q.Text(1)) ||
            !std::filesystem::is_regular_file(MediaPathOf(q.Text(1)), ec))
          missing.push_back(q.Int(0));
      }
      Statement drop(db, "DELETE FROM media WHERE id = ?1");
      for (std::int64_t id : missing) {
        drop.Bind(1, id).Run();
        drop.Reset();
      }
      result.missing_files = static_cast<std::int64_t>(missing.size());
      for (const std::string& name : ListFiles(options_.media_dir))
        if (known.count(name) == 0) orphans.push_back(name);
      result.orphan_files = static_cast<std::int64_t>(orphans.size());
    });
    RemoveFiles(orphans);
    return result;
  }

  // ---- retention -----------------------------------------------------------
  RetentionResult ApplyRetention(const RetentionPolicy& policy, double now) override {
    policy.Check();
    RetentionResult result;
    Write([&](sqlite3* db) {
      // Protected tier: every point of a track an alert refers to.
      Statement thin(db,
                     "DELETE FROM track_points WHERE t < ?1 "
                     "AND track_id NOT IN (SELECT track_id FROM alerts) "
                     "AND rowid NOT IN (SELECT MIN(rowid) FROM track_points WHERE t < ?1 "
                     "GROUP BY track_id, CAST(t / ?2 AS INTEGER))");
      thin.Bind(1, now - policy.thin_after_s).Bind(2, policy.thin_interval_s).Run();
      result.thinned = sqlite3_changes(db);
      Statement drop(db,
                     "DELETE FROM track_points WHERE t < ?1 "
                     "AND track_id NOT IN (SELECT track_id FROM alerts)");
      drop.Bind(1, now - policy.delete_after_s).Run();
      result.deleted = sqlite3_changes(db);
      Exec(db, "DELETE FROM tracks WHERE id NOT IN (SELECT DISTINCT track_id FROM track_points)");
    });
    return result;
  }

  StoreStats Stats() override {
    StoreStats stats;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      stats.queued_points = static_cast<std::int64_t>(queued_points_);
      stats.written_points = written_points_;
      stats.dropped_points = dropped_points_;
      stats.batches = batches_;
    }
    std::lock_guard<std::mutex> lock(db_mutex_);
    Statement pages(db_, "SELECT page_count * page_size FROM pragma_page_count, pragma_page_size");
    if (pages.Step()) stats.db_bytes = pages.Int(0);
    const char* file = sqlite3_db_filename(db_, "main");
    if (file != nullptr && file[0] != '\0') {
      std::string dir = file;
      const auto slash = dir.rfind('/');
      dir = slash == std::string::npos ? "." : dir.substr(0, slash + 1);
      stats.disk_free_bytes = FreeBytes(dir);
    }
    Statement media(db_, "SELECT COUNT(*), COALESCE(SUM(bytes), 0) FROM media");
    if (media.Step()) {
      stats.media_count = media.Int(0);
      stats.media_bytes = media.Int(1);
    }
    return stats;
  }

  int SchemaVersion() override {
    std::lock_guard<std::mutex> lock(db_mutex_);
    return ReadSchemaVersion();
  }

 private:
  // Runs one statement in a write transaction, `key` bound to ?1 and
  // `values` to ?2, ?3, ...; true if it changed a row.
  template <typename Key, typename... Values>
  bool ChangeRow(const char* sql, const Key& key, const Values&... values) {
    bool changed = false;
    Write([&](sqlite3* db) {
      Statement statement(db, sql);
      statement.Bind(1, key);
      int i = 2;
      (statement.Bind(i++, values), ...);
      statement.Run();
      changed = sqlite3_changes(db) > 0;
    });
    return changed;
  }

  // Marks row `id` of `table` (alerts and incidents both have
  // acknowledged_by/acknowledged_at) acknowledged; the first acknowledgement
  // is kept. `then` (?1 id, ?2 by, ?3 at) runs in the same transaction after
  // a new acknowledgement: the other side of the alert/incident rule.
  AckResult AcknowledgeRow(const std::string& table, std::int64_t id, const std::string& by,
                           double at, const char* then) {
    const std::string select =
        "SELECT acknowledged_by IS NOT NULL FROM " + table + " WHERE id = ?1";
    const std::string update =
        "UPDATE " + table + " SET acknowledged_by = ?2, acknowledged_at = ?3 WHERE id = ?1";
    AckResult result = AckResult::kNotFound;
    Write([&](sqlite3* db) {
      Statement q(db, select.c_str());
      q.Bind(1, id);
      if (!q.Step()) return;
      if (q.Int(0) != 0) {
        result = AckResult::kAlreadyAcknowledged;
        return;
      }
      Statement(db, update.c_str()).Bind(1, id).Bind(2, by).Bind(3, at).Run();
      Statement(db, then).Bind(1, id).Bind(2, by).Bind(3, at).Run();
      result = AckResult::kAcknowledged;
    });
    return result;
  }

  static constexpr const char* kIncidentSelect =
      "SELECT i.id, i.track_id, i.first_t, i.last_t, i.created_at, "
      "(SELECT COUNT(*) FROM alerts a WHERE a.incident_id = i.id), "
      "(SELECT COUNT(*) FROM media m WHERE m.incident_id = i.id), "
      "(SELECT COALESCE(SUM(bytes), 0) FROM media m WHERE m.incident_id = i.id), "
      "i.acknowledged_by, i.acknowledged_at, i.notes, i.exported_at, "
      "(SELECT group_concat(DISTINCT a.track_id) FROM alerts a WHERE a.incident_id = i.id) "
      "FROM incidents i ";

  static IncidentRecord ReadIncident(const Statement& q) {
    IncidentRecord r;
    r.id = q.Int(0);
    r.track_id = q.Int(1);
    r.first_t = q.Double(2);
    r.last_t = q.Double(3);
    r.created_at = q.Double(4);
    r.alert_count = q.Int(5);
    r.media_count = q.Int(6);
    r.media_bytes = q.Int(7);
    if (!q.IsNull(8)) {
      r.acknowledged_by = q.Text(8);
      r.acknowledged_at = q.Double(9);
    }
    r.notes = q.Text(10);
    if (!q.IsNull(11)) r.exported_at = q.Double(11);
    std::set<TrackId> tracks{r.track_id};
    std::istringstream list(q.IsNull(12) ? std::string() : q.Text(12));
    for (std::string id; std::getline(list, id, ',');) tracks.insert(std::stoll(id));
    r.track_ids.assign(tracks.begin(), tracks.end());
    return r;
  }

  // The incident a new alert goes into (IncidentGrouping: the track's open
  // incident, else an open one with an alert of another track close in time
  // and space, else a new one); its span grows to cover the alert. On the
  // writer thread.
  std::int64_t IncidentForAlert(sqlite3* db, const AlertRecord& alert, double at) {
    std::optional<std::int64_t> id = OpenTrackIncident(db, alert.track_id, alert.t);
    const IncidentGrouping& g = options_.incidents;
    if (!id && alert.position && g.join_window_s > 0) {
      const auto& p = *alert.position;
      Statement q(db,
                  "SELECT a.incident_id FROM alerts a JOIN incidents i ON i.id = a.incident_id "
                  "WHERE i.acknowledged_by IS NULL AND a.x IS NOT NULL "
                  "AND a.t >= ?1 - ?5 AND a.t <= ?1 + ?5 "
                  "AND (a.x - ?2) * (a.x - ?2) + (a.y - ?3) * (a.y - ?3) + (a.z - ?4) * (a.z - ?4) "
                  "<= ?6 * ?6 ORDER BY abs(a.t - ?1), a.id DESC LIMIT 1");
      q.Bind(1, alert.t).Bind(2, p[0]).Bind(3, p[1]).Bind(4, p[2]);
      q.Bind(5, g.join_window_s).Bind(6, g.join_radius_m);
      if (q.Step()) id = q.Int(0);
    }
    if (!id) return NewIncident(db, alert.track_id, alert.t, at);
    ExtendIncident(db, *id, alert.t);
    return *id;
  }

  // The incident of a medium of the alert of `track_id` at t: that alert's
  // (even when acknowledged since), else the track's open one, else a new
  // one (the alert could not be stored).
  std::int64_t IncidentForMedia(sqlite3* db, TrackId track_id, double t, double at) {
    Statement q(db,
                "SELECT incident_id FROM alerts WHERE track_id = ?1 AND incident_id IS NOT NULL "
                "AND abs(t - ?2) <= 1e-6 ORDER BY id DESC LIMIT 1");
    q.Bind(1, static_cast<std::int64_t>(track_id)).Bind(2, t);
    std::optional<std::int64_t> id;
    if (q.Step()) id = q.Int(0);
    if (!id) id = OpenTrackIncident(db, track_id, t);
    if (!id) return NewIncident(db, track_id, t, at);
    ExtendIncident(db, *id, t);
    return *id;
  }

  // The open incident holding the track (an alert of it, or opened by its
  // medium) whose span is within the gap of t.
  std::optional<std::int64_t> OpenTrackIncident(sqlite3* db, TrackId track_id, double t) {
    Statement q(db,
                "SELECT i.id FROM incidents i WHERE i.acknowledged_by IS NULL "
                "AND ?2 >= i.first_t - ?3 AND ?2 <= i.last_t + ?3 AND (i.track_id = ?1 OR "
                "EXISTS (SELECT 1 FROM alerts a WHERE a.incident_id = i.id AND a.track_id = ?1)) "
                "ORDER BY i.id DESC LIMIT 1");
    q.Bind(1, static_cast<std::int64_t>(track_id)).Bind(2, t).Bind(3, options_.incidents.gap_s);
    if (!q.Step()) return std::nullopt;
    return q.Int(0);
  }

  static void ExtendIncident(sqlite3* db, std::int64_t id, double t) {
    Statement(db,
              "UPDATE incidents SET first_t = min(first_t, ?2), last_t = max(last_t, ?2) "
              "WHERE id = ?1")
        .Bind(1, id)
        .Bind(2, t)
        .Run();
  }

  static std::int64_t NewIncident(sqlite3* db, TrackId track_id, double t, double at) {
    Statement(db,
              "INSERT INTO incidents(track_id, first_t, last_t, created_at) VALUES (?1,?2,?2,?3)")
        .Bind(1, static_cast<std::int64_t>(track_id))
        .Bind(2, t)
        .Bind(3, at)
        .Run();
    return sqlite3_last_insert_rowid(db);
  }

  std::vector<MediaRecord> QueryMedia(const std::string& where, std::int64_t arg) {
    std::lock_guard<std::mutex> lock(db_mutex_);
    const std::string sql =
        "SELECT id, incident_id, camera, kind, content_type, file, bytes, sha256, t, duration_s, "
        "frames, width, height, box, created_at, track_id FROM media " +
        where;
    Statement q(db_, sql.c_str());
    q.Bind(1, arg);
    std::vector<MediaRecord> out;
    while (q.Step()) {
      MediaRecord m;
      m.id = q.Int(0);
      m.incident_id = q.Int(1);
      m.camera = q.Text(2);
      m.kind = q.Text(3);
      m.content_type = q.Text(4);
      m.file = q.Text(5);
      m.bytes = q.Int(6);
      m.sha256 = q.Text(7);
      m.t = q.Double(8);
      m.duration_s = q.Double(9);
      m.frames = static_cast<int>(q.Int(10));
      m.width = static_cast<int>(q.Int(11));
      m.height = static_cast<int>(q.Int(12));
      m.box = ParseBox(q.Text(13));
      m.created_at = q.Double(14);
      if (!q.IsNull(15)) m.track_id = q.Int(15);
      out.push_back(std::move(m));
    }
    return out;
  }

  static std::vector<std::string> MediaFiles(sqlite3* db, const std::string& where,
                                             std::int64_t arg) {
    Statement q(db, ("SELECT file FROM media " + where).c_str());
    q.Bind(1, arg);
    std::vector<std::string> files;
    while (q.Step()) files.push_back(q.Text(0));
    return files;
  }

  std::string MediaPathOf(const std::string& name) const {
    return (std::filesystem::path(options_.media_dir) / name).string();
  }

  void RemoveFiles(const std::vector<std::string>& names) const {
    for (const std::string& name : names) {
      if (!IsPlainFileName(name)) continue;
      std::error_code ec;
      std::filesystem::remove(MediaPathOf(name), ec);
    }
  }

  static double WallNow() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }

  using Task = std::function<void(sqlite3*)>;
  struct PendingTask {
    Task task;
    std::promise<void> done;
  };

  int ReadSchemaVersion() {
    Statement q(db_, "SELECT COALESCE(MAX(version), 0) FROM schema_version");
    return q.Step() ? static_cast<int>(q.Int(0)) : 0;
  }

  // A file with tables but no schema_version is another program's database
  // (or a wrong --db path): refused as it is, not "migrated" into ours.
  void RefuseForeignDatabase() {
    Statement q(db_,
                "SELECT name FROM sqlite_master WHERE type = 'table' "
                "AND name NOT LIKE 'sqlite_%' ORDER BY name");
    std::vector<std::string> tables;
    while (q.Step()) {
      if (q.Text(0) == "schema_version") return;
      tables.push_back(q.Text(0));
    }
    if (tables.empty()) return;  // a new, empty database
    std::string names;
    for (std::size_t i = 0; i < tables.size() && i < 5; ++i) names += (i ? ", " : "") + tables[i];
    if (tables.size() > 5) names += ", ...";
    throw std::runtime_error("not a Skywatch database (tables " + names +
                             ", no schema_version); refusing to change it");
  }

  void Migrate() {
    Exec(db_,
         "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL, "
         "applied_at REAL NOT NULL DEFAULT (unixepoch('now')))");
    const int current = ReadSchemaVersion();
    const int latest = static_cast<int>(kMigrations.size());
    if (current > latest) {
      throw std::runtime_error("schema version " + std::to_string(current) +
                               " is newer than this build knows (" + std::to_string(latest) +
                               "); refusing to open");
    }
    for (int v = current; v < latest; ++v) {
      Transaction tx(db_);
      Exec(db_, kMigrations[static_cast<std::size_t>(v)]);
      Statement(db_, "INSERT INTO schema_version(version) VALUES (?1)").Bind(1, v + 1).Run();
      tx.Commit();
    }
  }

  std::vector<RigVersion> QueryRigs(const std::string& where) {
    std::lock_guard<std::mutex> lock(db_mutex_);
    const std::string sql = "SELECT id, json, active, changed_by, changed_at FROM rig_versions " +
                            where + " ORDER BY id";
    Statement q(db_, sql.c_str());
    std::vector<RigVersion> rigs;
    while (q.Step()) rigs.push_back({q.Int(0), q.Text(1), q.Int(2) != 0, q.Text(3), q.Double(4)});
    return rigs;
  }

  std::vector<AlertRecord> QueryAlerts(const std::string& where, std::int64_t arg,
                                       std::size_t limit, bool ascending = false) {
    std::lock_guard<std::mutex> lock(db_mutex_);
    const std::string sql =
        "SELECT id, t, kind, track_id, zone, message, acknowledged_by, acknowledged_at, "
        "incident_id, x, y, z FROM alerts " +
        where + (ascending ? " ORDER BY id" : " ORDER BY id DESC") + " LIMIT ?2";
    Statement q(db_, sql.c_str());
    q.Bind(1, arg).Bind(2, static_cast<std::int64_t>(limit));
    std::vector<AlertRecord> alerts;
    while (q.Step()) {
      AlertRecord a;
      a.id = q.Int(0);
      a.t = q.Double(1);
      a.kind = q.Text(2);
      a.track_id = q.Int(3);
      a.zone = q.Text(4);
      a.message = q.Text(5);
      if (!q.IsNull(6)) {
        a.acknowledged_by = q.Text(6);
        a.acknowledged_at = q.Double(7);
      }
      if (!q.IsNull(8)) a.incident_id = q.Int(8);
      if (!q.IsNull(9)) a.position = std::array<double, 3>{q.Double(9), q.Double(10), q.Double(11)};
      alerts.push_back(std::move(a));
    }
    return alerts;
  }

  // Runs `task` on the writer thread in its own transaction and waits.
  void Write(Task task) {
    PendingTask pending{std::move(task), {}};
    auto done = pending.done.get_future();
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (stop_) throw std::runtime_error("store is closing");
      pending_tasks_.push_back(&pending);
    }
    queue_cv_.notify_one();
    done.get();  // rethrows the task's exception
  }

  void WriterLoop() {
    using Clock = std::chrono::steady_clock;
    const auto interval = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options_.flush_interval_s));
    for (;;) {
      std::deque<std::vector<TrackPointRecord>> points;
      std::deque<PendingTask*> tasks;
      bool stopping = false;
      {
        std::unique_lock<std::mutex> lock(queue_mutex_);
        queue_cv_.wait_for(lock, interval, [this] {
          return stop_ || !pending_tasks_.empty() || queued_points_ >= options_.max_batch;
        });
        points.swap(pending_points_);
        tasks.swap(pending_tasks_);
        stopping = stop_;
      }
      WritePoints(points);
      for (PendingTask* task : tasks) RunTask(task);
      if (stopping) {
        // Anything queued during the last batch is written before closing.
        std::lock_guard<std::mutex> lock(queue_mutex_);
        if (pending_points_.empty() && pending_tasks_.empty()) return;
      }
    }
  }

  void WritePoints(const std::deque<std::vector<TrackPointRecord>>& batches) {
    std::size_t count = 0;
    for (const auto& b : batches) count += b.size();
    if (count == 0) return;
    try {
      std::lock_guard<std::mutex> lock(db_mutex_);
      Transaction tx(db_);
      Statement insert(
          db_,
          "INSERT INTO track_points(track_id, t, x, y, z, vx, vy, vz, covariance, "
          "state, class, class_score) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12)");
      Statement track(db_,
                      "INSERT INTO tracks(id, first_t, last_t) VALUES (?1, ?2, ?2) "
                      "ON CONFLICT(id) DO UPDATE SET first_t = min(first_t, excluded.first_t), "
                      "last_t = max(last_t, excluded.last_t)");
      for (const auto& batch : batches) {
        for (const auto& p : batch) {
          insert.Bind(1, static_cast<std::int64_t>(p.track_id)).Bind(2, p.t);
          for (int i = 0; i < 3; ++i) insert.Bind(3 + i, p.position[i]);
          for (int i = 0; i < 3; ++i) insert.Bind(6 + i, p.velocity[i]);
          insert.BindBlob(9, p.covariance.data(), static_cast<int>(sizeof(p.covariance)))
              .Bind(10, p.state)
              .Bind(11, std::string(TargetClassName(p.target_class)))
              .Bind(12, p.class_score)
              .Run();
          insert.Reset();
          track.Bind(1, static_cast<std::int64_t>(p.track_id)).Bind(2, p.t).Run();
          track.Reset();
        }
      }
      tx.Commit();
      std::lock_guard<std::mutex> qlock(queue_mutex_);
      written_points_ += static_cast<std::int64_t>(count);
      ++batches_;
      queued_points_ -= count;
    } catch (const std::exception&) {
      // A failed batch (disk full, I/O error) is counted as dropped, never
      // retried forever; Stats() and the health endpoint show it.
      std::lock_guard<std::mutex> qlock(queue_mutex_);
      dropped_points_ += static_cast<std::int64_t>(count);
      queued_points_ -= count;
    }
  }

  void RunTask(PendingTask* pending) {
    try {
      std::lock_guard<std::mutex> lock(db_mutex_);
      Transaction tx(db_);
      pending->task(db_);
      tx.Commit();
      pending->done.set_value();
    } catch (...) {
      pending->done.set_exception(std::current_exception());
    }
  }

  SqliteStoreOptions options_;
  sqlite3* db_ = nullptr;
  std::mutex db_mutex_;  // one connection: one user at a time

  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::vector<TrackPointRecord>> pending_points_;
  std::deque<PendingTask*> pending_tasks_;
  std::size_t queued_points_ = 0;
  std::int64_t written_points_ = 0;
  std::int64_t dropped_points_ = 0;
  std::int64_t batches_ = 0;
  bool stop_ = false;
  std::thread writer_;
};

}  // namespace

void RetentionPolicy::Check() const {
  if (!(thin_interval_s > 0))
    throw std::invalid_argument("RetentionPolicy.thin_interval_s must be > 0");
  if (!(thin_after_s >= 0))
    throw std::invalid_argument("RetentionPolicy.thin_after_s must be >= 0");
  if (!(delete_after_s >= thin_after_s)) {
    throw std::invalid_argument("RetentionPolicy.delete_after_s must be >= thin_after_s");
  }
}

void SqliteStoreOptions::Check() const {
  if (path.empty()) throw std::invalid_argument("SqliteStoreOptions.path is empty");
  if (!(flush_interval_s > 0))
    throw std::invalid_argument("SqliteStoreOptions.flush_interval_s must be > 0");
  if (max_batch == 0) throw std::invalid_argument("SqliteStoreOptions.max_batch must be > 0");
  incidents.Check();
}

void IncidentGrouping::Check() const {
  if (!(gap_s >= 0)) throw std::invalid_argument("IncidentGrouping.gap_s must be >= 0");
  if (!(join_window_s >= 0))
    throw std::invalid_argument("IncidentGrouping.join_window_s must be >= 0");
  if (!(join_radius_m >= 0))
    throw std::invalid_argument("IncidentGrouping.join_radius_m must be >= 0");
}

void MediaRetentionPolicy::Check() const {
  if (!(max_age_s > 0)) throw std::invalid_argument("MediaRetentionPolicy.max_age_s must be > 0");
  if (max_bytes < 0) throw std::invalid_argument("MediaRetentionPolicy.max_bytes must be >= 0");
  if (min_free_bytes < 0)
    throw std::invalid_argument("MediaRetentionPolicy.min_free_bytes must be >= 0");
}

std::unique_ptr<Store> OpenSqliteStore(const SqliteStoreOptions& options) {
  return std::make_unique<SqliteStore>(options);
}

int LatestSchemaVersion() { return static_cast<int>(kMigrations.size()); }

}  // namespace skywatch::db
