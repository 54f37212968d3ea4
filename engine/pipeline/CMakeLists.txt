# Real-time pipeline: synchronisation of the frame sources' frames
# (engine/capture), bounded queues, stage threads, statistics
# (docs/pipeline.md).
find_package(Threads REQUIRED)

skywatch_library(pipeline
  SOURCES stats.cc synchronizer.cc acquisition.cc
  DEPS skywatch::capture skywatch::core Threads::Threads)

skywatch_test(pipeline_test
  SOURCES bounded_queue_test.cc stats_test.cc synchronizer_test.cc pipeline_test.cc
          source_acquisition_test.cc
  DEPS skywatch::pipeline skywatch::events skywatch_capture_testing)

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
  SOURCES surveillance_pipeline_test.cc camera_detect_stage_test.cc simulated_cameras_test.cc
  DEPS skywatch::surveillance)
