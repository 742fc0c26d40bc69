// Map descriptions (YAML) -> OctoMap (map_description.hpp, docs/obstacles.md).
#include "safewalk/obstacles/map_description.hpp"

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace safewalk::obstacles {

namespace {

constexpr double kEps = 1e-9;  // m, boundaries of primitives are inclusive within this

struct Where {
  std::string source;
  std::string what;  // "obstacles[2] (wall)", "bounds", ...
};

[[noreturn]] void fail(const Where& w, const YAML::Node& node, const std::string& message) {
  std::ostringstream s;
  s << w.source;
  if (node.IsDefined() && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  s << ": " << w.what << ": " << message;
  throw DescriptionError(s.str());
}

std::string dump(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  std::string s = e.c_str();
  return s.size() > 60 ? s.substr(0, 60) + "..." : s;
}

double get_number(const Where& w, const YAML::Node& parent, const char* key, bool required, double fallback) {
  const YAML::Node n = parent[key];
  if (!n) {
    if (required) fail(w, parent, std::string("missing '") + key + "'");
    return fallback;
  }
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(w, n, std::string("'") + key + "' must be a number (got " + dump(n) + ")");
  }
  if (!std::isfinite(v)) fail(w, n, std::string("'") + key + "' must be finite (got " + dump(n) + ")");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> get_vector(const Where& w, const YAML::Node& parent, const char* key) {
  const YAML::Node n = parent[key];
  if (!n) fail(w, parent, std::string("missing '") + key + "'");
  if (!n.IsSequence() || n.size() != N)
    fail(w, n, std::string("'") + key + "' must be a list of " + std::to_string(N) + " numbers (got " + dump(n) + ")");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    try {
      v[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(w, n, std::string("'") + key + "' must be a list of " + std::to_string(N) + " numbers (got " + dump(n) + ")");
    }
    if (!std::isfinite(v[i])) fail(w, n, std::string("'") + key + "' must be finite (got " + dump(n) + ")");
  }
  return v;
}

void positive(const Where& w, const YAML::Node& node, const char* key, double v) {
  if (!(v > 0.0)) {
    std::ostringstream s;
    s << "'" << key << "' must be > 0 (got " << v << ")";
    fail(w, node[key] ? node[key] : node, s.str());
  }
}

void only_keys(const Where& w, const YAML::Node& node, const std::set<std::string>& allowed) {
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(w, kv.first, "unknown field '" + k + "' (expected: " + list + ")");
    }
  }
}

Primitive parse_primitive(const std::string& source, const YAML::Node& node, std::size_t index) {
  Where w{source, "obstacles[" + std::to_string(index) + "]"};
  if (!node.IsMap()) fail(w, node, "must be a map with a 'type' (got " + dump(node) + ")");
  Primitive p;
  p.line = node.Mark().line + 1;
  const YAML::Node type = node["type"];
  if (!type || !type.IsScalar()) fail(w, node, "missing 'type' (wall, box, pillar or doorway)");
  const std::string t = type.as<std::string>();
  if (node["name"]) p.name = node["name"].as<std::string>();
  w.what += " (" + t + (p.name.empty() ? "" : " '" + p.name + "'") + ")";
  if (t == "wall" || t == "doorway") {
    p.type = t == "wall" ? Primitive::Type::Wall : Primitive::Type::Doorway;
    if (p.type == Primitive::Type::Wall)
      only_keys(w, node, {"type", "name", "from", "to", "thickness", "height", "base"});
    else
      only_keys(w, node, {"type", "name", "from", "to", "thickness", "height", "base", "gap_center", "gap_width"});
    p.from = get_vector<2>(w, node, "from");
    p.to = get_vector<2>(w, node, "to");
    p.thickness = get_number(w, node, "thickness", true, 0.0);
    p.height = get_number(w, node, "height", true, 0.0);
    p.base = get_number(w, node, "base", false, 0.0);
    positive(w, node, "thickness", p.thickness);
    positive(w, node, "height", p.height);
    const double length = (p.to - p.from).norm();
    if (!(length > 0.0)) fail(w, node["to"], "'from' and 'to' must differ");
    if (p.type == Primitive::Type::Doorway) {
      p.gap_center = get_vector<2>(w, node, "gap_center");
      p.gap_width = get_number(w, node, "gap_width", true, 0.0);
      positive(w, node, "gap_width", p.gap_width);
      const Eigen::Vector2d u = (p.to - p.from) / length;
      const Eigen::Vector2d r = p.gap_center - p.from;
      const double along = r.dot(u), across = std::abs(r.x() * u.y() - r.y() * u.x());
      if (across > 0.5 * p.thickness + kEps) {
        std::ostringstream s;
        s << "'gap_center' must lie on the wall (it is " << across << " m off its centre line)";
        fail(w, node["gap_center"], s.str());
      }
      if (along - 0.5 * p.gap_width < -kEps || along + 0.5 * p.gap_width > length + kEps) {
        std::ostringstream s;
        s << "the gap [" << along - 0.5 * p.gap_width << ", " << along + 0.5 * p.gap_width
          << "] m along the wall must lie within the wall's length " << length << " m";
        fail(w, node["gap_width"], s.str());
      }
    }
  } else if (t == "box") {
    p.type = Primitive::Type::Box;
    only_keys(w, node, {"type", "name", "min", "max", "center", "size"});
    const bool corners = node["min"] || node["max"], centred = node["center"] || node["size"];
    if (corners == centred) fail(w, node, "give either 'min' and 'max' or 'center' and 'size'");
    if (corners) {
      p.min = get_vector<3>(w, node, "min");
      p.max = get_vector<3>(w, node, "max");
    } else {
      const Eigen::Vector3d c = get_vector<3>(w, node, "center"), s = get_vector<3>(w, node, "size");
      if (!(s.minCoeff() > 0.0)) fail(w, node["size"], "'size' must be > 0 in x, y and z (got " + dump(node["size"]) + ")");
      p.min = c - 0.5 * s;
      p.max = c + 0.5 * s;
    }
    if (!((p.max - p.min).minCoeff() > 0.0))
      fail(w, node["max"] ? node["max"] : node, "'max' must be > 'min' in x, y and z");
  } else if (t == "pillar") {
    p.type = Primitive::Type::Pillar;
    only_keys(w, node, {"type", "name", "center", "radius", "height", "base"});
    p.center = get_vector<2>(w, node, "center");
    p.radius = get_number(w, node, "radius", true, 0.0);
    p.height = get_number(w, node, "height", true, 0.0);
    p.base = get_number(w, node, "base", false, 0.0);
    positive(w, node, "radius", p.radius);
    positive(w, node, "height", p.height);
  } else {
    fail(w, type, "unknown type '" + t + "' (expected wall, box, pillar or doorway)");
  }
  return p;
}

}  // namespace

const char* to_string(Primitive::Type t) {
  switch (t) {
    case Primitive::Type::Wall: return "wall";
    case Primitive::Type::Box: return "box";
    case Primitive::Type::Pillar: return "pillar";
    case Primitive::Type::Doorway: return "doorway";
  }
  return "?";
}

bool Primitive::contains(const Eigen::Vector3d& p) const {
  switch (type) {
    case Type::Box:
      return (p.array() >= min.array() - kEps).all() && (p.array() <= max.array() + kEps).all();
    case Type::Pillar: {
      if (p.z() < base - kEps || p.z() > base + height + kEps) return false;
      const double r = radius + kEps;
      return (p.head<2>() - center).squaredNorm() <= r * r;
    }
    case Type::Wall:
    case Type::Doorway: {
      if (p.z() < base - kEps || p.z() > base + height + kEps) return false;
      const double length = (to - from).norm();
      const Eigen::Vector2d u = (to - from) / length;
      const Eigen::Vector2d r = p.head<2>() - from;
      const double along = r.dot(u), across = r.x() * u.y() - r.y() * u.x();
      if (along < -kEps || along > length + kEps || std::abs(across) > 0.5 * thickness + kEps) return false;
      if (type == Type::Doorway) {
        const double gap = (gap_center - from).dot(u);
        // The gap is open: strictly inside it is free (its edges belong to the wall).
        if (std::abs(along - gap) < 0.5 * gap_width - kEps) return false;
      }
      return true;
    }
  }
  return false;
}

void Primitive::bounding_box(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
  switch (type) {
    case Type::Box:
      *lo = min;
      *hi = max;
      return;
    case Type::Pillar:
      *lo = Eigen::Vector3d(center.x() - radius, center.y() - radius, base);
      *hi = Eigen::Vector3d(center.x() + radius, center.y() + radius, base + height);
      return;
    case Type::Wall:
    case Type::Doorway: {
      const Eigen::Vector2d u = (to - from).normalized();
      const Eigen::Vector2d half = 0.5 * thickness * Eigen::Vector2d(std::abs(u.y()), std::abs(u.x()));
      const Eigen::Vector2d a = from.cwiseMin(to) - half, b = from.cwiseMax(to) + half;
      *lo = Eigen::Vector3d(a.x(), a.y(), base);
      *hi = Eigen::Vector3d(b.x(), b.y(), base + height);
      return;
    }
  }
}

bool MapDescription::occupied(const Eigen::Vector3d& p) const {
  if ((p.array() < bounds_min.array() - kEps).any() || (p.array() > bounds_max.array() + kEps).any()) return false;
  if (floor && p.z() >= -floor_thickness - kEps && p.z() <= kEps) return true;
  for (const auto& prim : primitives)
    if (prim.contains(p)) return true;
  return false;
}

MapDescription parse_map_description(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream s;
    s << source << ":" << e.mark.line + 1 << ": not valid YAML (" << e.msg << ")";
    throw DescriptionError(s.str());
  }
  MapDescription d;
  d.source = source;
  Where top{source, "map"};
  if (!root.IsMap()) fail(top, root, "the description must be a YAML map with resolution, bounds and obstacles");
  only_keys(top, root, {"name", "description", "resolution", "bounds", "floor", "obstacles"});
  d.resolution = get_number({source, "resolution"}, root, "resolution", true, 0.0);
  if (!(d.resolution > 0.0) || d.resolution > 1.0) {
    std::ostringstream s;
    s << "'resolution' must be in (0, 1] m (got " << d.resolution << ")";
    fail({source, "resolution"}, root["resolution"], s.str());
  }
  const YAML::Node bounds = root["bounds"];
  Where wb{source, "bounds"};
  if (!bounds || !bounds.IsMap()) fail(wb, bounds ? bounds : root, "missing 'bounds: {min: [x, y, z], max: [x, y, z]}'");
  only_keys(wb, bounds, {"min", "max"});
  d.bounds_min = get_vector<3>(wb, bounds, "min");
  d.bounds_max = get_vector<3>(wb, bounds, "max");
  if (!((d.bounds_max - d.bounds_min).minCoeff() > 0.0)) fail(wb, bounds["max"], "'max' must be > 'min' in x, y and z");
  if (const YAML::Node floor = root["floor"]) {
    Where wf{source, "floor"};
    if (floor.IsScalar()) {
      bool on = false;
      try {
        on = floor.as<bool>();
      } catch (const YAML::Exception&) {
        fail(wf, floor, "'floor' must be true, false or {thickness: m} (got " + dump(floor) + ")");
      }
      d.floor = on;
    } else if (floor.IsMap()) {
      only_keys(wf, floor, {"thickness"});
      d.floor = true;
      d.floor_thickness = get_number(wf, floor, "thickness", false, d.floor_thickness);
      positive(wf, floor, "thickness", d.floor_thickness);
    } else {
      fail(wf, floor, "'floor' must be true, false or {thickness: m} (got " + dump(floor) + ")");
    }
  }
  if (d.floor && (d.bounds_min.z() > -0.5 * d.floor_thickness || d.bounds_max.z() < -0.5 * d.floor_thickness)) {
    std::ostringstream s;
    s << "the floor slab z in [" << -d.floor_thickness << ", 0] is outside the bounds (z from " << d.bounds_min.z()
      << " to " << d.bounds_max.z() << ")";
    fail({source, "floor"}, root["floor"], s.str());
  }
  const YAML::Node obstacles = root["obstacles"];
  if (obstacles) {
    if (!obstacles.IsSequence()) fail({source, "obstacles"}, obstacles, "'obstacles' must be a list");
    for (std::size_t i = 0; i < obstacles.size(); ++i) d.primitives.push_back(parse_primitive(source, obstacles[i], i));
  }
  if (d.primitives.empty() && !d.floor) fail(top, root, "nothing to build: no 'obstacles' and no 'floor'");
  // A primitive wholly outside the bounds is a mistake in the description.
  for (std::size_t i = 0; i < d.primitives.size(); ++i) {
    Eigen::Vector3d lo, hi;
    d.primitives[i].bounding_box(&lo, &hi);
    if ((hi.array() < d.bounds_min.array()).any() || (lo.array() > d.bounds_max.array()).any()) {
      std::ostringstream s;
      s << source << ":" << d.primitives[i].line << ": obstacles[" << i << "] ("
        << to_string(d.primitives[i].type) << "): lies entirely outside the bounds";
      throw DescriptionError(s.str());
    }
  }
  return d;
}

MapDescription load_map_description(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw DescriptionError(path + ": cannot open the map description");
  std::stringstream s;
  s << f.rdbuf();
  return parse_map_description(s.str(), path);
}

std::unique_ptr<octomap::OcTree> build_octree(const MapDescription& d, double resolution_override) {
  const double res = resolution_override > 0.0 ? resolution_override : d.resolution;
  auto tree = std::make_unique<octomap::OcTree>(res);
  const float occupied = tree->getClampingThresMaxLog();
  // Voxel index range of a box, clipped to the bounds: voxel k covers
  // [k res, (k+1) res], centre (k + 0.5) res (octomap's grid).
  auto range = [res](double lo, double hi, int* k0, int* k1) {
    *k0 = static_cast<int>(std::floor(lo / res - 0.5 - 1e-6)) - 1;
    *k1 = static_cast<int>(std::ceil(hi / res - 0.5 + 1e-6)) + 1;
  };
  auto fill = [&](const Eigen::Vector3d& lo_in, const Eigen::Vector3d& hi_in, const auto& inside) {
    const Eigen::Vector3d lo = lo_in.cwiseMax(d.bounds_min), hi = hi_in.cwiseMin(d.bounds_max);
    int x0, x1, y0, y1, z0, z1;
    range(lo.x(), hi.x(), &x0, &x1);
    range(lo.y(), hi.y(), &y0, &y1);
    range(lo.z(), hi.z(), &z0, &z1);
    for (int kz = z0; kz <= z1; ++kz)
      for (int ky = y0; ky <= y1; ++ky)
        for (int kx = x0; kx <= x1; ++kx) {
          const Eigen::Vector3d c((kx + 0.5) * res, (ky + 0.5) * res, (kz + 0.5) * res);
          if (!d.occupied(c) || !inside(c)) continue;
          octomap::OcTreeKey key;
          if (!tree->coordToKeyChecked(c.x(), c.y(), c.z(), key))
            throw DescriptionError(d.source + ": a voxel lies outside octomap's range at this resolution");
          tree->setNodeValue(key, occupied, /*lazy_eval=*/true);
        }
  };
  if (d.floor)
    fill(Eigen::Vector3d(d.bounds_min.x(), d.bounds_min.y(), -d.floor_thickness),
         Eigen::Vector3d(d.bounds_max.x(), d.bounds_max.y(), 0.0),
         [&](const Eigen::Vector3d& c) { return c.z() >= -d.floor_thickness - kEps && c.z() <= kEps; });
  for (const auto& p : d.primitives) {
    Eigen::Vector3d lo, hi;
    p.bounding_box(&lo, &hi);
    fill(lo, hi, [&p](const Eigen::Vector3d& c) { return p.contains(c); });
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

void write_octree(const octomap::OcTree& tree, const std::string& path) {
  const std::filesystem::path out(path);
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  const bool full = out.extension() == ".ot";
  bool ok;
  if (full) {
    ok = tree.write(path);
  } else {
    std::ofstream f(path, std::ios::binary);
    ok = f && tree.writeBinaryConst(f) && f.good();
  }
  if (!ok) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace safewalk::obstacles
