# Classification: per-camera tracklet features and target classes (drone,
# bird, aircraft, unknown) with a trained model (docs/classification.md).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc videoio ml)

skywatch_library(classification
  SOURCES features.cc classifier.cc labelled_clips.cc simulated_clips.cc
  DEPS skywatch::detection skywatch::sim skywatch::core opencv_core opencv_imgproc opencv_videoio)
set_source_files_properties(classifier.cc PROPERTIES COMPILE_DEFINITIONS
  "SKYWATCH_DEFAULT_CLASSIFIER_MODEL=\"${CMAKE_CURRENT_SOURCE_DIR}/models/halmstad.yml\"")

# The training command (deploy/train-classifier.sh builds and runs it).
add_executable(skywatch_train_classifier train_classifier_main.cc)
target_compile_options(skywatch_train_classifier PRIVATE ${SKYWATCH_WARNINGS})
target_include_directories(skywatch_train_classifier PRIVATE ${SKYWATCH_SOURCE_ROOT})
target_link_libraries(skywatch_train_classifier PRIVATE skywatch::classification opencv_ml)

skywatch_test(classification_test
  SOURCES features_test.cc classifier_test.cc halmstad_model_test.cc simulated_clips_test.cc
  DEPS skywatch::classification)

skywatch_benchmark(classification_benchmark
  SOURCES classification_benchmark.cc
  DEPS skywatch::classification)
