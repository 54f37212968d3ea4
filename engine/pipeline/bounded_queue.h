#pragma once
// A bounded multi-producer multi-consumer queue with an explicit policy for
// a full queue: kDropOldest (the producer never waits: the oldest item is
// evicted, returned to the producer and counted) or kBlock (the producer
// waits for room: back-pressure). Close() wakes everyone; Pop() drains what
// is left, then returns std::nullopt.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <utility>

namespace skywatch {

enum class QueuePolicy { kDropOldest, kBlock };

inline const char* QueuePolicyName(QueuePolicy policy) {
  return policy == QueuePolicy::kDropOldest ? "drop_oldest" : "block";
}

struct QueueCounters {
  std::int64_t pushed = 0;
  std::int64_t popped = 0;
  std::int64_t dropped = 0;  // evicted by kDropOldest, or pushed after Close()
  int depth = 0;
  int max_depth = 0;
  int capacity = 0;
};

template <typename T>
class BoundedQueue {
 public:
  BoundedQueue(int capacity, QueuePolicy policy) : capacity_(capacity), policy_(policy) {
    if (capacity < 1) throw std::invalid_argument("BoundedQueue: capacity must be >= 1");
    counters_.capacity = capacity;
  }
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  struct PushResult {
    bool accepted = false;     // false only when the queue is closed
    std::optional<T> evicted;  // kDropOldest: the item that made room
  };

  // kDropOldest never waits. kBlock waits until there is room or the queue
  // is closed.
  PushResult Push(T item) {
    PushResult result;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (policy_ == QueuePolicy::kBlock) {
        not_full_.wait(lock,
                       [&] { return closed_ || static_cast<int>(items_.size()) < capacity_; });
      }
      if (closed_) {
        ++counters_.dropped;
        return result;
      }
      if (static_cast<int>(items_.size()) >= capacity_) {
        result.evicted = std::move(items_.front());
        items_.pop_front();
        ++counters_.dropped;
      }
      items_.push_back(std::move(item));
      ++counters_.pushed;
      UpdateDepth();
      result.accepted = true;
    }
    not_empty_.notify_one();
    return result;
  }

  // Waits until there is room (or the queue is closed); false if closed.
  // A single producer that waits here before it takes its next item from
  // upstream never holds an item while it waits: with a kDropOldest queue
  // upstream, what it takes is the newest, not one that went stale.
  bool WaitForRoom() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || static_cast<int>(items_.size()) < capacity_; });
    return !closed_;
  }

  // Waits for an item; std::nullopt once the queue is closed and empty.
  std::optional<T> Pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return TakeFront(lock);
  }

  // Waits at most `timeout`; std::nullopt on timeout or closed and empty.
  template <typename Rep, typename Period>
  std::optional<T> PopFor(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); });
    return TakeFront(lock);
  }

  std::optional<T> TryPop() {
    std::unique_lock<std::mutex> lock(mutex_);
    return TakeFront(lock);
  }

  // No more pushes; waiting producers and consumers wake up. Items already
  // queued can still be popped (drain).
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  bool closed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }
  bool Drained() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_ && items_.empty();
  }
  int size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(items_.size());
  }
  int capacity() const { return capacity_; }
  QueuePolicy policy() const { return policy_; }
  QueueCounters counters() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return counters_;
  }

 private:
  std::optional<T> TakeFront(std::unique_lock<std::mutex>& lock) {
    if (items_.empty()) return std::nullopt;
    std::optional<T> item(std::move(items_.front()));
    items_.pop_front();
    ++counters_.popped;
    UpdateDepth();
    lock.unlock();
    not_full_.notify_all();  // a blocked Push() and a WaitForRoom() may both wait
    return item;
  }
  void UpdateDepth() {
    counters_.depth = static_cast<int>(items_.size());
    if (counters_.depth > counters_.max_depth) counters_.max_depth = counters_.depth;
    counters_.capacity = capacity_;
  }

  const int capacity_;
  const QueuePolicy policy_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<T> items_;
  bool closed_ = false;
  QueueCounters counters_;
};

}  // namespace skywatch
