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
# (MOTA against gt.csv) and on the crossing scenarios of scenarios/*.json:
# each fixture setup test renders and tracks one input once
# (render_track_video.cmake, output in test-tmp/track_video_NAME), the tests
# read its output. track_video_render(NAME FIXTURE ARGS...): ARGS are
# render_track_video.cmake's -DPRESET=... or -DSCENARIO=... [-DDROP_VIDEOS=ON].
function(track_video_render name fixture)
  string(SUBSTRING ${name} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${name} 1 -1 rest)
  add_test(NAME TrackVideoRender${first}${rest}
    COMMAND ${CMAKE_COMMAND} -DSKYWATCH=$<TARGET_FILE:skywatch> ${ARGN}
            -DOUT=${CMAKE_BINARY_DIR}/test-tmp/track_video_${name}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_track_video.cmake)
  set_tests_properties(TrackVideoRender${first}${rest} PROPERTIES
    FIXTURES_SETUP ${fixture} TIMEOUT 600)
endfunction()
foreach(preset swarm crossing)
  track_video_render(${preset} track_video -DPRESET=${preset})
endforeach()
skywatch_test(pipeline_track_video_test
  SOURCES track_video_test.cc track_video_score.cc
  DEPS skywatch_testing skywatch_metrics skywatch::io
  PROPERTIES FIXTURES_REQUIRED track_video)
add_dependencies(pipeline_track_video_test skywatch)

# Issue 6's crossing scenarios from rendered video (crossing_video_test.cc,
# docs/tracking.md): their own fixture, so that the preset tests above do
# not wait for them; the tests read only the CSV files.
file(GLOB crossing_scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.json)
foreach(file ${crossing_scenarios})
  get_filename_component(name ${file} NAME_WE)
  track_video_render(${name} crossing_video -DSCENARIO=${file} -DDROP_VIDEOS=ON)
endforeach()
skywatch_test(pipeline_crossing_video_test
  SOURCES crossing_video_test.cc track_video_score.cc
  DEPS skywatch_testing skywatch_metrics skywatch::io
  PROPERTIES FIXTURES_REQUIRED crossing_video)
add_dependencies(pipeline_crossing_video_test skywatch)
