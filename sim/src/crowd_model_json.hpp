// safewalk::sim (private) — JSON of the crowd model's and the crowd mix's
// parameters (params.json of safewalk-eval), with the YAML keys' names.
#pragma once

#include "safewalk/sim/crowd_models.hpp"

#include <nlohmann/json.hpp>

namespace safewalk::sim::json_io {

/// {model, max_speed_factor, standing_max_speed, social_force: {...}, orca: {...}}
nlohmann::json crowd_model_json(const CrowdModelParams& params);
/// Missing keys keep their defaults; throws nlohmann::json::exception on a
/// value of the wrong type, std::invalid_argument on an unknown model.
CrowdModelParams crowd_model_from(const nlohmann::json& j);
/// {group_sizes, group_spacing, standing_fraction}
nlohmann::json crowd_mix_json(const CrowdMixParams& mix);
CrowdMixParams crowd_mix_from(const nlohmann::json& j);

}  // namespace safewalk::sim::json_io
