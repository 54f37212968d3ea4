#include "server/health_publisher.h"

#include <chrono>
#include <iostream>

namespace skywatch::server {

HealthPublisher::HealthPublisher(events::EventBus& bus,
                                 std::function<events::HealthUpdate()> health, std::string what)
    : bus_(bus), health_(std::move(health)), what_(std::move(what)) {
  thread_ = std::thread([this] { Run(); });
}

HealthPublisher::~HealthPublisher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void HealthPublisher::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  do {
    try {
      bus_.Publish(health_());
    } catch (const std::exception& e) {
      std::cerr << "skywatch serve: " << what_ << ": " << e.what() << "\n";
    }
  } while (!cv_.wait_for(lock, std::chrono::seconds(1), [this] { return stop_; }));
}

}  // namespace skywatch::server
