skywatch_test(tracking_preset_test
  SOURCES crossing_preset_test.cc
  DEPS skywatch_testing skywatch_metrics skywatch::io)
add_dependencies(tracking_preset_test skywatch)
