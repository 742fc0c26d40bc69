#include "safewalk/obstacles/footprint.hpp"

#include "map_data.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <stdexcept>

namespace safewalk::obstacles {

namespace {

// Shortest round-trip text of a double (what the run logs use).
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::size_t Footprint::occupied_cells() const {
  return static_cast<std::size_t>(std::count_if(occupied.begin(), occupied.end(), [](std::uint8_t v) { return v != 0; }));
}

Footprint obstacle_footprint(const ObstacleMap& map) {
  const FootprintGrid& g = map.data().grid;
  Footprint f;
  f.resolution = g.res;
  f.origin = Eigen::Vector2d(g.x0, g.y0);
  f.width = g.nx;
  f.height = g.ny;
  f.occupied = g.occupied;
  return f;
}

void write_footprint_json(const Footprint& f, const std::string& path, const std::string& source) {
  const auto parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "{\"resolution\": " << number(f.resolution) << ", \"origin\": [" << number(f.origin.x()) << ", "
      << number(f.origin.y()) << "], \"width\": " << f.width << ", \"height\": " << f.height
      << ", \"source\": " << quoted(source) << ", \"occupied_cells\": " << f.occupied_cells() << ",\n \"data\": [";
  for (std::size_t k = 0; k < f.occupied.size(); ++k) {
    if (k != 0) out << (k % static_cast<std::size_t>(std::max(f.width, 1)) == 0 ? ",\n  " : ",");
    out << (f.occupied[k] != 0 ? 1 : 0);
  }
  out << "]}\n";
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace safewalk::obstacles
