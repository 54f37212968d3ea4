#include "engine/pipeline/bounded_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace skywatch {
namespace {

TEST(BoundedQueue, DropOldestEvictsAndCounts) {
  BoundedQueue<int> q(3, QueuePolicy::kDropOldest);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(q.Push(i).evicted.has_value());
  auto r = q.Push(3);
  ASSERT_TRUE(r.accepted);
  ASSERT_TRUE(r.evicted.has_value());
  EXPECT_EQ(*r.evicted, 0);
  EXPECT_EQ(*q.Push(4).evicted, 1);
  EXPECT_EQ(q.counters().dropped, 2);
  EXPECT_EQ(q.counters().max_depth, 3);
  std::vector<int> got;
  while (auto v = q.TryPop()) got.push_back(*v);
  EXPECT_EQ(got, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(q.counters().pushed, 5);
  EXPECT_EQ(q.counters().popped, 3);
}

TEST(BoundedQueue, BlockWaitsForRoomAndLosesNothing) {
  BoundedQueue<int> q(2, QueuePolicy::kBlock);
  constexpr int kItems = 2000;
  std::thread producer([&] {
    for (int i = 0; i < kItems; ++i) q.Push(i);
    q.Close();
  });
  std::vector<int> got;
  while (auto v = q.Pop()) got.push_back(*v);
  producer.join();
  ASSERT_EQ(static_cast<int>(got.size()), kItems);
  for (int i = 0; i < kItems; ++i) EXPECT_EQ(got[i], i);
  EXPECT_EQ(q.counters().dropped, 0);
  EXPECT_LE(q.counters().max_depth, 2);
}

// The dispatch stage waits for room before it takes the next set from a
// drop-oldest queue upstream, so what it takes is the newest set.
TEST(BoundedQueue, WaitForRoomReturnsOnceThereIsRoomAndFalseWhenClosed) {
  BoundedQueue<int> upstream(1, QueuePolicy::kDropOldest);
  BoundedQueue<int> q(1, QueuePolicy::kBlock);
  q.Push(0);
  std::atomic<bool> room{false};
  std::thread producer([&] {
    room = q.WaitForRoom();
    q.Push(*upstream.TryPop());
  });
  for (int i = 1; i <= 5; ++i) upstream.Push(i);  // 1-4 go stale and are dropped
  EXPECT_FALSE(room.load());
  EXPECT_EQ(q.Pop(), 0);
  producer.join();
  EXPECT_TRUE(room.load());
  EXPECT_EQ(q.Pop(), 5);
  EXPECT_EQ(upstream.counters().dropped, 4);
  q.Push(6);
  std::thread closed([&] { room = q.WaitForRoom(); });
  q.Close();
  closed.join();
  EXPECT_FALSE(room.load());
}

TEST(BoundedQueue, CloseDrainsThenEnds) {
  BoundedQueue<int> q(4, QueuePolicy::kBlock);
  q.Push(7);
  q.Push(8);
  q.Close();
  EXPECT_FALSE(q.Push(9).accepted);
  EXPECT_EQ(q.Pop(), 7);
  EXPECT_EQ(q.Pop(), 8);
  EXPECT_FALSE(q.Pop().has_value());
  EXPECT_TRUE(q.Drained());
}

TEST(BoundedQueue, CloseWakesBlockedProducerAndConsumer) {
  BoundedQueue<int> full(1, QueuePolicy::kBlock);
  full.Push(1);
  std::atomic<bool> producer_returned{false};
  std::thread producer([&] {
    const bool accepted = full.Push(2).accepted;
    EXPECT_FALSE(accepted);
    producer_returned = true;
  });
  BoundedQueue<int> empty(1, QueuePolicy::kBlock);
  std::thread consumer([&] { EXPECT_FALSE(empty.Pop().has_value()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(producer_returned.load());
  full.Close();
  empty.Close();
  producer.join();
  consumer.join();
  EXPECT_TRUE(producer_returned.load());
}

TEST(BoundedQueue, PopForTimesOut) {
  BoundedQueue<int> q(1, QueuePolicy::kDropOldest);
  EXPECT_FALSE(q.PopFor(std::chrono::milliseconds(5)).has_value());
  EXPECT_THROW(BoundedQueue<int>(0, QueuePolicy::kBlock), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
