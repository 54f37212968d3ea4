// Linked into every test executable of a ThreadSanitizer build (SKYWATCH_TSAN,
// cmake/SkywatchHelpers.cmake) and nowhere else. OpenCV's parallel_for_ hands
// work to TBB's worker threads, whose hand-offs (uninstrumented atomics) TSan
// cannot see: a buffer a worker allocates and the caller frees is reported
// as a race (connectedComponents in the detector). One OpenCV thread runs
// those loops in the caller, so our own threads' use of OpenCV is still
// checked. (OPENCV_FOR_THREADS_NUM does not reach OpenCV 4.6's TBB backend.)

#include <opencv2/core/utility.hpp>

namespace {

const bool kOpenCvSerial = [] {
  cv::setNumThreads(1);
  return true;
}();

}  // namespace
