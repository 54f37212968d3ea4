#pragma once
// Publishes a running engine's HealthUpdate on the bus at once (a short
// offline replay can end within the first second), then every second, from
// its own thread, until destroyed. Shared by the demo and the site engines.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "engine/events/events.h"

namespace skywatch::server {

class HealthPublisher {
 public:
  // `health` is called on the publisher's thread; an exception it throws is
  // logged as "skywatch serve: <what>: ..." and the loop goes on.
  HealthPublisher(events::EventBus& bus, std::function<events::HealthUpdate()> health,
                  std::string what);
  ~HealthPublisher();
  HealthPublisher(const HealthPublisher&) = delete;
  HealthPublisher& operator=(const HealthPublisher&) = delete;

 private:
  void Run();

  events::EventBus& bus_;
  std::function<events::HealthUpdate()> health_;
  std::string what_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace skywatch::server
