#include "engine/capture/capture_testing.h"

#include <stdexcept>
#include <thread>

#include <unistd.h>

#include <opencv2/videoio.hpp>

namespace skywatch::capture_test {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  fs::path dir =
      fs::path(SKYWATCH_TEST_TMP) / ("pipeline_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string WriteGreyVideo(const fs::path& dir, int n, double fps) {
  const std::string path = (dir / "clip.avi").string();
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(64, 48));
  if (!writer.isOpened()) throw std::runtime_error("cannot write " + path);
  for (int i = 0; i < n; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(10 * i + 5)));
  writer.release();
  return path;
}

AravisOptions FakeAravisOptions() {
  AravisOptions o;
  o.device_id = "Fake_1";
  o.enable_fake_interface = true;
  o.pixel_format = "Mono8";
  o.width = 640;
  o.height = 480;
  o.exposure_us = 10000;
  o.gain = 0;
  o.frame_rate_hz = 100;
  return o;
}

void DelayedOpen::Open() {
  std::this_thread::sleep_for(delay_);
  inner_->Open();
  SetOpen(true);
}

GrabResult DelayedOpen::Grab(std::chrono::milliseconds timeout) {
  GrabResult r = inner_->Grab(timeout);
  if (r.status == GrabStatus::kFrame) CountFrame();
  return r;
}

void DelayedOpen::Close() {
  inner_->Close();
  SetOpen(false);
}

}  // namespace skywatch::capture_test
