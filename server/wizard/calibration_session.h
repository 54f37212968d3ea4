#pragma once
// The browser calibration wizard's state on the server (issue 10,
// docs/calibration.md "Wizard"): the chosen cameras and their intrinsics, the
// measured baselines, the lamp flight's spots and coverage, the solved rig
// and its review data. One session per server; the flight and the solve run
// on the session's worker thread and report through the EventBus as
// CalibrationProgress events (the `calibration` WebSocket message). Every
// change is written to `state_path` (atomically), so an operator who leaves
// the page, or a server that restarts, resumes where the wizard was.
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/calibration/extrinsic_calibration.h"
#include "engine/calibration/lamp_spots.h"
#include "engine/calibration/spot_coverage.h"
#include "engine/camera/rig.h"
#include "engine/events/events.h"
#include "server/wizard/calibration_boards.h"

namespace skywatch::server {

// What a site offers the wizard: its cameras with stored intrinsics, and the
// lamp flight's frame sources (live cameras, recordings, or on the demo site
// the simulator's calibration flight).
struct CalibrationSite {
  std::string description;
  Rig cameras;  // poses ignored
  // The frame sources of the chosen cameras, in that order.
  std::function<std::vector<LampSpotSource>(const std::vector<CameraId>& cameras)> open_flight;
  int target_correspondences = 400;  // "enough spots" from here on
  // A chessboard image set for a camera (DemoBoardImages' JSON), offered
  // where the cameras cannot photograph a board (the demo's simulator);
  // empty: none.
  std::function<nlohmann::json(const CameraId& camera)> demo_boards;
  // The cameras found on the machine (Aravis sites), for step 1:
  // [{id, vendor, model, serial, address, protocol, camera}] (camera: the
  // site camera configured with that device, or null); empty: not offered.
  std::function<nlohmann::json()> discover_cameras;
};

// A request that does not fit the session's current state (HTTP 409).
class SessionConflict : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CalibrationSessionOptions {
  std::string state_path;  // empty: not persisted
  ExtrinsicOptions extrinsics;
  SpotCoverageOptions coverage;  // target_correspondences taken from the site
  int min_correspondences = 30;  // fewer: solve refused ("too few spots")
  int histogram_bins = 20;
  // Residuals above land in the last bin; 0: 4 x the worst camera's RMS,
  // rounded up to 1, 2 or 5 x 10^k px.
  double histogram_max_px = 0;
  int max_review_points = 2000;    // of the spot cloud
  int max_review_residuals = 300;  // per camera
};

class CalibrationSession {
 public:
  CalibrationSession(CalibrationSite site, events::EventBus& bus,
                     CalibrationSessionOptions options = {});
  ~CalibrationSession();  // cancels a running flight, joins the worker
  CalibrationSession(const CalibrationSession&) = delete;
  CalibrationSession& operator=(const CalibrationSession&) = delete;

  // The whole state for the page (GET /calibration).
  nlohmann::json State();
  // Step 1. `intrinsics_from`: per camera "stored" (the site's) or
  // "chessboard" (its fitted board set); cameras not named keep theirs.
  // `intrinsics`: uploaded intrinsics replacing those of the cameras it
  // names. InputError: unknown camera, fewer than two, "chessboard" for a
  // camera without a fitted board set.
  void SetCameras(const std::vector<CameraId>& ids, const std::optional<Rig>& intrinsics,
                  const std::map<CameraId, std::string>& intrinsics_from = {});
  // Step 1, chessboard intrinsics of one camera (BoardSetJson answers).
  // InputError: unknown camera, not an image, wrong size, too few views.
  nlohmann::json AddBoardImage(const CameraId& id, const std::string& name,
                               const std::string& bytes, const ChessboardSpec& board);
  nlohmann::json CalibrateBoards(const CameraId& id);
  nlohmann::json ClearBoards(const CameraId& id);
  // The site's demo set (nullopt: the site has none).
  std::optional<nlohmann::json> DemoBoards(const CameraId& id);
  // Step 2. InputError: none, unknown camera, a == b, distance <= 0.
  void SetBaselines(const std::vector<MeasuredBaseline>& baselines);
  // Step 3. SessionConflict while busy or before step 1.
  void StartFlight();
  void StopFlight();
  nlohmann::json Flight();
  // The newest flight frame of each chosen camera (2 per second at most,
  // 256 px JPEG): {"cameras": [{id, frame, t, width, height, source_width,
  // source_height, data (base64)}]}, empty before a flight.
  nlohmann::json FlightImages();
  // Step 4. InputError: no baseline, a camera with no spots, too few
  // correspondences. SessionConflict while busy.
  void StartSolve();
  // Step 5 (SessionConflict before a solve).
  nlohmann::json Review();
  // Step 6: the solved rig's rig.json text (SessionConflict before a solve
  // or with a camera left uncalibrated); then Saved() with its version.
  std::string RigToSave();
  void Saved(std::int64_t version);
  void Reset();
  // Blocks until the worker is idle (tests).
  void WaitIdle();

 private:
  void Publish(const std::string& stage, double progress, const std::string& message);
  void RunFlight();
  void TapFlightFrames(std::vector<LampSpotSource>* sources);
  void RunSolve(std::vector<Observation2d> spots, std::vector<MeasuredBaseline> baselines, Rig rig);
  void JoinWorkerLocked(std::unique_lock<std::mutex>& lock);
  void Persist();  // with mutex_ held
  void Load();
  Rig ChosenRig() const;
  const Camera& SiteCamera(const CameraId& id) const;  // InputError if unknown
  nlohmann::json FlightLocked();
  // A new flight, solve or input: the solved rig, review, saved version and
  // last failure no longer hold (with mutex_ held).
  void ForgetSolveLocked(const std::string& solve_status);
  double HistogramMaxPx(const ExtrinsicResult& result) const;
  nlohmann::json MakeReview(const ExtrinsicResult& result, const std::vector<Observation2d>& spots);

  CalibrationSite site_;
  events::EventBus& bus_;
  CalibrationSessionOptions options_;

  std::mutex mutex_;
  std::vector<CameraId> cameras_;
  Rig intrinsics_;                                   // site cameras, uploaded intrinsics applied
  std::map<CameraId, std::string> intrinsics_from_;  // "chessboard", "uploaded"; else stored
  std::map<CameraId, BoardSet> boards_;
  std::vector<MeasuredBaseline> baselines_;
  std::vector<Observation2d> spots_;
  std::vector<CameraSpotProgress> flight_cameras_;
  std::string flight_status_ = "idle";  // idle, running, done, cancelled, failed
  std::string solve_status_ = "idle";   // idle, running, done, failed
  double flight_fraction_ = 0;
  double solve_fraction_ = 0;
  std::string solve_stage_;
  std::string error_;  // last worker failure
  std::optional<std::string> solved_rig_json_;
  nlohmann::json review_;
  std::optional<std::int64_t> saved_version_;
  std::map<CameraId, events::CameraImage> flight_images_;  // live only, not persisted

  std::atomic<bool> cancel_{false};
  std::thread worker_;
  bool busy_ = false;
};

}  // namespace skywatch::server
