skywatch_test(recover_cli_test
  SOURCES recover_cli_test.cc
  DEPS skywatch_testing nlohmann_json::nlohmann_json)
add_dependencies(recover_cli_test skywatch)
skywatch_test(mavlink_interop_test
  SOURCES mavlink_interop_test.cc
  DEPS skywatch_testing skywatch::guidance nlohmann_json::nlohmann_json)
if(TARGET mavlink_interop_test)
  add_dependencies(mavlink_interop_test skywatch)
  target_compile_definitions(mavlink_interop_test PRIVATE
    MAVLINK_INTEROP_SRC="${CMAKE_CURRENT_SOURCE_DIR}/mavlink_interop"
    MAVLINK_INTEROP_DIR="${CMAKE_CURRENT_BINARY_DIR}/mavlink_interop")
endif()
