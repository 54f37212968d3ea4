// Server throughput on 127.0.0.1: keep-alive GET /api/v1/health requests per
// second, and WebSocket fan-out (one tracks frame to N clients).
#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>

#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

void BM_HealthKeepAlive(benchmark::State& state) {
  TestServer s;
  HttpClient client(s.port());
  for (auto _ : state) {
    const auto r = client.Get("/api/v1/health");
    if (r.status != 200) state.SkipWithError("health failed");
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HealthKeepAlive)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_TracksAuthenticated(benchmark::State& state) {
  TestServer s;
  s.bus.Publish(MakeTracks(1, 10));
  HttpClient client(s.port());
  for (auto _ : state) {
    const auto r = client.Get("/api/v1/tracks", s.viewer);
    if (r.status != 200) state.SkipWithError("tracks failed");
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TracksAuthenticated)->Unit(benchmark::kMicrosecond)->UseRealTime();

// Time from Publish() until every one of N clients has the frame (10 tracks).
void BM_WebSocketFanout(benchmark::State& state) {
  const int n_clients = static_cast<int>(state.range(0));
  TestServer s;
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < n_clients; ++i) {
    clients.push_back(std::make_unique<WsClient>(s.port(), "/api/v1/stream", s.viewer));
  }
  WaitFor([&] { return s.server->metrics().ws_clients == n_clients; });
  int frame = 0;
  for (auto _ : state) {
    ++frame;
    s.bus.Publish(MakeTracks(frame, 10));
    for (auto& c : clients) {
      for (;;) {
        auto m = c->ReadJson(std::chrono::seconds(5));
        if (!m) {
          state.SkipWithError("client lost");
          return;
        }
        if ((*m)["type"] == "tracks" && (*m)["frame"] == frame) break;
      }
    }
  }
  state.SetItemsProcessed(state.iterations() * n_clients);
}
BENCHMARK(BM_WebSocketFanout)
    ->Arg(1)
    ->Arg(10)
    ->Arg(50)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
}  // namespace skywatch::server::testing
BENCHMARK_MAIN();
