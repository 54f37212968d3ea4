#include "server/scaleout/candidate_inbox.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/core/log_line.h"

namespace skywatch::scaleout {
namespace {

TimeNs WallNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr TimeNs kSecond = 1'000'000'000;
constexpr int kClockSamples = 4;   // messages of a node before its clock is judged
constexpr std::size_t kKept = 16;  // camera-frames kept per camera between the pipeline's stages

std::string Ms(TimeNs t) {
  char text[32];
  std::snprintf(text, sizeof text, "%+.1f ms", static_cast<double>(t) * 1e-6);
  return text;
}

}  // namespace

PipelineOptions FusionPipelineOptions(TimeNs sync_tolerance, TimeNs sync_max_wait) {
  PipelineOptions o = PipelineOptions::Live(SyncMode::kTimestamp);
  o.acquisition.sync.tolerance = sync_tolerance;
  o.acquisition.sync.max_wait = sync_max_wait;
  o.acquisition.capture.retry_max = 1'000'000'000;
  o.acquisition.capture.stall_timeout = 5'000'000'000;
  return o;
}

void InboxOptions::Check() const {
  CheckName(site, "InboxOptions.site");
  std::set<CameraId> seen;
  for (const NodeCameras& n : nodes) {
    CheckName(n.node, "InboxOptions.nodes");
    for (const CameraId& c : n.cameras) {
      if (std::find(cameras.begin(), cameras.end(), c) == cameras.end())
        throw std::invalid_argument("node " + n.node + ": camera " + c + " is not in the rig");
      if (!seen.insert(c).second)
        throw std::invalid_argument("camera " + c + " is in more than one node");
    }
  }
  for (const CameraId& c : cameras) {
    if (!seen.count(c)) throw std::invalid_argument("camera " + c + " is in no node");
  }
  if (clock_tolerance <= 0) throw std::invalid_argument("InboxOptions.clock_tolerance must be > 0");
  if (offset_window < 1 || queue_capacity < 1)
    throw std::invalid_argument("InboxOptions: offset_window and queue_capacity must be >= 1");
}

// Rig camera c as the pipeline sees it: its node's messages in arrival order.
class CandidateInbox::CameraSource : public FrameSource {
 public:
  CameraSource(CandidateInbox& inbox, int camera) : inbox_(inbox), camera_(camera) {}
  void Open() override {
    std::lock_guard<std::mutex> lock(inbox_.mutex_);
    const Node& node = inbox_.nodes_[static_cast<std::size_t>(Cam().node)];
    if (!inbox_.NodeUp(node))
      throw std::runtime_error("node " + NodeName() + " is " + inbox_.NodeState(node));
    SetOpen(true);
  }
  GrabResult Grab(std::chrono::milliseconds timeout) override {
    std::unique_lock<std::mutex> lock(inbox_.mutex_);
    Camera& cam = Cam();
    const Node& node = inbox_.nodes_[static_cast<std::size_t>(cam.node)];
    inbox_.changed_.wait_for(lock, timeout, [&] {
      return inbox_.closed_ || !cam.queue.empty() || !inbox_.NodeUp(node);
    });
    if (inbox_.closed_) return GrabResult::End();
    if (!inbox_.NodeUp(node))
      throw std::runtime_error("node " + NodeName() + " is " + inbox_.NodeState(node));
    if (cam.queue.empty()) return GrabResult::Timeout();
    Pending p = std::move(cam.queue.front());
    cam.queue.pop_front();
    Frame f;
    f.frame_id = cam.next_seq++;  // the fusion side's own count (edges restart theirs)
    f.time = p.time;
    f.image = cv::Mat(1, 1, CV_8UC1, cv::Scalar(0));  // the candidates stand for the image
    cam.delivered[f.frame_id] = std::move(p);
    // Frames the capture queue dropped never reach detection: keep a few.
    while (cam.delivered.size() > kKept) cam.delivered.erase(cam.delivered.begin());
    lock.unlock();
    CountFrame();
    return GrabResult::Of(std::move(f));
  }
  void Close() override { SetOpen(false); }
  std::string Describe() const override {
    return "mqtt:" + NodeName() + "/" + inbox_.options_.cameras[static_cast<std::size_t>(camera_)];
  }

 private:
  Camera& Cam() { return inbox_.cameras_[static_cast<std::size_t>(camera_)]; }
  std::string NodeName() const {
    return inbox_.options_
        .nodes[static_cast<std::size_t>(inbox_.cameras_[static_cast<std::size_t>(camera_)].node)]
        .node;
  }
  CandidateInbox& inbox_;
  int camera_;
};

CandidateInbox::CandidateInbox(InboxOptions options) : options_(std::move(options)) {
  options_.Check();
  if (!options_.now) options_.now = WallNow;
  if (!options_.log) options_.log = [](const std::string& line) { WriteLogLine(line); };
  cameras_.resize(options_.cameras.size());
  for (const NodeCameras& n : options_.nodes) {
    Node node;
    for (const CameraId& id : n.cameras) {
      const int c =
          static_cast<int>(std::find(options_.cameras.begin(), options_.cameras.end(), id) -
                           options_.cameras.begin());
      node.cameras.push_back(c);
      cameras_[static_cast<std::size_t>(c)].node = static_cast<int>(nodes_.size());
    }
    nodes_.push_back(std::move(node));
  }
}

CandidateInbox::~CandidateInbox() { Close(); }

void CandidateInbox::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

int CandidateInbox::NodeIndex(const std::string& name) const {
  for (std::size_t i = 0; i < options_.nodes.size(); ++i) {
    if (options_.nodes[i].node == name) return static_cast<int>(i);
  }
  return -1;
}

bool CandidateInbox::NodeUp(const Node& n) const {
  return !n.clock_bad && n.state != "lost" && n.state != "offline";
}

std::string CandidateInbox::NodeState(const Node& n) const {
  if (n.state == "lost" || n.state == "offline") return n.state;
  return n.clock_bad ? "clock" : n.state;
}

void CandidateInbox::Receive(const MqttMessage& message) {
  const TimeNs now = options_.now();
  if (options_.record) options_.record(message, now);
  std::string node_name;
  TopicKind kind;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!ParseTopic(message.topic, options_.site, &node_name, &kind)) {
    Reject(&InboxCounters::unknown, -1, "topic " + message.topic.substr(0, 128), now);
    return;
  }
  const int node = NodeIndex(node_name);
  if (node < 0) {
    Reject(&InboxCounters::unknown, -1, "node " + node_name + " is not in the site config", now);
    return;
  }
  try {
    if (kind == TopicKind::kStatus) {
      ReceiveStatus(node, message.payload, message.topic, now);
    } else {
      ReceiveCandidates(node, message.payload, message.topic, now);
    }
  } catch (const InputError& e) {
    Reject(&InboxCounters::unparsable, node, e.what(), now);
  }
}

void CandidateInbox::ReceiveStatus(int node, const std::string& payload, const std::string& source,
                                   TimeNs) {
  // An empty retained message clears the topic (a deleted node): unknown.
  const NodeStatus status = payload.empty() ? NodeStatus{} : DecodeStatus(payload, source);
  if (!payload.empty() && status.node != options_.nodes[static_cast<std::size_t>(node)].node)
    throw InputError(source + ": node: \"" + status.node + "\" on another node's topic");
  Node& n = nodes_[static_cast<std::size_t>(node)];
  const std::string state = payload.empty() ? "unknown" : status.state;
  if (state != n.state)
    options_.log("mqtt: node " + options_.nodes[static_cast<std::size_t>(node)].node + " " + state);
  n.state = state;
  if (state != "online") {
    // Its queued frames are stale by the time it is back.
    for (int c : n.cameras) cameras_[static_cast<std::size_t>(c)].queue.clear();
    n.delays.clear();
  }
  changed_.notify_all();
}

void CandidateInbox::ReceiveCandidates(int node, const std::string& payload,
                                       const std::string& source, TimeNs now) {
  CandidateMessage m = DecodeCandidates(payload, source);
  const std::string& name = options_.nodes[static_cast<std::size_t>(node)].node;
  if (m.node != name)
    throw InputError(source + ": node: \"" + m.node + "\" on " + name + "'s topic");
  Node& n = nodes_[static_cast<std::size_t>(node)];
  int camera = -1;
  for (int c : n.cameras) {
    if (options_.cameras[static_cast<std::size_t>(c)] == m.camera) camera = c;
  }
  if (camera < 0) {
    Reject(&InboxCounters::unknown, node, "node " + name + " has no camera " + m.camera, now);
    return;
  }
  // A message means the node is up, whatever the status said before (a
  // status lost in a broker restart).
  if (n.state != "online") {
    if (n.state != "unknown") options_.log("mqtt: node " + name + " online (its candidates)");
    n.state = "online";
    changed_.notify_all();
  }
  n.delays.push_back(now - m.sent);
  while (static_cast<int>(n.delays.size()) > options_.offset_window) n.delays.pop_front();
  n.estimate = *std::min_element(n.delays.begin(), n.delays.end());
  const bool beyond = std::llabs(n.estimate) > options_.clock_tolerance;
  // A few messages before a verdict: the first ones after a (re)connect can
  // be late. Meanwhile a node far beyond the tolerance (10x) is held back,
  // unwarned; a little beyond is let through.
  if (static_cast<int>(n.delays.size()) < kClockSamples) {
    if (std::llabs(n.estimate) / 10 <= options_.clock_tolerance) {  // no overflow of 10x
      Accept(n, node, camera, std::move(m));
      return;
    }
    ++counters_.clock;
    ++n.rejected;
    return;
  }
  const bool bad = beyond;
  if (bad != n.clock_bad || (bad && now - n.last_clock_warning >= 10 * kSecond)) {
    options_.log(
        "mqtt: node " + name + " clock " + Ms(-n.estimate) + " off the fusion node's (tolerance " +
        Ms(options_.clock_tolerance).substr(1) +
        "): " + (bad ? "its frames are not fused until it is back within" : "back within, fused"));
    n.last_clock_warning = now;
  }
  if (bad != n.clock_bad) {
    n.clock_bad = bad;
    changed_.notify_all();
  }
  if (bad) {
    ++counters_.clock;
    ++n.rejected;
    return;
  }
  Accept(n, node, camera, std::move(m));
}

void CandidateInbox::Accept(Node& n, int, int camera, CandidateMessage m) {
  Camera& cam = cameras_[static_cast<std::size_t>(camera)];
  if (static_cast<int>(cam.queue.size()) >= options_.queue_capacity) {
    cam.queue.pop_front();
    ++counters_.overflow;
  }
  // The send time on this clock: the estimate is the node's offset plus the
  // fastest trip of its window, so the split latency leaves that trip out
  // (docs/scale-out.md "Added latency of the split").
  cam.queue.push_back({m.frame_id, m.time, std::move(m.candidates), m.sent + n.estimate});
  ++counters_.accepted;
  ++n.messages;
  changed_.notify_all();
}

void CandidateInbox::Reject(std::int64_t InboxCounters::*counter, int node, const std::string& why,
                            TimeNs now) {
  ++(counters_.*counter);
  if (node >= 0) ++nodes_[static_cast<std::size_t>(node)].rejected;
  ++rejects_since_log_;
  if (now - last_reject_log_ < kSecond) return;  // at most one line a second
  options_.log("mqtt: " + std::to_string(rejects_since_log_) +
               " message(s) rejected since the last report, e.g. " + why.substr(0, 300));
  last_reject_log_ = now;
  rejects_since_log_ = 0;
}

std::unique_ptr<FrameSource> CandidateInbox::Source(int camera) {
  if (camera < 0 || camera >= static_cast<int>(cameras_.size()))
    throw std::invalid_argument("CandidateInbox: no camera " + std::to_string(camera));
  return std::make_unique<CameraSource>(*this, camera);
}

ObservationFactory CandidateInbox::Observations() {
  return [this](int camera) -> ObservationFunction {
    return [this, camera](const Frame& f) {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& delivered = cameras_[static_cast<std::size_t>(camera)].delivered;
      const auto it = delivered.find(f.frame_id);
      if (it == delivered.end()) return CameraDetections{};
      CameraDetections rows = std::move(it->second.rows);
      auto& handed = cameras_[static_cast<std::size_t>(camera)].handed;
      handed[f.frame_id] = {it->second.sent, options_.now()};
      while (handed.size() > kKept) handed.erase(handed.begin());
      delivered.erase(delivered.begin(), std::next(it));
      return rows;
    };
  };
}

FrameSetHook CandidateInbox::SetHandedToFusion() {
  return [this](const FrameSet& set) {
    std::lock_guard<std::mutex> lock(mutex_);
    TimeNs sent = 0, taken = 0;
    bool whole = set.cameras != 0;
    for (int c = 0; c < set.NumCameras() && c < static_cast<int>(cameras_.size()); ++c) {
      if (!set.Has(c) || !set.frames[static_cast<std::size_t>(c)]) continue;
      auto& handed = cameras_[static_cast<std::size_t>(c)].handed;
      const auto it = handed.find(set.frames[static_cast<std::size_t>(c)]->frame_id);
      if (it == handed.end()) {
        whole = false;  // not this inbox's, or no longer kept: not measured
        continue;
      }
      sent = std::max(sent, it->second.sent);
      taken = std::max(taken, it->second.taken);
      handed.erase(handed.begin(), std::next(it));
    }
    if (whole) split_latency_.Record(taken - sent, SteadyNowNs());
  };
}

events::SplitLatency CandidateInbox::SplitLatency() const {
  const TimingSummary s = split_latency_.Summary();
  events::SplitLatency out;
  out.sets = s.count;
  out.p50_ms = s.p50_ms;
  out.p99_ms = s.p99_ms;
  out.max_ms = s.max_ms;
  return out;
}

std::vector<events::NodeHealth> CandidateInbox::Nodes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<events::NodeHealth> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    events::NodeHealth h;
    h.id = options_.nodes[i].node;
    h.state = NodeState(n);
    h.clock_offset_ms = n.delays.empty() ? 0.0 : -static_cast<double>(n.estimate) * 1e-6;
    h.messages = n.messages;
    h.rejected = n.rejected;
    h.cameras = options_.nodes[i].cameras;
    out.push_back(std::move(h));
  }
  return out;
}

void CandidateInbox::Annotate(events::HealthUpdate* health) const {
  health->nodes = Nodes();
  health->split_latency = SplitLatency();
  for (const events::NodeHealth& node : health->nodes) {
    if (node.state != "lost" && node.state != "offline" && node.state != "clock") continue;
    for (events::CameraHealth& camera : health->cameras) {
      if (std::find(node.cameras.begin(), node.cameras.end(), camera.id) != node.cameras.end())
        camera.state = node.state == "clock" ? "clock" : "lost";
    }
  }
}

InboxCounters CandidateInbox::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

}  // namespace skywatch::scaleout
