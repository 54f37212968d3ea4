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

std::vector<ModalityChoice> CameraModalities(const Rig& rig, const ModalityChoices& given) {
  std::vector<ModalityChoice> out;
  for (const RigCamera& c : rig.cameras) out.push_back(ChooseModality(given, c.id, c.modality));
  return out;
}

}  // namespace skywatch
