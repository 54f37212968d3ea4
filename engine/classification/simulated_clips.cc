#include "engine/classification/simulated_clips.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

namespace skywatch {

const char* SimKindName(int kind) {
  static const char* kNames[kNumSimKinds] = {"drone", "bird", "aircraft", "insect", "none"};
  return kind >= 0 && kind < kNumSimKinds ? kNames[kind] : "?";
}

namespace {

// The square that MatchBox, growing it by a quarter of its side on each
// side, makes reach gate_px from the truth pixel (raw pixels, (0,0) the
// centre of the top-left pixel; boxes are in the labels' convention, pixel i
// spanning [i, i+1)).
LabelledBox BoxAround(const Eigen::Vector2d& pixel, double gate_px, int label) {
  const double half = gate_px / 1.5;
  LabelledBox b;
  b.x = pixel.x() + 0.5 - half;
  b.y = pixel.y() + 0.5 - half;
  b.w = b.h = 2 * half;
  b.label = label;
  return b;
}

void AddSeen(const std::vector<sim::ObjectTruth>& objects, int camera, double gate_px, int label,
             std::vector<LabelledBox>* out) {
  for (const sim::ObjectTruth& o : objects) {
    const sim::CameraTruth& c = o.cameras[camera];
    if (c.visible) out->push_back(BoxAround(c.pixel, gate_px, label));
  }
}

}  // namespace

std::vector<SimulatedClip> RecordSimulation(const std::string& preset, std::uint64_t seed,
                                            const DetectorOptions& detector,
                                            const FeatureOptions& features,
                                            const SimulationOptions& options) {
  DetectorsByModality detectors;
  detectors.fill(detector);
  return RecordSimulation(preset, seed, detectors, features, options);
}

std::vector<SimulatedClip> RecordSimulation(const std::string& preset, std::uint64_t seed,
                                            const DetectorsByModality& detectors,
                                            const FeatureOptions& features,
                                            const SimulationOptions& options) {
  sim::Simulator simulator(sim::PresetScenario(preset), seed);
  const sim::Scenario& scenario = simulator.scenario();
  const int cameras = static_cast<int>(scenario.rig.cameras.size());
  const long frames = options.max_frames > 0 ? std::min(options.max_frames, scenario.NumFrames())
                                             : scenario.NumFrames();
  std::vector<SimulatedClip> clips(cameras);
  std::vector<std::unique_ptr<ClipRecorder>> recorders(cameras);  // from the first frame
  for (int c = 0; c < cameras; ++c) {
    clips[c].record.name = preset + "-s" + std::to_string(seed) + "-" + scenario.rig.cameras[c].id;
    clips[c].frame_rate = scenario.frame_rate;
  }
  std::vector<cv::Mat> images;
  cv::Mat bgr;
  for (long f = 0; f < frames; ++f) {
    const sim::FrameTruth truth = simulator.Render(&images);
    for (int c = 0; c < cameras; ++c) {
      SimulatedClip& clip = clips[c];
      std::vector<LabelledBox>& boxes = clip.record.boxes[f];
      AddSeen(truth.uavs, c, options.gate_px, kModelDrone, &boxes);
      AddSeen(truth.birds, c, options.gate_px, kModelBird, &boxes);
      AddSeen(truth.aircraft, c, options.gate_px, kModelAircraft, &boxes);
      for (std::size_t i = 0; i < truth.insects.size(); ++i) {
        // Only its own camera draws an insect.
        const sim::CameraTruth& t = truth.insects[i].cameras[c];
        if (scenario.insects[i].camera_index == c && t.visible)
          clip.insects[f].push_back(BoxAround(t.pixel, options.gate_px, kModelClutter));
      }
      const cv::Mat& image = images[c];
      if (!recorders[c]) {
        clip.record.modality = FrameHasColour(image) ? Modality::kVisible : Modality::kMonoVisible;
        recorders[c] = std::make_unique<ClipRecorder>(
            &clip.record, detectors[static_cast<int>(clip.record.modality)], features);
      }
      // What OpenCV decodes from the lossless video: mono as three equal channels.
      if (image.channels() == 1) {
        cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
        recorders[c]->Process(bgr);
      } else {
        recorders[c]->Process(image);
      }
    }
  }
  return clips;
}

void SimulatedScore::Add(const SimulatedScore& o) {
  for (int k = 0; k < kNumSimKinds; ++k) {
    for (int c = 0; c < 4; ++c) calls[k][c] += o.calls[k][c];
    seen[k] += o.seen[k];
    detected[k] += o.detected[k];
    called_drone[k] += o.called_drone[k];
    unsettled[k] += o.unsettled[k];
  }
  frames += o.frames;
}

SimulatedScore ScoreSimulated(const SimulatedClip& clip, const std::vector<Classification>& calls,
                              long first_frame, int min_evidence_frames) {
  SimulatedScore s;
  const ClipRecord& r = clip.record;
  std::map<long, std::vector<std::size_t>> rows_of_frame;
  for (std::size_t i = 0; i < r.rows.size(); ++i) rows_of_frame[r.rows[i].frame].push_back(i);
  static const std::vector<LabelledBox> kNone;
  for (long f = first_frame; f < r.frames; ++f) {
    ++s.frames;
    const auto b = r.boxes.find(f);
    const auto in = clip.insects.find(f);
    const std::vector<LabelledBox>& boxes = b == r.boxes.end() ? kNone : b->second;
    const std::vector<LabelledBox>& insects = in == clip.insects.end() ? kNone : in->second;
    std::vector<int> hit(boxes.size(), 0), drone(boxes.size(), 0);
    std::vector<int> insect_hit(insects.size(), 0), insect_drone(insects.size(), 0);
    const auto rows = rows_of_frame.find(f);
    if (rows != rows_of_frame.end()) {
      for (std::size_t i : rows->second) {
        const CandidateRow& row = r.rows[i];
        const bool is_drone = calls[i].target_class == TargetClass::kDrone;
        int kind = kSimNone;
        if (row.box >= 0) {
          kind = boxes[row.box].label;  // drone, bird, aircraft: SimKind equals ModelClass
          hit[row.box] = 1;
          drone[row.box] |= is_drone;
        } else {
          const int k = MatchBox(row.candidate, insects);
          if (k >= 0) {
            kind = kSimInsect;
            insect_hit[k] = 1;
            insect_drone[k] |= is_drone;
          }
        }
        ++s.calls[kind][static_cast<int>(calls[i].target_class)];
        if (calls[i].evidence_frames < min_evidence_frames) ++s.unsettled[kind];
      }
    }
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const int kind = boxes[k].label;
      ++s.seen[kind];
      s.detected[kind] += hit[k];
      s.called_drone[kind] += drone[k];
    }
    for (std::size_t k = 0; k < insects.size(); ++k) {
      ++s.seen[kSimInsect];
      s.detected[kSimInsect] += insect_hit[k];
      s.called_drone[kSimInsect] += insect_drone[k];
    }
  }
  return s;
}

}  // namespace skywatch
