skywatch_library(camera
  SOURCES camera_models.cc camera.cc rig.cc
  DEPS skywatch::core Eigen3::Eigen Ceres::ceres)
skywatch_test(camera_test
  SOURCES camera_models_test.cc
  DEPS skywatch::camera ${OpenCV_LIBS})
