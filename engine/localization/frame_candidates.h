#pragma once
// The one place where 2D candidate rows (observation files, the detector's
// output, the simulator's observation mode) become the Localizer's input:
// FrameCandidates, one list of pixels per rig camera, in rig order.
#include <string>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/observation.h"
#include "engine/localization/localizer.h"

namespace skywatch {

// The candidates of one frame set. Every row must name a camera of `rig`
// (InputError "<source>: unknown camera '<id>'" otherwise); rows keep their
// order within a camera. `frame` and `time` are the set's, the rows' own
// frame/t are not looked at.
FrameCandidates MakeFrameCandidates(FrameIndex frame, TimeNs time, const Rig& rig,
                                    const std::vector<Observation2d>& rows,
                                    const std::string& source = "candidates");

// Groups the rows of an observation file by frame, in increasing frame
// order; a set's time is its first row's t. InputError naming `source` when
// rows of one frame disagree on t (by more than 1 ms) or name an unknown
// camera. Frames without rows do not appear.
std::vector<FrameCandidates> GroupByFrame(const std::vector<Observation2d>& rows, const Rig& rig,
                                          const std::string& source);

}  // namespace skywatch
