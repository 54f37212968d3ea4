#pragma once
// The camera array: cameras with ids, intrinsics and (optionally) poses.
// Opaque `extra_json` strings carry the fields this version does not know,
// so that rewriting a rig preserves them (the io module fills them).
#include <optional>
#include <string>
#include <vector>

#include "engine/camera/camera.h"
#include "engine/camera/rigid.h"
#include "engine/core/geodetic.h"
#include "engine/core/types.h"

namespace skywatch {

struct RigCamera {
  CameraId id;
  Camera camera;
  std::optional<Rigid3d> world_from_cam;  // absent: "intrinsics only"
  std::optional<std::string> mask_path;
  std::string extra_json;  // unknown fields of this camera object, as JSON
};

struct Rig {
  int version = 1;
  std::vector<RigCamera> cameras;
  std::optional<Sim3d> world_from_reference;
  // The WGS84 origin of the site frame, which is East-North-Up there (spec
  // "Geo-referencing"): `site.lat_deg/lon_deg/alt_m`; absent: no geo output.
  std::optional<GeodeticPoint> site;
  std::string extra_json;  // unknown top-level fields, as JSON

  // Index of a camera by id, or -1.
  int IndexOf(const CameraId& id) const;
  bool HasAllPoses() const;
};

}  // namespace skywatch
