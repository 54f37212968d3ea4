#include "engine/capture/file_sources.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "engine/capture/capture_testing.h"
#include "engine/core/error.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using capture_test::TempDir;
using capture_test::WriteGreyVideo;

std::vector<Frame> ReadAll(FrameSource& source) {
  std::vector<Frame> frames;
  source.Open();
  for (int guard = 0; guard < 1000; ++guard) {
    GrabResult r = source.Grab(std::chrono::milliseconds(100));
    if (r.status == GrabStatus::kEnd) break;
    if (r.status == GrabStatus::kFrame) frames.push_back(std::move(r.frame));
  }
  source.Close();
  return frames;
}

TEST(VideoFileSource, ReadsEveryFrameWithIndexAndTime) {
  const fs::path dir = TempDir("video");
  VideoFileOptions o;
  o.path = WriteGreyVideo(dir, 20, 10.0);
  o.grey = true;
  o.start_time = 1'000'000'000;
  VideoFileSource source(o);
  std::vector<Frame> frames = ReadAll(source);
  ASSERT_EQ(frames.size(), 20u);
  EXPECT_DOUBLE_EQ(source.fps(), 10.0);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(frames[i].frame_id, i);
    EXPECT_EQ(frames[i].time, 1'000'000'000 + i * 100'000'000LL);
    ASSERT_EQ(frames[i].image.type(), CV_8UC1);
    EXPECT_NEAR(cv::mean(frames[i].image)[0], 10 * i + 5, 2.0);
  }
  EXPECT_EQ(source.Health().errors, 0);
}

TEST(VideoFileSource, UndecodableFrameMidStreamIsCountedAndSkipped) {
  const fs::path dir = TempDir("video_corrupt");
  const std::string path = WriteGreyVideo(dir, 20, 10.0);
  // Destroy frame 10's JPEG: overwrite it after its start-of-image marker.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  size_t pos = 0;
  for (int i = 0; i <= 10; ++i) {
    pos = bytes.find("\xff\xd8", pos + (i ? 2 : 0));
    ASSERT_NE(pos, std::string::npos);
  }
  // Up to the next frame's AVI chunk header (8 bytes before its JPEG).
  const size_t next = bytes.find("\xff\xd8", pos + 2);
  ASSERT_NE(next, std::string::npos);
  for (size_t k = pos; k + 8 < next; ++k) bytes[k] = 0;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  VideoFileOptions o;
  o.path = path;
  o.grey = true;
  VideoFileSource source(o);
  std::vector<Frame> frames = ReadAll(source);
  ASSERT_EQ(frames.size(), 19u);
  EXPECT_EQ(source.Health().errors, 1);
  std::vector<std::int64_t> ids;
  for (const Frame& f : frames) {
    ids.push_back(f.frame_id);
    EXPECT_NEAR(cv::mean(f.image)[0], 10 * f.frame_id + 5, 2.0) << f.frame_id;
  }
  EXPECT_EQ(std::find(ids.begin(), ids.end(), 10), ids.end());
  EXPECT_EQ(ids.back(), 19);
}

// After a fault the pipeline closes and re-opens a source: a file resumes
// where it stopped instead of replaying from the start.
TEST(VideoFileSource, ReopenResumesAfterTheLastDeliveredFrame) {
  const fs::path dir = TempDir("video_resume");
  VideoFileOptions o;
  o.path = WriteGreyVideo(dir, 20, 10.0);
  o.grey = true;
  VideoFileSource source(o);
  source.Open();
  for (int i = 0; i < 7; ++i) {
    ASSERT_EQ(source.Grab(std::chrono::milliseconds(100)).frame.frame_id, i);
  }
  source.Close();
  std::vector<Frame> rest = ReadAll(source);
  ASSERT_EQ(rest.size(), 13u);
  for (int k = 0; k < 13; ++k) {
    EXPECT_EQ(rest[k].frame_id, 7 + k);
    EXPECT_NEAR(cv::mean(rest[k].image)[0], 10 * (7 + k) + 5, 2.0);
  }
}

TEST(VideoFileSource, MissingFileIsAnInputError) {
  VideoFileOptions o;
  o.path = "/nonexistent/clip.mp4";
  VideoFileSource source(o);
  try {
    source.Open();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clip.mp4"), std::string::npos);
  }
}

TEST(ImageFolderSource, SortedImagesUnreadableOnesCountedAndSkipped) {
  const fs::path dir = TempDir("folder");
  // Written out of order; a text file is ignored; a broken PNG is skipped.
  for (int i : {3, 0, 4, 1}) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04d.png", i);
    cv::imwrite((dir / name).string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(i * 20)));
  }
  std::ofstream(dir / "frame_0002.png") << "not a png";
  std::ofstream(dir / "notes.txt") << "ignored";
  ImageFolderOptions o;
  o.folder = dir.string();
  o.fps = 4;
  ImageFolderSource source(o);
  std::vector<Frame> frames = ReadAll(source);
  ASSERT_EQ(source.files().size(), 5u);
  ASSERT_EQ(frames.size(), 4u);
  const std::vector<std::int64_t> expected_ids = {0, 1, 3, 4};
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].frame_id, expected_ids[k]);
    EXPECT_EQ(frames[k].time, expected_ids[k] * 250'000'000LL);
    EXPECT_EQ(frames[k].image.at<std::uint8_t>(0, 0), expected_ids[k] * 20);
  }
  EXPECT_EQ(source.Health().errors, 1);
  EXPECT_NE(source.Health().last_error.find("frame_0002.png"), std::string::npos);
}

TEST(ImageFolderSource, ReopenResumes) {
  const fs::path dir = TempDir("folder_resume");
  for (int i = 0; i < 4; ++i) {
    cv::imwrite((dir / ("img" + std::to_string(i) + ".png")).string(),
                cv::Mat(4, 4, CV_8UC1, cv::Scalar(i)));
  }
  ImageFolderOptions o;
  o.folder = dir.string();
  ImageFolderSource source(o);
  source.Open();
  EXPECT_EQ(source.Grab(std::chrono::milliseconds(10)).frame.frame_id, 0);
  EXPECT_EQ(source.Grab(std::chrono::milliseconds(10)).frame.frame_id, 1);
  source.Close();
  std::vector<Frame> rest = ReadAll(source);
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_EQ(rest[0].frame_id, 2);
  EXPECT_EQ(rest[1].image.at<std::uint8_t>(0, 0), 3);
}

TEST(ImageFolderSource, EmptyOrMissingFolderIsAnInputError) {
  const fs::path dir = TempDir("empty");
  ImageFolderOptions o;
  o.folder = dir.string();
  ImageFolderSource empty(o);
  EXPECT_THROW(empty.Open(), InputError);
  o.folder = (dir / "missing").string();
  ImageFolderSource missing(o);
  EXPECT_THROW(missing.Open(), InputError);
}

TEST(CallbackSource, PacesAtTheRequestedRate) {
  int n = 0;
  CallbackSourceOptions o;
  o.rate_hz = 100;
  CallbackSource source(
      [&](std::chrono::milliseconds) {
        Frame f;
        f.frame_id = n++;
        f.image = cv::Mat(1, 1, CV_8UC1);
        return GrabResult::Of(std::move(f));
      },
      o);
  source.Open();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 11; ++i)
    ASSERT_EQ(source.Grab(std::chrono::milliseconds(100)).status, GrabStatus::kFrame);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(elapsed_ms, 95.0);  // 10 periods of 10 ms after the first frame
  EXPECT_EQ(source.Health().frames, 11);
}

}  // namespace
}  // namespace skywatch
