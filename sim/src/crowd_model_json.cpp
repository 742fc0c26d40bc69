#include "crowd_model_json.hpp"

#include <stdexcept>

namespace safewalk::sim::json_io {

using nlohmann::json;

namespace {

void read(const json& j, const char* key, double& value) {
  if (j.contains(key)) value = j.at(key).get<double>();
}

}  // namespace

json crowd_model_json(const CrowdModelParams& m) {
  const SocialForceParams& s = m.social_force;
  const OrcaParams& o = m.orca;
  return {{"model", to_string(m.kind)},
          {"max_speed_factor", m.max_speed_factor},
          {"standing_max_speed", m.standing_max_speed},
          {"social_force",
           {{"relaxation_time", s.relaxation_time},
            {"strength", s.strength},
            {"range", s.range},
            {"wall_strength", s.wall_strength},
            {"wall_range", s.wall_range},
            {"body_stiffness", s.body_stiffness},
            {"friction", s.friction},
            {"anisotropy", s.anisotropy},
            {"group_attraction", s.group_attraction},
            {"group_threshold", s.group_threshold},
            {"wall_cutoff", s.wall_cutoff},
            {"substep", s.substep}}},
          {"orca",
           {{"time_horizon", o.time_horizon},
            {"wall_time_horizon", o.wall_time_horizon},
            {"robot_responsibility", o.robot_responsibility},
            {"wall_cutoff", o.wall_cutoff},
            {"substep", o.substep}}}};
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
  if (j.contains("social_force")) {
    const json& f = j.at("social_force");
    SocialForceParams& s = m.social_force;
    read(f, "relaxation_time", s.relaxation_time);
    read(f, "strength", s.strength);
    read(f, "range", s.range);
    read(f, "wall_strength", s.wall_strength);
    read(f, "wall_range", s.wall_range);
    read(f, "body_stiffness", s.body_stiffness);
    read(f, "friction", s.friction);
    read(f, "anisotropy", s.anisotropy);
    read(f, "group_attraction", s.group_attraction);
    read(f, "group_threshold", s.group_threshold);
    read(f, "wall_cutoff", s.wall_cutoff);
    read(f, "substep", s.substep);
  }
  if (j.contains("orca")) {
    const json& f = j.at("orca");
    OrcaParams& o = m.orca;
    read(f, "time_horizon", o.time_horizon);
    read(f, "wall_time_horizon", o.wall_time_horizon);
    read(f, "robot_responsibility", o.robot_responsibility);
    read(f, "wall_cutoff", o.wall_cutoff);
    read(f, "substep", o.substep);
  }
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
