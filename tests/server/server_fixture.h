#pragma once
// A real server on 127.0.0.1 (ephemeral port) over an in-memory store, with
// one token per role and the calibration wizard's and the plan's routes
// mounted as serve mounts them (the wizard's without a session: they answer
// 503 until a test sets one).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "db/store.h"
#include "engine/events/events.h"
#include "server/http/http_server.h"
#include "server/http/plan_api.h"
#include "server/wizard/calibration_api.h"
#include "tests/server/test_client.h"

namespace skywatch::server::testing {

struct TestServer {
  explicit TestServer(ServerOptions options = {}, std::optional<std::string> env_token = {},
                      std::string db_path = ":memory:") {
    options.address = "127.0.0.1";
    options.port = 0;
    db::SqliteStoreOptions store_options;
    store_options.path = db_path;
    store_options.flush_interval_s = 0.05;
    if (db_path == ":memory:") {  // the incidents' media in a fresh folder of their own
      static int count = 0;
      store_options.media_dir = std::string(SKYWATCH_TEST_TMP) + "/server_media_" +
                                std::to_string(::getpid()) + "_" + std::to_string(++count);
      std::filesystem::remove_all(store_options.media_dir);
    }
    store = db::OpenSqliteStore(store_options);
    calibration = std::make_unique<CalibrationApi>(*store);
    options.api.routes = calibration->Routes();
    for (JsonRoute& route : PlanRoutes()) options.api.routes.push_back(std::move(route));
    server = std::make_unique<Server>(options, *store, bus, std::move(env_token));
    server->Start();
    viewer = server->auth().CreateToken(Role::kViewer, "test viewer", 1.0).first;
    op = server->auth().CreateToken(Role::kOperator, "test operator", 1.0).first;
    admin = server->auth().CreateToken(Role::kAdmin, "test admin", 1.0).first;
  }
  ~TestServer() {
    server.reset();
    calibration.reset();
    store.reset();
  }
  unsigned short port() const { return server->port(); }
  bool Healthy() {
    try {
      HttpClient client(port());
      return client.Get("/api/v1/health").status == 200;
    } catch (const std::exception&) {
      return false;
    }
  }

  std::unique_ptr<db::Store> store;
  events::EventBus bus;
  std::unique_ptr<CalibrationApi> calibration;  // the wizard's routes
  std::unique_ptr<Server> server;
  std::string viewer, op, admin;
};

inline events::TrackUpdate MakeTracks(int frame, int n_tracks) {
  events::TrackUpdate update;
  update.frame = frame;
  update.t = frame * 0.04;
  for (int i = 0; i < n_tracks; ++i) {
    events::TrackState track;
    track.id = i + 1;
    track.t = update.t;
    track.position = {10.0 * i + frame, 5.0, 50.0 + i};
    track.velocity = {1.0, 0.0, -0.5};
    for (int k = 0; k < 9; ++k) track.covariance[k] = k % 4 == 0 ? 0.5 : 0.0;
    track.state = "confirmed";
    // Track i + 1: drone 0.6, bird 0.7, aircraft 0.8, unknown 0.9, drone ...
    track.target_class = static_cast<TargetClass>(i % kNumTargetClasses);
    track.class_score = 0.6 + 0.1 * (i % kNumTargetClasses);
    update.tracks.push_back(track);
  }
  return update;
}

inline std::filesystem::path FreshDir(const std::string& name) {
  const auto dir = std::filesystem::path(SKYWATCH_TEST_TMP) /
                   ("server_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace skywatch::server::testing
