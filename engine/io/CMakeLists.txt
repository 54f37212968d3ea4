skywatch_library(io
  SOURCES json_text.cc strict_json.cc rig_io.cc csv_io.cc
  DEPS skywatch::camera skywatch::core Eigen3::Eigen nlohmann_json::nlohmann_json)
skywatch_test(io_test
  SOURCES json_text_test.cc rig_io_test.cc csv_io_test.cc
  DEPS skywatch::io)
