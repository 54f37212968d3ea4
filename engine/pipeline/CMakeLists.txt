# Real-time pipeline: frame sources (files, Aravis cameras, callbacks),
# synchronisation, bounded queues, stage threads, statistics (docs/pipeline.md).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc videoio imgcodecs)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

skywatch_library(pipeline
  SOURCES stats.cc frame_source.cc file_sources.cc aravis_source.cc aravis_settings.cc
          synchronizer.cc trigger_clock.cc
          acquisition.cc
  DEPS skywatch::camera skywatch::core opencv_core opencv_imgproc opencv_videoio
       opencv_imgcodecs Threads::Threads PkgConfig::ARAVIS)

skywatch_test(pipeline_test
  SOURCES bounded_queue_test.cc stats_test.cc synchronizer_test.cc file_sources_test.cc
          aravis_source_test.cc pipeline_test.cc
  DEPS skywatch::pipeline skywatch::events)

skywatch_benchmark(pipeline_benchmark
  SOURCES pipeline_benchmark.cc
  DEPS skywatch::pipeline)

# The surveillance pipeline: the real detection (+ classification: the
# per-camera detect stage, camera_detect_stage.h), localisation and tracking
# stages composed on the machinery above (surveillance_pipeline.h).
skywatch_library(surveillance
  SOURCES camera_detect_stage.cc surveillance_pipeline.cc simulated_cameras.cc
  DEPS skywatch::pipeline skywatch::detection skywatch::classification skywatch::localization
       skywatch::tracking skywatch::sim skywatch::events)
skywatch_test(surveillance_pipeline_test
  SOURCES surveillance_pipeline_test.cc camera_detect_stage_test.cc
  DEPS skywatch::surveillance)
