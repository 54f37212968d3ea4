// skywatch recover --sim: closed-loop guided landings against the built-in
// UAV simulator, observed through the real localisation and tracking path.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/guidance/mavlink.h"
#include "engine/guidance/mavlink_udp.h"
#include "engine/guidance/recovery_sim.h"
#include "engine/io/json_text.h"
#include "server/cli/commands.h"

namespace skywatch::cli {
namespace {

struct RecoverOptions {
  bool sim = false;
  int trials = 1;
  unsigned long long seed = 1;
  std::string mavlink, out;
};

// Streams every guidance command as MAVLink 2: a HEARTBEAT at 1 Hz,
// velocity set-points (body frame) every step, MAV_CMD_NAV_LAND once per
// landing, LANDING_TARGET with the pad's body-frame offset while guiding.
class MavlinkStreamer {
 public:
  explicit MavlinkStreamer(const std::string& address) : link_(address) {}
  void OnCommand(TimeNs now, const guidance::GuidanceCommand& cmd) {
    using namespace mavlink;
    if (now - last_heartbeat_ >= SecondsToNs(1.0) || last_heartbeat_ < 0) {
      link_.Send(Encode(Heartbeat{}, kHeartbeat, seq_++));
      last_heartbeat_ = now;
    }
    if (cmd.send_setpoint) {
      SetPositionTargetLocalNed sp;
      sp.time_boot_ms = static_cast<std::uint32_t>(now / 1000000);
      sp.vx = static_cast<float>(cmd.velocity_body.x());
      sp.vy = static_cast<float>(cmd.velocity_body.y());
      sp.vz = static_cast<float>(cmd.velocity_body.z());
      sp.yaw_rate = static_cast<float>(cmd.yaw_rate_rps);
      sp.type_mask = kVelocityAndYawRateMask;
      link_.Send(Encode(sp, kSetPositionTargetLocalNed, seq_++));
    }
    if (cmd.land && !land_sent_) {
      CommandLong land;
      land.command = kMavCmdNavLand;
      link_.Send(Encode(land, kCommandLong, seq_++));
      land_sent_ = true;
    }
    if (!cmd.land) land_sent_ = false;
    if (cmd.pad_valid) {
      // Precision-landing path: PX4 reads x/y/z (position_valid), ArduPilot
      // the angles; both in MAV_FRAME_BODY_FRD.
      LandingTarget lt;
      lt.time_usec = static_cast<std::uint64_t>(now / 1000);
      const Eigen::Vector3d& p = cmd.pad_body;
      lt.x = static_cast<float>(p.x());
      lt.y = static_cast<float>(p.y());
      lt.z = static_cast<float>(p.z());
      lt.angle_x = static_cast<float>(std::atan2(p.x(), p.z()));
      lt.angle_y = static_cast<float>(std::atan2(p.y(), p.z()));
      lt.distance = static_cast<float>(p.norm());
      link_.Send(Encode(lt, kLandingTarget, seq_++));
    }
  }
  std::uint64_t sent() const { return link_.sent(); }

 private:
  mavlink::UdpLink link_;
  std::uint8_t seq_ = 0;
  TimeNs last_heartbeat_ = -1;
  bool land_sent_ = false;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

int RunRecover(const RecoverOptions& o) {
  if (!o.sim)
    throw InputError("recover: only --sim is available (no live vehicle link in this build)");
  if (o.trials < 1 || o.trials > 100000) throw InputError("--trials must be in [1, 100000]");
  std::optional<MavlinkStreamer> streamer;
  if (!o.mavlink.empty()) streamer.emplace(o.mavlink);
  const Rig rig = guidance::DefaultRecoveryRig();
  const guidance::RecoveryTrialOptions topt;
  nlohmann::json trials = nlohmann::json::array();
  std::vector<double> errors, landed_errors;
  int landed = 0, on_pad = 0, blind_descents = 0;
  double max_speed = 0.0;
  for (int i = 0; i < o.trials; ++i) {
    guidance::CommandSink sink;
    if (streamer)
      sink = [&](TimeNs now, const guidance::GuidanceCommand& c) { streamer->OnCommand(now, c); };
    const auto r =
        guidance::RunRecoveryTrial(rig, topt, o.seed * 1000003ULL + static_cast<unsigned>(i), sink);
    landed += r.landed;
    on_pad += r.on_pad;
    blind_descents += r.descended_without_track;
    max_speed = std::max(max_speed, r.max_speed_mps);
    errors.push_back(r.landing_error_m);
    if (r.landed) landed_errors.push_back(r.landing_error_m);
    trials.push_back({{"trial", i},
                      {"landed", r.landed},
                      {"on_pad", r.on_pad},
                      {"landing_error_m", r.landing_error_m},
                      {"max_speed_mps", r.max_speed_mps},
                      {"final_phase", guidance::PhaseName(r.final_phase)},
                      {"reason", r.final_reason},
                      {"duration_s", r.duration_s},
                      {"start", {r.start.x(), r.start.y(), r.start.z()}},
                      {"wind_mps", r.wind_mps},
                      {"compass_error_deg", r.compass_error_deg}});
    if ((i + 1) % 10 == 0 || i + 1 == o.trials) {
      std::cerr << "recover: " << (i + 1) << "/" << o.trials << " trials, " << on_pad
                << " on the pad\n";
    }
  }
  nlohmann::json report = {
      {"trials", o.trials},
      {"landed", on_pad},  // landed on the pad (touchdown off the pad does not count)
      {"touchdowns", landed},
      {"landing_error_m", errors},
      {"median_landing_error_m", Percentile(landed_errors, 0.5)},
      {"p95_landing_error_m", Percentile(landed_errors, 0.95)},
      {"max_speed_mps", max_speed},
      {"speed_limit_mps", topt.guidance.max_speed_mps},
      {"descents_without_track", blind_descents},
      {"pad_diameter_m", topt.pad_diameter_m},
      {"details", trials}};
  if (streamer) report["mavlink_frames_sent"] = streamer->sent();
  const std::string text = DumpJson(report, 2) + "\n";
  WriteFileAtomically(o.out, [&](std::ostream& os) { os << text; });
  std::cout << "landed on the pad " << on_pad << "/" << o.trials << ", median error "
            << Percentile(landed_errors, 0.5) << " m, p95 " << Percentile(landed_errors, 0.95)
            << " m, max speed " << max_speed << " m/s (limit " << topt.guidance.max_speed_mps
            << ")\n";
  return kExitOk;
}

}  // namespace

void AddRecoverCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "recover", "Autonomous recovery (guided landing) in closed loop with the UAV simulator");
  auto o = std::make_shared<RecoverOptions>();
  cmd->add_flag("--sim", o->sim, "Run against the built-in UAV simulator");
  cmd->add_option("--trials", o->trials, "Number of landings")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("--mavlink", o->mavlink, "udp:HOST:PORT, also send every command as MAVLink 2");
  cmd->add_option("--out", o->out, "report.json to write")->required();
  cmd->callback([run, o] { *run = [o] { return RunRecover(*o); }; });
}

}  // namespace skywatch::cli
