#pragma once
// Typed events from the engine to its consumers (the server, the store, later
// MQTT/C2 bridges), and the EventBus that carries them. Plain values, no JSON,
// no sockets: the engine publishes, consumers subscribe (docs/server.md).
//
// Times are float seconds `t` on the rig's shared clock (the API's unit), so a
// consumer never converts; the engine converts its TimeNs once when publishing.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "engine/core/target_class.h"
#include "engine/core/types.h"
#include "engine/events/recovery_status.h"

namespace skywatch::events {

// One confirmed track at one frame set (spec: GET /tracks).
struct TrackState {
  TrackId id = 0;
  double t = 0;
  std::array<double, 3> position{};    // world frame, metres
  std::array<double, 3> velocity{};    // metres per second
  std::array<double, 9> covariance{};  // position covariance, row-major, m^2
  std::string state;                   // e.g. "confirmed", "coasting"
  // Spec "Target classes": the track's class and its probability (unknown
  // with 1 when the track has no class evidence, e.g. no classifier).
  TargetClass target_class = TargetClass::kUnknown;
  double class_score = 1.0;
  // Ours (docs/interfaces-extensions.md): the other tracks this one's UAV is
  // merged with this frame (one blob shared, docs/tracking.md
  // "Near-collisions"); empty otherwise. The covariance then holds the
  // group's spread.
  std::vector<TrackId> merged_with;
};

// Every frame set: the complete list of live tracks (not a delta).
struct TrackUpdate {
  double t = 0;
  FrameIndex frame = 0;
  std::vector<TrackState> tracks;
};

struct CameraHealth {
  CameraId id;
  std::string state;  // "ok", "stale", "offline", ...
  double fps = 0;
  std::int64_t drops = 0;
  double last_frame_age_s = 0;
};

struct StageTiming {
  std::string stage;  // "capture", "detect", "associate", "track", ...
  double mean_ms = 0;
  double p99_ms = 0;
};

// A node of a scaled-out site (docs/scale-out.md): an edge node that
// captures and detects for some of the site's cameras.
struct NodeHealth {
  std::string id;
  std::string state;           // "online", "lost" (its last will), "offline", "clock", "unknown"
  double clock_offset_ms = 0;  // estimated: its clock minus the fusion node's
  std::int64_t messages = 0;   // candidate messages accepted
  std::int64_t rejected = 0;   // dropped: unparsable, unknown camera, clock beyond tolerance
  std::vector<CameraId> cameras;
};

// The latency a scaled-out site's split adds per frame set (docs/scale-out.md
// "Added latency of the split"): the set's last candidate message published
// by its edge -> the set complete and handed to fusion, on the fusion node's
// clock (the edges' send times moved by their estimated clock offsets).
struct SplitLatency {
  std::int64_t sets = 0;  // frame sets measured since the start
  double p50_ms = 0;      // over the most recent sets (up to 1024)
  double p99_ms = 0;
  double max_ms = 0;
};

struct HealthUpdate {
  double t = 0;
  std::vector<CameraHealth> cameras;
  std::vector<NodeHealth> nodes;              // empty but for a site whose source is "mqtt"
  std::optional<SplitLatency> split_latency;  // only for a site whose source is "mqtt"
  double fps = 0;                             // frame sets per second through the whole pipeline
  std::vector<StageTiming> stages;
};

// An alert raised by a rule (zone entered, predicted entry, loitering). The
// engine's `id` is its own; the store assigns the id the API uses.
struct Alert {
  std::int64_t id = 0;
  double t = 0;
  std::string kind;  // "zone_entry", "predicted_entry", "loiter"
  TrackId track_id = 0;
  std::string zone;
  std::string message;
  // The track's position when it fired (world frame, metres); the store
  // groups alerts of tracks close in time and space into one incident.
  std::optional<std::array<double, 3>> position;
};

struct CalibrationProgress {
  double t = 0;
  std::string stage;    // e.g. "spots", "pairwise", "bundle_adjustment"
  double progress = 0;  // 0..1
  std::string message;
};

// One camera's candidates of one frame set and what association made of
// them (the console draws them on the camera's image): raw pixels (spec
// convention), the box, and the 3D point / track the candidate went into.
struct CandidateView {
  double x = 0, y = 0;
  double w = 0, h = 0;  // 0 when the detector gave no box
  double score = 0;
  int point = -1;         // index of the 3D point of this frame set it was triangulated into
  TrackId track_id = -1;  // the confirmed track that point was assigned to, -1 if none
};
struct CameraCandidates {
  CameraId camera;
  std::vector<CandidateView> candidates;
};
// Per frame set (throttled by the engine): every camera of the rig, in rig
// order, with the candidates it had (an absent camera has none).
struct CandidateUpdate {
  double t = 0;
  FrameIndex frame = 0;
  std::vector<CameraCandidates> cameras;
};

// A camera's latest image for display: downscaled, JPEG-encoded in the
// engine, a few per second at most (engine/display). Candidates are in the
// camera's raw pixels: scale by width / source_width to draw on the image.
struct CameraImage {
  double t = 0;
  std::int64_t frame = 0;  // the camera's frame id
  CameraId camera;
  int width = 0, height = 0;                // of the JPEG
  int source_width = 0, source_height = 0;  // of the camera (the rig's image size)
  std::shared_ptr<const std::string> jpeg;  // shared: never copied on the way to clients
};

// What the cameras saw of an alert's track (engine/evidence): per camera
// that saw it, a snapshot with the target boxed, a crop of the target at the
// resolution the camera's ring buffer kept, and a clip from pre_s before to
// post_s after the alert. Published once per capture, seconds after the alert
// (when the post-roll is in); the store groups it into the track's incident.
struct EvidenceMedia {
  CameraId camera;
  std::string kind;          // "snapshot", "crop", "clip"
  std::string content_type;  // "image/jpeg", "video/webm"
  std::string extension;     // "jpg", "webm"
  double t = 0;              // the frame's rig time (clip: its first frame)
  double duration_s = 0;     // clip only
  int frames = 1;
  int width = 0, height = 0;
  std::array<double, 4> box{};  // the target in this medium's pixels: x, y, w, h
  std::shared_ptr<const std::string> bytes;
};
struct Evidence {
  double t = 0;  // the alert's time
  TrackId track_id = 0;
  std::int64_t alert_id = 0;  // the engine's alert id
  std::string alert_kind;
  std::string zone;
  std::vector<EvidenceMedia> media;
};

using Event = std::variant<TrackUpdate, HealthUpdate, Alert, CalibrationProgress, CandidateUpdate,
                           CameraImage, RecoveryStatus, Evidence>;

// Thread-safe publish/subscribe of Events. Publish() calls every handler
// synchronously on the publisher's thread, outside the bus's lock, so a
// handler must be quick and must never block (the server's handler only
// queues). Handlers may subscribe/unsubscribe from any thread, including from
// inside a handler; a handler removed while a Publish is running may still
// receive that one event.
class EventBus {
 public:
  using Handler = std::function<void(const Event&)>;
  using SubscriptionId = std::uint64_t;

  SubscriptionId Subscribe(Handler handler) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto next = std::make_shared<HandlerList>(*handlers_);
    next->emplace_back(++last_id_, std::make_shared<Handler>(std::move(handler)));
    handlers_ = std::move(next);
    return last_id_;
  }

  void Unsubscribe(SubscriptionId id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto next = std::make_shared<HandlerList>();
    for (const auto& entry : *handlers_) {
      if (entry.first != id) next->push_back(entry);
    }
    handlers_ = std::move(next);
  }

  void Publish(const Event& event) const {
    std::shared_ptr<const HandlerList> handlers;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      handlers = handlers_;  // copy-on-write: publishing never holds the lock
    }
    for (const auto& entry : *handlers) (*entry.second)(event);
  }

  std::size_t SubscriberCount() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return handlers_->size();
  }

 private:
  using HandlerList = std::vector<std::pair<SubscriptionId, std::shared_ptr<Handler>>>;
  mutable std::mutex mutex_;
  std::shared_ptr<const HandlerList> handlers_ = std::make_shared<HandlerList>();
  SubscriptionId last_id_ = 0;
};

// Unsubscribes when it goes out of scope.
class ScopedSubscription {
 public:
  ScopedSubscription() = default;
  ScopedSubscription(EventBus& bus, EventBus::Handler handler)
      : bus_(&bus), id_(bus.Subscribe(std::move(handler))) {}
  ScopedSubscription(const ScopedSubscription&) = delete;
  ScopedSubscription& operator=(const ScopedSubscription&) = delete;
  ~ScopedSubscription() {
    if (bus_ != nullptr) bus_->Unsubscribe(id_);
  }

 private:
  EventBus* bus_ = nullptr;
  EventBus::SubscriptionId id_ = 0;
};

}  // namespace skywatch::events
