# Coverage and accuracy planning of a camera layout (docs/planning.md): the
# views and the Cramer-Rao bound of a point, plans per altitude, the
# detection range of a target size, the greedy suggestion of one more camera
# (sim::LookUpRotation for its mount) and the PNG heat maps.
skywatch_library(planning
  SOURCES coverage.cc detection_range.cc plan.cc suggestion.cc plan_maps.cc
  DEPS skywatch::camera skywatch::sim ${OpenCV_LIBS})
skywatch_test(planning_test
  SOURCES coverage_test.cc plan_test.cc suggestion_test.cc
  DEPS skywatch::planning skywatch::localization skywatch::sim)
skywatch_benchmark(planning_benchmark
  SOURCES planning_benchmark.cc
  DEPS skywatch::planning skywatch::sim)
