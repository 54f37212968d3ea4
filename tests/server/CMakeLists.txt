# Server tests over real sockets on 127.0.0.1 (docs/server.md). The test
# server (server_fixture.h) is the HTTP core with the wizard's routes mounted,
# as serve runs it.
add_library(skywatch_server_testing STATIC test_client.cc)
target_include_directories(skywatch_server_testing PUBLIC ${SKYWATCH_SOURCE_ROOT})
target_link_libraries(skywatch_server_testing PUBLIC skywatch::wizard skywatch::http)

skywatch_test(server_test
  SOURCES server_test.cc stream_test.cc event_bus_test.cc openapi_test.cc zones_test.cc
          camera_stream_test.cc invalid_utf8_test.cc plan_api_test.cc incidents_test.cc
          geojson_test.cc incident_stream_test.cc incident_grouping_test.cc
          evidence_config_test.cc history_config_test.cc result_publisher_test.cc prometheus_test.cc
  DEPS skywatch_server_testing skywatch::app skywatch::display)
target_compile_definitions(server_test PRIVATE
  SKYWATCH_OPENAPI="${SKYWATCH_SOURCE_ROOT}/docs/openapi.yaml")

# `skywatch serve` as a process (needs the executable); the kill -9 test reads
# the database file with SQLite directly.
find_package(SQLite3 REQUIRED)
skywatch_test(serve_test
  SOURCES serve_test.cc serve_site_test.cc serve_video_test.cc serve_disk_full_test.cc
  DEPS skywatch_server_testing skywatch_testing skywatch::app SQLite::SQLite3)
add_dependencies(serve_test skywatch)

# The recovery console's API, the demo site's drone landed end to end
# (docs/server.md "Recovery").
skywatch_test(recovery_api_test
  SOURCES recovery_api_test.cc
  DEPS skywatch_server_testing skywatch::app)

# The demo site as serve ships it: rendered cameras, the real detector and
# classifier (server/app/demo_engine.h); about a core against the wall clock,
# so not in the sanitizer trees.
skywatch_test(demo_engine_test
  SOURCES demo_engine_test.cc
  DEPS skywatch::app)

# The browser calibration wizard's routes (server/wizard/calibration_api.h) on the
# simulated calibration flight.
skywatch_test(calibration_api_test
  SOURCES calibration_api_test.cc
  DEPS skywatch_server_testing skywatch::app)
target_compile_definitions(calibration_api_test PRIVATE
  SKYWATCH_OPENAPI="${SKYWATCH_SOURCE_ROOT}/docs/openapi.yaml")

# The site config's Aravis camera settings into Aravis's in-process fake
# camera (server/app/site_config.*, SiteAravisOptions in server/app/site_engine.h).
skywatch_test(site_aravis_test
  SOURCES site_aravis_test.cc
  DEPS skywatch::app)

# The wizard on a configured site: `serve --config` on rendered flight videos
# with an uncalibrated rig, walked over HTTP (server/app/site_calibration.h), and
# which layout a configured site runs on (server/app/site_layout.h).
skywatch_test(serve_calibration_test
  SOURCES serve_calibration_test.cc
  DEPS skywatch_server_testing skywatch_testing skywatch::app)
add_dependencies(serve_calibration_test skywatch)
skywatch_test(site_layout_test
  SOURCES site_layout_test.cc
  DEPS skywatch::app)

# The live C2 outputs of serve on the demo site, to receivers on 127.0.0.1
# (docs/c2.md "Live outputs").
skywatch_test(c2_live_test
  SOURCES c2_live_test.cc
  DEPS skywatch_server_testing skywatch_testing)
add_dependencies(c2_live_test skywatch)
