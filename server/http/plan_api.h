#pragma once
// POST /api/v1/plan (docs/planning.md, docs/server.md): the coverage and
// accuracy plan of a proposed layout, for the console's plan view. Mounted
// like the wizard's routes (ApiOptions::routes) by serve and the test server.
#include <vector>

#include "server/http/json_route.h"
#include "server/http/plan_json.h"

namespace skywatch::server {

// {"rig": {rig.json}, "options": {...}} -> the request; throws InputError
// naming the JSON path of what is wrong (unknown keys included). Limits
// keep one request within about a second of one server thread: grid <= 200,
// at most 8 altitudes.
PlanRequest ParsePlanRequest(const nlohmann::json& body, Rig* rig);

std::vector<JsonRoute> PlanRoutes();

}  // namespace skywatch::server
