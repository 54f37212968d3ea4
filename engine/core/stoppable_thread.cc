#include "engine/core/stoppable_thread.h"

#include <stdexcept>

namespace skywatch {

bool StopSignal::stopped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stop_;
}

void StopSignal::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

void StoppableThread::Start(std::function<void(const StopSignal&)> body) {
  if (thread_.joinable() || signal_.stopped())
    throw std::logic_error("StoppableThread: started twice, or after Stop()");
  thread_ = std::thread([this, body = std::move(body)] { body(signal_); });
}

StoppableThread::~StoppableThread() { Stop(); }

void StoppableThread::Stop() {
  signal_.Stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace skywatch
