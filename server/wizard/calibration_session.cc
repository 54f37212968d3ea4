#include "server/wizard/calibration_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "engine/camera/camera_models.h"
#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/display/camera_images.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "server/wizard/calibration_report.h"

namespace skywatch::server {

using nlohmann::json;

namespace {

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json SpotJson(const Observation2d& s) {
  return json::array({s.frame, s.t, s.camera, s.x, s.y, Number(s.w), Number(s.h), Number(s.score)});
}

Observation2d SpotFromJson(const json& j) {
  Observation2d s;
  s.frame = j.at(0).get<FrameIndex>();
  s.t = j.at(1).get<double>();
  s.camera = j.at(2).get<std::string>();
  s.x = j.at(3).get<double>();
  s.y = j.at(4).get<double>();
  s.w = j.at(5).is_null() ? kNoValue : j.at(5).get<double>();
  s.h = j.at(6).is_null() ? kNoValue : j.at(6).get<double>();
  s.score = j.at(7).is_null() ? kNoValue : j.at(7).get<double>();
  return s;
}

json BaselineJson(const MeasuredBaseline& b) {
  return {{"a", b.a}, {"b", b.b}, {"distance_m", b.distance_m}};
}

json CameraProgressJson(const CameraSpotProgress& c) {
  json last = nullptr;
  if (c.last_spot)
    last = {{"frame", c.last_spot->frame}, {"x", c.last_spot->x}, {"y", c.last_spot->y}};
  return {{"id", c.camera}, {"frames", c.frames}, {"spots", c.spots}, {"last_spot", last}};
}

json CoverageJson(const SpotCoverage& c) {
  json cams = json::array();
  for (const CameraCoverage& cc : c.cameras) {
    std::vector<int> in_view(cc.in_view.begin(), cc.in_view.end());
    cams.push_back({{"id", cc.camera},
                    {"spots", cc.spots},
                    {"grid", cc.grid},
                    {"cells", cc.cells},
                    {"in_view", in_view},
                    {"fraction", cc.fraction},
                    {"empty_regions", cc.empty_regions}});
  }
  return {{"correspondences", c.correspondences},
          {"target", c.target},
          {"enough", c.enough},
          {"guidance", c.guidance},
          {"cameras", cams}};
}

Eigen::Vector3d Centre(const RigCamera& rc) { return rc.world_from_cam->translation; }

}  // namespace

CalibrationSession::CalibrationSession(CalibrationSite site, events::EventBus& bus,
                                       CalibrationSessionOptions options)
    : site_(std::move(site)), bus_(bus), options_(std::move(options)) {
  options_.coverage.target_correspondences = site_.target_correspondences;
  options_.coverage.Check();
  options_.extrinsics.Check();
  intrinsics_ = site_.cameras;
  for (RigCamera& rc : intrinsics_.cameras) rc.world_from_cam.reset();
  intrinsics_.world_from_reference.reset();
  Load();
}

CalibrationSession::~CalibrationSession() {
  cancel_ = true;
  std::unique_lock<std::mutex> lock(mutex_);
  JoinWorkerLocked(lock);
}

void CalibrationSession::JoinWorkerLocked(std::unique_lock<std::mutex>& lock) {
  if (!worker_.joinable()) return;
  std::thread worker = std::move(worker_);
  lock.unlock();
  worker.join();
  lock.lock();
}

void CalibrationSession::ForgetSolveLocked(const std::string& solve_status) {
  solve_status_ = solve_status;
  solve_fraction_ = 0;
  solved_rig_json_.reset();
  review_ = nullptr;
  saved_version_.reset();
  error_.clear();
}

void CalibrationSession::WaitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  JoinWorkerLocked(lock);
}

void CalibrationSession::Publish(const std::string& stage, double progress,
                                 const std::string& message) {
  bus_.Publish(events::CalibrationProgress{WallNow(), stage, progress, message});
}

Rig CalibrationSession::ChosenRig() const {
  Rig rig = intrinsics_;
  rig.cameras.clear();
  for (const CameraId& id : cameras_)
    rig.cameras.push_back(intrinsics_.cameras[intrinsics_.IndexOf(id)]);
  return rig;
}

const Camera& CalibrationSession::SiteCamera(const CameraId& id) const {
  const int i = site_.cameras.IndexOf(id);
  if (i < 0) throw InputError("unknown camera '" + id + "'");
  return site_.cameras.cameras[i].camera;
}

// ---- steps -------------------------------------------------------------------

json CalibrationSession::AddBoardImage(const CameraId& id, const std::string& name,
                                       const std::string& bytes, const ChessboardSpec& board) {
  const Camera& camera = SiteCamera(id);
  BoardImage image = ReadBoardImage(name, bytes, board, camera);  // slow: unlocked
  std::lock_guard<std::mutex> lock(mutex_);
  BoardSet& set = boards_[id];
  set.Add(std::move(image), board, camera);
  Persist();
  return BoardSetJson(set);
}

json CalibrationSession::CalibrateBoards(const CameraId& id) {
  SiteCamera(id);
  BoardSet set;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    set = boards_[id];
  }
  set.Calibrate(id);  // slow: unlocked
  std::lock_guard<std::mutex> lock(mutex_);
  boards_[id] = set;
  Persist();
  return BoardSetJson(set);
}

json CalibrationSession::ClearBoards(const CameraId& id) {
  SiteCamera(id);
  std::lock_guard<std::mutex> lock(mutex_);
  boards_.erase(id);
  Persist();
  return BoardSetJson(BoardSet{});
}

std::optional<json> CalibrationSession::DemoBoards(const CameraId& id) {
  SiteCamera(id);
  if (!site_.demo_boards) return std::nullopt;
  return site_.demo_boards(id);
}

void CalibrationSession::SetCameras(const std::vector<CameraId>& ids,
                                    const std::optional<Rig>& intrinsics,
                                    const std::map<CameraId, std::string>& intrinsics_from) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (busy_) throw SessionConflict("the lamp flight or the solve is running: wait or stop it");
  std::set<CameraId> seen;
  for (const CameraId& id : ids) {
    if (intrinsics_.IndexOf(id) < 0) throw InputError("cameras: unknown camera '" + id + "'");
    if (!seen.insert(id).second) throw InputError("cameras: '" + id + "' is listed twice");
  }
  if (ids.size() < 2) throw InputError("cameras: choose at least two cameras");
  Rig updated = intrinsics_;
  std::map<CameraId, std::string> from = intrinsics_from_;
  for (const auto& [id, source] : intrinsics_from) {
    const int i = updated.IndexOf(id);
    const std::string where = "intrinsics_from." + id + ": ";
    if (i < 0) throw InputError(where + "unknown camera");
    if (source == "stored") {
      updated.cameras[i].camera = SiteCamera(id);
      from.erase(id);
    } else if (source == "chessboard") {
      const auto it = boards_.find(id);
      if (it == boards_.end() || !it->second.result)
        throw InputError(where + "no chessboard calibration yet: upload images and calibrate");
      updated.cameras[i].camera = it->second.result->camera;
      from[id] = source;
    } else {
      throw InputError(where + "expected \"stored\" or \"chessboard\"");
    }
  }
  if (intrinsics) {
    for (const RigCamera& rc : intrinsics->cameras) {
      const int i = updated.IndexOf(rc.id);
      if (i < 0) throw InputError("intrinsics: unknown camera '" + rc.id + "'");
      updated.cameras[i].camera = rc.camera;
      from[rc.id] = "uploaded";
    }
  }
  intrinsics_ = updated;
  intrinsics_from_ = from;
  cameras_ = ids;
  // Later steps no longer fit: baselines of dropped cameras, spots, solve.
  std::vector<MeasuredBaseline> kept;
  for (const auto& b : baselines_) {
    if (seen.count(b.a) && seen.count(b.b)) kept.push_back(b);
  }
  baselines_ = kept;
  spots_.clear();
  flight_cameras_.clear();
  flight_status_ = "idle";
  flight_fraction_ = 0;
  ForgetSolveLocked("idle");
  Persist();
}

void CalibrationSession::SetBaselines(const std::vector<MeasuredBaseline>& baselines) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (busy_) throw SessionConflict("the lamp flight or the solve is running: wait or stop it");
  if (cameras_.empty()) throw SessionConflict("choose the cameras first (step 1)");
  if (baselines.empty())
    throw InputError("baselines: enter at least one measured distance between camera centres");
  const std::set<CameraId> chosen(cameras_.begin(), cameras_.end());
  for (std::size_t i = 0; i < baselines.size(); ++i) {
    const auto& b = baselines[i];
    const std::string where = "baselines[" + std::to_string(i) + "]: ";
    for (const CameraId& id : {b.a, b.b}) {
      if (!chosen.count(id))
        throw InputError(where + "camera '" + id + "' is not one of the chosen cameras");
    }
    if (b.a == b.b) throw InputError(where + "a baseline joins two different cameras");
    if (!std::isfinite(b.distance_m) || !(b.distance_m > 0))
      throw InputError(where + "distance_m must be a positive number of metres");
  }
  baselines_ = baselines;
  ForgetSolveLocked("idle");
  Persist();
}

void CalibrationSession::StartFlight() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (busy_) throw SessionConflict("the lamp flight or the solve is already running");
  if (cameras_.empty()) throw SessionConflict("choose the cameras first (step 1)");
  if (!site_.open_flight) throw SessionConflict("this site has no lamp flight source");
  JoinWorkerLocked(lock);
  spots_.clear();
  flight_cameras_.clear();
  for (const CameraId& id : cameras_) flight_cameras_.push_back({id, 0, 0, std::nullopt, false});
  flight_status_ = "running";
  flight_fraction_ = 0;
  flight_images_.clear();
  ForgetSolveLocked("idle");
  cancel_ = false;
  busy_ = true;
  Persist();
  worker_ = std::thread([this] { RunFlight(); });
}

void CalibrationSession::RunFlight() {
  std::vector<CameraId> ids;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ids = cameras_;
  }
  Publish("spots", 0, "lamp flight started");
  std::string status;
  try {
    std::vector<LampSpotSource> sources = site_.open_flight(ids);
    TapFlightFrames(&sources);
    SpotExtractionOptions opt;
    opt.cancel = &cancel_;
    opt.progress_every = 2;
    opt.progress = [&](const SpotExtractionProgress& p) {
      std::string message;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        spots_.insert(spots_.end(), p.new_spots.begin(), p.new_spots.end());
        flight_cameras_ = p.cameras;
        flight_fraction_ = p.fraction;
      }
      for (const auto& c : p.cameras)
        message +=
            (message.empty() ? "" : ", ") + c.camera + " " + std::to_string(c.spots) + " spots";
      Publish("spots", p.fraction, message);
    };
    const SpotExtractionResult r = ExtractLampSpots(sources, opt);
    std::lock_guard<std::mutex> lock(mutex_);
    spots_ = r.spots;
    flight_cameras_ = r.cameras;
    status = r.cancelled ? "cancelled" : "done";
    if (!r.cancelled) flight_fraction_ = 1;
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    status = "failed";
    error_ = std::string("lamp flight: ") + e.what();
  }
  double fraction = 0;
  {
    // Status and idleness change together: a client that sees "done" may solve.
    std::lock_guard<std::mutex> lock(mutex_);
    flight_status_ = status;
    busy_ = false;
    fraction = flight_fraction_;
    Persist();
  }
  Publish("spots", fraction, "lamp flight " + status);
}

// Each source handed on through a tap that keeps its newest frame, for the
// page's live view of the flight (any source: live cameras, recordings, the
// demo's renders).
void CalibrationSession::TapFlightFrames(std::vector<LampSpotSource>* sources) {
  auto limiter = std::make_shared<display::RateLimiter>(static_cast<int>(sources->size()), 2.0);
  for (std::size_t slot = 0; slot < sources->size(); ++slot) {
    LampSpotSource& s = (*sources)[slot];
    std::shared_ptr<FrameSource> inner(std::move(s.source));
    const CameraId id = s.camera;
    auto grab = [this, inner, limiter, slot, id](std::chrono::milliseconds timeout) {
      GrabResult g = inner->Grab(timeout);
      if (g.status == GrabStatus::kFrame && limiter->Due(static_cast<int>(slot))) {
        display::CameraImageOptions o;
        o.max_side = 256;
        events::CameraImage image = display::EncodeCameraImage(
            id, g.frame.image, NsToSeconds(g.frame.time), g.frame.frame_id, o);
        std::lock_guard<std::mutex> lock(mutex_);
        flight_images_[id] = std::move(image);
      }
      return g;
    };
    CallbackSourceOptions o;
    o.name = inner->Describe();
    s.source = std::make_unique<CallbackSource>(
        grab, o, [inner] { inner->Open(); }, [inner] { inner->Close(); });
  }
}

json CalibrationSession::FlightImages() {
  std::lock_guard<std::mutex> lock(mutex_);
  json cams = json::array();
  for (const CameraId& id : cameras_) {
    const auto it = flight_images_.find(id);
    if (it == flight_images_.end() || !it->second.jpeg) continue;
    const events::CameraImage& im = it->second;
    cams.push_back({{"id", id},
                    {"frame", im.frame},
                    {"t", im.t},
                    {"width", im.width},
                    {"height", im.height},
                    {"source_width", im.source_width},
                    {"source_height", im.source_height},
                    {"data", EncodeBase64(*im.jpeg)}});
  }
  return {{"cameras", cams}};
}

void CalibrationSession::StopFlight() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (flight_status_ != "running") throw SessionConflict("no lamp flight is running");
  cancel_ = true;
}

void CalibrationSession::StartSolve() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (busy_) throw SessionConflict("the lamp flight or the solve is already running");
  if (cameras_.empty()) throw SessionConflict("choose the cameras first (step 1)");
  if (baselines_.empty())
    throw InputError(
        "no measured baseline: enter at least one distance between camera centres (step 2)");
  if (spots_.empty()) throw InputError("no spots yet: fly the lamp first (step 3)");
  const Rig rig = ChosenRig();
  const SpotCoverage cov = AssessSpotCoverage(rig, spots_, options_.coverage);
  for (const CameraCoverage& c : cov.cameras) {
    if (c.spots == 0)
      throw InputError(c.camera + " has no spots: fly the lamp through its view (step 3)");
  }
  if (cov.correspondences < options_.min_correspondences) {
    throw InputError("too few spots: " + std::to_string(cov.correspondences) +
                     " frames seen by two or more cameras, at least " +
                     std::to_string(options_.min_correspondences) + " are needed (step 3)");
  }
  JoinWorkerLocked(lock);
  ForgetSolveLocked("running");
  solve_stage_ = "bearings";
  busy_ = true;
  worker_ = std::thread(&CalibrationSession::RunSolve, this, spots_, baselines_, rig);
}

void CalibrationSession::RunSolve(std::vector<Observation2d> spots,
                                  std::vector<MeasuredBaseline> baselines, Rig rig) {
  ExtrinsicOptions opt = options_.extrinsics;
  opt.progress = [this](const std::string& stage, double fraction) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      solve_stage_ = stage;
      solve_fraction_ = fraction;
    }
    Publish(stage, fraction, "self-calibration: " + stage);
  };
  std::string failure;
  json review;
  std::string rig_json;
  try {
    const ExtrinsicResult r = CalibrateExtrinsics(rig, spots, baselines, opt);
    review = MakeReview(r, spots);
    rig_json = RigToJson(r.rig);
  } catch (const std::exception& e) {
    failure = std::string("solve: ") + e.what();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure.empty()) {
      review_ = std::move(review);
      solved_rig_json_ = rig_json;
      solve_status_ = "done";
    } else {
      solve_status_ = "failed";
      error_ = failure;
    }
    busy_ = false;
    Persist();
  }
  if (!failure.empty()) Publish("failed", solve_fraction_, failure);
}

// The histogram's range: fixed, or (histogram_max_px 0) 4 x the worst
// camera's RMS rounded up to 1, 2 or 5 x 10^k px, so the bins resolve the
// residuals whether the RMS is 0.03 px or 3 px.
double CalibrationSession::HistogramMaxPx(const ExtrinsicResult& r) const {
  if (options_.histogram_max_px > 0) return options_.histogram_max_px;
  double rms = 0;
  for (const CameraCalibrationReport& c : r.cameras) {
    if (std::isfinite(c.reproj_rms_px)) rms = std::max(rms, c.reproj_rms_px);
  }
  const double want = std::max(4 * rms, 1e-3);
  const double decade = std::pow(10.0, std::floor(std::log10(want)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= want * (1 - 1e-12)) return m * decade;
  }
  return 10 * decade;
}

json CalibrationSession::MakeReview(const ExtrinsicResult& r,
                                    const std::vector<Observation2d>& spots) {
  const int bins = options_.histogram_bins;
  const double bin_px = HistogramMaxPx(r) / bins;
  std::map<FrameIndex, const LampPoint*> points;
  for (const LampPoint& p : r.points) points[p.frame] = &p;
  json review = ExtrinsicReportJson(r);
  for (std::size_t c = 0; c < r.rig.cameras.size(); ++c) {
    const RigCamera& rc = r.rig.cameras[c];
    json& cam = review["cameras"][c];
    cam["width"] = rc.camera.width();
    cam["height"] = rc.camera.height();
    std::vector<int> hist(bins, 0);
    json residuals = json::array();
    if (rc.world_from_cam) {
      const Eigen::Vector3d centre = Centre(rc);
      const Eigen::Matrix3d& R = rc.world_from_cam->rotation;
      cam["position"] = {centre.x(), centre.y(), centre.z()};
      cam["rotation"] = {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1),
                         R(1, 2), R(2, 0), R(2, 1), R(2, 2)};
      const Rigid3d cam_from_world = rc.world_from_cam->Inverse();
      std::vector<std::array<double, 4>> all;
      for (const Observation2d& s : spots) {
        if (s.camera != rc.id) continue;
        const auto it = points.find(s.frame);
        if (it == points.end()) continue;
        const auto uv = rc.camera.ImgFromCam(
            cam_from_world * Eigen::Vector3d(it->second->x, it->second->y, it->second->z));
        if (!uv) continue;
        const Eigen::Vector2d d = *uv - Eigen::Vector2d(s.x, s.y);
        ++hist[std::min(bins - 1, static_cast<int>(d.norm() / bin_px))];
        all.push_back({s.x, s.y, d.x(), d.y()});
      }
      const std::size_t step = std::max<std::size_t>(
          1, (all.size() + options_.max_review_residuals - 1) / options_.max_review_residuals);
      for (std::size_t i = 0; i < all.size(); i += step)
        residuals.push_back({all[i][0], all[i][1], all[i][2], all[i][3]});
    } else {
      cam["position"] = nullptr;
      cam["rotation"] = nullptr;
    }
    cam["histogram"] = hist;
    cam["residuals"] = residuals;  // [x, y, dx, dy]: spot pixel, projection - spot
  }
  json cloud = json::array();
  const std::size_t step = std::max<std::size_t>(
      1, (r.points.size() + options_.max_review_points - 1) / options_.max_review_points);
  for (std::size_t i = 0; i < r.points.size(); i += step)
    cloud.push_back({r.points[i].x, r.points[i].y, r.points[i].z});
  review["histogram_bin_px"] = bin_px;
  review["points"] = cloud;
  return review;
}

json CalibrationSession::Review() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!solved_rig_json_) throw SessionConflict("nothing solved yet (step 4)");
  json review = review_;
  review["rig"] = json::parse(*solved_rig_json_);  // the console's coverage of the solved layout
  return review;
}

std::string CalibrationSession::RigToSave() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!solved_rig_json_) throw SessionConflict("nothing solved yet (step 4)");
  for (const auto& c : review_.at("cameras")) {
    if (!c.at("calibrated").get<bool>()) {
      throw SessionConflict(c.at("id").get<std::string>() + " was not calibrated (" +
                            c.at("status").get<std::string>() +
                            "): redo the flight or leave the camera out");
    }
  }
  if (!review_.at("metric_scale").get<bool>())
    throw SessionConflict("no baseline joins two calibrated cameras: the scale is unknown");
  return *solved_rig_json_;
}

void CalibrationSession::Saved(std::int64_t version) {
  std::lock_guard<std::mutex> lock(mutex_);
  saved_version_ = version;
  Persist();
}

void CalibrationSession::Reset() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (busy_) throw SessionConflict("the lamp flight or the solve is running: wait or stop it");
  JoinWorkerLocked(lock);
  cameras_.clear();
  baselines_.clear();
  spots_.clear();
  flight_cameras_.clear();
  flight_status_ = "idle";
  flight_fraction_ = 0;
  ForgetSolveLocked("idle");
  intrinsics_ = site_.cameras;
  for (RigCamera& rc : intrinsics_.cameras) rc.world_from_cam.reset();
  intrinsics_from_.clear();
  boards_.clear();
  Persist();
}

// ---- views -------------------------------------------------------------------

json CalibrationSession::FlightLocked() {
  json cams = json::array();
  for (const auto& c : flight_cameras_) cams.push_back(CameraProgressJson(c));
  json coverage = nullptr;
  if (!cameras_.empty())
    coverage = CoverageJson(AssessSpotCoverage(ChosenRig(), spots_, options_.coverage));
  return {{"status", flight_status_},
          {"progress", flight_fraction_},
          {"spots", spots_.size()},
          {"cameras", cams},
          {"coverage", coverage}};
}

json CalibrationSession::Flight() {
  std::lock_guard<std::mutex> lock(mutex_);
  return FlightLocked();
}

json CalibrationSession::State() {
  // Outside the lock: a rescan can wait for the network.
  json discovered = site_.discover_cameras ? site_.discover_cameras() : json::array();
  std::lock_guard<std::mutex> lock(mutex_);
  std::string step = "saved";
  if (cameras_.empty())
    step = "cameras";
  else if (baselines_.empty())
    step = "baselines";
  else if (flight_status_ == "running" || spots_.empty())
    step = "flight";
  else if (solve_status_ != "done")
    step = "solve";
  else if (!saved_version_)
    step = "review";
  json site_cams = json::array();
  for (const RigCamera& rc : intrinsics_.cameras) {
    const auto from = intrinsics_from_.find(rc.id);
    const auto board = boards_.find(rc.id);
    site_cams.push_back(
        {{"id", rc.id},
         {"intrinsics_from", from == intrinsics_from_.end() ? "stored" : from->second},
         {"chessboard", board == boards_.end() ? json(nullptr) : BoardSetJson(board->second)},
         {"model", CameraModelName(rc.camera.model())},
         {"width", rc.camera.width()},
         {"height", rc.camera.height()},
         {"fov_deg", rc.camera.fov_deg() ? json(*rc.camera.fov_deg()) : json(nullptr)},
         {"params", rc.camera.params()}});
  }
  json bl = json::array();
  for (const auto& b : baselines_) bl.push_back(BaselineJson(b));
  return {{"step", step},
          {"site", site_.description},
          {"site_cameras", site_cams},
          {"cameras", cameras_},
          {"baselines", bl},
          {"flight", FlightLocked()},
          {"solve",
           {{"status", solve_status_}, {"stage", solve_stage_}, {"progress", solve_fraction_}}},
          {"saved_version", saved_version_ ? json(*saved_version_) : json(nullptr)},
          {"demo_chessboards", static_cast<bool>(site_.demo_boards)},
          {"discovered_cameras", std::move(discovered)},
          {"error", error_.empty() ? json(nullptr) : json(error_)}};
}

// ---- persistence -------------------------------------------------------------

void CalibrationSession::Persist() {
  if (options_.state_path.empty()) return;
  json spots = json::array();
  for (const auto& s : spots_) spots.push_back(SpotJson(s));
  json bl = json::array();
  for (const auto& b : baselines_) bl.push_back(BaselineJson(b));
  json flight_cams = json::array();
  for (const auto& c : flight_cameras_) flight_cams.push_back({c.camera, c.frames, c.spots});
  // A flight or solve cut short by a restart is not resumed: it restarts.
  const auto settled = [](const std::string& s) {
    return s == "running" ? std::string("cancelled") : s;
  };
  json boards = json::object();
  for (const auto& [id, set] : boards_) boards[id] = BoardSetToState(set);
  const json state = {{"version", 1},
                      {"cameras", cameras_},
                      {"intrinsics", json::parse(RigToJson(intrinsics_))},
                      {"intrinsics_from", intrinsics_from_},
                      {"boards", boards},
                      {"baselines", bl},
                      {"spots", spots},
                      {"flight_cameras", flight_cams},
                      {"flight_status", settled(flight_status_)},
                      {"flight_progress", flight_fraction_},
                      {"solve_status", solve_status_ == "running" ? "idle" : solve_status_},
                      {"solved_rig", solved_rig_json_ ? json(*solved_rig_json_) : json(nullptr)},
                      {"review", review_},
                      {"saved_version", saved_version_ ? json(*saved_version_) : json(nullptr)}};
  WriteFileAtomically(options_.state_path, [&](std::ostream& os) { os << DumpJson(state); });
}

void CalibrationSession::Load() {
  if (options_.state_path.empty() || !std::filesystem::exists(options_.state_path)) return;
  std::ifstream in(options_.state_path);
  std::stringstream text;
  text << in.rdbuf();
  try {
    const json state = json::parse(text.str());
    const Rig intrinsics = ParseRig(DumpJson(state.at("intrinsics")), options_.state_path);
    for (const auto& id : state.at("cameras")) {
      if (intrinsics.IndexOf(id.get<std::string>()) < 0)
        throw InputError("camera " + id.get<std::string>() + " is not in the intrinsics");
    }
    intrinsics_ = intrinsics;
    cameras_ = state.at("cameras").get<std::vector<CameraId>>();
    // Absent from states written before the chessboard step.
    intrinsics_from_.clear();
    if (state.contains("intrinsics_from"))
      intrinsics_from_ = state.at("intrinsics_from").get<std::map<CameraId, std::string>>();
    boards_.clear();
    if (state.contains("boards")) {
      const json& boards = state.at("boards");
      for (auto it = boards.begin(); it != boards.end(); ++it)
        boards_[it.key()] = BoardSetFromState(it.value());
    }
    baselines_.clear();
    for (const auto& b : state.at("baselines"))
      baselines_.push_back({b.at("a").get<std::string>(), b.at("b").get<std::string>(),
                            b.at("distance_m").get<double>()});
    spots_.clear();
    for (const auto& s : state.at("spots")) spots_.push_back(SpotFromJson(s));
    flight_cameras_.clear();
    for (const auto& c : state.at("flight_cameras"))
      flight_cameras_.push_back({c.at(0).get<std::string>(), c.at(1).get<std::int64_t>(),
                                 c.at(2).get<int>(), std::nullopt, true});
    flight_status_ = state.at("flight_status").get<std::string>();
    flight_fraction_ = state.at("flight_progress").get<double>();
    solve_status_ = state.at("solve_status").get<std::string>();
    if (!state.at("solved_rig").is_null())
      solved_rig_json_ = state.at("solved_rig").get<std::string>();
    review_ = state.at("review");
    if (!state.at("saved_version").is_null())
      saved_version_ = state.at("saved_version").get<std::int64_t>();
  } catch (const std::exception& e) {
    throw InputError(options_.state_path + ": not a calibration wizard state: " + e.what());
  }
}

}  // namespace skywatch::server
