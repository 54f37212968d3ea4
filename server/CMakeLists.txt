# The application layer, one library per folder in dependency order: a
# library links only the ones listed before it (and the engine and db/), so
# a dependency pointing the wrong way fails to link (docs/architecture.md).
#   http   - the HTTP/WebSocket core: routes, auth, hub, sessions, console files
#   wizard - the browser calibration wizard's session and routes (mounted into http)
#   scaleout - edge and fusion nodes over MQTT: messages, client, the fusion inbox
#   app    - a site assembled: engine + store + server (serve, demo and configured sites)
#   cli    - the `skywatch` executable, one file per sub-command
find_package(Boost 1.74 REQUIRED)
foreach(part http wizard scaleout app cli)
  add_subdirectory(${part})
endforeach()

# Throughput of the server as serve runs it (the test server of
# tests/server/server_fixture.h: the HTTP core with the wizard mounted).
skywatch_benchmark(server_benchmark
  SOURCES http/server_benchmark.cc ${SKYWATCH_SOURCE_ROOT}/tests/server/test_client.cc
  DEPS skywatch::wizard skywatch::http)
if(TARGET server_benchmark)
  target_compile_definitions(server_benchmark PRIVATE SKYWATCH_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
endif()
