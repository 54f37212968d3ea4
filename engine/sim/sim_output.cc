#include "engine/sim/sim_output.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/videoio.hpp>
#include <ostream>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "engine/sim/simulator.h"

namespace skywatch::sim {
namespace {

std::vector<GtRow> GtRows(const std::vector<FrameTruth>& truth) {
  std::vector<GtRow> rows;
  for (const FrameTruth& f : truth) {
    for (const ObjectTruth& u : f.uavs) {
      rows.push_back({f.frame, f.t, u.state.id, u.state.position.x(), u.state.position.y(),
                      u.state.position.z()});
    }
  }
  return rows;
}

// Videos are written to temporary names and renamed at the end; removed on
// failure.
class VideoSet {
 public:
  ~VideoSet() {
    for (auto& w : writers_) w->release();
    if (!committed_)
      for (const auto& p : temp_paths_) std::remove(p.c_str());
  }
  void Open(const std::string& path, double fps, cv::Size size, bool colour) {
    const std::string temp = path + ".tmp-" + std::to_string(::getpid()) + "." + kVideoExtension;
    auto w = std::make_unique<cv::VideoWriter>(
        temp, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps, size, colour);
    if (!w->isOpened()) throw InputError(path + ": cannot open a video for writing (FFV1/AVI)");
    writers_.push_back(std::move(w));
    temp_paths_.push_back(temp);
    final_paths_.push_back(path);
  }
  void Write(std::size_t i, const cv::Mat& frame) { writers_[i]->write(frame); }
  void Commit() {
    for (auto& w : writers_) w->release();
    for (std::size_t i = 0; i < temp_paths_.size(); ++i) {
      std::error_code ec;
      std::filesystem::rename(temp_paths_[i], final_paths_[i], ec);
      if (ec) throw InputError(final_paths_[i] + ": cannot write: " + ec.message());
    }
    committed_ = true;
  }

 private:
  std::vector<std::unique_ptr<cv::VideoWriter>> writers_;
  std::vector<std::string> temp_paths_, final_paths_;
  bool committed_ = false;
};

}  // namespace

void WriteGroundTruth2d(const std::string& path, const Rig& rig,
                        const std::vector<FrameTruth>& truth) {
  WriteFileAtomically(path, [&](std::ostream& o) {
    o << "frame,t,uav_id,camera,x,y,visible\n";
    char buf[256];
    for (const FrameTruth& f : truth) {
      for (const ObjectTruth& u : f.uavs) {
        for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
          const CameraTruth& ct = u.cameras[c];
          if (ct.projects) {
            std::snprintf(buf, sizeof buf, "%lld,%.6f,%s,%s,%.4f,%.4f,%d\n",
                          static_cast<long long>(f.frame), f.t, u.state.id.c_str(),
                          rig.cameras[c].id.c_str(), ct.pixel.x(), ct.pixel.y(),
                          ct.visible ? 1 : 0);
          } else {
            std::snprintf(buf, sizeof buf, "%lld,%.6f,%s,%s,,,0\n", static_cast<long long>(f.frame),
                          f.t, u.state.id.c_str(), rig.cameras[c].id.c_str());
          }
          o << buf;
        }
      }
    }
  });
}

void WriteDistractorTruth(const std::string& path, const std::vector<FrameTruth>& truth) {
  WriteFileAtomically(path, [&](std::ostream& o) {
    o << "frame,t,id,kind,x,y,z\n";
    char buf[256];
    for (const FrameTruth& f : truth) {
      auto rows = [&](const std::vector<ObjectTruth>& objects, const char* kind) {
        for (const ObjectTruth& b : objects) {
          const Eigen::Vector3d& p = b.state.position;
          std::snprintf(buf, sizeof buf, "%lld,%.6f,%s,%s,%.6f,%.6f,%.6f\n",
                        static_cast<long long>(f.frame), f.t, b.state.id.c_str(), kind, p.x(),
                        p.y(), p.z());
          o << buf;
        }
      };
      rows(f.birds, "bird");
      rows(f.insects, "insect");
      rows(f.aircraft, "aircraft");
    }
  });
}

SimulationSummary RunSimulation(const Scenario& scenario, std::uint64_t seed,
                                const std::string& out_dir, bool observations_only) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw InputError(out_dir + ": cannot create the output folder" +
                     (ec ? ": " + ec.message() : std::string()));
  const std::string dir = out_dir + "/";
  SimulationSummary summary;
  summary.frames = scenario.NumFrames();
  std::vector<FrameTruth> truth;
  if (observations_only) {
    const auto rows = GenerateObservations(scenario, seed, &truth);
    WriteObservations(dir + "observations.csv", rows);
    summary.files.push_back(dir + "observations.csv");
  } else {
    Simulator sim(scenario, seed);
    VideoSet videos;
    for (const RigCamera& c : scenario.rig.cameras) {
      const std::string path = dir + c.id + "." + kVideoExtension;
      videos.Open(path, scenario.frame_rate, cv::Size(c.camera.width(), c.camera.height()),
                  scenario.sensor.channels == 3);
      summary.files.push_back(path);
    }
    std::vector<cv::Mat> images;
    for (long f = 0; f < summary.frames; ++f) {
      truth.push_back(sim.Render(&images));
      for (std::size_t i = 0; i < images.size(); ++i) videos.Write(i, images[i]);
    }
    videos.Commit();
  }
  WriteRig(dir + "rig.json", scenario.rig);
  WriteGroundTruth(dir + "gt.csv", GtRows(truth));
  WriteGroundTruth2d(dir + "gt_2d.csv", scenario.rig, truth);
  WriteDistractorTruth(dir + "gt_distractors.csv", truth);
  for (const char* f : {"rig.json", "gt.csv", "gt_2d.csv", "gt_distractors.csv"})
    summary.files.push_back(dir + f);
  return summary;
}

}  // namespace skywatch::sim
