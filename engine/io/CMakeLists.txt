skywatch_library(io
  SOURCES rig_io.cc csv_io.cc
  DEPS skywatch::camera skywatch::core nlohmann_json::nlohmann_json)
skywatch_test(io_test
  SOURCES rig_io_test.cc csv_io_test.cc
  DEPS skywatch::io)
