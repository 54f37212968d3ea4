# The `skywatch` executable: one file per sub-command. Every sub-command but
# serve calls the engine; serve runs the application (server/app), and
# `calibrate extrinsics` prints the report the wizard's review shows
# (server/wizard/calibration_report.h).
add_executable(skywatch
  main.cc
  cli_common.cc
  cmd_serve.cc
  cmd_edge.cc
  cmd_simulate.cc
  cmd_track.cc
  cmd_detect.cc
  cmd_calibrate.cc
  cmd_recover.cc
  cmd_bench.cc
  cmd_plan.cc
  cmd_export.cc)
target_compile_options(skywatch PRIVATE ${SKYWATCH_WARNINGS})
target_include_directories(skywatch PRIVATE ${SKYWATCH_SOURCE_ROOT})
target_link_libraries(skywatch PRIVATE CLI11::CLI11 skywatch::app skywatch::wizard skywatch::io skywatch::c2)
foreach(optional_module sim localization tracking detection capture calibration pipeline surveillance guidance)
  if(TARGET skywatch_${optional_module})
    target_link_libraries(skywatch PRIVATE skywatch::${optional_module})
  endif()
endforeach()
# Where the scripts and docs expect it: <build>/server/skywatch.
set_target_properties(skywatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/server)
