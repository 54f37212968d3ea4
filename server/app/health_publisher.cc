#include "server/app/health_publisher.h"

#include <chrono>

#include "engine/core/log_line.h"

namespace skywatch::server {

HealthPublisher::HealthPublisher(events::EventBus& bus,
                                 std::function<events::HealthUpdate()> health, std::string what)
    : bus_(bus),
      health_(std::move(health)),
      what_(std::move(what)),
      thread_([this](const StopSignal& stop) { Run(stop); }) {}

void HealthPublisher::Run(const StopSignal& stop) {
  do {
    try {
      bus_.Publish(health_());
    } catch (const std::exception& e) {
      LogLine("skywatch serve: ", what_, ": ", e.what());
    }
  } while (!stop.WaitFor(std::chrono::seconds(1)));
}

}  // namespace skywatch::server
