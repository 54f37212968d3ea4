#include "engine/io/rig_io.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/json_text.h"

namespace skywatch {
namespace {

using nlohmann::json;

class JsonReader {
 public:
  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw InputError(source_ + ": " + (path.empty() ? std::string("(top level)") : path) + ": " +
                     what);
  }
  const json& Member(const json& obj, const std::string& path, const std::string& key) const {
    if (!obj.contains(key)) Fail(path, "missing required field '" + key + "'");
    return obj.at(key);
  }
  double Number(const json& v, const std::string& path) const {
    if (!v.is_number()) Fail(path, "expected a number, found " + std::string(v.type_name()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail(path, "expected a finite number");
    return d;
  }
  int PositiveInt(const json& v, const std::string& path, int max_value) const {
    if (!v.is_number_integer() && !v.is_number_unsigned()) Fail(path, "expected an integer");
    const auto i = v.get<long long>();
    if (i <= 0 || i > max_value) Fail(path, "must be in [1, " + std::to_string(max_value) + "]");
    return static_cast<int>(i);
  }
  std::string String(const json& v, const std::string& path) const {
    if (!v.is_string()) Fail(path, "expected a string, found " + std::string(v.type_name()));
    return v.get<std::string>();
  }
  std::vector<double> Numbers(const json& v, const std::string& path, std::size_t min_n,
                              std::size_t max_n) const {
    if (!v.is_array()) Fail(path, "expected an array of numbers");
    if (v.size() < min_n || v.size() > max_n) {
      Fail(path, "expected " +
                     (min_n == max_n ? std::to_string(min_n)
                                     : std::to_string(min_n) + " to " + std::to_string(max_n)) +
                     " numbers, found " + std::to_string(v.size()));
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(Number(v[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }
  void Object(const json& v, const std::string& path) const {
    if (!v.is_object()) Fail(path, "expected an object, found " + std::string(v.type_name()));
  }

 private:
  std::string source_;
};

Eigen::Matrix3d RotationFrom(const JsonReader& r, const json& v, const std::string& path) {
  const auto n = r.Numbers(v, path, 9, 9);
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = n[i];  // row-major
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    r.Fail(path, "not a rotation matrix (must be orthonormal with determinant +1, to 1e-6)");
  }
  // Re-orthonormalise the rounding away.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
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

RigCamera ParseCamera(const JsonReader& r, const json& c, const std::string& path) {
  r.Object(c, path);
  RigCamera rc;
  rc.id = r.String(r.Member(c, path, "id"), path + ".id");
  if (rc.id.empty() || rc.id.find_first_of(",\n\r\" =") != std::string::npos) {
    r.Fail(path + ".id", "camera id must be non-empty and contain no comma, space, '=' or quote");
  }
  const std::string model_name = r.String(r.Member(c, path, "model"), path + ".model");
  CameraModelId model;
  try {
    model = CameraModelFromName(model_name);
  } catch (const std::invalid_argument& e) {
    r.Fail(path + ".model", e.what());
  }
  const int width = r.PositiveInt(r.Member(c, path, "width"), path + ".width", 1 << 16);
  const int height = r.PositiveInt(r.Member(c, path, "height"), path + ".height", 1 << 16);
  std::optional<double> fov;
  if (c.contains("fov_deg")) fov = r.Number(c["fov_deg"], path + ".fov_deg");
  const std::string ipath = path + ".intrinsics";
  const json& in = r.Member(c, path, "intrinsics");
  r.Object(in, ipath);
  std::vector<double> params;
  for (const char* k : {"fx", "fy", "cx", "cy"})
    params.push_back(r.Number(r.Member(in, ipath, k), ipath + "." + k));
  if (model == CameraModelId::kKannalaBrandt) {
    const auto k = r.Numbers(r.Member(in, ipath, "k"), ipath + ".k", 4, 4);
    params.insert(params.end(), k.begin(), k.end());
    params.push_back(in.contains("k2nd") ? r.Number(in["k2nd"], ipath + ".k2nd") : 0.0);
  } else if (model == CameraModelId::kPinholeRadTan) {
    std::vector<double> d;
    if (in.contains("dist")) d = r.Numbers(in["dist"], ipath + ".dist", 0, 5);
    d.resize(5, 0.0);
    params.insert(params.end(), d.begin(), d.end());
  }
  try {
    rc.camera = Camera(model, width, height, params, fov);
  } catch (const std::invalid_argument& e) {
    r.Fail(path, e.what());
  }
  if (c.contains("pose")) {
    const std::string ppath = path + ".pose";
    const json& p = c["pose"];
    r.Object(p, ppath);
    Rigid3d pose;
    pose.rotation = RotationFrom(r, r.Member(p, ppath, "R_wc"), ppath + ".R_wc");
    const auto t = r.Numbers(r.Member(p, ppath, "t_wc"), ppath + ".t_wc", 3, 3);
    pose.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    rc.world_from_cam = pose;
  }
  if (c.contains("mask")) rc.mask_path = r.String(c["mask"], path + ".mask");
  if (c.contains("modality")) {
    const std::string mpath = path + ".modality";
    const std::string m = r.String(c["modality"], mpath);
    if (!ParseModalityChoice(m, &rc.modality))
      r.Fail(mpath,
             "camera '" + rc.id + "': '" + m + "' is not auto, visible, thermal or mono-visible");
  }
  rc.extra_json = c.dump();
  return rc;
}

// `site`: the geodetic origin when the object names any of its three keys
// (then all three are required); other keys of `site` (e.g. a name) are the
// rig's unknown fields, kept on rewrite.
std::optional<GeodeticPoint> ParseSite(const JsonReader& r, const json& s) {
  const std::string path = "site";
  r.Object(s, path);
  if (!s.contains("lat_deg") && !s.contains("lon_deg") && !s.contains("alt_m")) return std::nullopt;
  struct Field {
    const char* key;
    double min, max;
  };
  const Field fields[] = {{"lat_deg", -90, 90}, {"lon_deg", -180, 180}, {"alt_m", -12000, 100000}};
  double v[3];
  for (int i = 0; i < 3; ++i) {
    const std::string fpath = path + "." + fields[i].key;
    v[i] = r.Number(r.Member(s, path, fields[i].key), fpath);
    if (v[i] < fields[i].min || v[i] > fields[i].max) {
      r.Fail(fpath, "out of range (must be in [" + FormatNumber(fields[i].min) + ", " +
                        FormatNumber(fields[i].max) + "])");
    }
  }
  return GeodeticPoint{v[0], v[1], v[2]};
}

}  // namespace

Rig ParseRig(const std::string& text, const std::string& source) {
  json doc = ParseJson(text, source);
  JsonReader r(source);
  r.Object(doc, "");
  Rig rig;
  if (doc.contains("version")) {
    if (!doc["version"].is_number_integer() || doc["version"].get<long long>() != 1) {
      r.Fail("version", "unsupported rig version (this build reads version 1)");
    }
  }
  const json& cams = r.Member(doc, "", "cameras");
  if (!cams.is_array() || cams.empty()) r.Fail("cameras", "expected a non-empty array of cameras");
  if (cams.size() > 64) r.Fail("cameras", "at most 64 cameras are supported");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const std::string path = "cameras[" + std::to_string(i) + "]";
    rig.cameras.push_back(ParseCamera(r, cams[i], path));
    if (!ids.insert(rig.cameras.back().id).second)
      r.Fail(path + ".id", "duplicate camera id '" + rig.cameras.back().id + "'");
  }
  if (doc.contains("world_from_reference")) {
    const json& s = doc["world_from_reference"];
    const std::string path = "world_from_reference";
    r.Object(s, path);
    Sim3d sim;
    sim.scale = r.Number(r.Member(s, path, "scale"), path + ".scale");
    if (!(sim.scale > 0)) r.Fail(path + ".scale", "must be positive");
    sim.rotation = RotationFrom(r, r.Member(s, path, "R"), path + ".R");
    const auto t = r.Numbers(r.Member(s, path, "t"), path + ".t", 3, 3);
    sim.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    rig.world_from_reference = sim;
  }
  if (doc.contains("site")) rig.site = ParseSite(r, doc["site"]);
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
