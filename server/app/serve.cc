#include "server/app/serve.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <csignal>
#include <cstdlib>

#include "db/store.h"
#include "engine/alerts/alert_monitor.h"
#include "engine/core/error.h"
#include "engine/core/log_line.h"
#include "engine/events/events.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "server/app/c2_outputs.h"
#include "server/app/demo_calibration.h"
#include "server/app/demo_engine.h"
#include "server/app/site_calibration.h"
#include "server/app/site_config.h"
#include "server/app/site_engine.h"
#include "server/app/site_layout.h"
#include "server/http/http_server.h"
#include "server/http/plan_api.h"
#include "server/http/zone_json.h"
#include "server/wizard/calibration_api.h"

namespace skywatch::server {

namespace net = boost::asio;

namespace {

// The admin token: SKYWATCH_ADMIN_TOKEN's, or one written beside the
// database (--token-file) the first time.
void AnnounceAdminToken(const ServeOptions& options, bool from_environment, Server& server,
                        double now) {
  const std::string token_file =
      !options.token_file.empty() ? options.token_file
                                  : (options.db == ":memory:" ? std::string("skywatch.admin-token")
                                                              : options.db + ".admin-token");
  if (from_environment) {
    LogLine("skywatch serve: admin token from SKYWATCH_ADMIN_TOKEN");
  } else if (const auto written = server.auth().EnsureAdminToken(token_file, now)) {
    LogLine("skywatch serve: created an admin token, written to ", *written);
  }
}

// The live C2 outputs (none if the site config has no c2 outputs). A SAPIENT
// node registers the health of every camera of the rig it runs.
std::unique_ptr<C2Outputs> StartC2Outputs(const SiteConfig& site, const SiteConfig& running,
                                          bool demo, events::EventBus& bus, Server& server) {
  if (site.c2.outputs.empty()) return nullptr;
  C2Settings c2_settings = site.c2;
  const Rig c2_rig = demo ? ParseRig(DemoRigJson(), "demo rig") : running.rig;
  for (C2OutputSettings& o : c2_settings.outputs) {
    for (const RigCamera& camera : c2_rig.cameras) o.options.sapient.cameras.push_back(camera.id);
  }
  auto c2_outputs = std::make_unique<C2Outputs>(bus, *site.c2.site, c2_settings);
  C2Outputs* outputs = c2_outputs.get();
  server.hub().AddHealthSection("c2", [outputs] { return C2StateJson(outputs->State()); });
  server.hub().AddMetricsSection([outputs] { return C2StateMetrics(outputs->State()); });
  for (const C2OutputSettings& o : site.c2.outputs) {
    LogLine("skywatch serve: C2 output ", c2::C2FormatName(o.format), " over ",
            C2TransportName(o.transport), " to ", o.address);
  }
  return c2_outputs;
}

// What runs, one log line each.
void AnnounceEngine(const std::string& name, const SiteConfig& site, const SiteLayout* layout,
                    bool running, const std::string& unposed, std::size_t zone_count) {
  const bool demo = site.source == SiteSource::kDemo;
  if (layout) LogLine("skywatch serve: ", name, " layout: ", layout->note);
  if (!running) {
    LogLine("skywatch serve: ", name, " not calibrated (camera ", unposed,
            " has no pose): no surveillance engine, calibrate it in the browser's wizard and "
            "restart serve; ",
            zone_count, " zones watched");
  } else {
    LogLine("skywatch serve: ", name, " running (",
            !demo ? std::string(SiteSourceName(site.source)) +
                        " source: detection, association, localisation and tracking"
            : site.demo_cameras == DemoCameras::kRendered
                ? std::string("demo source: rendered cameras, real detection, classification, "
                              "association, localisation and tracking")
                : std::string("demo source: simulated cameras and detections, real "
                              "association, localisation and tracking"),
            "), ", zone_count, " zones watched");
  }
}

// Retention every history.every_s (a minute by default): evidence media by
// wall-clock age, total size and a free-space floor (the site config's
// evidence.retention; docs/evidence.md "Retention"); the track history by the
// site config's history section on the rig clock of the newest live data
// (track times are rig-clock seconds, not wall-clock).
class RetentionLoop {
 public:
  RetentionLoop(net::io_context& ioc, db::Store& store, Hub& hub,
                const db::MediaRetentionPolicy& media, const HistorySettings& history)
      : timer_(ioc), store_(store), hub_(hub), media_(media), history_(history) {}
  void Schedule() {
    timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(history_.every_s)));
    timer_.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      Apply();
      Schedule();
    });
  }
  void Cancel() { timer_.cancel(); }

 private:
  void Apply() {
    try {
      const double wall =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      store_.ApplyMediaRetention(media_, wall);
    } catch (const std::exception& e) {
      LogLine("skywatch serve: media retention failed: ", e.what());
    }
    const auto tracks = hub_.LiveTracks();
    if (!tracks.empty()) {
      try {
        store_.ApplyRetention(history_.retention, tracks.front().value("t", 0.0));
      } catch (const std::exception& e) {
        LogLine("skywatch serve: retention failed: ", e.what());
      }
    }
  }

  net::steady_timer timer_;
  db::Store& store_;
  Hub& hub_;
  const db::MediaRetentionPolicy media_;
  const HistorySettings history_;
};

}  // namespace

int RunServe(const ServeOptions& options) {
  if (options.demo_cameras && !options.config.empty())
    throw InputError(
        "--demo-cameras: only for the built-in demo (no --config); a config's demo source says "
        "it in source.cameras");
  const SiteConfig site =
      options.config.empty()
          ? DemoSiteConfig(options.demo_cameras.value_or(DemoCameras::kSimulated))
          : ReadSiteConfig(options.config);
  CheckSiteInputs(site, options.config);  // bad videos exit 2 before the database opens
  ServerOptions server_options;
  ParseListenAddress(options.listen, "--listen", &server_options);
  server_options.web_root = options.web;

  db::SqliteStoreOptions store_options;
  store_options.path = options.db;
  store_options.incidents = site.evidence.incidents;
  auto store = db::OpenSqliteStore(store_options);
  events::EventBus bus;

  // Zones: the site's are (re)written at every start, zones added through the
  // API stay; the alert rules run on the bus from before the engine starts.
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  for (const auto& zone : site.zones) {
    store->PutZone({zone.id, DumpJson(ZoneJson(zone)), "site config", now});
  }
  alerts::AlertMonitor alert_monitor(bus, site.rules, StoredZones(*store));
  server_options.api.zones_changed = [&alert_monitor](std::vector<alerts::Zone> zones) {
    alert_monitor.SetZones(std::move(zones));
  };

  const char* env_token = std::getenv("SKYWATCH_ADMIN_TOKEN");
  std::optional<std::string> admin_token;
  if (env_token != nullptr && env_token[0] != '\0') admin_token = std::string(env_token);
  const bool demo = site.source == SiteSource::kDemo;
  // The layout the engine runs on is the active one (the console draws it):
  // the demo's rig, or for a configured site its config's rig unless a
  // layout saved in the wizard has replaced it (server/app/site_layout.h).
  std::optional<SiteLayout> layout;
  if (demo) {
    if (!store->ActiveRig()) store->AddRigVersion(DemoRigJson(), "demo site", now);
  } else {
    layout = ChooseSiteLayout(*store, site, now);
  }
  const SiteConfig running = demo ? site : SiteOnLayout(site, layout->rig);
  // The browser calibration wizard (demo site: the simulated calibration
  // flight; a configured site: its recordings, server/app/site_calibration.h);
  // its state lives next to the database, so the wizard resumes.
  CalibrationSessionOptions calibration_options;
  if (options.db != ":memory:") calibration_options.state_path = options.db + ".calibration.json";
  auto calibration = std::make_unique<CalibrationSession>(
      demo ? DemoCalibrationSite() : SiteCalibration(running), bus, calibration_options);
  CalibrationApi calibration_api(*store);  // mounted into the server's routes
  calibration_api.SetSession(calibration.get());
  server_options.api.routes = calibration_api.Routes();
  for (JsonRoute& route : PlanRoutes()) server_options.api.routes.push_back(std::move(route));
  // The tracks' WGS84 origin (GET /tracks/geojson): the running rig's, or the
  // one the demo's c2 section gives (the same the C2 outputs use).
  server_options.api.site_origin = site.c2.site ? site.c2.site : running.rig.site;
  Server server(server_options, *store, bus, admin_token);

  AnnounceAdminToken(options, admin_token.has_value(), server, now);

  // The live C2 outputs hear the bus from before the engine starts; /health
  // shows each one's state (docs/c2.md "Live outputs").
  std::unique_ptr<C2Outputs> c2_outputs = StartC2Outputs(site, running, demo, bus, server);

  // Signals are caught from before the port opens: a SIGINT during start-up
  // still stops cleanly.
  net::io_context main_ioc;
  net::signal_set signals(main_ioc, SIGINT, SIGTERM);
  server.Start();
  LogLine("skywatch serve: listening on http://", server_options.address, ":", server.port(),
          " (database ", options.db, ")");
  // A site whose layout has a camera without a pose is not calibrated yet:
  // no surveillance engine, only the wizard (its saved layout is what the
  // engine runs on from the next start).
  const std::string unposed = demo ? "" : CameraWithoutPose(running.rig);
  std::unique_ptr<RunningEngine> engine;
  if (demo) {
    engine = StartDemoEngine(bus, DemoOptions(site, options.demo_speed));
  } else if (unposed.empty()) {
    engine = StartSiteEngine(bus, running);
  }
  server.api().recovery().SetController(engine ? engine->recovery() : nullptr);
  const std::string name = options.config.empty() ? std::string("demo site") : "site " + site.name;
  AnnounceEngine(name, site, layout ? &*layout : nullptr, engine != nullptr, unposed,
                 alert_monitor.Zones().size());

  RetentionLoop retention(main_ioc, *store, server.hub(), site.evidence.retention, site.history);
  retention.Schedule();
  signals.async_wait([&](boost::system::error_code, int signal) {
    LogLine("skywatch serve: ", signal == SIGINT ? "SIGINT" : "SIGTERM", ", stopping");
    retention.Cancel();
  });
  main_ioc.run();

  server.api().recovery().SetController(nullptr);
  engine.reset();  // the engine first: nothing is published after this
  server.Stop();
  c2_outputs.reset();  // after the server: /health asks it until then
  store->Flush();
  LogLine("skywatch serve: stopped");
  return 0;
}

}  // namespace skywatch::server
