# Multi-object tracking metrics (CLEAR MOT, identity metrics, RMSE) used by
# the tracking tests. Test-tree code: not part of the engine.
add_library(skywatch_metrics STATIC mot_metrics.cc mot_frames.cc)
target_include_directories(skywatch_metrics PUBLIC ${SKYWATCH_SOURCE_ROOT})
target_compile_options(skywatch_metrics PRIVATE ${SKYWATCH_WARNINGS})
target_link_libraries(skywatch_metrics PUBLIC skywatch::geometry skywatch::core Eigen3::Eigen)

skywatch_test(metrics_test
  SOURCES mot_metrics_test.cc
  DEPS skywatch_metrics)
