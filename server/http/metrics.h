#pragma once
// Counters the server keeps for GET /api/v1/metrics (Prometheus text). Plain
// atomics: incremented on any thread, read when the metrics are rendered.
#include <atomic>
#include <cstdint>

namespace skywatch::server {

struct Metrics {
  std::atomic<std::int64_t> http_requests{0};
  std::atomic<std::int64_t> http_responses_2xx{0};
  std::atomic<std::int64_t> http_responses_4xx{0};
  std::atomic<std::int64_t> http_responses_5xx{0};
  std::atomic<std::int64_t> http_malformed{0};  // parse errors, body too large
  std::atomic<std::int64_t> ws_clients{0};      // gauge
  std::atomic<std::int64_t> ws_messages_sent{0};
  std::atomic<std::int64_t> ws_tracks_replaced{0};  // "latest wins" drops
  std::atomic<std::int64_t> ws_closed_slow{0};
  std::atomic<std::int64_t> ws_bad_frames{0};
  std::atomic<std::int64_t> track_updates{0};
  std::atomic<std::int64_t> health_updates{0};
  std::atomic<std::int64_t> alerts{0};
  std::atomic<std::int64_t> evidence_media{0};     // media of Evidence events stored
  std::atomic<std::int64_t> evidence_failures{0};  // media the store could not write
  std::atomic<std::int64_t> calibration_updates{0};
  std::atomic<std::int64_t> events_coalesced{0};  // bus events replaced before the hub ran
  std::atomic<std::int64_t> candidate_updates{0};
  std::atomic<std::int64_t> camera_images{0};              // CameraImage events from the engine
  std::atomic<std::int64_t> camera_image_bytes_served{0};  // JPEG bytes of GET /cameras/{id}/image

  void CountStatus(int status) {
    if (status < 400) {
      ++http_responses_2xx;
    } else if (status < 500) {
      ++http_responses_4xx;
    } else {
      ++http_responses_5xx;
    }
  }
};

}  // namespace skywatch::server
