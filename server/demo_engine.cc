#include "server/demo_engine.h"

#include <iostream>
#include <mutex>

namespace skywatch::server {

std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& /*bus*/) {
  // PLACEHOLDER (issue 8): build the demo scenario with engine/sim, run it
  // through localisation and tracking, publish TrackUpdate / HealthUpdate /
  // Alert to `bus`. Until then nothing is published: the API serves an empty
  // live picture and /health reports "engine": "none".
  static std::once_flag logged;
  std::call_once(logged, [] { std::cerr << "skywatch serve: demo engine not built yet\n"; });
  return nullptr;
}

}  // namespace skywatch::server
