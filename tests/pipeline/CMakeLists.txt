# Pipeline integration tests with real components (docs/pipeline.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

# Two GigE Vision fake cameras over UDP: the test re-runs itself inside a
# network namespace that has nothing but loopback (unshare -n, as root).
skywatch_test(pipeline_gige_test
  SOURCES gige_fake_camera_test.cc
  DEPS skywatch::pipeline PkgConfig::ARAVIS)

# `skywatch bench` (JSON shape).
skywatch_test(pipeline_cli_test
  SOURCES bench_cli_test.cc
  DEPS skywatch_testing skywatch::io nlohmann_json::nlohmann_json)
add_dependencies(pipeline_cli_test skywatch)

# `skywatch track --video` on the simulator's swarm and crossing presets
# (MOTA against gt.csv): the fixture's two setup tests render and track each
# once, the tests read their output.
foreach(preset swarm crossing)
  string(SUBSTRING ${preset} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${preset} 1 -1 rest)
  add_test(NAME TrackVideoRender${first}${rest}
    COMMAND ${CMAKE_COMMAND} -DSKYWATCH=$<TARGET_FILE:skywatch> -DPRESET=${preset}
            -DOUT=${CMAKE_BINARY_DIR}/test-tmp/track_video_${preset}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_track_video.cmake)
  set_tests_properties(TrackVideoRender${first}${rest} PROPERTIES
    FIXTURES_SETUP track_video TIMEOUT 600)
endforeach()
skywatch_test(pipeline_track_video_test
  SOURCES track_video_test.cc
  DEPS skywatch_testing skywatch_metrics skywatch::io
  PROPERTIES FIXTURES_REQUIRED track_video)
add_dependencies(pipeline_track_video_test skywatch)
