# `skywatch track --observations` end to end: bad inputs, a synthetic scene,
# and the real drone-tracking-datasets sequences (read from ../shared).
skywatch_test(localization_cli_test
  SOURCES track_cli_test.cc real_data_test.cc
  DEPS skywatch_testing skywatch::io skywatch::localization_testing nlohmann_json::nlohmann_json)
add_dependencies(localization_cli_test skywatch)
