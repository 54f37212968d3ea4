#include "engine/io/rig_io.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/strict_json.h"

namespace skywatch {
namespace {

using io::StrictObject;
using nlohmann::json;

// A required integer in [1, max_value].
int PositiveInt(StrictObject& o, const std::string& key, int max_value) {
  o.Get(key);
  return o.Int(key, 0, 1, max_value);
}

std::string FormatNumber(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

json RotationTo(const Eigen::Matrix3d& R) {
  json a = json::array();
  for (int i = 0; i < 9; ++i) a.push_back(R(i / 3, i % 3));
  return a;
}

// The rig keeps the keys it does not know (spec: "Rig file"), so no Done().
RigCamera ParseCamera(StrictObject c) {
  RigCamera rc;
  rc.id = c.String("id");
  if (rc.id.empty() || rc.id.find_first_of(",\n\r\" =") != std::string::npos) {
    c.Fail("id", "camera id must be non-empty and contain no comma, space, '=' or quote");
  }
  const std::string model_name = c.String("model");
  CameraModelId model;
  try {
    model = CameraModelFromName(model_name);
  } catch (const std::invalid_argument& e) {
    c.Fail("model", e.what());
  }
  const int width = PositiveInt(c, "width", 1 << 16);
  const int height = PositiveInt(c, "height", 1 << 16);
  std::optional<double> fov;
  if (c.Has("fov_deg")) fov = c.Number("fov_deg");
  StrictObject in = c.Object("intrinsics");
  const std::vector<double> params = ReadIntrinsicParams(in, model);
  try {
    rc.camera = Camera(model, width, height, params, fov);
  } catch (const std::invalid_argument& e) {
    c.Fail("", e.what());
  }
  if (c.Has("pose")) {
    StrictObject p = c.Object("pose");
    Rigid3d pose;
    pose.rotation = ReadRotation(p, "R_wc");
    pose.translation = p.Vec3("t_wc");
    rc.world_from_cam = pose;
  }
  if (c.Has("mask")) rc.mask_path = c.String("mask");
  if (c.Has("modality")) {
    const std::string m = c.String("modality");
    if (!ParseModalityChoice(m, &rc.modality))
      c.Fail("modality",
             "camera '" + rc.id + "': '" + m + "' is not auto, visible, thermal or mono-visible");
  }
  return rc;
}

// `site`: the geodetic origin when the object names any of its three keys
// (then all three are required); other keys of `site` (e.g. a name) are the
// rig's unknown fields, kept on rewrite.
std::optional<GeodeticPoint> ParseSite(StrictObject s) {
  if (!s.Has("lat_deg") && !s.Has("lon_deg") && !s.Has("alt_m")) return std::nullopt;
  struct Field {
    const char* key;
    double min, max;
  };
  const Field fields[] = {{"lat_deg", -90, 90}, {"lon_deg", -180, 180}, {"alt_m", -12000, 100000}};
  double v[3];
  for (int i = 0; i < 3; ++i) {
    v[i] = s.Number(fields[i].key);
    if (v[i] < fields[i].min || v[i] > fields[i].max) {
      s.Fail(fields[i].key, "out of range (must be in [" + FormatNumber(fields[i].min) + ", " +
                                FormatNumber(fields[i].max) + "])");
    }
  }
  return GeodeticPoint{v[0], v[1], v[2]};
}

}  // namespace

Eigen::Matrix3d ReadRotation(io::StrictObject& o, const std::string& key) {
  const auto n = o.Numbers(key, 9, 9);
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = n[i];  // row-major
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    o.Fail(key, "not a rotation matrix (must be orthonormal with determinant +1, to 1e-6)");
  }
  // Re-orthonormalise the rounding away.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

std::vector<double> ReadIntrinsicParams(io::StrictObject& in, CameraModelId model) {
  std::vector<double> params;
  for (const char* k : {"fx", "fy", "cx", "cy"}) params.push_back(in.Number(k));
  if (model == CameraModelId::kKannalaBrandt) {
    const auto k = in.Numbers("k", 4, 4);
    params.insert(params.end(), k.begin(), k.end());
    params.push_back(in.Number("k2nd", 0.0));
  } else if (model == CameraModelId::kPinholeRadTan) {
    std::vector<double> d;
    if (in.Has("dist")) d = in.Numbers("dist", 0, 5);
    d.resize(5, 0.0);
    params.insert(params.end(), d.begin(), d.end());
  }
  return params;
}

Rig ParseRig(const std::string& text, const std::string& source) {
  const json doc = ParseJson(text, source);
  StrictObject r(doc, "", &source);
  Rig rig;
  if (r.Has("version")) {
    const json& version = r.Get("version");
    if (!version.is_number_integer() || version.get<long long>() != 1) {
      r.Fail("version", "unsupported rig version (this build reads version 1)");
    }
  }
  const json& cams = r.Get("cameras");
  if (!cams.is_array() || cams.empty()) r.Fail("cameras", "expected a non-empty array of cameras");
  if (cams.size() > 64) r.Fail("cameras", "at most 64 cameras are supported");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const std::string path = io::IndexPath("cameras", i);
    rig.cameras.push_back(ParseCamera(StrictObject(cams[i], path, &source)));
    rig.cameras.back().extra_json = cams[i].dump();
    if (!ids.insert(rig.cameras.back().id).second)
      io::FailAt(source, path + ".id", "duplicate camera id '" + rig.cameras.back().id + "'");
  }
  if (r.Has("world_from_reference")) {
    StrictObject s = r.Object("world_from_reference");
    Sim3d sim;
    sim.scale = s.Number("scale");
    if (!(sim.scale > 0)) s.Fail("scale", "must be positive");
    sim.rotation = ReadRotation(s, "R");
    sim.translation = s.Vec3("t");
    rig.world_from_reference = sim;
  }
  if (r.Has("site")) rig.site = ParseSite(r.Object("site"));
  rig.extra_json = doc.dump();
  return rig;
}

Rig ReadRig(const std::string& path) { return ParseRig(ReadWholeFile(path), path); }

std::string RigToJson(const Rig& rig) {
  // Start from what was read, so unknown fields (at any depth) survive.
  json doc = rig.extra_json.empty() ? json::object() : json::parse(rig.extra_json);
  doc["version"] = 1;
  json cams = json::array();
  for (const RigCamera& rc : rig.cameras) {
    json c = rc.extra_json.empty() ? json::object() : json::parse(rc.extra_json);
    const Camera& cam = rc.camera;
    const auto& p = cam.params();
    c["id"] = rc.id;
    c["model"] = CameraModelName(cam.model());
    c["width"] = cam.width();
    c["height"] = cam.height();
    if (cam.fov_deg())
      c["fov_deg"] = *cam.fov_deg();
    else
      c.erase("fov_deg");
    json in =
        c.contains("intrinsics") && c["intrinsics"].is_object() ? c["intrinsics"] : json::object();
    in["fx"] = p[0];
    in["fy"] = p[1];
    in["cx"] = p[2];
    in["cy"] = p[3];
    in.erase("k");
    in.erase("k2nd");
    in.erase("dist");
    if (cam.model() == CameraModelId::kKannalaBrandt) {
      in["k"] = {p[4], p[5], p[6], p[7]};
      if (p[8] != 0.0) in["k2nd"] = p[8];
    } else if (cam.model() == CameraModelId::kPinholeRadTan) {
      in["dist"] = {p[4], p[5], p[6], p[7], p[8]};
    }
    c["intrinsics"] = in;
    if (rc.world_from_cam) {
      json pose = c.contains("pose") && c["pose"].is_object() ? c["pose"] : json::object();
      pose["R_wc"] = RotationTo(rc.world_from_cam->rotation);
      const auto& t = rc.world_from_cam->translation;
      pose["t_wc"] = {t.x(), t.y(), t.z()};
      c["pose"] = pose;
    } else {
      c.erase("pose");
    }
    if (rc.mask_path)
      c["mask"] = *rc.mask_path;
    else
      c.erase("mask");
    // "auto" is the same as no field: not written.
    if (rc.modality != ModalityChoice::kAuto)
      c["modality"] = ModalityChoiceName(rc.modality);
    else
      c.erase("modality");
    cams.push_back(c);
  }
  doc["cameras"] = cams;
  if (rig.world_from_reference) {
    const auto& s = *rig.world_from_reference;
    doc["world_from_reference"] = {
        {"scale", s.scale},
        {"R", RotationTo(s.rotation)},
        {"t", {s.translation.x(), s.translation.y(), s.translation.z()}}};
  } else {
    doc.erase("world_from_reference");
  }
  if (rig.site) {
    json site = doc.contains("site") && doc["site"].is_object() ? doc["site"] : json::object();
    site["lat_deg"] = rig.site->lat_deg;
    site["lon_deg"] = rig.site->lon_deg;
    site["alt_m"] = rig.site->alt_m;
    doc["site"] = site;
  } else if (doc.contains("site") && doc["site"].is_object()) {
    for (const char* k : {"lat_deg", "lon_deg", "alt_m"}) doc["site"].erase(k);
  }
  return doc.dump(2) + "\n";
}

void WriteRig(const std::string& path, const Rig& rig) {
  const std::string text = RigToJson(rig);
  WriteFileAtomically(path, [&](std::ostream& o) { o << text; });
}

}  // namespace skywatch
