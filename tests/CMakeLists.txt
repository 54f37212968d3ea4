# Tests that cross modules or run the `skywatch` executable. Unit tests live
# beside the code (engine/<module>/*_test.cc).
add_library(skywatch_testing STATIC testing/run_command.cc)
target_include_directories(skywatch_testing PUBLIC ${SKYWATCH_SOURCE_ROOT})
target_compile_definitions(skywatch_testing PUBLIC SKYWATCH_BINARY="$<TARGET_FILE:skywatch>")

skywatch_test(cli_test
  SOURCES cli/cli_test.cc cli/reader_fuzz_test.cc
  DEPS skywatch_testing skywatch::io)
add_dependencies(cli_test skywatch)
skywatch_test(plan_cli_test
  SOURCES cli/plan_cli_test.cc
  DEPS skywatch_testing skywatch::io skywatch::sim)
add_dependencies(plan_cli_test skywatch)
add_subdirectory(detection)
add_subdirectory(server)
add_subdirectory(metrics)
add_subdirectory(pipeline)
add_subdirectory(calibration)
add_subdirectory(sim)
add_subdirectory(localization)
add_subdirectory(guidance)
add_subdirectory(tracking)
add_subdirectory(e2e)
add_subdirectory(c2)
add_subdirectory(scaleout)
