#include "crowd_model_json.hpp"

#include <stdexcept>

namespace safewalk::sim {

// The models' parameters, one list each: written by name, read by name with
// the defaults kept for the keys a file leaves out.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SocialForceParams, relaxation_time, strength, range, wall_strength,
                                                wall_range, body_stiffness, friction, anisotropy, group_attraction,
                                                group_threshold, wall_cutoff, substep)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OrcaParams, time_horizon, wall_time_horizon, robot_responsibility,
                                                wall_cutoff, substep)

}  // namespace safewalk::sim

namespace safewalk::sim::json_io {

using nlohmann::json;

namespace {

void read(const json& j, const char* key, double& value) {
  if (j.contains(key)) value = j.at(key).get<double>();
}

}  // namespace

json crowd_model_json(const CrowdModelParams& m) {
  return {{"model", to_string(m.kind)},
          {"max_speed_factor", m.max_speed_factor},
          {"standing_max_speed", m.standing_max_speed},
          {"social_force", m.social_force},
          {"orca", m.orca}};
}

CrowdModelParams crowd_model_from(const json& j) {
  CrowdModelParams m;
  if (j.contains("model")) {
    const std::string name = j.at("model").get<std::string>();
    const auto kind = parse_crowd_model(name);
    if (!kind) throw std::invalid_argument("unknown crowd model '" + name + "'");
    m.kind = *kind;
  }
  read(j, "max_speed_factor", m.max_speed_factor);
  read(j, "standing_max_speed", m.standing_max_speed);
  if (j.contains("social_force")) m.social_force = j.at("social_force").get<SocialForceParams>();
  if (j.contains("orca")) m.orca = j.at("orca").get<OrcaParams>();
  return m;
}

json crowd_mix_json(const CrowdMixParams& mix) {
  return {{"group_sizes", mix.group_size_weights},
          {"group_spacing", mix.group_spacing},
          {"standing_fraction", mix.standing_fraction}};
}

CrowdMixParams crowd_mix_from(const json& j) {
  CrowdMixParams mix;
  if (j.contains("group_sizes")) mix.group_size_weights = j.at("group_sizes").get<std::vector<double>>();
  read(j, "group_spacing", mix.group_spacing);
  read(j, "standing_fraction", mix.standing_fraction);
  return mix;
}

}  // namespace safewalk::sim::json_io
