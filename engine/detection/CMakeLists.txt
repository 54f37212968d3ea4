# Detection: ViBe background model, regions, candidates (docs/detection.md).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc videoio imgcodecs video)
find_package(OpenCV 4.6 QUIET OPTIONAL_COMPONENTS bgsegm)

skywatch_library(detection
  SOURCES vibe.cc vibe_rows.cc regions.cc point_targets.cc temporal_filter.cc detector.cc
          video_detection.cc
  DEPS skywatch::camera skywatch::core opencv_core opencv_imgproc opencv_videoio opencv_imgcodecs)

# The ViBe inner loops are written for the auto-vectoriser; GCC's -O2 uses
# the "very cheap" cost model that leaves them scalar, so this file gets -O3
# (portable: no -march, the baseline SSE2 of x86-64 or NEON of aarch64).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(vibe.cc vibe_rows.cc regions.cc PROPERTIES COMPILE_OPTIONS "-O3")
endif()

skywatch_test(detection_test
  SOURCES vibe_test.cc vibe_reference_test.cc regions_test.cc temporal_filter_test.cc detector_test.cc
  DEPS skywatch::detection)

# Side by side with OpenCV's background subtractors (MOG2, KNN and, when
# libopencv-contrib-dev is installed, bgsegm GSOC/LSBP).
set(SKYWATCH_DETECTION_BENCH_DEPS skywatch::detection skywatch::sim opencv_video)
set(SKYWATCH_HAVE_BGSEGM OFF)
if(TARGET opencv_bgsegm)
  set(SKYWATCH_HAVE_BGSEGM ON)
  list(APPEND SKYWATCH_DETECTION_BENCH_DEPS opencv_bgsegm)
endif()
skywatch_benchmark(detection_benchmark
  SOURCES detection_benchmark.cc
  DEPS ${SKYWATCH_DETECTION_BENCH_DEPS})
if(TARGET detection_benchmark AND SKYWATCH_HAVE_BGSEGM)
  target_compile_definitions(detection_benchmark PRIVATE SKYWATCH_HAVE_BGSEGM=1)
endif()
