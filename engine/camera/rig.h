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
#include "engine/core/modality.h"
#include "engine/core/types.h"

namespace skywatch {

struct RigCamera {
  CameraId id;
  Camera camera;
  std::optional<Rigid3d> world_from_cam;  // absent: "intrinsics only"
  std::optional<std::string> mask_path;
  // "modality" (docs/interfaces-extensions.md): what the camera sees;
  // kAuto when the rig does not say (guessed from its first frame).
  ModalityChoice modality = ModalityChoice::kAuto;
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

// Per camera of `rig` (rig order), the modality it runs with:
// ChooseModality(given, its id, its own) (engine/core/modality.h: what is
// given explicitly > the rig's > kAuto). The one place the precedence is
// applied for a rig (detect, track --video, serve's site engine, edge, bench).
std::vector<ModalityChoice> CameraModalities(const Rig& rig, const ModalityChoices& given = {});

}  // namespace skywatch
