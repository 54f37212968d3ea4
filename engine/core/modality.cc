#include "engine/core/modality.h"

namespace skywatch {

const char* ModalityName(Modality m) {
  switch (m) {
    case Modality::kVisible:
      return "visible";
    case Modality::kThermal:
      return "thermal";
    case Modality::kMonoVisible:
      return "mono-visible";
  }
  return "?";
}

bool ParseModality(const std::string& text, Modality* out) {
  for (int m = 0; m < kNumModalities; ++m) {
    if (text == ModalityName(static_cast<Modality>(m))) {
      *out = static_cast<Modality>(m);
      return true;
    }
  }
  return false;
}

bool ParseModalityChoice(const std::string& text, ModalityChoice* out) {
  if (text == "auto") {
    *out = ModalityChoice::kAuto;
    return true;
  }
  Modality m;
  if (!ParseModality(text, &m)) return false;
  *out = static_cast<ModalityChoice>(static_cast<int>(m) + 1);
  return true;
}

const char* ModalityChoiceName(ModalityChoice choice) {
  if (choice == ModalityChoice::kAuto) return "auto";
  return ModalityName(static_cast<Modality>(static_cast<int>(choice) - 1));
}

ModalityChoice ChooseModality(std::optional<ModalityChoice> given, ModalityChoice rig_camera) {
  return given ? *given : rig_camera;
}

ModalityChoice ChooseModality(const ModalityChoices& given, const CameraId& camera,
                              ModalityChoice rig_camera) {
  const auto it = given.find(camera);
  return ChooseModality(it == given.end() ? std::nullopt : std::optional(it->second), rig_camera);
}

}  // namespace skywatch
