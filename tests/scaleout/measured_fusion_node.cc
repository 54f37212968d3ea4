#include "tests/scaleout/measured_fusion_node.h"

#include <algorithm>

#include "tests/scaleout/simulated_edges.h"

namespace skywatch::scaleout::testing {

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(values.size()));
  return values[std::min(values.size() - 1, i)];
}

MeasuredFusionNode::MeasuredFusionNode(const sim::Scenario& scenario,
                                       const std::vector<NodeCameras>& nodes,
                                       const BrokerSettings& broker, const std::string& site) {
  InboxOptions io;
  io.site = site;
  for (const auto& c : scenario.rig.cameras) io.cameras.push_back(c.id);
  io.nodes = nodes;
  inbox_ = std::make_unique<CandidateInbox>(io);
  SurveillanceOptions options;
  options.pipeline = FusionPipelineOptions(5'000'000, 100'000'000);
  options.observations = [this](int camera) -> ObservationFunction {
    ObservationFunction rows = inbox_->Observations()(camera);
    return [this, rows](const Frame& f) {
      CameraDetections out = rows(f);
      const TimeNs now = WallNowNs();
      std::lock_guard<std::mutex> lock(mutex_);
      TimeNs& h = handed_[f.time];
      h = std::max(h, now);
      return out;
    };
  };
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (int c = 0; c < static_cast<int>(io.cameras.size()); ++c)
    sources.push_back(inbox_->Source(c));
  pipeline_ = std::make_unique<SurveillancePipeline>(
      scenario.rig, std::move(sources), options, [this](SurveillanceResult& r) {
        ++sets_;
        tracks_ += static_cast<std::int64_t>(r.tracks.size());
      });
  pipeline_->Start();
  MosquittoClientOptions co;
  co.client_id = "measured-fusion-" + site;
  co.broker = broker;
  co.subscriptions = {{CandidatesFilter(site), 1}, {StatusFilter(site), 1}};
  co.on_message = [this](const MqttMessage& m) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (m.topic.size() > 11 && m.topic.compare(m.topic.size() - 11, 11, "/candidates") == 0)
        arrivals_.emplace_back(WallNowNs(), m.payload);
    }
    inbox_->Receive(m);
  };
  client_ = std::make_unique<MosquittoClient>(co);
}

MeasuredFusionNode::~MeasuredFusionNode() { Stop(); }

void MeasuredFusionNode::Stop() {
  if (!pipeline_) return;
  client_.reset();
  stats_ = pipeline_->Stats();
  inbox_->Close();
  pipeline_->Stop();
  pipeline_.reset();
}

SplitLatency MeasuredFusionNode::Latency() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SplitLatency out;
  std::map<TimeNs, std::pair<TimeNs, TimeNs>> last;  // capture time -> last sent, last arrival
  for (const auto& [at, payload] : arrivals_) {
    const CandidateMessage m = DecodeCandidates(payload, "arrival");
    out.transit_ms.push_back(static_cast<double>(at - m.sent) * 1e-6);
    auto& [sent, arrived] = last[m.time];
    sent = std::max(sent, m.sent);
    arrived = std::max(arrived, at);
  }
  for (const auto& [time, at] : handed_) {
    const auto it = last.find(time);
    if (it == last.end()) continue;
    out.added_ms.push_back(static_cast<double>(at - it->second.first) * 1e-6);
    out.forming_ms.push_back(static_cast<double>(at - it->second.second) * 1e-6);
  }
  return out;
}

}  // namespace skywatch::scaleout::testing
