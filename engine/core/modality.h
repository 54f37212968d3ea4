#pragma once
// What a camera sees (docs/classification.md "Modalities"): a colour
// visible camera, a thermal camera or a mono visible camera (the array's
// fisheye cameras, the simulator's renders: a grey visible-light frame is
// not a thermal one). It picks the classifier's weight group and the
// detector the model was trained with; the rig carries it per camera
// (RigCamera::modality, rig.json's optional "modality"), options and site
// configs may override it.
#include <map>
#include <optional>
#include <string>

#include "engine/core/types.h"

namespace skywatch {

enum class Modality { kVisible = 0, kThermal = 1, kMonoVisible = 2 };
constexpr int kNumModalities = 3;
const char* ModalityName(Modality m);  // "visible", "thermal", "mono-visible"
// "visible", "thermal", "mono-visible" -> the modality; false for another text.
bool ParseModality(const std::string& text, Modality* out);

// A camera's modality as given: one of the three, or kAuto (guessed from
// the camera's first frame: real colour is visible, grey is thermal).
enum class ModalityChoice { kAuto, kVisible, kThermal, kMonoVisible };
// "auto", "visible", "thermal", "mono-visible" -> the choice; false otherwise.
bool ParseModalityChoice(const std::string& text, ModalityChoice* out);
const char* ModalityChoiceName(ModalityChoice choice);

// Modalities given explicitly, by camera id (a command-line option, a site
// config's detector.modality); a camera not in it has none given.
using ModalityChoices = std::map<CameraId, ModalityChoice>;

// The one precedence of a camera's modality: the choice given explicitly
// for it (`given`, even kAuto) > the rig camera's own (`rig_camera`, kAuto
// when the rig says none) > kAuto. Rig-wide: CameraModalities (rig.h).
ModalityChoice ChooseModality(std::optional<ModalityChoice> given, ModalityChoice rig_camera);
// ChooseModality with the choice `given` has for `camera`, if any.
ModalityChoice ChooseModality(const ModalityChoices& given, const CameraId& camera,
                              ModalityChoice rig_camera);

}  // namespace skywatch
