# The application layer: the `skywatch` command line (cli/) and, later, the
# HTTP/WebSocket server. It talks to the engine through its public headers.

# The appliance's HTTP/WebSocket server (docs/server.md): it talks to the
# engine only through engine/events (typed events) and persists through db/.
find_package(Boost 1.74 REQUIRED)
skywatch_library(server
  SOURCES api.cc auth.cc camera_image_api.cc demo_engine.cc demo_recovery.cc event_json.cc health_publisher.cc http_server.cc hub.cc
          recovery_api.cc serve.cc site_config.cc site_engine.cc site_layout.cc static_files.cc zone_json.cc
  DEPS skywatch::alerts skywatch::guidance skywatch::display skywatch::surveillance skywatch::sim skywatch::tracking skywatch::localization skywatch::io skywatch::db Boost::headers nlohmann_json::nlohmann_json Threads::Threads)

# The browser calibration wizard (docs/calibration.md "Wizard").
target_sources(skywatch_server PRIVATE calibration_api.cc calibration_boards.cc calibration_report.cc calibration_session.cc demo_calibration.cc site_calibration.cc)
target_link_libraries(skywatch_server PUBLIC skywatch::calibration)

add_executable(skywatch
  cli/main.cc
  cli/cli_common.cc
  cli/cmd_serve.cc
  cli/cmd_simulate.cc
  cli/cmd_track.cc
  cli/cmd_detect.cc
  cli/cmd_calibrate.cc
  cli/cmd_recover.cc
  cli/cmd_bench.cc)
target_compile_options(skywatch PRIVATE ${SKYWATCH_WARNINGS})
target_include_directories(skywatch PRIVATE ${SKYWATCH_SOURCE_ROOT})
target_link_libraries(skywatch PRIVATE CLI11::CLI11 skywatch::io skywatch::server)
foreach(optional_module sim localization tracking detection calibration pipeline surveillance guidance)
  if(TARGET skywatch_${optional_module})
    target_link_libraries(skywatch PRIVATE skywatch::${optional_module})
  endif()
endforeach()

skywatch_benchmark(server_benchmark
  SOURCES server_benchmark.cc ../tests/server/test_client.cc
  DEPS skywatch::server)
if(TARGET server_benchmark)
  target_compile_definitions(server_benchmark PRIVATE SKYWATCH_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
endif()
