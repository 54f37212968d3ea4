# skywatch export, decoded by independent implementations (docs/c2.md
# "Tests"): node (web/node_modules: @tak-ps/node-cot, protobufjs), python3,
# tshark. Where the web tests are required (CI: SKYWATCH_WEB_TESTS=ON, with
# deploy/install-deps.sh and install-web-deps.sh run first) a missing decoder
# fails the tests; otherwise they skip with one line.
if(SKYWATCH_WEB_TESTS)
  set(c2_decoders_required 1)
else()
  set(c2_decoders_required 0)
endif()
skywatch_test(c2_export_test
  SOURCES c2_export_test.cc
  DEPS skywatch_testing skywatch::geo skywatch::io skywatch::c2 nlohmann_json::nlohmann_json)
target_compile_definitions(c2_export_test PRIVATE
  SKYWATCH_WEB_DIR="${SKYWATCH_SOURCE_ROOT}/web"
  SKYWATCH_C2_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}"
  SKYWATCH_C2_DECODERS_REQUIRED=${c2_decoders_required})
add_dependencies(c2_export_test skywatch)

# The live SAPIENT node of serve on the demo site against a stand-in fusion
# node in node (protobufjs, the official protos) on 127.0.0.1 (docs/c2.md
# "Live SAPIENT").
skywatch_test(sapient_live_test
  SOURCES sapient_live_test.cc
  DEPS skywatch_server_testing skywatch_testing skywatch::geo skywatch::c2
       nlohmann_json::nlohmann_json)
target_compile_definitions(sapient_live_test PRIVATE
  SKYWATCH_WEB_DIR="${SKYWATCH_SOURCE_ROOT}/web"
  SKYWATCH_C2_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}"
  SKYWATCH_C2_DECODERS_REQUIRED=${c2_decoders_required})
add_dependencies(sapient_live_test skywatch)
