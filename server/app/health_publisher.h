#pragma once
// Publishes a running engine's HealthUpdate on the bus at once (a short
// offline replay can end within the first second), then every second, from
// its own thread, until destroyed. Shared by the demo and the site engines.
#include <functional>
#include <string>

#include "engine/core/stoppable_thread.h"
#include "engine/events/events.h"

namespace skywatch::server {

class HealthPublisher {
 public:
  // `health` is called on the publisher's thread; an exception it throws is
  // logged as "skywatch serve: <what>: ..." and the loop goes on.
  HealthPublisher(events::EventBus& bus, std::function<events::HealthUpdate()> health,
                  std::string what);

 private:
  void Run(const StopSignal& stop);

  events::EventBus& bus_;
  std::function<events::HealthUpdate()> health_;
  std::string what_;
  StoppableThread thread_;  // last: stops before the members it uses go
};

}  // namespace skywatch::server
