// The engines' result publisher (server/app/result_publisher.h).
#include "server/app/result_publisher.h"

#include <gtest/gtest.h>

#include <mutex>

namespace skywatch::server {
namespace {

TEST(ResultPublisher, PublisherThrottlesCandidatesButNotTracks) {
  events::EventBus bus;
  std::mutex mutex;
  int candidates = 0, tracks = 0;
  events::ScopedSubscription sub(bus, [&](const events::Event& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (std::holds_alternative<events::CandidateUpdate>(e)) ++candidates;
    if (std::holds_alternative<events::TrackUpdate>(e)) ++tracks;
  });
  ResultPublisher publisher(bus, std::vector<CameraId>{"cam1"}, 10);
  for (int i = 0; i < 20; ++i) {
    SurveillanceResult r;
    r.update.t = i * 0.01;
    publisher(r);
  }
  EXPECT_EQ(tracks, 20);
  EXPECT_EQ(candidates, 1);  // 20 sets within far less than 100 ms
  EXPECT_DOUBLE_EQ(publisher.last_t(), 0.19);
}

}  // namespace
}  // namespace skywatch::server
