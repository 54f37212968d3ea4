# `skywatch simulate` end to end: outputs readable by the other commands'
# readers, determinism, presets, bad scenarios.
skywatch_test(sim_cli_test
  SOURCES sim_cli_test.cc
  DEPS skywatch_testing skywatch::sim skywatch::io ${OpenCV_LIBS})
add_dependencies(sim_cli_test skywatch)
