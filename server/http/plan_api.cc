#include "server/http/plan_api.h"

#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "engine/io/strict_json.h"

namespace skywatch::server {

using nlohmann::json;

PlanRequest ParsePlanRequest(const json& body, Rig* rig) {
  static const std::string source = "POST /plan";
  io::StrictObject top(body, "", &source);
  *rig = ParseRig(DumpJson(top.Get("rig")), source + ": rig");
  PlanRequest request;
  request.suggest = false;
  if (top.Has("options")) {
    io::StrictObject o = top.Object("options");
    planning::PlanOptions& plan = request.plan;
    plan.pixel_sigma_px = o.Number("pixel_sigma_px", plan.pixel_sigma_px, 1e-3, 100);
    if (o.Has("altitudes_m")) plan.altitudes_m = o.Numbers("altitudes_m", 1, 8);
    plan.extent_m = o.Number("extent_m", plan.extent_m, 1, 1e5);
    plan.grid = o.Int("grid", 50, 1, 200);
    if (o.Has("centre_m")) {
      const auto c = o.Numbers("centre_m", 2, 2);
      plan.centre_m = Eigen::Vector2d(c[0], c[1]);
    }
    plan.target.size_m = o.Number("drone_size_m", plan.target.size_m, 1e-3, 100);
    plan.target.min_pixels = o.Number("min_pixels", plan.target.min_pixels, 0.1, 1000);
    request.suggest = o.Bool("suggest", false);
    if (o.Has("area")) {
      const auto a = o.Numbers("area", 4, 4);
      if (!(a[2] > a[0] && a[3] > a[1])) o.Fail("area", "expected [xmin, ymin, xmax, ymax]");
      request.suggestion.area = planning::GroundArea{a[0], a[1], a[2], a[3]};
    }
    o.Done();
  } else {
    request.plan.grid = 50;
  }
  top.Done();
  try {
    request.plan.Check();
  } catch (const InputError& e) {
    throw InputError(source + ": options: " + e.what());
  }
  return request;
}

std::vector<JsonRoute> PlanRoutes() {
  JsonRoute plan;
  plan.method = "POST";
  plan.path = "/plan";
  plan.role = Role::kViewer;
  plan.handle = [](const std::string& text, const std::vector<std::string>&, const Principal&) {
    const json body = ParseJson(text, "request body");
    Rig rig;
    const PlanRequest request = ParsePlanRequest(body, &rig);
    RigPlan result;
    try {
      result = PlanRig(rig, request);
    } catch (const InputError& e) {
      throw InputError("POST /plan: rig: " + std::string(e.what()));
    }
    return JsonRoute::Reply{boost::beast::http::status::ok, PlanToJson(rig, result)};
  };
  return {plan};
}

}  // namespace skywatch::server
