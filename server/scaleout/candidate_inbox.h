#pragma once
// The fusion node's side of the scale-out (docs/scale-out.md): what arrives
// on the broker, turned into the surveillance pipeline's cameras. Every rig
// camera becomes a FrameSource whose frames are its edge node's candidate
// messages (no pixels), and whose detection stage returns the message's rows
// (SurveillanceOptions::observations); the pipeline's synchroniser then
// rebuilds the frame sets across nodes by capture timestamp, and fusion,
// tracking, health and everything after are the single-process code.
//
// Here: the strict decoding (a payload that does not parse is counted and
// logged at most once a second), the nodes' states from their retained
// status topic (the broker's last will says "lost": the node's cameras are
// closed and re-open when it is back), and each node's clock offset,
// estimated from the messages' send times as the lower envelope of
// (arrival - sent) over the last messages. A node whose offset exceeds the
// tolerance is warned about and its frames are dropped, never put into
// another instant's frame set. It also measures what the split adds per
// frame set (events::SplitLatency): the set's last message's send time, moved
// onto the fusion node's clock by its node's offset estimate, to the set's
// last rows taken by the pipeline's detect stage (the pipeline's before_fuse
// hook calls SetHandedToFusion). Thread-safe: Receive() on the MQTT thread,
// the sources on the pipeline's capture threads.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/capture/frame_source.h"
#include "engine/events/events.h"
#include "engine/pipeline/stats.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "server/scaleout/candidate_message.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::scaleout {

struct NodeCameras {
  std::string node;
  std::vector<CameraId> cameras;
};

struct InboxOptions {
  std::string site;
  std::vector<CameraId> cameras;   // the rig's, in rig order
  std::vector<NodeCameras> nodes;  // every rig camera in exactly one node
  TimeNs clock_tolerance = 5'000'000;
  int offset_window = 64;       // messages per node in the offset estimate
  int queue_capacity = 64;      // messages per camera waiting for its capture thread
  std::function<TimeNs()> now;  // wall clock, ns (default: system clock)
  std::function<void(const std::string&)> log;  // default: stderr
  // Every message as it arrived (its wall-clock time), before any check:
  // the candidate stream's recorder (candidate_recording.h).
  std::function<void(const MqttMessage&, TimeNs)> record;
  void Check() const;  // throws std::invalid_argument naming the problem
};

struct InboxCounters {
  std::int64_t accepted = 0;
  std::int64_t unparsable = 0;  // not a version-1 message
  std::int64_t unknown = 0;     // a node or camera not in the site config
  std::int64_t clock = 0;       // the node's clock beyond the tolerance
  std::int64_t overflow = 0;    // a camera's queue was full (the oldest went)
  std::int64_t rejected() const { return unparsable + unknown + clock; }
};

// The fusion node's pipeline over an inbox's sources: live, frame sets by
// capture timestamp within `sync_tolerance`, a set waiting `sync_max_wait`
// for a late node; a node that is back is taken again within a second, and
// a silent camera of a live node is down after 5 s (a lost node is known at
// once from its will; nodes that start a little apart must not come up one
// by one, with partial frame sets in between).
PipelineOptions FusionPipelineOptions(TimeNs sync_tolerance, TimeNs sync_max_wait);

class CandidateInbox {
 public:
  explicit CandidateInbox(InboxOptions options);
  ~CandidateInbox();

  void Receive(const MqttMessage& message);
  // Rig camera c's source (one per camera, the pipeline's).
  std::unique_ptr<FrameSource> Source(int camera);
  ObservationFactory Observations();
  // The pipeline's before_fuse hook: the set's split latency, once every
  // camera-frame it holds came from this inbox and was taken.
  FrameSetHook SetHandedToFusion();
  events::SplitLatency SplitLatency() const;
  // The nodes' health, and the cameras of a lost (or clock-faulted) node
  // marked "lost" ("clock") in `health`.
  void Annotate(events::HealthUpdate* health) const;
  std::vector<events::NodeHealth> Nodes() const;
  InboxCounters counters() const;
  // Stops every Grab() waiting (shutdown).
  void Close();

 private:
  class CameraSource;
  struct Node {
    std::string state = "unknown";  // online, offline, lost, clock, unknown
    bool clock_bad = false;
    std::deque<TimeNs> delays;  // arrival - sent, the last offset_window
    TimeNs estimate = 0;        // min of delays
    TimeNs last_clock_warning = 0;
    std::int64_t messages = 0, rejected = 0;
    std::vector<int> cameras;
  };
  struct Pending {
    std::int64_t frame_id;
    TimeNs time;
    std::vector<Observation2d> rows;
    TimeNs sent = 0;  // on the fusion node's clock: the node's sent + its offset estimate
  };
  struct Handed {
    TimeNs sent = 0;   // as Pending::sent
    TimeNs taken = 0;  // when the detect stage took its rows (the inbox's clock)
  };
  struct Camera {
    int node = -1;
    std::deque<Pending> queue;
    std::int64_t next_seq = 0;
    std::map<std::int64_t, Pending> delivered;  // by fusion-side frame id
    std::map<std::int64_t, Handed> handed;      // taken, by fusion-side frame id
  };

  void Reject(std::int64_t InboxCounters::*counter, int node, const std::string& why, TimeNs now);
  void ReceiveCandidates(int node, const std::string& payload, const std::string& source,
                         TimeNs now);
  void Accept(Node& n, int node, int camera, CandidateMessage m);
  void ReceiveStatus(int node, const std::string& payload, const std::string& source, TimeNs now);
  bool NodeUp(const Node& n) const;
  std::string NodeState(const Node& n) const;
  int NodeIndex(const std::string& name) const;

  InboxOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool closed_ = false;
  std::vector<Node> nodes_;
  std::vector<Camera> cameras_;
  InboxCounters counters_;
  TimingRecorder split_latency_;
  TimeNs last_reject_log_ = 0;
  std::int64_t rejects_since_log_ = 0;
};

}  // namespace skywatch::scaleout
