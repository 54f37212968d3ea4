#pragma once
// Each camera's candidates of a frame set with what association made of
// them: the 3D point a candidate was triangulated into (LocalizedPoint::
// views) and the confirmed track that point was assigned to (TrackState::
// assigned_point). The console draws them on the camera images.
#include <vector>

#include "engine/display/camera_images.h"
#include "engine/events/events.h"
#include "engine/pipeline/surveillance_pipeline.h"

namespace skywatch::display {

// Every camera of `camera_ids` (rig order) with its candidates of `result`
// (in the order the detector gave them), each with point / track_id.
events::CandidateUpdate ToCandidateUpdate(const SurveillanceResult& result,
                                          const std::vector<CameraId>& camera_ids);

}  // namespace skywatch::display
