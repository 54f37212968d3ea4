# Evidence of alerts (docs/evidence.md): per-camera frame ring buffers, the
# tracks' boxes, and per alert a snapshot, crop and WebM clip per camera that
# saw the track, published as events::Evidence. No files or SQL: the server
# stores what the engine publishes.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio)

skywatch_library(evidence
  SOURCES frame_ring.cc track_boxes.cc evidence_media.cc evidence_recorder.cc
  DEPS skywatch::events skywatch::core opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio Threads::Threads)

skywatch_test(evidence_test
  SOURCES evidence_test.cc
  DEPS skywatch::evidence)

skywatch_benchmark(evidence_benchmark
  SOURCES evidence_benchmark.cc
  DEPS skywatch::evidence)
