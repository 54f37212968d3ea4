// skywatch plan: what a camera layout covers and how accurately, per
// altitude, and where one more camera would help most (docs/planning.md).
#include <cmath>
#include <filesystem>
#include <iostream>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "engine/planning/plan_maps.h"
#include "server/cli/commands.h"
#include "server/http/plan_json.h"

namespace skywatch::cli {
namespace {

struct PlanCliOptions {
  std::string rig, out, altitudes = "5,20,50,100", area;
  double pixel_sigma_px = 0.5, extent_m = 200, drone_size_m = 0.35, min_pixels = 3;
  int grid = 100;
  bool no_suggestion = false, no_maps = false;
};

// "plan.json" -> "plan.alt20m.png" beside it.
std::string MapPath(const std::string& out, double altitude) {
  std::filesystem::path p(out);
  char name[64];
  std::snprintf(name, sizeof name, ".alt%gm.png", altitude);
  return (p.parent_path() / (p.stem().string() + name)).string();
}

server::PlanRequest MakeRequest(const PlanCliOptions& o) {
  server::PlanRequest r;
  r.plan.pixel_sigma_px = o.pixel_sigma_px;
  r.plan.altitudes_m = ParseNumberList(o.altitudes, "--altitudes");
  r.plan.extent_m = o.extent_m;
  r.plan.grid = o.grid;
  r.plan.target = {o.drone_size_m, o.min_pixels};
  if (o.grid < 1) throw InputError("--grid must be >= 1 (got " + std::to_string(o.grid) + ")");
  if (!(o.extent_m > 0)) throw InputError("--extent must be > 0 m");
  if (!(o.pixel_sigma_px > 0)) throw InputError("--pixel-sigma must be > 0 px");
  try {
    r.plan.Check();
  } catch (const InputError& e) {
    throw InputError(std::string("plan options: ") + e.what());
  }
  r.suggest = !o.no_suggestion;
  if (!o.area.empty()) {
    const auto v = ParseNumberList(o.area, "--area");
    if (v.size() != 4 || !(v[2] > v[0] && v[3] > v[1]))
      throw InputError("--area: expected xmin,ymin,xmax,ymax with xmax > xmin, ymax > ymin");
    r.suggestion.area = planning::GroundArea{v[0], v[1], v[2], v[3]};
  }
  return r;
}

int RunPlan(const PlanCliOptions& o) {
  const server::PlanRequest request = MakeRequest(o);
  const Rig rig = ReadRig(o.rig);
  if (rig.cameras.empty()) throw InputError(o.rig + ": the rig has no camera");
  server::RigPlan plan;
  try {
    plan = server::PlanRig(rig, request);
  } catch (const InputError& e) {
    throw InputError(o.rig + ": " + e.what());
  }
  nlohmann::json doc = server::PlanToJson(rig, plan);
  planning::MapMarks marks;
  for (const auto& c : plan.cameras) marks.cameras.push_back(c.world_from_cam.translation);
  if (plan.suggestion) marks.suggested = plan.suggestion->position;
  for (std::size_t s = 0; s < plan.plan.slices.size(); ++s) {
    const auto& slice = plan.plan.slices[s];
    if (o.no_maps) continue;
    const std::string path = MapPath(o.out, slice.altitude_m);
    planning::WritePng(
        path, planning::RenderSliceMap(slice, plan.plan.grid, request.plan.pixel_sigma_px, marks));
    doc["altitudes"][s]["map_png"] = std::filesystem::path(path).filename().string();
  }
  const std::string text = DumpJson(doc) + "\n";
  WriteFileAtomically(o.out, [&](std::ostream& os) { os << text; });
  for (const auto& slice : plan.plan.slices) {
    std::cout << "altitude " << slice.altitude_m << " m: blind " << 100 * slice.blind_fraction
              << " %, median bound " << slice.rms.median << " m, p90 " << slice.rms.p90 << " m\n";
  }
  if (plan.suggestion) {
    const auto& s = *plan.suggestion;
    std::cout << "one more camera at (" << s.position.x() << ", " << s.position.y() << ", "
              << s.position.z() << "), tilt " << s.tilt_deg << " deg towards " << s.tilt_azimuth_deg
              << " deg: median bound " << s.median_before_m << " -> " << s.median_after_m << " m\n";
  }
  return kExitOk;
}

}  // namespace

void AddPlanCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "plan", "Coverage and accuracy of a camera layout per altitude, and where to add a camera");
  auto o = std::make_shared<PlanCliOptions>();
  cmd->add_option("--rig", o->rig, "rig.json with every camera posed")->required();
  cmd->add_option("--out", o->out, "plan.json to write (PNG maps beside it)")->required();
  cmd->add_option("--pixel-sigma", o->pixel_sigma_px, "Pixel noise, px")->capture_default_str();
  cmd->add_option("--altitudes", o->altitudes, "Altitudes (world z), m: A,B,...")
      ->capture_default_str();
  cmd->add_option("--extent", o->extent_m, "Side of the square grid, m (centred on the cameras)")
      ->capture_default_str();
  cmd->add_option("--grid", o->grid, "Cells a side")->capture_default_str();
  cmd->add_option("--drone-size", o->drone_size_m, "Target size for the detection range, m")
      ->capture_default_str();
  cmd->add_option("--min-pixels", o->min_pixels, "Pixels across a target the detector finds")
      ->capture_default_str();
  cmd->add_option("--area", o->area,
                  "xmin,ymin,xmax,ymax where the suggested camera may stand (default: the grid)");
  cmd->add_flag("--no-suggestion", o->no_suggestion, "Skip the one-more-camera search");
  cmd->add_flag("--no-maps", o->no_maps, "Write plan.json only");
  cmd->callback([run, o] { *run = [o] { return RunPlan(*o); }; });
}

}  // namespace skywatch::cli
