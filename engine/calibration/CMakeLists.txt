skywatch_library(calibration
  SOURCES extrinsic_calibration.cc synthetic_flight.cc
  DEPS skywatch::geometry skywatch::camera skywatch::core Ceres::ceres ${OpenCV_LIBS})
skywatch_test(calibration_test
  SOURCES extrinsic_calibration_test.cc
  DEPS skywatch::calibration)
