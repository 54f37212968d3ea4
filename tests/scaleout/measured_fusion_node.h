#pragma once
// The fusion node's transport and pipeline (its MQTT client, the inbox, the
// live SurveillancePipeline with FusionPipelineOptions) with the latency the
// split adds measured apart from the pipeline's own (docs/scale-out.md
// "Added latency of the split"), for the benchmark and the tests:
//
//   transit      a message's sent_ns -> its arrival in the MQTT callback
//   set forming  a set's last message's arrival -> the set handed to fusion
//                (its last camera's rows taken by the detect stage)
//   added        a set's last message's sent_ns -> the set handed to fusion
//
// (wall clock; publishers on this host, so no clock offset to remove).
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/scenario.h"
#include "server/scaleout/candidate_inbox.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::scaleout::testing {

struct SplitLatency {
  std::vector<double> transit_ms, forming_ms, added_ms;
};

// p in [0, 1] of `values` (0 when empty).
double Percentile(std::vector<double> values, double p);

class MeasuredFusionNode {
 public:
  MeasuredFusionNode(const sim::Scenario& scenario, const std::vector<NodeCameras>& nodes,
                     const BrokerSettings& broker, const std::string& site);
  ~MeasuredFusionNode();
  // Disconnects and drains the pipeline; then the numbers below are final.
  void Stop();
  SplitLatency Latency() const;
  PipelineStats Stats() const { return stats_; }  // at Stop()
  std::int64_t sets() const { return sets_.load(); }
  std::int64_t tracks() const { return tracks_.load(); }  // summed over the sets

 private:
  std::unique_ptr<CandidateInbox> inbox_;
  mutable std::mutex mutex_;
  std::vector<std::pair<TimeNs, std::string>> arrivals_;  // candidate payloads
  std::map<TimeNs, TimeNs> handed_;  // capture time -> its last camera's rows taken
  std::atomic<std::int64_t> sets_{0}, tracks_{0};
  PipelineStats stats_;
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<MosquittoClient> client_;
};

}  // namespace skywatch::scaleout::testing
