# The application layer: the `skywatch` command line (cli/) and, later, the
# HTTP/WebSocket server. It talks to the engine through its public headers.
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
target_link_libraries(skywatch PRIVATE CLI11::CLI11 skywatch::io)
foreach(optional_module sim localization tracking detection calibration pipeline guidance)
  if(TARGET skywatch_${optional_module})
    target_link_libraries(skywatch PRIVATE skywatch::${optional_module})
  endif()
endforeach()
