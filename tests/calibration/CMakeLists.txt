skywatch_test(calibration_cli_test
  SOURCES calibration_cli_test.cc
  DEPS skywatch_testing skywatch::calibration skywatch::io nlohmann_json::nlohmann_json)
add_dependencies(calibration_cli_test skywatch)
skywatch_test(calibration_real_data_test
  SOURCES real_data_test.cc
  DEPS skywatch::calibration nlohmann_json::nlohmann_json)
skywatch_test(calibration_flight_test
  SOURCES calibration_flight_test.cc
  DEPS skywatch_testing skywatch::io nlohmann_json::nlohmann_json)
add_dependencies(calibration_flight_test skywatch)
