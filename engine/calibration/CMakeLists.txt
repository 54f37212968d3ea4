skywatch_library(calibration
  SOURCES extrinsic_calibration.cc synthetic_flight.cc spot_extractor.cc intrinsic_calibration.cc
          lamp_spots.cc spot_coverage.cc synthetic_boards.cc
  DEPS skywatch::geometry skywatch::camera skywatch::core skywatch::capture Ceres::ceres ${OpenCV_LIBS})
skywatch_test(calibration_test
  SOURCES extrinsic_calibration_test.cc spot_extractor_test.cc intrinsic_calibration_test.cc
          lamp_spots_test.cc spot_coverage_test.cc
  DEPS skywatch::calibration)
skywatch_benchmark(calibration_benchmark
  SOURCES calibration_benchmark.cc
  DEPS skywatch::calibration)
