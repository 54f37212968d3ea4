#include "server/app/mqtt_site_engine.h"

#include <unistd.h>

#include <atomic>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "server/app/frame_engine.h"
#include "server/app/health_publisher.h"
#include "server/app/result_publisher.h"
#include "server/scaleout/candidate_inbox.h"
#include "server/scaleout/candidate_recording.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::server {
namespace {

class MqttSiteEngine : public RunningEngine {
 public:
  MqttSiteEngine(events::EventBus& bus, const SiteConfig& site)
      : rig_(std::make_shared<const Rig>(site.rig)), publisher_(bus, *rig_) {
    const MqttSiteSettings& m = site.mqtt;
    if (!m.record.empty()) recorder_ = std::make_unique<scaleout::CandidateRecorder>(m.record);
    scaleout::InboxOptions inbox;
    inbox.site = m.site;
    for (const RigCamera& camera : rig_->cameras) inbox.cameras.push_back(camera.id);
    inbox.nodes = m.nodes;
    inbox.clock_tolerance = m.clock_tolerance;
    if (!m.replay.empty()) inbox.now = [this] { return replay_clock_.load(); };
    if (recorder_) {
      inbox.record = [this](const scaleout::MqttMessage& message, TimeNs at) {
        recorder_->Write(message, at);
      };
    }
    inbox_ = std::make_unique<scaleout::CandidateInbox>(inbox);

    SurveillanceOptions options;
    options.pipeline = scaleout::FusionPipelineOptions(m.sync_tolerance, m.sync_max_wait);
    options.observations = inbox_->Observations();
    options.before_fuse = inbox_->SetHandedToFusion();  // the split's added latency
    std::vector<std::unique_ptr<FrameSource>> sources;
    for (int c = 0; c < static_cast<int>(rig_->cameras.size()); ++c)
      sources.push_back(inbox_->Source(c));
    pipeline_ = StartSitePipeline(rig_, std::move(sources), options, publisher_);

    if (!m.replay.empty()) {
      replay_ = std::make_unique<scaleout::CandidateReplay>(
          scaleout::ReadCandidateRecording(m.replay), 1.0,
          [this](TimeNs at) { replay_clock_ = at; },
          [this](const scaleout::MqttMessage& message) { inbox_->Receive(message); });
    } else {
      StartClient(m);
    }
    health_ = std::make_unique<HealthPublisher>(
        bus,
        [this] {
          events::HealthUpdate h = pipeline_->Health(publisher_.last_t());
          inbox_->Annotate(&h);
          return h;
        },
        "mqtt site health");
  }
  ~MqttSiteEngine() override {
    health_.reset();
    client_.reset();  // no more messages
    replay_.reset();
    inbox_->Close();  // the cameras end: the pipeline drains
    pipeline_->Stop();
  }

 private:
  void StartClient(const MqttSiteSettings& m) {
    scaleout::MosquittoClientOptions client;
    client.client_id = "skywatch-fusion-" + m.site + "-" + std::to_string(::getpid());
    client.broker = m.broker;
    client.subscriptions = {{scaleout::CandidatesFilter(m.site), 1},
                            {scaleout::StatusFilter(m.site), 1}};
    client.on_message = [this](const scaleout::MqttMessage& message) { inbox_->Receive(message); };
    client_ = std::make_unique<scaleout::MosquittoClient>(client);
  }

  std::shared_ptr<const Rig> rig_;
  ResultPublisher publisher_;
  std::unique_ptr<scaleout::CandidateRecorder> recorder_;
  std::atomic<TimeNs> replay_clock_{0};
  std::unique_ptr<scaleout::CandidateInbox> inbox_;  // the pipeline's sources: outlives it
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<scaleout::MosquittoClient> client_;
  std::unique_ptr<scaleout::CandidateReplay> replay_;
  std::unique_ptr<HealthPublisher> health_;
};

}  // namespace

std::unique_ptr<RunningEngine> StartMqttSiteEngine(events::EventBus& bus, const SiteConfig& site) {
  if (site.source != SiteSource::kMqtt)
    throw std::invalid_argument("StartMqttSiteEngine: not an mqtt site");
  return std::make_unique<MqttSiteEngine>(bus, site);
}

}  // namespace skywatch::server
