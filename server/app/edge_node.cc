#include "server/app/edge_node.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <opencv2/core/utils/logger.hpp>

#include "engine/core/error.h"
#include "engine/core/log_line.h"
#include "engine/io/json_text.h"
#include "engine/io/strict_json.h"
#include "engine/pipeline/camera_detect_stage.h"
#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/simulated_cameras.h"
#include "engine/sim/presets.h"
#include "server/app/site_engine.h"
#include "server/scaleout/broker_config.h"
#include "server/scaleout/candidate_message.h"

namespace skywatch::server {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

TimeNs WallNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string Name(io::StrictObject& o, const std::string& key) {
  const std::string s = o.String(key);
  try {
    scaleout::CheckName(s, key);
  } catch (const InputError& e) {
    o.Fail(key, e.what());
  }
  return s;
}

// The demo's simulated camera c on the wall clock: frame k is released at
// start + k / rate on every node alike (the shared trigger of an array that
// spans processes), its frame id is k and its time k / rate (rig clock).
std::unique_ptr<FrameSource> EpochSource(const std::string& name, TimeNs start, double rate_hz) {
  const TimeNs period = SecondsToNs(1.0 / rate_hz);
  auto last = std::make_shared<std::int64_t>(-1);
  auto grab = [=](std::chrono::milliseconds timeout) {
    const TimeNs now = WallNow();
    std::int64_t k = *last + 1;
    if (*last < 0) k = std::max<std::int64_t>(0, (now - start + period - 1) / period);
    const TimeNs due = start + k * period;
    if (due - now > std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count()) {
      std::this_thread::sleep_for(timeout);
      return GrabResult::Timeout();
    }
    if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    *last = k;
    Frame f;
    f.frame_id = k;
    f.time = k * period;
    f.image = cv::Mat(1, 1, CV_8UC1, cv::Scalar(0));  // the candidates stand for the image
    return GrabResult::Of(std::move(f));
  };
  CallbackSourceOptions options;
  options.name = name;
  return std::make_unique<CallbackSource>(std::move(grab), options);
}

// The demo source's scenario: the preset or the scenario file.
sim::Scenario DemoScenario(const EdgeConfig& c) {
  return c.scenario_file.empty() ? sim::PresetScenario(c.preset)
                                 : sim::ReadScenario(c.scenario_file);
}

}  // namespace

EdgeConfig ParseEdgeConfig(const std::string& text, const std::string& source,
                           const std::string& base_dir) {
  const json doc = io::ParseJsonWithPaths(text, source);
  io::StrictObject edge(doc, "", &source);
  EdgeConfig c;
  if (edge.Has("version")) edge.Int("version", 1, 1, 1);
  c.node = Name(edge, "node");
  c.site = Name(edge, "site");
  c.broker = scaleout::ParseBroker(edge, "broker", base_dir);
  // The cameras as a site config has them (its parser, its errors and paths).
  json site = {{"name", c.node}};
  for (const char* key : {"source", "rig", "detector"}) {
    if (edge.Has(key)) site[key] = edge.Get(key);
  }
  if (!edge.Has("source")) edge.Get("source");  // "missing key" naming it
  {
    io::StrictObject src = edge.Object("source");
    if (src.Has("type") && src.String("type") == "mqtt")
      src.Fail("type", "an edge node captures: \"mqtt\" is the fusion node's source");
  }
  c.cameras = ParseSiteConfig(DumpJson(site), source, base_dir);
  const bool demo = c.cameras.source == SiteSource::kDemo;
  if (demo) {
    if (edge.Has("scenario")) {
      if (edge.Has("preset")) edge.Fail("scenario", "give a preset or a scenario file, not both");
      c.scenario_file = fs::absolute(fs::path(base_dir) / edge.String("scenario")).string();
      c.preset = c.scenario_file;
    } else {
      c.preset = edge.String("preset", "demo");
    }
    c.rig = DemoScenario(c).rig;  // InputError naming an unknown preset or a bad file
    c.seed = static_cast<std::uint64_t>(edge.Int("seed", 1, 0, 1 << 30));
  } else {
    for (const char* key : {"preset", "scenario", "seed"}) {
      if (edge.Has(key)) edge.Fail(key, "only for the demo source");
    }
    c.rig = c.cameras.rig;
  }
  if (edge.Has("cameras")) {
    if (!demo) edge.Fail("cameras", "the node runs every camera of its rig and source: give none");
    const json& ids = edge.Array("cameras");
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const std::string at = io::IndexPath("cameras", i);
      const int index = ids[i].is_string() ? c.rig.IndexOf(ids[i].get<std::string>()) : -1;
      if (index < 0)
        io::FailAt(source, at,
                   std::string("not a camera of ") +
                       (c.scenario_file.empty() ? "preset " : "scenario ") + c.preset);
      if (std::find(c.camera_index.begin(), c.camera_index.end(), index) != c.camera_index.end())
        io::FailAt(source, at, "named twice");
      c.camera_index.push_back(index);
    }
    if (c.camera_index.empty()) edge.Fail("cameras", "name at least one camera");
    std::sort(c.camera_index.begin(), c.camera_index.end());
  } else {
    for (int i = 0; i < static_cast<int>(c.rig.cameras.size()); ++i) c.camera_index.push_back(i);
  }
  if (edge.Has("clock")) {
    io::StrictObject clock = edge.Object("clock");
    if (c.cameras.source == SiteSource::kAravis)
      edge.Fail("clock", "Aravis cameras are stamped with the host's clock: give none");
    c.start = static_cast<TimeNs>(clock.RequiredNumber("start_unix_ms", 0, 1e14)) * 1'000'000;
    clock.Done();
  }
  edge.Done();
  return c;
}

EdgeConfig ReadEdgeConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("--config: cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return ParseEdgeConfig(text.str(), path, fs::path(path).parent_path().string());
}

struct EdgeNode::Impl {
  EdgeConfig config;
  TimeNs start = 0;
  std::unique_ptr<SimulatedObservations> simulated;        // demo
  std::vector<std::unique_ptr<CameraDetectStage>> stages;  // video, aravis
  std::unique_ptr<scaleout::MosquittoClient> client;
  std::unique_ptr<Pipeline<CameraDetections, int>> pipeline;
  std::atomic<std::int64_t> published{0};
  std::string topic;

  CameraId Id(int i) const {
    return config.rig
        .cameras[static_cast<std::size_t>(config.camera_index[static_cast<std::size_t>(i)])]
        .id;
  }
  TimeNs NodeClock(const Frame& f) const {
    return config.cameras.source == SiteSource::kAravis ? f.time : start + f.time;
  }
  std::string Status(const std::string& state) const {
    scaleout::NodeStatus s;
    s.node = config.node;
    s.state = state;
    for (std::size_t i = 0; i < config.camera_index.size(); ++i)
      s.cameras.push_back(Id(static_cast<int>(i)));
    s.time = state == "lost" ? 0 : WallNow();
    return scaleout::EncodeStatus(s);
  }

  CameraDetections Detect(const Frame& f) {
    const int rig_index = config.camera_index[static_cast<std::size_t>(f.camera)];
    if (simulated) {
      return ToObservations(0, 0, Id(f.camera), simulated->Detectors()(rig_index)(f));
    }
    return stages[static_cast<std::size_t>(f.camera)]->Process(f.image, 0, 0.0);
  }

  int Publish(const DetectedSet<CameraDetections>& set) {
    if (!client->connected()) return 0;  // a broker outage loses its frames, no backlog
    for (int i = 0; i < set.frames.NumCameras(); ++i) {
      const auto& frame = set.frames.frames[static_cast<std::size_t>(i)];
      const auto& rows = set.detections[static_cast<std::size_t>(i)];
      if (!frame || !rows) continue;
      scaleout::CandidateMessage m;
      m.node = config.node;
      m.camera = Id(i);
      m.frame_id = frame->frame_id;
      m.time = NodeClock(*frame);
      m.candidates = *rows;
      m.sent = WallNow();
      if (client->Publish(topic, scaleout::EncodeCandidates(m), 1, false)) ++published;
    }
    return 0;
  }
};

EdgeNode::EdgeNode(const EdgeConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.config = config;
  d.start = config.start.value_or(WallNow());
  d.topic = scaleout::CandidatesTopic(config.site, config.node);
  const bool demo = config.cameras.source == SiteSource::kDemo;
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  std::vector<std::unique_ptr<FrameSource>> sources;
  PipelineOptions options;
  if (demo) {
    const sim::Scenario scenario = DemoScenario(config);
    d.simulated = std::make_unique<SimulatedObservations>(scenario, config.seed);
    for (int c : config.camera_index)
      sources.push_back(
          EpochSource("simulated " + config.rig.cameras[static_cast<std::size_t>(c)].id, d.start,
                      scenario.frame_rate));
    options = PipelineOptions::Live(SyncMode::kFrameId);
  } else {
    CameraDetectStageOptions stage;
    stage.detector = config.cameras.detector.options;
    stage.classifier = LoadClassifierModel();       // InputError naming a missing model
    const std::vector<ModalityChoice> modalities =  // the config's > the rig's
        CameraModalities(config.rig, config.cameras.detector.modalities);
    for (int c : config.camera_index) {
      const auto i = static_cast<std::size_t>(c);
      sources.push_back(SiteInput(config.cameras, config.rig, i));
      stage.classifier_options.modality = modalities[i];
      d.stages.push_back(std::make_unique<CameraDetectStage>(config.rig.cameras[i].id, stage));
    }
    options = SitePipelineOptions(config.cameras);
  }

  scaleout::MosquittoClientOptions client;
  client.client_id = "skywatch-edge-" + config.site + "-" + config.node;
  client.broker = config.broker;
  client.will = scaleout::LastWill{scaleout::StatusTopic(config.site, config.node),
                                   d.Status("lost"), 1, true};
  client.on_connect = [&d](scaleout::MosquittoClient& connected) {
    connected.Publish(scaleout::StatusTopic(d.config.site, d.config.node), d.Status("online"), 1,
                      true);
  };
  d.client = std::make_unique<scaleout::MosquittoClient>(client);

  PipelineStages<CameraDetections, int> stages;
  stages.detect = [&d](const Frame& f) { return d.Detect(f); };
  stages.fuse = [&d](const DetectedSet<CameraDetections>& set) { return d.Publish(set); };
  stages.sink = [](const DetectedSet<CameraDetections>&, int&) {};
  d.pipeline = std::make_unique<Pipeline<CameraDetections, int>>(std::move(sources), options,
                                                                 std::move(stages));
  d.pipeline->Start();
}

EdgeNode::~EdgeNode() {
  Impl& d = *impl_;
  d.pipeline->Stop();
  if (d.client->connected()) {
    d.client->Publish(scaleout::StatusTopic(d.config.site, d.config.node), d.Status("offline"), 1,
                      true);
    std::this_thread::sleep_for(
        std::chrono::milliseconds(200));  // on its way before the DISCONNECT
  }
  d.client.reset();
}

std::int64_t EdgeNode::published() const { return impl_->published.load(); }

std::string EdgeNode::Describe() const {
  const Impl& d = *impl_;
  std::string cameras;
  for (std::size_t i = 0; i < d.config.camera_index.size(); ++i)
    cameras += (i ? "," : "") + d.Id(static_cast<int>(i));
  return "node " + d.config.node + " of site " + d.config.site + " (" +
         SiteSourceName(d.config.cameras.source) + " cameras " + cameras + ") -> mqtt://" +
         d.config.broker.host + ":" + std::to_string(d.config.broker.port) + " " + d.topic;
}

int RunEdge(const std::string& config_path) {
  const EdgeConfig config = ReadEdgeConfig(config_path);
  CheckSiteInputs(config.cameras, config_path);  // bad videos, a missing model: exit 2
  // The signals are waited for here; every thread started below inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  int signal = 0;
  {
    EdgeNode node(config);
    LogLine("skywatch edge: ", node.Describe());
    sigwait(&signals, &signal);
    LogLine("skywatch edge: ", signal == SIGINT ? "SIGINT" : "SIGTERM", ", stopping (",
            node.published(), " messages published)");
  }
  LogLine("skywatch edge: stopped");
  return 0;
}

}  // namespace skywatch::server
