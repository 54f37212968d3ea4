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

# What `track` and `calibrate extrinsics` write on every simulator preset
# hashes to the recorded tests/cli/refactor_outputs.sha256 (issue 23: a
# refactor of the tracker or the extrinsic calibration changes no output
# byte). About 1.5 min.
add_test(NAME refactor_outputs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/refactor_outputs.sh $<TARGET_FILE:skywatch> --check
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/refactor_outputs.sha256)
set_tests_properties(refactor_outputs PROPERTIES TIMEOUT 600 LABELS output_hashes)

# docs/architecture.md's module table and server picture against the
# libraries' links in engine/*/ and server/*/ CMakeLists.txt, and every link
# pointing down the layer order (reads text only: well under a second).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture_table
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_module_table.py
          ${SKYWATCH_SOURCE_ROOT})
set_tests_properties(architecture_table PROPERTIES TIMEOUT 60)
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
