// `skywatch detect`'s class columns (issue 18; spec "Target classes": rows
// end with class,class_score,tracklet). On the shared thermal dev clip the
// command line's classes are the classification library's online calls
// (ClassifyClip, what docs/classification.md scores), each labelled drone
// keeps one tracklet id, and --no-classify writes exactly the detector's
// rows of before; a missing or corrupt model is exit 2 with one line naming
// it (detect and track --video).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "engine/classification/classifier.h"
#include "engine/classification/labelled_clips.h"
#include "engine/core/csv_reader.h"
#include "engine/core/error.h"
#include "engine/detection/video_detection.h"
#include "engine/io/csv_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

using testing::RunSkywatch;

const std::string kDevDir = std::string(SKYWATCH_SHARED_DIR) + "/data/real/detection/halmstad/";
const std::string kIrClip = kDevDir + "IR_DRONE_145.mp4";
const std::string kIrLabels = kDevDir + "IR_DRONE_145.csv";
constexpr long kFirstScoredFrame = 30;  // the 31st frame, as everywhere

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The text with the last `n` comma-separated fields of every line removed.
std::string DropLastFields(const std::string& text, int n) {
  std::stringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    for (int i = 0; i < n; ++i) line.erase(line.rfind(','));
    out += line + "\n";
  }
  return out;
}

// A labelled drone box: 0-based top-left (x_cv, y_cv), size, the label's
// track id.
struct DroneBox {
  double x = 0, y = 0, w = 0, h = 0;
  long id = 0;
  // The scoring rule of real_footage_test: the centre inside the box grown
  // by a quarter of its size on each side.
  bool Holds(double cx, double cy) const {
    return cx >= x - w / 4 && cx <= x + 1.25 * w && cy >= y - h / 4 && cy <= y + 1.25 * h;
  }
};

std::map<long, std::vector<DroneBox>> ReadDroneBoxes(const std::string& path) {
  std::ifstream in(path);
  CsvReader r(in, path);
  r.ReadHeader({"frame", "class", "x_cv", "y_cv", "w", "h", "track_id_derived"});
  std::map<long, std::vector<DroneBox>> boxes;
  while (r.Next()) {
    if (r.Text("class") != "DRONE") continue;
    boxes[static_cast<long>(r.Integer("frame"))].push_back(
        {r.Finite("x_cv"), r.Finite("y_cv"), r.Finite("w"), r.Finite("h"),
         static_cast<long>(r.Integer("track_id_derived"))});
  }
  return boxes;
}

// engine/io's observation writer and reader with the class columns.
TEST(ClassColumns, WrittenOnlyWhenARowHasAClassAndReadBack) {
  const std::string dir = testing::MakeTempDir("skywatch_class_columns");
  Observation2d a;
  a.frame = 3;
  a.t = 0.1;
  a.camera = "cam1";
  a.x = 10.5;
  a.y = 20.25;
  a.w = 4;
  a.h = 3;
  a.score = 7.5;
  Observation2d b = a;
  b.camera = "cam2";
  // Without a class (the simulator's observations.csv): no class column,
  // the text of before.
  WriteObservations(dir + "/plain.csv", {a, b});
  EXPECT_EQ(ReadText(dir + "/plain.csv"),
            "frame,t,camera,x,y,w,h,score\n"
            "3,0.100000,cam1,10.5000,20.2500,4.00,3.00,7.5000\n"
            "3,0.100000,cam2,10.5000,20.2500,4.00,3.00,7.5000\n");
  for (const Observation2d& o : ReadObservations(dir + "/plain.csv")) {
    EXPECT_FALSE(o.HasClass());
    EXPECT_EQ(o.tracklet, -1);
  }
  a.target_class = TargetClass::kBird;
  a.class_score = 0.8125;
  a.tracklet = 12;
  b.target_class = TargetClass::kDrone;
  b.class_score = 1.0;
  b.tracklet = 0;
  Observation2d c = b;  // no class among classified rows
  c.class_score = kNoValue;
  c.tracklet = -1;
  WriteObservations(dir + "/classes.csv", {a, b, c});
  EXPECT_EQ(ReadText(dir + "/classes.csv"),
            "frame,t,camera,x,y,w,h,score,class,class_score,tracklet\n"
            "3,0.100000,cam1,10.5000,20.2500,4.00,3.00,7.5000,bird,0.8125,12\n"
            "3,0.100000,cam2,10.5000,20.2500,4.00,3.00,7.5000,drone,1.0000,0\n"
            "3,0.100000,cam2,10.5000,20.2500,4.00,3.00,7.5000,unknown,0.0000,-1\n");
  const auto rows = ReadObservations(dir + "/classes.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].target_class, TargetClass::kBird);
  EXPECT_DOUBLE_EQ(rows[0].class_score, 0.8125);
  EXPECT_EQ(rows[0].tracklet, 12);
  EXPECT_EQ(rows[1].target_class, TargetClass::kDrone);
  EXPECT_EQ(rows[1].tracklet, 0);
  EXPECT_EQ(rows[2].target_class, TargetClass::kUnknown);
  EXPECT_EQ(rows[2].tracklet, -1);
  // Bad class columns: errors naming file, line and problem.
  const std::string header = "frame,t,camera,x,y,class,class_score,tracklet\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"0,0,cam1,1,2,plane,0.5,3\n", "plane"},
      {"0,0,cam1,1,2,drone,1.5,3\n", "class_score"},
      {"0,0,cam1,1,2,drone,0.5,-2\n", "tracklet"},
      {"0,0,cam1,1,2,,0.5,3\n", "class"},
  };
  for (const auto& [row, says] : bad) {
    std::ofstream(dir + "/bad.csv") << header << row;
    try {
      ReadObservations(dir + "/bad.csv");
      ADD_FAILURE() << row;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.csv:2"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
  std::ofstream(dir + "/partial.csv") << "frame,t,camera,x,y,class\n0,0,cam1,1,2,drone\n";
  EXPECT_THROW(ReadObservations(dir + "/partial.csv"), InputError);
  std::filesystem::remove_all(dir);
}

class DetectClasses : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("skywatch_detect_classes"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(DetectClasses, ThermalClipClassesAreTheLibrarysAndFollowEachDrone) {
  if (!std::filesystem::exists(kIrClip)) GTEST_SKIP() << "shared data absent: " << kIrClip;
  const std::string out = dir_ + "/det.csv";
  const auto r = RunSkywatch({"detect", "--video", "cam1=" + kIrClip, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = ReadText(out);
  ASSERT_EQ(text.substr(0, text.find('\n')),
            "frame,t,camera,x,y,w,h,score,class,class_score,tracklet");
  const std::vector<Observation2d> rows = ReadObservations(out);

  // The same calls as the library's online path on the same clip.
  const ClassifierModel model = LoadClassifier(DefaultClassifierModelPath());
  ClipRecord clip;
  const auto calls = ClassifyClip("IR_DRONE_145", kIrClip, kIrLabels, model, DetectorOptions{},
                                  ClassifierOptions{}, &clip);
  ASSERT_EQ(rows.size(), calls.size());
  ASSERT_GT(rows.size(), 500u);
  std::map<TargetClass, int> counts;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Observation2d& o = rows[i];
    ASSERT_TRUE(o.HasClass()) << i;
    EXPECT_EQ(o.frame, clip.rows[i].frame) << i;
    EXPECT_NEAR(o.x, clip.rows[i].candidate.x, 1e-4) << i;
    EXPECT_EQ(o.target_class, calls[i].target_class) << i;
    EXPECT_NEAR(o.class_score, calls[i].score, 0.5e-4) << i;
    EXPECT_EQ(o.tracklet, calls[i].tracklet) << i;
    EXPECT_GE(o.class_score, 0.0) << i;
    EXPECT_LE(o.class_score, 1.0) << i;
    EXPECT_GE(o.tracklet, 0) << i;  // the temporal filter is on by default
    ++counts[o.target_class];
  }
  for (const auto& [c, n] : counts) std::cout << TargetClassName(c) << ": " << n << " rows\n";

  // Each labelled drone (two in this clip), from the 31st frame: the rows on
  // it and their tracklet ids.
  const auto boxes = ReadDroneBoxes(kIrLabels);
  std::map<long, std::map<int, int>> ids_on_drone;  // label id -> tracklet -> rows
  std::map<long, int> on_drone, called_drone;
  for (const Observation2d& o : rows) {
    if (o.frame < kFirstScoredFrame) continue;
    const auto it = boxes.find(static_cast<long>(o.frame));
    if (it == boxes.end()) continue;
    for (const DroneBox& b : it->second) {
      if (!b.Holds(o.x, o.y)) continue;
      ++ids_on_drone[b.id][o.tracklet];
      ++on_drone[b.id];
      called_drone[b.id] += o.target_class == TargetClass::kDrone ? 1 : 0;
      break;
    }
  }
  ASSERT_EQ(ids_on_drone.size(), 2u);
  std::set<int> main_ids;
  for (const auto& [id, tracklets] : ids_on_drone) {
    const auto main =
        std::max_element(tracklets.begin(), tracklets.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    const double share = static_cast<double>(main->second) / on_drone[id];
    const double drone = static_cast<double>(called_drone[id]) / on_drone[id];
    std::cout << "drone " << id << ": " << on_drone[id] << " rows, " << tracklets.size()
              << " tracklets, main " << main->first << " holds " << share << ", called drone "
              << drone << "\n";
    EXPECT_GE(share, 0.95) << "drone " << id;
    main_ids.insert(main->first);
  }
  EXPECT_EQ(main_ids.size(), 2u);  // two drones, two tracklets
}

// Without classification `detect` writes what it wrote before the class
// columns (the detector alone, DetectVideo), and the classified file is the
// same rows with the three columns appended.
TEST_F(DetectClasses, NoClassifyWritesTheDetectorRowsUnchanged) {
  if (!std::filesystem::exists(kIrClip)) GTEST_SKIP() << "shared data absent: " << kIrClip;
  const std::string plain = dir_ + "/plain.csv", classified = dir_ + "/classified.csv",
                    library = dir_ + "/library.csv";
  auto r = RunSkywatch({"detect", "--video", "cam1=" + kIrClip, "--no-classify", "--out", plain});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSkywatch({"detect", "--video", "cam1=" + kIrClip, "--out", classified});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  WriteObservations(library, DetectVideo(kIrClip, "cam1", cv::Mat(), DetectorOptions{}));
  const std::string plain_text = ReadText(plain);
  EXPECT_EQ(plain_text.substr(0, plain_text.find('\n')), "frame,t,camera,x,y,w,h,score");
  EXPECT_GT(Lines(plain_text), 500);
  EXPECT_EQ(plain_text, ReadText(library));
  EXPECT_EQ(DropLastFields(ReadText(classified), 3), plain_text);
}

// --modality picks the camera's weight group (and the model's detector
// settings for it): the library's online path with the same modality.
TEST_F(DetectClasses, ModalityFlagPicksTheWeightGroup) {
  if (!std::filesystem::exists(kIrClip)) GTEST_SKIP() << "shared data absent: " << kIrClip;
  const std::string out = dir_ + "/det.csv";
  const auto r = RunSkywatch(
      {"detect", "--video", "cam1=" + kIrClip, "--modality", "cam1=mono-visible", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Observation2d> rows = ReadObservations(out);
  const ClassifierModel model = LoadClassifier(DefaultClassifierModelPath());
  ClassifierOptions mono;
  mono.modality = ClassifierOptions::ModalityChoice::kMonoVisible;
  ClipRecord clip, thermal_clip;
  const auto calls =
      ClassifyClip("IR_DRONE_145", kIrClip, kIrLabels, model, DetectorOptions{}, mono, &clip);
  const auto thermal = ClassifyClip("IR_DRONE_145", kIrClip, kIrLabels, model, DetectorOptions{},
                                    ClassifierOptions{}, &thermal_clip);
  ASSERT_EQ(rows.size(), calls.size());
  ASSERT_GT(rows.size(), 500u);
  int differ = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].target_class, calls[i].target_class) << i;
    EXPECT_NEAR(rows[i].class_score, calls[i].score, 0.5e-4) << i;
    if (i < thermal.size()) differ += std::abs(thermal[i].score - calls[i].score) > 1e-3 ? 1 : 0;
  }
  EXPECT_GT(differ, 100);  // another group than kAuto's thermal one
}

// The precedence (docs/classification.md "Modalities"): --modality > the
// rig camera's "modality" > auto. A rig saying mono-visible gives the rows
// of --modality mono-visible; --modality thermal over it gives auto's rows
// (a grey clip: thermal).
TEST_F(DetectClasses, RigModalityIsTheDefaultAndTheFlagOverridesIt) {
  if (!std::filesystem::exists(kIrClip)) GTEST_SKIP() << "shared data absent: " << kIrClip;
  const std::string rig = dir_ + "/rig.json";
  std::ofstream(rig) << R"({"version": 1, "cameras": [{"id": "cam1", "model": "pinhole",
    "width": 640, "height": 512, "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 256},
    "modality": "mono-visible"}]})";
  auto detect = [&](const std::string& name, std::vector<std::string> flags) {
    const std::string out = dir_ + "/" + name + ".csv";
    std::vector<std::string> args = {"detect", "--video", "cam1=" + kIrClip, "--out", out};
    args.insert(args.end(), flags.begin(), flags.end());
    const auto r = RunSkywatch(args);
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    return ReadText(out);
  };
  const std::string by_rig = detect("rig", {"--rig", rig});
  const std::string by_flag = detect("flag", {"--modality", "mono-visible"});
  const std::string overridden = detect("override", {"--rig", rig, "--modality", "cam1=thermal"});
  const std::string by_frame = detect("auto", {});
  EXPECT_GT(Lines(by_rig), 500);
  EXPECT_EQ(by_rig, by_flag);
  EXPECT_EQ(overridden, by_frame);
  EXPECT_NE(by_rig, by_frame);  // the groups (and detectors) differ on this clip
}

TEST_F(DetectClasses, BadModalityIsExit2NamingIt) {
  const std::string rig = dir_ + "/rig.json";
  std::ofstream(rig) << R"({"version": 1, "cameras": [{"id": "cam1", "model": "pinhole",
    "width": 640, "height": 512, "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 256},
    "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}]})";
  const std::string bad_rig = dir_ + "/bad_rig.json";  // a modality the reader does not know
  std::ofstream(bad_rig) << R"({"version": 1, "cameras": [{"id": "cam1", "model": "pinhole",
    "width": 640, "height": 512, "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 256},
    "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}, "modality": "infrared"}]})";
  const std::string out = dir_ + "/out.csv";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--modality", "infrared"}, "--modality infrared: 'infrared' is not auto, visible,"},
      {{"--modality", "cam1=Thermal"}, "--modality cam1=Thermal: 'Thermal' is not"},
      {{"--modality", "cam9=thermal"}, "--modality cam9=thermal: no camera 'cam9'"},
      {{"--modality", "cam1=thermal", "--modality", "cam1=visible"}, "given twice"},
      {{"--modality", "thermal", "--modality", "visible"}, "given twice"},
      {{"--modality", "thermal", "--no-classify"}, "--modality and --no-classify"},
      {{"--rig", bad_rig}, "cameras[0].modality: camera 'cam1': 'infrared' is not auto"},
  };
  for (const auto& [flags, says] : cases) {
    for (const std::string command : {"detect", "track"}) {
      std::vector<std::string> args = {command, "--video", "cam1=" + kIrClip, "--out", out};
      const bool gives_rig = std::find(flags.begin(), flags.end(), "--rig") != flags.end();
      if (command == "track" && !gives_rig) args.insert(args.end(), {"--rig", rig});
      args.insert(args.end(), flags.begin(), flags.end());
      const auto r = RunSkywatch(args);
      EXPECT_EQ(r.exit_code, 2) << command << " " << says << ": " << r.err;
      EXPECT_EQ(Lines(r.err), 1) << r.err;
      EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
      EXPECT_FALSE(std::filesystem::exists(out));
    }
  }
}

TEST_F(DetectClasses, MissingOrCorruptModelIsExit2WithOneLineNamingIt) {
  if (!std::filesystem::exists(kIrClip)) GTEST_SKIP() << "shared data absent: " << kIrClip;
  const std::string garbage = dir_ + "/garbage.yml";
  std::ofstream(garbage) << "\x01\x02 not: [a model\n";
  const std::string empty = dir_ + "/empty.yml";
  std::ofstream(empty).close();
  const std::string other = dir_ + "/other.yml";
  std::ofstream(other) << "%YAML:1.0\n---\nformat: something-else\n";
  const std::string truncated = dir_ + "/truncated.yml";
  {
    const std::string model = ReadText(DefaultClassifierModelPath());
    std::ofstream(truncated) << model.substr(0, model.size() / 2);
  }
  const std::string missing = dir_ + "/missing.yml";
  const std::string rig = dir_ + "/rig.json";
  std::ofstream(rig) << R"({"version": 1, "cameras": [{"id": "cam1", "model": "pinhole",
    "width": 640, "height": 512, "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 256},
    "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}]})";
  const std::string out = dir_ + "/out.csv";
  for (const std::string& model : {missing, garbage, empty, other, truncated}) {
    const std::vector<std::vector<std::string>> commands = {
        {"detect", "--video", "cam1=" + kIrClip, "--classifier-model", model, "--out", out},
        {"track", "--rig", rig, "--video", "cam1=" + kIrClip, "--classifier-model", model, "--out",
         out, "--detections-out", out + ".det"}};
    for (const auto& args : commands) {
      const auto r = RunSkywatch(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << " " << model << ": " << r.err;
      EXPECT_EQ(Lines(r.err), 1) << r.err;
      EXPECT_NE(r.err.find(model), std::string::npos) << r.err;
      EXPECT_FALSE(std::filesystem::exists(out));
      EXPECT_FALSE(std::filesystem::exists(out + ".det"));
    }
  }
  // The committed model given explicitly is the default.
  const auto r = RunSkywatch({"detect", "--video", "cam1=" + kIrClip, "--classifier-model",
                              DefaultClassifierModelPath(), "--no-classify", "--out", out});
  EXPECT_EQ(r.exit_code, 2);  // the two flags exclude each other
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

}  // namespace
}  // namespace skywatch
