#pragma once
// A thread whose body sleeps in steps and is woken at once to stop: the loop
// of every periodic task (the serve health publisher, the demo's console
// images, the software trigger clock). The body gets a StopSignal and returns
// when one of its waits reports a stop:
//
//   StoppableThread thread([this](const StopSignal& stop) {
//     do Publish(); while (!stop.WaitFor(std::chrono::seconds(1)));
//   });
//
// The destructor stops and joins. Declare the StoppableThread as the owner's
// LAST member, so the thread has ended before the members it uses are gone.
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace skywatch {

class StopSignal {
 public:
  // Each waits until the time or a stop, whichever comes first; true: stop.
  template <class Rep, class Period>
  bool WaitFor(std::chrono::duration<Rep, Period> duration) const {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, duration, [this] { return stop_; });
  }
  template <class Clock, class Duration>
  bool WaitUntil(std::chrono::time_point<Clock, Duration> time) const {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_until(lock, time, [this] { return stop_; });
  }
  bool stopped() const;

 private:
  friend class StoppableThread;
  void Stop();

  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  bool stop_ = false;
};

class StoppableThread {
 public:
  StoppableThread() = default;  // no thread until Start()
  explicit StoppableThread(std::function<void(const StopSignal&)> body) { Start(std::move(body)); }
  ~StoppableThread();  // Stop()
  StoppableThread(const StoppableThread&) = delete;
  StoppableThread& operator=(const StoppableThread&) = delete;

  // Runs `body` on the thread (once: std::logic_error if started before), for
  // an owner that starts it only after its constructor checked its options.
  void Start(std::function<void(const StopSignal&)> body);
  // Wakes the body's wait with "stop" and joins; idempotent.
  void Stop();

 private:
  StopSignal signal_;
  std::thread thread_;
};

}  // namespace skywatch
