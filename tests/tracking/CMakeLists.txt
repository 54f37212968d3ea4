skywatch_test(tracking_preset_test
  SOURCES crossing_preset_test.cc
  DEPS skywatch_testing skywatch_metrics skywatch::io)
add_dependencies(tracking_preset_test skywatch)

# In-process harness: simulator observation mode -> localiser -> tracker.
add_library(skywatch_sim_tracking STATIC sim_tracking.cc)
target_include_directories(skywatch_sim_tracking PUBLIC ${SKYWATCH_SOURCE_ROOT})
target_compile_options(skywatch_sim_tracking PRIVATE ${SKYWATCH_WARNINGS})
target_link_libraries(skywatch_sim_tracking PUBLIC skywatch_metrics skywatch::sim
  skywatch::localization skywatch::tracking)
skywatch_test(tracking_sim_test
  SOURCES sim_tracking_test.cc
  DEPS skywatch_sim_tracking)
