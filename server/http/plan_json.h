#pragma once
// A layout's coverage and accuracy plan as JSON (docs/planning.md): what
// `skywatch plan` writes and POST /api/v1/plan answers.
#include <nlohmann/json.hpp>

#include "engine/camera/rig.h"
#include "engine/planning/suggestion.h"

namespace skywatch::server {

struct PlanRequest {
  planning::PlanOptions plan;
  bool suggest = true;
  planning::SuggestionOptions suggestion;
};

struct RigPlan {
  std::vector<planning::PlannedCamera> cameras;
  planning::Plan plan;
  std::optional<planning::Suggestion> suggestion;
};

// Throws InputError for a camera without a pose or bad options.
RigPlan PlanRig(const Rig& rig, const PlanRequest& request);
nlohmann::json PlanToJson(const Rig& rig, const RigPlan& plan);

}  // namespace skywatch::server
