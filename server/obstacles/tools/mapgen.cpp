// safewalk-mapgen: builds an OctoMap (.bt or .ot) from a readable map
// description (config/maps/*.yaml; format in docs/obstacles.md).
//
//   safewalk-mapgen --in config/maps/corridor.yaml --out build/maps/corridor.bt [--resolution 0.05]
//                   [--occupancy corridor.json]
//
// --occupancy also writes the xy footprint of the obstacle voxels (default
// MapOptions) as JSON (footprint.hpp), e.g. for scripts/plot_run.py.
//
// Prints one line with what it wrote, then the file's SHA-256 as
//   sha256 <64 hex digits>  <out>
// (sha256sum's format): the digest a server config or a scenario pins with
// `map_sha256:` beside `map:` (docs/obstacles.md). On a bad description or an
// unwritable output prints one line naming the file, line and field, and
// exits 1.
#include "safewalk/obstacles/footprint.hpp"
#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"

#include "safewalk/cli.hpp"
#include <octomap/OcTree.h>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"safewalk-mapgen: build an OctoMap from a map description (walls, boxes, pillars, doorways)"};
  std::string in, out, occupancy;
  double resolution = 0.0;
  bool check = true;
  app.add_option("--in", in, "map description (YAML)")->required();
  app.add_option("--out", out, "output OctoMap: .bt (binary) or .ot (full)")->required();
  app.add_option("--resolution", resolution, "leaf voxel size, m (default: the description's)")
      ->check(CLI::Range(safewalk::obstacles::kMinMapResolution, safewalk::obstacles::kMaxMapResolution));
  app.add_option("--occupancy", occupancy, "also write the xy footprint of the obstacle voxels (JSON)");
  app.add_flag("!--no-check", check, "do not reload the written map with load_map");
  safewalk::cli::add_version_flag(app, "safewalk-mapgen");
  if (const auto done = safewalk::cli::parse(app, argc, argv)) return *done;
  try {
    const auto description = safewalk::obstacles::load_map_description(in);
    const auto tree = safewalk::obstacles::build_octree(description, resolution);
    std::size_t voxels = 0;
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      const double n = it.getSize() / tree->getResolution();
      voxels += static_cast<std::size_t>(n * n * n + 0.5);
    }
    if (voxels == 0) throw std::runtime_error(in + ": no voxel inside the bounds: nothing to write");
    safewalk::obstacles::write_octree(*tree, out);
    std::cout << "safewalk-mapgen: " << out << ": " << description.primitives.size() << " primitives, " << voxels
              << " occupied voxels at " << tree->getResolution() << " m";
    if (check || !occupancy.empty()) {
      // The map must load as the planner will load it (default MapOptions).
      const auto map = safewalk::obstacles::load_map(out);
      std::cout << ", " << map->obstacle_voxels() << " above the floor";
      if (!occupancy.empty()) {
        const auto footprint = safewalk::obstacles::obstacle_footprint(*map);
        safewalk::obstacles::write_footprint_json(footprint, occupancy, out);
        std::cout << ", footprint " << footprint.occupied_cells() << " cells in " << occupancy;
      }
    }
    std::cout << "\n" << "sha256 " << safewalk::obstacles::file_sha256(out) << "  " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "safewalk-mapgen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
