// `skywatch detect` on the two real clips of ../shared/data/real/detection
// (one visible, one thermal), scored against the labelled boxes: a candidate
// matches a drone when its centre lies inside the box grown by a quarter of
// its size on each side; frames from the 31st on. Extra fragments on a drone
// are not false alarms and count once for recall. `detect`'s defaults detect
// the visible clip with the adaptive radius (the committed model's detector
// for visible cameras, docs/detection.md "One sensitive default"): it finds
// the clip's birds too, which the classifier keeps out of the drone class.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "engine/core/csv_reader.h"
#include "engine/detection/video_detection.h"
#include "engine/io/csv_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

const std::string kDataDir = std::string(SKYWATCH_SHARED_DIR) + "/data/real/detection/halmstad/";
constexpr FrameIndex kFirstScoredFrame = 30;  // the 31st frame

struct Box {
  double x, y, w, h;  // 0-based, pixel i spans [i, i+1)
};

std::map<FrameIndex, std::vector<Box>> ReadLabels(const std::string& path) {
  std::map<FrameIndex, std::vector<Box>> labels;
  std::ifstream in(path);
  CsvReader csv(in, path);
  // frame,t_ms,class,x,y,w,h,x_cv,y_cv,cx_cv,cy_cv,track_id_derived
  csv.ReadHeader({"frame", "x_cv", "y_cv", "w", "h"});
  while (csv.Next()) {
    labels[csv.Integer("frame", 0)].push_back(
        {csv.Finite("x_cv"), csv.Finite("y_cv"), csv.Finite("w"), csv.Finite("h")});
  }
  return labels;
}

struct Score {
  long boxes = 0, found = 0, false_alarms = 0;
  long called_drone = 0, called_drone_on_drone = 0;  // candidates called drone
  double drone_precision() const {
    return called_drone ? static_cast<double>(called_drone_on_drone) / called_drone : 0.0;
  }
  double recall() const { return boxes ? static_cast<double>(found) / boxes : 0.0; }
  double precision() const {
    return found + false_alarms ? static_cast<double>(found) / (found + false_alarms) : 0.0;
  }
  double false_per_frame(long frames) const { return static_cast<double>(false_alarms) / frames; }
};

Score ScoreDetections(const std::map<FrameIndex, std::vector<Box>>& labels,
                      const std::vector<Observation2d>& detections) {
  std::map<FrameIndex, std::vector<const Observation2d*>> by_frame;
  for (const auto& d : detections) by_frame[d.frame].push_back(&d);
  Score s;
  for (const auto& [frame, boxes] : labels) {
    if (frame < kFirstScoredFrame) continue;
    std::vector<bool> box_found(boxes.size(), false);
    for (const Observation2d* d : by_frame[frame]) {
      // Our pixel centres are integers; the label convention's are i + 0.5.
      const double cx = d->x + 0.5, cy = d->y + 0.5;
      bool on_a_drone = false;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const Box& box = boxes[b];
        if (cx >= box.x - box.w / 4 && cx <= box.x + box.w * 1.25 && cy >= box.y - box.h / 4 &&
            cy <= box.y + box.h * 1.25) {
          on_a_drone = true;
          box_found[b] = true;
        }
      }
      if (!on_a_drone) ++s.false_alarms;
      if (d->target_class == TargetClass::kDrone) {
        ++s.called_drone;
        s.called_drone_on_drone += on_a_drone ? 1 : 0;
      }
    }
    s.boxes += static_cast<long>(boxes.size());
    for (bool f : box_found) s.found += f ? 1 : 0;
  }
  return s;
}

struct Clip {
  const char* name;
  // Of all candidates, on a drone: measured 0.634 (visible, adaptive radius:
  // the birds; 0.98 with the fixed radius) and 1.000 (thermal).
  double min_precision;
};
void PrintTo(const Clip& c, std::ostream* os) { *os << c.name; }

class RealFootage : public ::testing::TestWithParam<Clip> {};

TEST_P(RealFootage, DetectFindsTheDronesWithFewFalseAlarms) {
  const std::string name = GetParam().name;
  const std::string video = kDataDir + name + ".mp4";
  ASSERT_TRUE(std::filesystem::exists(video)) << video;
  const auto labels = ReadLabels(kDataDir + name + ".csv");
  const long scored_frames = static_cast<long>(labels.size()) - kFirstScoredFrame;

  const std::string dir = testing::MakeTempDir("skywatch_detect_" + name);
  const std::string out = dir + "/detections.csv";
  const auto r = testing::RunSkywatch({"detect", "--video", "cam1=" + video, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto detections = ReadObservations(out);
  for (const auto& d : detections) {
    ASSERT_EQ(d.camera, "cam1");
    ASSERT_TRUE(d.HasBox());
    ASSERT_GT(d.w, 0);
    ASSERT_GT(d.h, 0);
  }
  const Score s = ScoreDetections(labels, detections);

  // The plain baseline (ViBe + median filter + components, no merging, no
  // contrast test, no temporal filter), for the record.
  DetectorOptions plain;
  plain.regions.merge_gap_px = 0;
  plain.regions.merge_gap_rel = 0;
  plain.regions.min_area_px = 1;
  plain.regions.max_elongation = 1e9;
  plain.min_contrast = 0;
  plain.use_temporal_filter = false;
  const Score base = ScoreDetections(labels, DetectVideo(video, "cam1", cv::Mat(), plain));

  std::cout << name << ": detector recall " << s.recall() << " precision " << s.precision()
            << " false/frame " << s.false_per_frame(scored_frames) << " | plain ViBe recall "
            << base.recall() << " precision " << base.precision() << " false/frame "
            << base.false_per_frame(scored_frames) << " | called drone " << s.called_drone
            << " precision " << s.drone_precision() << "\n";
  EXPECT_GE(s.recall(), 0.95);
  EXPECT_GE(s.precision(), GetParam().min_precision);
  // The precision is that of the drone calls (measured 1.000 on both).
  EXPECT_GT(s.called_drone, 100);
  EXPECT_GE(s.drone_precision(), 0.95);
  // The clutter removal must do real work against the plain model.
  EXPECT_LE(s.false_alarms, base.false_alarms);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Halmstad, RealFootage,
                         ::testing::Values(Clip{"V_DRONE_106", 0.60}, Clip{"IR_DRONE_145", 0.80}),
                         [](const ::testing::TestParamInfo<Clip>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace skywatch
