skywatch_library(io
  SOURCES json_text.cc rig_io.cc csv_io.cc
  DEPS skywatch::camera skywatch::core nlohmann_json::nlohmann_json)
skywatch_test(io_test
  SOURCES json_text_test.cc rig_io_test.cc csv_io_test.cc
  DEPS skywatch::io)
