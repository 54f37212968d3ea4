skywatch_library(localization
  SOURCES localizer.cc frame_candidates.cc miss_rate_estimator.cc pixel_noise_estimator.cc false_candidate_rate.cc
  DEPS skywatch::geometry skywatch::camera)
# Synthetic scenes for tests and benchmarks (not linked into the product).
skywatch_library(localization_testing
  SOURCES testing/synthetic_scene.cc
  DEPS skywatch::localization)
skywatch_test(localization_test
  SOURCES localizer_test.cc frame_candidates_test.cc miss_rate_estimator_test.cc
          pixel_noise_estimator_test.cc discounted_mean_test.cc
  DEPS skywatch::localization_testing)
skywatch_benchmark(localization_benchmark
  SOURCES localizer_benchmark.cc
  DEPS skywatch::localization_testing)
