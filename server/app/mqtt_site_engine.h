#pragma once
// The fusion node of a scaled-out site (`serve --config` with the "mqtt"
// source, docs/scale-out.md): the edge nodes' candidates from the broker
// (server/scaleout/candidate_inbox.h) as the surveillance pipeline's
// cameras, frame sets rebuilt across nodes by capture timestamp, then the
// same association, localisation, tracking and events as a single-process
// site. HealthUpdate carries the nodes, and a lost node's cameras as "lost".
#include <memory>

#include "engine/events/events.h"
#include "server/app/demo_engine.h"
#include "server/app/site_config.h"

namespace skywatch::server {

std::unique_ptr<RunningEngine> StartMqttSiteEngine(events::EventBus& bus, const SiteConfig& site);

}  // namespace skywatch::server
