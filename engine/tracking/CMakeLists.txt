# Multi-target 3D tracking. Consumes LocalizedPoint (engine/localization,
# header-only value type) and the global assignment of engine/geometry.
set(TRACKING_DEPS skywatch::geometry skywatch::camera skywatch::core Eigen3::Eigen)
if(TARGET skywatch::localization)
  list(APPEND TRACKING_DEPS skywatch::localization)
endif()
skywatch_library(tracking
  SOURCES motion_model.cc tracker.cc track_projection.cc
  DEPS ${TRACKING_DEPS})

# Synthetic point streams: test and benchmark support only.
add_library(skywatch_tracking_synthetic STATIC synthetic_stream.cc)
target_include_directories(skywatch_tracking_synthetic PUBLIC ${SKYWATCH_SOURCE_ROOT})
target_compile_options(skywatch_tracking_synthetic PRIVATE ${SKYWATCH_WARNINGS})
target_link_libraries(skywatch_tracking_synthetic PUBLIC skywatch::core Eigen3::Eigen)

skywatch_test(tracking_test
  SOURCES motion_model_test.cc tracker_test.cc track_projection_test.cc
  DEPS skywatch::tracking skywatch_tracking_synthetic)
skywatch_test(tracking_scenario_test
  SOURCES tracking_scenario_test.cc
  DEPS skywatch::tracking skywatch_tracking_synthetic skywatch_metrics)
skywatch_benchmark(tracking_benchmark
  SOURCES tracker_benchmark.cc
  DEPS skywatch::tracking skywatch_tracking_synthetic)
