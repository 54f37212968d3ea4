# C2 encoders (docs/c2.md): Cursor on Target, SAPIENT (BSI Flex 335 v2.0,
# protobuf from our own sapient_v2.proto) and ASTERIX CAT062; pure functions
# of track states, no sockets.
find_package(Protobuf 3.15 REQUIRED)
# The generated code in its own target, compiled without our warning flags
# (protoc's output is not ours to fix) and included as a system header.
protobuf_generate_cpp(sapient_pb_sources sapient_pb_headers sapient_v2.proto)
add_library(skywatch_c2_proto STATIC ${sapient_pb_sources})
target_include_directories(skywatch_c2_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/../..)
target_link_libraries(skywatch_c2_proto PUBLIC protobuf::libprotobuf)
skywatch_library(c2
  SOURCES utc_time.cc ulid.cc cot_encoder.cc sapient_encoder.cc asterix_encoder.cc c2_encoder.cc
          sapient_node.cc sapient_session.cc c2_stream.cc
  DEPS skywatch::geo skywatch::core skywatch_c2_proto)
skywatch_test(c2_test
  SOURCES utc_time_test.cc ulid_test.cc c2_encoder_test.cc sapient_session_test.cc
  DEPS skywatch::c2)
skywatch_benchmark(c2_benchmark
  SOURCES c2_benchmark.cc
  DEPS skywatch::c2)
