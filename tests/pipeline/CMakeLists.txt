# Pipeline integration tests with real components (docs/pipeline.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

# Two GigE Vision fake cameras over UDP: the test re-runs itself inside a
# network namespace that has nothing but loopback (unshare -n, as root).
skywatch_test(pipeline_gige_test
  SOURCES gige_fake_camera_test.cc
  DEPS skywatch::pipeline PkgConfig::ARAVIS)

# `skywatch track --video` on the simulator's swarm preset (MOTA against
# gt.csv) and `skywatch bench` (JSON shape).
skywatch_test(pipeline_cli_test
  SOURCES track_video_test.cc bench_cli_test.cc
  DEPS skywatch_testing skywatch_metrics skywatch::io nlohmann_json::nlohmann_json)
add_dependencies(pipeline_cli_test skywatch)
