# Multi-target 3D tracking. Consumes LocalizedPoint (engine/localization)
# and the global assignment of engine/geometry; frame_fusion.cc runs the
# localiser and the tracker of one frame set.
skywatch_library(tracking
  SOURCES motion_model.cc tracker.cc tracker_options.cc tracker_association.cc tracker_bearings.cc
          tracker_life_cycle.cc track_projection.cc track_class.cc frame_fusion.cc
  DEPS skywatch::localization skywatch::geometry skywatch::camera skywatch::core Eigen3::Eigen)

# Synthetic point streams: test and benchmark support only.
add_library(skywatch_tracking_synthetic STATIC synthetic_stream.cc)
target_include_directories(skywatch_tracking_synthetic PUBLIC ${SKYWATCH_SOURCE_ROOT})
target_compile_options(skywatch_tracking_synthetic PRIVATE ${SKYWATCH_WARNINGS})
target_link_libraries(skywatch_tracking_synthetic PUBLIC skywatch::core Eigen3::Eigen)

skywatch_test(tracking_test
  SOURCES motion_model_test.cc tracker_test.cc track_projection_test.cc bearing_update_test.cc
          track_class_test.cc
  DEPS skywatch::tracking skywatch_tracking_synthetic skywatch::localization_testing)
skywatch_test(tracking_scenario_test
  SOURCES tracking_scenario_test.cc
  DEPS skywatch::tracking skywatch_tracking_synthetic skywatch_metrics)
skywatch_benchmark(tracking_benchmark
  SOURCES tracker_benchmark.cc
  DEPS skywatch::tracking skywatch_tracking_synthetic)
