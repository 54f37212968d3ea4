#pragma once
// Test doubles and fixtures for frame sources, shared by the capture tests
// and the pipeline's tests of sources in an acquisition (not in a product).
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/capture/aravis_source.h"
#include "engine/capture/frame_source.h"

namespace skywatch::capture_test {

// An empty folder test-tmp/pipeline_<name>_<pid> (SKYWATCH_TEST_TMP).
std::filesystem::path TempDir(const std::string& name);

// `dir`/clip.avi, MJPEG 64x48 at `fps`: frame i is uniformly grey 10 * i + 5
// (MJPEG keeps flat images nearly exact). Throws if it cannot be written.
std::string WriteGreyVideo(const std::filesystem::path& dir, int n, double fps);

// Aravis's in-process fake camera "Fake_1" (no sockets): Mono8 640x480 at
// 100 Hz, exposure 10 ms, gain 0 (the fake's ramp is scaled by
// 1 + gain + log10(exposure / 10 ms)).
AravisOptions FakeAravisOptions();

// Opens `inner` only after a delay: a camera that starts acquiring later
// than the others, so its frame ids count from a later start.
class DelayedOpen : public FrameSource {
 public:
  DelayedOpen(std::unique_ptr<FrameSource> inner, std::chrono::milliseconds delay)
      : inner_(std::move(inner)), delay_(delay) {}
  void Open() override;
  GrabResult Grab(std::chrono::milliseconds timeout) override;
  void Close() override;
  std::string Describe() const override { return inner_->Describe(); }

 private:
  std::unique_ptr<FrameSource> inner_;
  std::chrono::milliseconds delay_;
};

}  // namespace skywatch::capture_test
