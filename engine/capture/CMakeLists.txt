# Frame capture: the FrameSource interface and its sources (video files,
# image folders, GenICam cameras through Aravis, callbacks), the simulated
# and software trigger lines (docs/pipeline.md "Sources"). Below calibration
# (lamp flights are read from any FrameSource) and pipeline (which drives
# sources from its capture threads).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc videoio imgcodecs)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

skywatch_library(capture
  SOURCES frame_source.cc file_sources.cc aravis_source.cc aravis_buffer_lender.cc aravis_settings.cc
          trigger_clock.cc
  DEPS skywatch::core opencv_core opencv_imgproc opencv_videoio opencv_imgcodecs
       Threads::Threads PkgConfig::ARAVIS)

if(SKYWATCH_BUILD_TESTS)
  # Fixtures and doubles for source tests here and in engine/pipeline.
  add_library(skywatch_capture_testing STATIC capture_testing.cc)
  target_compile_options(skywatch_capture_testing PRIVATE ${SKYWATCH_WARNINGS})
  target_link_libraries(skywatch_capture_testing PUBLIC skywatch::capture)
  skywatch_test_paths(skywatch_capture_testing)
endif()

skywatch_test(capture_test
  SOURCES file_sources_test.cc aravis_source_test.cc
  DEPS skywatch_capture_testing)
