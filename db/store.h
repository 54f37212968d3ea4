#pragma once
// The appliance's history: SQLite behind an interface (docs/server.md).
//
// One writer thread owns every write: track points are queued without
// blocking the caller and committed in batched transactions (at most
// `flush_interval_s` after they were queued); the other writes are small and
// run on the same thread while the caller waits. Reads run on the caller's
// thread. The file is in WAL mode; the schema is created by numbered,
// forward-only migrations recorded in `schema_version`.
//
// Times: track point and alert `t` are on the rig clock (float seconds, the
// API's unit); `*_at` columns are wall-clock Unix seconds given by the caller,
// so tests can use synthetic timestamps.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/target_class.h"
#include "engine/core/types.h"

namespace skywatch::db {

struct TrackPointRecord {
  TrackId track_id = 0;
  double t = 0;
  std::array<double, 3> position{};
  std::array<double, 3> velocity{};
  std::array<double, 9> covariance{};
  std::string state;
  // The track's class then (spec "Target classes"); points stored before
  // the class existed (schema 1) read as unknown, 1.
  TargetClass target_class = TargetClass::kUnknown;
  double class_score = 1.0;
};

struct RigVersion {
  std::int64_t id = 0;
  std::string json;  // the rig file's text, as PUT
  bool active = false;
  std::string changed_by;
  double changed_at = 0;
};

struct CalibrationReport {
  std::int64_t id = 0;
  double created_at = 0;
  std::string kind;  // "intrinsics", "extrinsics", ...
  std::string json;
};

struct AlertRecord {
  std::int64_t id = 0;  // assigned by the store
  double t = 0;
  std::string kind;
  TrackId track_id = 0;
  std::string zone;
  std::string message;
  std::optional<std::string> acknowledged_by;
  double acknowledged_at = 0;
  std::int64_t incident_id = 0;  // the incident the store grouped it into
  // Where the track was when it fired (site frame, metres); none for alerts
  // stored before schema 4 or raised without a position. Alerts of other
  // tracks join an incident by it (IncidentGrouping).
  std::optional<std::array<double, 3>> position;
};

// The alerts of one track, or of tracks close in time and space (a swarm),
// grouped (issue 25, docs/evidence.md "Incidents"), with the media the engine
// captured and the operator's acknowledgement and notes.
struct IncidentRecord {
  std::int64_t id = 0;
  TrackId track_id = 0;            // the track whose alert (or medium) opened it
  std::vector<TrackId> track_ids;  // every track of its alerts and `track_id`, ascending
  double first_t = 0, last_t = 0;  // rig seconds: its first and last alert or medium
  double created_at = 0;           // wall clock
  std::int64_t alert_count = 0;
  std::int64_t media_count = 0;
  std::int64_t media_bytes = 0;
  std::optional<std::string> acknowledged_by;
  double acknowledged_at = 0;
  std::string notes;
  std::optional<double> exported_at;  // wall clock of the last export
};

// One stored file of an incident: a snapshot, crop or clip of one camera.
struct MediaRecord {
  std::int64_t id = 0;
  std::int64_t incident_id = 0;
  TrackId track_id = 0;  // the track it shows (0: stored before schema 4)
  std::string camera;
  std::string kind;  // "snapshot", "crop", "clip"
  std::string content_type;
  std::string file;  // the name inside the media directory (never a path)
  std::int64_t bytes = 0;
  std::string sha256;  // hex of the file's bytes
  double t = 0;        // rig seconds
  double duration_s = 0;
  int frames = 1;
  int width = 0, height = 0;
  std::array<double, 4> box{};  // x, y, w, h in the medium's pixels
  double created_at = 0;
};

// A medium to store: its metadata (id, incident_id, track_id, file, bytes,
// sha256 and created_at are the store's) and its bytes.
struct NewMedia {
  MediaRecord meta;
  std::string extension;  // "jpg", "webm": [a-z0-9]{1,8}
  std::string data;
};

struct IncidentFilter {
  std::optional<TrackId> track_id;  // incidents holding this track
  std::optional<double> from, to;   // rig seconds: incidents overlapping [from, to]
  std::optional<bool> acknowledged;
  std::size_t limit = 100;
};

// Media older than max_age_s (wall clock) are deleted, their incident with
// them once it has none; then, while the media exceed max_bytes, the oldest
// media of unprotected incidents. An acknowledged incident not exported since
// is protected from the size cap (never from age).
// The same goes for `min_free_bytes`: while the disk the media live on has
// less free space than that, the oldest unprotected media go (evidence is
// what fills a disk first, and a full disk also stops the track history).
struct MediaRetentionPolicy {
  double max_age_s = 30 * 24 * 3600.0;
  std::int64_t max_bytes = std::int64_t{20} << 30;
  std::int64_t min_free_bytes = 0;  // 0: no floor
  void Check() const;
};

struct MediaRetentionResult {
  std::int64_t deleted_media = 0;
  std::int64_t deleted_incidents = 0;
  std::int64_t freed_bytes = 0;
};

// What the startup check found: files without a row (a crash between the
// file's rename and the row's commit, or a temporary file) and rows without
// a file (removed by hand); both are removed.
struct MediaReconcileResult {
  std::int64_t orphan_files = 0;
  std::int64_t missing_files = 0;
};

// Which incident a new alert goes into (docs/evidence.md "Incidents"). Only
// an open (unacknowledged) incident takes new alerts:
//  1. the incident holding an alert of the same track (or opened by its
//     medium) whose span [first_t, last_t] is within `gap_s` of the alert;
//  2. else the incident holding an alert of another track at most
//     `join_window_s` before or after it and `join_radius_m` from it (both
//     alerts with a position): a swarm entering a zone is one incident;
//  3. else a new incident.
// A medium goes into the incident of its alert (same track and time), even
// an acknowledged one, else by rule 1, else a new incident.
struct IncidentGrouping {
  double gap_s = 300;
  double join_window_s = 30;  // 0: no grouping across tracks
  double join_radius_m = 100;
  void Check() const;  // std::invalid_argument naming the field
};

enum class AckResult { kAcknowledged, kAlreadyAcknowledged, kNotFound };

struct ZoneRecord {
  std::string id;
  std::string json;  // the zone's definition (prism or cylinder), as given
  std::string updated_by;
  double updated_at = 0;
};

struct TokenRecord {
  std::int64_t id = 0;
  std::string role;  // "viewer", "operator", "admin"
  std::string label;
  double created_at = 0;
  bool revoked = false;
};

struct AuditEntry {
  std::int64_t id = 0;
  double at = 0;
  std::string actor;
  std::string action;
  std::string detail;
};

// Track points older than `thin_after_s` keep one point per track per
// `thin_interval_s`; older than `delete_after_s` they are deleted. Points of a
// track that an alert refers to are the protected tier: never thinned or
// deleted.
struct RetentionPolicy {
  double thin_after_s = 24 * 3600.0;
  double thin_interval_s = 1.0;
  double delete_after_s = 30 * 24 * 3600.0;
  void Check() const;
};

struct RetentionResult {
  std::int64_t thinned = 0;
  std::int64_t deleted = 0;
};

struct StoreStats {
  std::int64_t queued_points = 0;     // waiting for the writer
  std::int64_t written_points = 0;    // committed since open
  std::int64_t dropped_points = 0;    // refused because the queue was full
  std::int64_t batches = 0;           // point transactions committed
  std::int64_t db_bytes = 0;          // size of the main database
  std::int64_t disk_free_bytes = -1;  // free space where the file lives (-1: in memory)
  std::int64_t media_bytes = 0;       // incidents' media files
  std::int64_t media_count = 0;
};

class Store {
 public:
  virtual ~Store() = default;

  // Track points: never blocks on SQLite. A full queue drops (and counts).
  virtual void AppendTrackPoints(std::vector<TrackPointRecord> points) = 0;
  // Returns once everything queued before the call is committed.
  virtual void Flush() = 0;
  // Points with from <= t <= to (optionally of one track), ordered by t, id.
  virtual std::vector<TrackPointRecord> TrackPoints(double from, double to,
                                                    std::optional<TrackId> track_id,
                                                    std::size_t limit) = 0;

  // A new rig version becomes the active one.
  virtual std::int64_t AddRigVersion(const std::string& json, const std::string& changed_by,
                                     double at) = 0;
  virtual std::optional<RigVersion> ActiveRig() = 0;
  virtual std::vector<RigVersion> RigVersions() = 0;

  virtual std::int64_t AddCalibrationReport(const CalibrationReport& report) = 0;
  virtual std::vector<CalibrationReport> CalibrationReports() = 0;

  virtual std::int64_t AddAlert(const AlertRecord& alert) = 0;  // returns the new id
  virtual std::optional<AlertRecord> GetAlert(std::int64_t id) = 0;
  // Newest first.
  virtual std::vector<AlertRecord> Alerts(std::size_t limit) = 0;
  // Acknowledging the last unacknowledged alert of an incident also
  // acknowledges the incident (by the same operator, at the same time).
  virtual AckResult AcknowledgeAlert(std::int64_t id, const std::string& by, double at) = 0;

  virtual void PutZone(const ZoneRecord& zone) = 0;  // insert or replace by id
  virtual std::vector<ZoneRecord> Zones() = 0;
  virtual bool DeleteZone(const std::string& id) = 0;

  // Tokens are stored only as SHA-256 hex of the secret.
  virtual std::int64_t AddToken(const std::string& hash_hex, const std::string& role,
                                const std::string& label, double at) = 0;
  // A live (not revoked) token by hash.
  virtual std::optional<TokenRecord> FindToken(const std::string& hash_hex) = 0;
  virtual std::vector<TokenRecord> Tokens() = 0;
  virtual bool RevokeToken(std::int64_t id, double at) = 0;

  virtual void Audit(const std::string& actor, const std::string& action, const std::string& detail,
                     double at) = 0;
  virtual std::vector<AuditEntry> AuditLog(std::size_t limit) = 0;  // newest first

  // ---- incidents and their media (docs/evidence.md) ----------------------
  // Stores `media`'s file (temporary file, fsync, rename) and then its row,
  // in the incident of the alert of `track_id` at rig time t (see
  // IncidentGrouping). Returns the stored record. std::runtime_error without
  // a media directory.
  virtual MediaRecord AddMedia(TrackId track_id, double t, const NewMedia& media, double at) = 0;
  virtual std::vector<IncidentRecord> Incidents(const IncidentFilter& filter) = 0;  // newest first
  virtual std::optional<IncidentRecord> GetIncident(std::int64_t id) = 0;
  virtual std::vector<AlertRecord> IncidentAlerts(std::int64_t id) = 0;  // oldest first
  virtual std::vector<MediaRecord> IncidentMedia(std::int64_t id) = 0;   // by camera, kind
  virtual std::optional<MediaRecord> GetMedia(std::int64_t id) = 0;
  // The medium's file: the media directory + its name.
  virtual std::string MediaPath(const MediaRecord& media) = 0;
  // Also acknowledges every unacknowledged alert of the incident (same
  // transaction): an acknowledged incident's alerts are all acknowledged.
  virtual AckResult AcknowledgeIncident(std::int64_t id, const std::string& by, double at) = 0;
  virtual bool SetIncidentNotes(std::int64_t id, const std::string& notes) = 0;
  virtual bool MarkIncidentExported(std::int64_t id, double at) = 0;
  // The incident, its media rows and files; its alerts stay (without incident).
  virtual bool DeleteIncident(std::int64_t id) = 0;
  virtual MediaRetentionResult ApplyMediaRetention(const MediaRetentionPolicy& policy,
                                                   double now) = 0;
  virtual MediaReconcileResult ReconcileMedia() = 0;  // also run at open

  virtual RetentionResult ApplyRetention(const RetentionPolicy& policy, double now) = 0;
  virtual StoreStats Stats() = 0;
  virtual int SchemaVersion() = 0;
};

struct SqliteStoreOptions {
  std::string path = ":memory:";
  double flush_interval_s = 0.2;  // longest a queued point waits
  std::size_t max_batch = 20000;  // points per transaction at most
  std::size_t max_queued_points = 2000000;
  // The incidents' media files; "" = "<path>.media" for a file database,
  // none for ":memory:" (AddMedia throws).
  std::string media_dir = "";
  IncidentGrouping incidents{};  // which incident an alert goes into
  void Check() const;
};

// Opens (creating and migrating) the database. Throws InputError when the
// file cannot be opened or is newer than this build's schema.
std::unique_ptr<Store> OpenSqliteStore(const SqliteStoreOptions& options);

// The number of migrations this build knows (the schema version it writes).
int LatestSchemaVersion();

}  // namespace skywatch::db
