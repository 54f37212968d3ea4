#include "engine/camera/rig.h"

namespace skywatch {

int Rig::IndexOf(const CameraId& id) const {
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

bool Rig::HasAllPoses() const {
  for (const auto& c : cameras) {
    if (!c.world_from_cam) return false;
  }
  return !cameras.empty();
}

}  // namespace skywatch
