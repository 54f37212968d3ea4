skywatch_library(geometry
  SOURCES assignment.cc triangulation.cc epipolar.cc essential_matrix.cc
  DEPS skywatch::camera Eigen3::Eigen Ceres::ceres)
skywatch_test(geometry_test
  SOURCES assignment_test.cc ransac_test.cc triangulation_test.cc epipolar_test.cc
  DEPS skywatch::geometry)
