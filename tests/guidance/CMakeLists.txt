skywatch_test(recover_cli_test
  SOURCES recover_cli_test.cc
  DEPS skywatch_testing nlohmann_json::nlohmann_json)
add_dependencies(recover_cli_test skywatch)
