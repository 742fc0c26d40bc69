// Map descriptions (YAML) -> OctoMap (map_description.hpp, docs/obstacles.md).
#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"

#include "safewalk/yaml/reader.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace safewalk::obstacles {

namespace {

constexpr double kEps = 1e-9;  // m, boundaries of primitives are inclusive within this

constexpr const char* kTopLabel = "map";  // FileLine label of the description's top level

Eigen::Vector2d vec2(const yaml::Map& m, const char* key) {
  const auto v = m.numbers<2>(key);
  return Eigen::Vector2d(v[0], v[1]);
}

Eigen::Vector3d vec3(const yaml::Map& m, const char* key) {
  const auto v = m.numbers<3>(key);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

std::string list_text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

Primitive parse_primitive(const yaml::Map& element, std::size_t index) {
  Primitive p;
  p.line = element.line();
  const std::string t = element.text("type");
  p.name = element.text("name", "");
  const yaml::Map m = element.labelled("obstacles[" + std::to_string(index) + "] (" + t +
                                      (p.name.empty() ? "" : " '" + p.name + "'") + ")");
  const yaml::Range positive = yaml::above(0.0);
  if (t == "wall" || t == "doorway") {
    p.type = t == "wall" ? Primitive::Type::Wall : Primitive::Type::Doorway;
    p.from = vec2(m, "from");
    p.to = vec2(m, "to");
    p.thickness = m.number("thickness", positive);
    p.base = m.number("base", yaml::finite(), 0.0);  // before the required height: a misspelt
    p.height = m.number("height", positive);         // height is then refused with every field listed
    const double length = (p.to - p.from).norm();
    if (!(length > 0.0)) m.fail("to", "'from' and 'to' must differ");
    if (p.type == Primitive::Type::Doorway) {
      p.gap_center = vec2(m, "gap_center");
      p.gap_width = m.number("gap_width", positive);
      const Eigen::Vector2d u = (p.to - p.from) / length;
      const Eigen::Vector2d r = p.gap_center - p.from;
      const double along = r.dot(u), across = std::abs(r.x() * u.y() - r.y() * u.x());
      if (across > 0.5 * p.thickness + kEps) {
        std::ostringstream s;
        s << "'gap_center' must lie on the wall (it is " << across << " m off its centre line)";
        m.fail("gap_center", s.str());
      }
      if (along - 0.5 * p.gap_width < -kEps || along + 0.5 * p.gap_width > length + kEps) {
        std::ostringstream s;
        s << "the gap [" << along - 0.5 * p.gap_width << ", " << along + 0.5 * p.gap_width
          << "] m along the wall must lie within the wall's length " << length << " m";
        m.fail("gap_width", s.str());
      }
    }
  } else if (t == "box") {
    p.type = Primitive::Type::Box;
    const bool corners = m.has("min") || m.has("max"), centred = m.has("center") || m.has("size");
    if (corners == centred) m.fail("give either 'min' and 'max' or 'center' and 'size'");
    if (corners) {
      p.min = vec3(m, "min");
      p.max = vec3(m, "max");
    } else {
      const Eigen::Vector3d c = vec3(m, "center"), s = vec3(m, "size");
      if (!(s.minCoeff() > 0.0)) m.fail("size", "'size' must be > 0 in x, y and z (got " + list_text(s) + ")");
      p.min = c - 0.5 * s;
      p.max = c + 0.5 * s;
    }
    if (!((p.max - p.min).minCoeff() > 0.0)) m.fail(corners ? "max" : "size", "'max' must be > 'min' in x, y and z");
  } else if (t == "pillar") {
    p.type = Primitive::Type::Pillar;
    p.center = vec2(m, "center");
    p.radius = m.number("radius", positive);
    p.base = m.number("base", yaml::finite(), 0.0);
    p.height = m.number("height", positive);
  } else {
    m.fail("type", "unknown type '" + t + "' (expected wall, box, pillar or doorway)");
  }
  return p;
}

MapDescription parse(const yaml::Document& doc, const std::string& source) {
  MapDescription d;
  d.source = source;
  if (!doc.is_map())
    throw DescriptionError(source + ": " + kTopLabel +
                           ": the description must be a YAML map with resolution, bounds and obstacles");
  const yaml::Map root = doc.root().labelled(kTopLabel);
  root.allow("name");
  root.allow("description");
  d.resolution = root.number("resolution", yaml::closed(kMinMapResolution, kMaxMapResolution, "m"));
  if (!root.is_map("bounds")) {
    if (root.has("bounds")) root.fail("bounds", "'bounds' must be {min: [x, y, z], max: [x, y, z]}");
    throw DescriptionError(source + ":" + std::to_string(root.line()) +
                           ": bounds: missing 'bounds: {min: [x, y, z], max: [x, y, z]}'");
  }
  const yaml::Map bounds = root.map("bounds");
  d.bounds_min = vec3(bounds, "min");
  d.bounds_max = vec3(bounds, "max");
  if (!((d.bounds_max - d.bounds_min).minCoeff() > 0.0)) bounds.fail("max", "'max' must be > 'min' in x, y and z");
  if (root.is_map("floor")) {
    d.floor = true;
    d.floor_thickness = root.map("floor").number("thickness", yaml::above(0.0), d.floor_thickness);
  } else {
    d.floor = root.boolean("floor", false);
  }
  if (d.floor && (d.bounds_min.z() > -0.5 * d.floor_thickness || d.bounds_max.z() < -0.5 * d.floor_thickness)) {
    std::ostringstream s;
    s << "the floor slab z in [" << -d.floor_thickness << ", 0] is outside the bounds (z from " << d.bounds_min.z()
      << " to " << d.bounds_max.z() << ")";
    root.fail("floor", s.str());
  }
  if (const auto obstacles = root.optional_list("obstacles"))
    for (std::size_t i = 0; i < obstacles->size(); ++i) d.primitives.push_back(parse_primitive(obstacles->map(i), i));
  doc.finish();
  if (d.primitives.empty() && !d.floor) root.fail("nothing to build: no 'obstacles' and no 'floor'");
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
  try {
    return parse(yaml::Document(yaml_text, source, yaml::Style::FileLine), source);
  } catch (const yaml::Error& e) {
    throw DescriptionError(e.what());
  }
}

MapDescription load_map_description(const std::string& path) {
  try {
    return parse(yaml::Document::load(path, path, yaml::Style::FileLine), path);
  } catch (const yaml::Error& e) {
    throw DescriptionError(e.what());
  }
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
