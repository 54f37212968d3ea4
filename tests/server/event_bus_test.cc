#include "engine/events/events.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace skywatch::events {
namespace {

TEST(EventBus, DeliversToEverySubscriberUntilUnsubscribed) {
  EventBus bus;
  std::vector<FrameIndex> a, b;
  const auto id_a = bus.Subscribe([&](const Event& e) {
    if (auto* u = std::get_if<TrackUpdate>(&e)) a.push_back(u->frame);
  });
  bus.Subscribe([&](const Event& e) {
    if (auto* u = std::get_if<TrackUpdate>(&e)) b.push_back(u->frame);
  });
  TrackUpdate update;
  update.frame = 1;
  bus.Publish(update);
  bus.Unsubscribe(id_a);
  update.frame = 2;
  bus.Publish(update);
  bus.Publish(Alert{});  // other types pass through the same bus
  EXPECT_EQ(a, (std::vector<FrameIndex>{1}));
  EXPECT_EQ(b, (std::vector<FrameIndex>{1, 2}));
  EXPECT_EQ(bus.SubscriberCount(), 1u);
}

TEST(EventBus, ScopedSubscriptionAndSelfUnsubscribe) {
  EventBus bus;
  int n = 0;
  {
    ScopedSubscription sub(bus, [&](const Event&) { ++n; });
    bus.Publish(HealthUpdate{});
  }
  bus.Publish(HealthUpdate{});
  EXPECT_EQ(n, 1);
  EventBus::SubscriptionId self = 0;
  int calls = 0;
  self = bus.Subscribe([&](const Event&) {
    ++calls;
    bus.Unsubscribe(self);  // allowed from inside a handler
  });
  bus.Publish(HealthUpdate{});
  bus.Publish(HealthUpdate{});
  EXPECT_EQ(calls, 1);
}

TEST(EventBus, ConcurrentPublishAndSubscribe) {
  EventBus bus;
  std::atomic<long> received{0};
  bus.Subscribe([&](const Event&) { ++received; });
  std::atomic<bool> stop{false};
  std::thread churn([&] {
    while (!stop) {
      ScopedSubscription temporary(bus, [](const Event&) {});
    }
  });
  std::vector<std::thread> publishers;
  for (int p = 0; p < 4; ++p) {
    publishers.emplace_back([&] {
      for (int i = 0; i < 5000; ++i) bus.Publish(CalibrationProgress{});
    });
  }
  for (auto& p : publishers) p.join();
  stop = true;
  churn.join();
  EXPECT_EQ(received.load(), 20000);
  EXPECT_EQ(bus.SubscriberCount(), 1u);
}

}  // namespace
}  // namespace skywatch::events
