#pragma once
// The engine of `skywatch serve --config site.json` for real frames (the
// "video" and "aravis" sources, docs/server.md "Site configuration"): the
// surveillance pipeline (engine/pipeline/surveillance_pipeline.h) with the
// production detector per camera on the site's frame sources and rig. It
// publishes what the demo engine publishes (TrackUpdate every frame set,
// HealthUpdate every second) plus the console's CandidateUpdate and
// CameraImage events (engine/display), so the server, store and console
// work unchanged.
#include <memory>

#include "engine/camera/rig.h"
#include "engine/capture/aravis_source.h"
#include "engine/detection/detector.h"
#include "engine/events/events.h"
#include "engine/pipeline/pipeline.h"
#include "server/app/demo_engine.h"
#include "server/app/site_config.h"

namespace skywatch::server {

// What serve checks before it opens the database: every video / image
// folder opens. InputError naming `config` (the file) and the JSON path. An
// Aravis camera is not opened here: one that is down at start is retried by
// the pipeline and shown in health. (A rig without poses is no error: serve
// then runs the calibration wizard only, server/app/site_layout.h.)
void CheckSiteInputs(const SiteConfig& site, const std::string& config);

// The "aravis" source's camera c (rig order) as AravisSource options: the
// rig's image size as the region, the config's settings and trigger, host
// timestamps, 8-bit frames, and a stderr line at every open with what the
// camera accepted (FormatApplied).
AravisOptions SiteAravisOptions(const SiteConfig& site, const Rig& rig, std::size_t c);
// A video file, or an image folder (frame id = position in name order) at
// `fps` (0: the video's own rate; 25 for a folder), paced or as fast as read.
std::unique_ptr<FrameSource> RecordingSource(const std::string& path, double fps, bool realtime);
// The site's frame source of rig camera c (site.inputs order = rig order):
// its recording (the site's fps and pacing) or its AravisSource.
std::unique_ptr<FrameSource> SiteInput(const SiteConfig& site, const Rig& rig, std::size_t c);
// The pipeline's policies for the site's source: live or offline replay
// for videos; live, with the config's synchronisation, for cameras.
PipelineOptions SitePipelineOptions(const SiteConfig& site);

std::unique_ptr<RunningEngine> StartSiteEngine(events::EventBus& bus, const SiteConfig& site);

}  // namespace skywatch::server
