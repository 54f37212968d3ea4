#include "server/app/site_calibration.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>

#include "engine/capture/aravis_source.h"
#include "engine/capture/file_sources.h"
#include "engine/core/error.h"
#include "server/app/site_engine.h"

namespace skywatch::server {

namespace {

const std::string* Named(const std::vector<std::pair<CameraId, std::string>>& list,
                         const CameraId& id) {
  const auto it =
      std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.first == id; });
  return it == list.end() ? nullptr : &it->second;
}

// The frames a recording holds (0: unknown), for the flight's progress.
std::int64_t FrameCount(FrameSource& source) {
  source.Open();
  std::int64_t n = 0;
  if (auto* video = dynamic_cast<VideoFileSource*>(&source)) n = video->frame_count();
  if (auto* folder = dynamic_cast<ImageFolderSource*>(&source))
    n = static_cast<std::int64_t>(folder->files().size());
  source.Close();
  return n;
}

// The devices Aravis finds, with the site camera configured on each;
// rescanned at most every 10 s (a GigE Vision discovery waits ~1 s, and the
// page polls the state).
class DeviceList {
 public:
  explicit DeviceList(const SiteConfig& site) : inputs_(site.inputs), fake_(site.aravis_fake) {}
  nlohmann::json Get() {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (!scanned_ || now - *scanned_ > std::chrono::seconds(10)) {
      list_ = nlohmann::json::array();
      for (const AravisDeviceInfo& d : DiscoverAravisDevices(fake_)) {
        const std::string* camera = nullptr;
        for (const auto& [id, device] : inputs_)
          if (device == d.id) camera = &id;
        list_.push_back({{"id", d.id},
                         {"vendor", d.vendor},
                         {"model", d.model},
                         {"serial", d.serial},
                         {"address", d.address},
                         {"protocol", d.protocol},
                         {"camera", camera ? nlohmann::json(*camera) : nlohmann::json(nullptr)}});
      }
      scanned_ = now;
    }
    return list_;
  }

 private:
  std::vector<std::pair<CameraId, std::string>> inputs_;  // camera, device id
  bool fake_;
  std::mutex mutex_;
  std::optional<std::chrono::steady_clock::time_point> scanned_;
  nlohmann::json list_;
};

}  // namespace

CalibrationSite SiteCalibration(const SiteConfig& site) {
  CalibrationSite out;
  out.cameras = site.rig;
  out.target_correspondences = site.calibration.target_correspondences;
  const std::size_t recorded = site.calibration.flights.size();
  out.description =
      "site " + site.name + " (" + SiteSourceName(site.source) + "): lamp flight from " +
      (site.source == SiteSource::kVideo
           ? std::to_string(recorded) + " flight recordings, the other cameras' videos"
           : std::to_string(recorded) + " flight recordings");
  out.open_flight = [site](const std::vector<CameraId>& ids) {
    const double fps = site.calibration.fps > 0 ? site.calibration.fps : site.fps;
    std::vector<LampSpotSource> sources;
    for (const CameraId& id : ids) {
      const std::string* input = Named(site.inputs, id);
      if (input == nullptr) throw InputError("the site has no camera '" + id + "'");
      const std::string* path = Named(site.calibration.flights, id);
      if (path == nullptr && site.source == SiteSource::kVideo) path = input;
      if (path == nullptr)
        throw InputError(id +
                         ": no flight recording: a live flight of Aravis cameras is not "
                         "supported yet; record the flight and name it in the site config's "
                         "calibration.flights." +
                         id);
      auto source = RecordingSource(*path, fps, false);
      const std::int64_t frames = FrameCount(*source);
      sources.push_back({id, std::move(source), frames});
    }
    return sources;
  };
  if (site.source == SiteSource::kAravis) {
    auto devices = std::make_shared<DeviceList>(site);
    out.discover_cameras = [devices] { return devices->Get(); };
  }
  return out;
}

}  // namespace skywatch::server
