// `skywatch detect`: output format and positions on a generated video, and
// bad input (exit 2 with one line on stderr, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <set>

#include "engine/io/csv_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

using testing::RunSkywatch;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

const std::string kIrClip =
    std::string(SKYWATCH_SHARED_DIR) + "/data/real/detection/halmstad/IR_DRONE_145.mp4";

// Where the generated video's target is in frame i.
cv::Point2d Target(int i) { return {40.0 + 2.0 * i, 30.0 + 1.0 * i}; }

// A 160x120 MJPEG video (lossless enough at quality 100 for a 3 px target):
// noisy grey sky, one dark disc moving at (2, 1) px/frame.
std::string WriteVideo(const std::string& dir, const std::string& name, int frames) {
  const std::string path = dir + "/" + name + ".avi";
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                         cv::Size(160, 120), true);
  EXPECT_TRUE(writer.isOpened());
  writer.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1.5);
  for (int i = 0; i < frames; ++i) {
    cv::Mat f(120, 160, CV_8UC3);
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 160; ++x) {
        const auto v = cv::saturate_cast<std::uint8_t>(180 + n(rng));
        f.at<cv::Vec3b>(y, x) = {v, v, v};
      }
    }
    // Shift 4 = 1/16 px precision for the anti-aliased disc.
    const cv::Point2d p = Target(i);
    cv::circle(
        f,
        cv::Point(static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16))),
        3 * 16, cv::Scalar(60, 60, 60), cv::FILLED, cv::LINE_AA, 4);
    writer.write(f);
  }
  return path;
}

class DetectCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("skywatch_detect_cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

// Every row on the target: the ghost of the first frame used to merge with the
// target that left it (frames 4-6 were 3 px off), see docs/detection.md.
TEST_F(DetectCli, WritesObservationsWithBoxesAtTheTargetPositions) {
  const std::string a = WriteVideo(dir_, "a", 40);
  const std::string b = WriteVideo(dir_, "b", 30);
  const std::string out = dir_ + "/detections.csv";
  const auto r =
      RunSkywatch({"detect", "--video", "camB=" + b, "--video", "camA=" + a, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out);
  std::string header;
  std::getline(in, header);
  // The per-camera class of each candidate's tracklet ends the row (spec,
  // "Target classes").
  EXPECT_EQ(header, "frame,t,camera,x,y,w,h,score,class,class_score,tracklet");
  const auto rows = ReadObservations(out);
  int a_rows = 0, b_rows = 0;
  FrameIndex last_frame = 0;
  std::map<CameraId, std::set<int>> tracklets;
  for (const auto& o : rows) {
    ASSERT_TRUE(o.HasClass()) << o.frame;
    EXPECT_GE(o.class_score, 0.0);
    EXPECT_LE(o.class_score, 1.0);
    tracklets[o.camera].insert(o.tracklet);
    EXPECT_GE(o.frame, last_frame);  // sorted by frame
    last_frame = o.frame;
    (o.camera == "camA" ? a_rows : b_rows)++;
    const cv::Point2d p = Target(static_cast<int>(o.frame));
    // Until the 7 px disc has left its first-frame place (frame 3 at 2.2 px a
    // frame) the pixels still covering that place are not foreground (the
    // start-up bootstrap, docs/detection.md) and it is measured on its
    // leading part: 0.56 px off in frame 2, the first frame it is reported.
    const double tolerance = o.frame <= 3 ? 1.0 : 0.5;
    EXPECT_NEAR(o.x, p.x, tolerance) << o.frame;
    EXPECT_NEAR(o.y, p.y, tolerance) << o.frame;
    EXPECT_NEAR(o.w, 7, 2);
    EXPECT_NEAR(o.h, 7, 2);
    EXPECT_NEAR(o.t, o.frame / 25.0, 1e-6);
  }
  // Everything after the warm-up and confirmation frames, one row a frame:
  // frames 0-5 (the disc is within ~11 px of the first frame's ghost until
  // frame 5; 0-4 before the median-background change of the adaptive-radius
  // round, docs/detection.md).
  EXPECT_GE(a_rows, 40 - 6);
  EXPECT_LE(a_rows, 40);
  EXPECT_GE(b_rows, 30 - 6);
  EXPECT_LE(b_rows, 30);
  // One disc a video: one tracklet a camera over all its frames.
  ASSERT_EQ(tracklets.size(), 2u);
  for (const auto& [camera, ids] : tracklets) {
    EXPECT_EQ(ids.size(), 1u) << camera;
    EXPECT_GE(*ids.begin(), 0) << camera;
  }
}

TEST_F(DetectCli, DamagedFramesMidStreamAreSkippedNotFatal) {
  const std::string a = WriteVideo(dir_, "a", 40);
  // Overwrite a stretch in the middle of the file with garbage.
  std::fstream f(a, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(0, std::ios::end);
  const auto size = static_cast<long>(f.tellg());
  f.seekp(size / 2);
  const std::string garbage(2000, '\x5a');
  f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  f.close();
  const std::string out = dir_ + "/detections.csv";
  const auto r = RunSkywatch({"detect", "--video", "cam1=" + a, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(ReadObservations(out).size(), 20u);
}

// The corrupt and truncated files used to add FFmpeg's own "moov atom not
// found" line (it bypasses OpenCV's logger), see docs/detection.md.
TEST_F(DetectCli, BadInputIsExit2WithOneLineAndNoOutput) {
  const std::string out = dir_ + "/detections.csv";
  const std::string garbage = dir_ + "/garbage.mp4";
  {
    std::ofstream g(garbage, std::ios::binary);
    std::mt19937 rng(1);
    for (int i = 0; i < 20000; ++i) g.put(static_cast<char>(rng() & 0xff));
  }
  const std::string empty = dir_ + "/empty.mp4";
  std::ofstream(empty).close();
  const std::string truncated = dir_ + "/truncated.mp4";
  {
    std::ifstream src(kIrClip, std::ios::binary);
    std::string head(600, '\0');
    src.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(truncated, std::ios::binary).write(head.data(), src.gcount());
  }
  const std::string small_mask = dir_ + "/mask.png";
  cv::imwrite(small_mask, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255)));
  const std::string text_mask = dir_ + "/mask.txt";
  std::ofstream(text_mask) << "not an image\n";

  struct Case {
    std::vector<std::string> args;
    std::string says;  // part of the message
  };
  const std::vector<Case> cases = {
      {{"--video", "cam1=" + dir_ + "/missing.mp4"}, "cannot read"},
      {{"--video", "cam1=" + garbage}, "garbage.mp4"},
      {{"--video", "cam1=" + empty}, "empty"},
      {{"--video", "cam1=" + truncated}, "truncated.mp4"},
      {{"--video", "cam1=" + kIrClip, "--mask", "cam1=" + small_mask}, "10x10"},
      {{"--video", "cam1=" + kIrClip, "--mask", "cam1=" + text_mask}, "mask"},
      {{"--video", "cam1=" + kIrClip, "--mask", "cam2=" + small_mask}, "cam2"},
      {{"--video", "cam1=" + kIrClip, "--video", "cam1=" + kIrClip}, "twice"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"detect"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--out", out});
    const auto r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 2) << c.args[1] << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

TEST_F(DetectCli, MaskOfTheRightSizeHidesItsArea) {
  const std::string a = WriteVideo(dir_, "a", 40);
  cv::Mat mask(120, 160, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 80, 120)).setTo(0);  // the target's path until x = 80
  const std::string mask_path = dir_ + "/mask.png";
  cv::imwrite(mask_path, mask);
  const std::string out = dir_ + "/detections.csv";
  const auto r =
      RunSkywatch({"detect", "--video", "cam1=" + a, "--mask", "cam1=" + mask_path, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = ReadObservations(out);
  EXPECT_GE(rows.size(), 10u);
  for (const auto& o : rows) EXPECT_GE(o.x, 78);
}

}  // namespace
}  // namespace skywatch
