// Files that cannot be silently wrong: 500 seeded mutations (bit flips,
// truncations, insertions, duplicated lines) of the shipped maps, scenarios
// and server config, fed to their loaders in process, and a handful through
// the executables (safewalk-server --print-config, safewalk-sim --print-map).
//
// Each mutated file is refused with one line naming it, or it loads; what
// loads is compared with what the original loads:
//   - a map must have the original's resolution and voxels (the loaded
//     octree written back is the original's, byte for byte), except a
//     resolution changed inside the plausible range, which only a pin can
//     tell; with the original's sha256 pinned every mutation is refused;
//   - a scenario or config must be the original's content (the mutation hit
//     a comment or spacing), or differ only in scalar values: the YAML tree of
//     the mutated file has the original's shape (the same keys, the same list
//     lengths) and a reader cannot tell 0.5 from 0.4. Any other loaded
//     difference (a key or a list element gone or added) fails the test.
// No case may crash or hang: the loaders walk their input once (no loop
// depends on anything but the bytes left), and ctest's TIMEOUT on this test
// is the guard; nothing here measures time.
#include "file_bytes.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/sim/scenario.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace safewalk;
using safewalk::sim::Vec2;

namespace {

constexpr std::uint32_t kSeed = 20181;          // the mutations are the same at every run
constexpr int kMapMutations = 120;              // 40 per shipped map
constexpr int kScenarioMutations = 280;         // 40 per shipped scenario
constexpr int kConfigMutations = 100;           // of config/server.yaml
constexpr int kExecutableCases = 6;             // per executable
constexpr std::size_t kMaxInsertedBytes = 8;

enum class Mutation { BitFlip, Truncation, Insertion, DuplicatedLine };
constexpr std::array<const char*, 4> kMutationNames = {"bit flip", "truncation", "insertion", "duplicated line"};

using safewalk::test::read_bytes;
using safewalk::test::write_bytes;

std::string temp_dir() {
  const fs::path d = fs::path(SAFEWALK_BINARY_DIR) / "test_fuzz_files" / std::to_string(::getpid());
  fs::create_directories(d);
  return d.string();
}

// One mutation of `bytes` at a place in its first `span` bytes (all of them
// by default); never the same bytes: a flip, a cut or an insertion always
// changes them, a duplicated line adds one.
std::string mutate(const std::string& bytes, Mutation m, std::mt19937& rng, std::size_t span = 0) {
  const auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  std::string out = bytes;
  const std::size_t places = span == 0 ? out.size() : std::min(span, out.size());
  switch (m) {
    case Mutation::BitFlip: {
      out[pick(places)] ^= static_cast<char>(1u << pick(8));
      break;
    }
    case Mutation::Truncation:
      out.resize(pick(places));
      break;
    case Mutation::Insertion: {
      std::string insert(1 + pick(kMaxInsertedBytes), '\0');
      for (char& c : insert) c = static_cast<char>(pick(256));
      out.insert(pick(places + 1), insert);
      break;
    }
    case Mutation::DuplicatedLine: {
      std::vector<std::size_t> starts{0};
      for (std::size_t i = 0; i + 1 < places; ++i)
        if (out[i] == '\n') starts.push_back(i + 1);
      const std::size_t start = starts[pick(starts.size())];
      const std::size_t end = out.find('\n', start);
      const std::string line = out.substr(start, end == std::string::npos ? std::string::npos : end + 1 - start);
      out.insert(start, line);
      break;
    }
  }
  return out;
}

bool one_line_naming(const std::string& message, const std::string& path) {
  return !message.empty() && message.find('\n') == std::string::npos && message.find(path) != std::string::npos;
}

// ---- maps ---------------------------------------------------------------------

// The loaded octree written back: equal strings are equal maps (resolution,
// every node and its occupancy).
std::string content(const obstacles::ObstacleMap& map) {
  std::ostringstream s;
  map.octree().writeBinaryConst(s);
  return s.str();
}

// ---- YAML ---------------------------------------------------------------------

std::string exact(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

// Every field of a scenario but its file, as text.
std::string content(const sim::Scenario& s) {
  std::ostringstream o;
  const auto v2 = [&](const Vec2& v) { o << exact(v.x()) << "," << exact(v.y()) << " "; };
  o << s.name << " " << exact(s.duration) << " " << s.seed << " ";
  v2(s.start_com.position);
  v2(s.start_com.velocity);
  v2(s.start_com.acceleration);
  v2(s.start_support.position);
  o << exact(s.start_support.theta) << " " << static_cast<int>(s.start_support.side) << " "
    << exact(s.start_support.start_time) << " " << exact(s.start_support.duration) << " "
    << exact(s.start_step_elapsed) << "\ngoals";
  for (const auto& g : s.goals) {
    o << " " << exact(g.time) << " " << static_cast<int>(g.goal.mode) << " ";
    v2(g.goal.velocity);
    v2(g.goal.position);
    o << exact(g.goal.max_speed);
  }
  o << "\nmap " << s.map << " " << s.map_sha256 << "\npeople";
  for (const auto& p : s.people) {
    o << " " << p.id << " ";
    v2(p.position);
    v2(p.velocity);
    o << exact(p.radius);
  }
  if (const auto& g = s.generator) {
    o << "\ngenerator " << g->persons << " " << exact(g->speed) << " ";
    for (double a : g->area) o << exact(a) << " ";
    o << exact(g->lateral_std) << " " << exact(g->radius) << " " << g->seed << " ";
    v2(g->robot_position);
    o << exact(g->robot_radius);
  }
  o << "\nperception " << exact(s.perception.range) << " " << exact(s.perception.position_uncertainty) << " "
    << exact(s.perception.velocity_uncertainty) << "\n";
  return o.str();
}

// The shape of a YAML tree: its keys and list lengths, not its scalars
// (a null counts as a scalar: `key: #0.5` is a value edited to nothing).
std::string shape(const YAML::Node& n) {
  if (n.IsMap()) {
    std::map<std::string, std::string> items;
    for (const auto& kv : n) items[kv.first.IsScalar() ? kv.first.Scalar() : "?"] = shape(kv.second);
    std::string s = "{";
    for (const auto& [k, v] : items) s += k + ":" + v + ",";
    return s + "}";
  }
  if (n.IsSequence()) {
    std::string s = "[";
    for (const auto& e : n) s += shape(e) + ",";
    return s + "]";
  }
  return "s";
}

// The shape of a text, "" when yaml-cpp cannot read it as one document.
std::string shape_of(const std::string& text) {
  try {
    const auto docs = YAML::LoadAll(text);
    return docs.size() == 1 ? shape(docs.front()) : "";
  } catch (const YAML::Exception&) {
    return "";
  }
}

// What happened to the mutations of one kind of file.
struct Tally {
  int refused = 0;
  int identical = 0;
  int values_edited = 0;  // loaded, differing only in scalar values
  int pinned_refused = 0;
  std::map<std::string, int> by_mutation;  // "bit flip refused", ...
  std::string report(const char* what) const {
    std::ostringstream s;
    s << what << ": " << refused << " refused, " << identical << " identical, " << values_edited
      << " with values edited (same shape)";
    for (const auto& [k, n] : by_mutation) s << "; " << k << " " << n;
    return s.str();
  }
};

Mutation pick_mutation(std::mt19937& rng) {
  return static_cast<Mutation>(std::uniform_int_distribution<int>(0, 3)(rng));
}

// Runs `exe args...`, returns its exit status; stdout and stderr into files.
int run(const std::string& command, const std::string& out, const std::string& err) {
  const int status = std::system((command + " > " + out + " 2> " + err).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The YAML fuzz of one kind of file: `load` returns the content or throws
// the loader's error (its what() is checked).
template <typename Load>
Tally fuzz_yaml(const std::vector<std::string>& originals, int mutations, const std::string& ext, Load load,
                std::mt19937& rng) {
  Tally t;
  const std::string dir = temp_dir();
  for (int i = 0; i < mutations; ++i) {
    const std::string& original = originals[static_cast<std::size_t>(i) % originals.size()];
    const std::string bytes = read_bytes(original);
    const std::string expected = load(original);
    const Mutation m = pick_mutation(rng);
    const std::string mutated = mutate(bytes, m, rng);
    // The shipped scenarios name their maps as the build's ("corridor"), found
    // from any folder (resolve_map_path): the mutated file is a temporary one.
    const std::string path = dir + "/case" + std::to_string(i) + ext;
    write_bytes(path, mutated);
    const char* name = kMutationNames[static_cast<std::size_t>(m)];
    try {
      const std::string got = load(path);
      if (got == expected) {
        ++t.identical;
        ++t.by_mutation[std::string(name) + " identical"];
      } else {
        ++t.values_edited;
        ++t.by_mutation[std::string(name) + " values edited"];
        EXPECT_EQ(shape_of(mutated), shape_of(bytes))
            << original << " case " << i << " (" << name << ") loaded with another shape, unrefused:\n"
            << mutated;
      }
    } catch (const std::exception& e) {
      ++t.refused;
      ++t.by_mutation[std::string(name) + " refused"];
      EXPECT_TRUE(one_line_naming(e.what(), path)) << "case " << i << " (" << name << "): " << e.what();
    }
    fs::remove(path);
  }
  return t;
}

std::vector<std::string> shipped(const std::string& folder) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(SAFEWALK_SOURCE_DIR) / folder))
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(fuzz_Files, MutatedMapsAreRefusedOrLoadTheOriginal) {
  std::mt19937 rng(kSeed);
  Tally t;
  int res_edited = 0;
  const std::string dir = temp_dir();
  const std::vector<std::string> maps = {std::string(SAFEWALK_BINARY_DIR) + "/maps/corridor.bt",
                                         std::string(SAFEWALK_BINARY_DIR) + "/maps/doorway.bt",
                                         std::string(SAFEWALK_BINARY_DIR) + "/maps/hall.bt"};
  std::vector<std::string> expected;
  for (const auto& m : maps) expected.push_back(content(*obstacles::load_map(m)));
  for (int i = 0; i < kMapMutations; ++i) {
    const std::size_t which = static_cast<std::size_t>(i) % maps.size();
    const std::string bytes = read_bytes(maps[which]);
    const Mutation m = pick_mutation(rng);
    // Every other case in the text header (its comments, id, size, res).
    const std::size_t header = bytes.find("\ndata\n") + std::strlen("\ndata\n");
    const std::string mutated = mutate(bytes, m, rng, i % 2 ? header : 0);
    const std::string path = dir + "/case" + std::to_string(i) + ".bt";
    write_bytes(path, mutated);
    const char* name = kMutationNames[static_cast<std::size_t>(m)];
    try {
      const auto map = obstacles::load_map(path);
      const double original_res = obstacles::load_map(maps[which])->resolution();
      if (content(*map) == expected[which]) {
        ++t.identical;
        ++t.by_mutation[std::string(name) + " identical"];
      } else {
        // Only the resolution may differ (the node stream is checked whole),
        // and the map then loads with the original's node count.
        EXPECT_NE(map->resolution(), original_res) << path << " (" << name << ") loaded other voxels";
        EXPECT_EQ(map->octree().size(), obstacles::load_map(maps[which])->octree().size());
        ++res_edited;
        ++t.values_edited;
        ++t.by_mutation[std::string(name) + " resolution edited"];
      }
    } catch (const obstacles::MapError& e) {
      ++t.refused;
      ++t.by_mutation[std::string(name) + " refused"];
      EXPECT_TRUE(one_line_naming(e.what(), path)) << "case " << i << " (" << name << "): " << e.what();
    }
    // Pinned to the original's digest, every mutation is refused.
    obstacles::MapOptions pinned;
    pinned.sha256 = obstacles::file_sha256(maps[which]);
    try {
      (void)obstacles::load_map(path, pinned);
      ADD_FAILURE() << path << " (" << name << ") loaded despite the pin";
    } catch (const obstacles::MapError& e) {
      ++t.pinned_refused;
      EXPECT_TRUE(one_line_naming(e.what(), path)) << e.what();
    }
  }
  std::printf("%s; resolution edited in range (only a pin tells): %d; refused when pinned: %d of %d\n",
              t.report("maps").c_str(), res_edited, t.pinned_refused, kMapMutations);
  EXPECT_EQ(t.pinned_refused, kMapMutations);
  EXPECT_GT(t.refused, kMapMutations / 2);  // the checks see most mutations without a pin
  EXPECT_GT(t.identical, 0);                // some hit a header comment
}

TEST(fuzz_Files, MutatedScenariosAreRefusedOrLoadTheOriginalsShape) {
  std::mt19937 rng(kSeed + 1);
  const planner::RobotParams robot;
  // The content, and the scenario's map resolved and loaded when it names one.
  const auto load = [&](const std::string& path) {
    const sim::Scenario s = sim::load_scenario(path);
    std::string c = content(s);
    if (const auto map = sim::load_scenario_map(s, robot)) c += content(*map);
    return c;
  };
  const Tally t = fuzz_yaml(shipped("config/scenarios"), kScenarioMutations, ".yaml", load, rng);
  std::printf("%s\n", t.report("scenarios").c_str());
  EXPECT_GT(t.refused, 0);
}

TEST(fuzz_Files, MutatedServerConfigsAreRefusedOrLoadTheOriginalsShape) {
  std::mt19937 rng(kSeed + 2);
  const auto load = [](const std::string& path) { return planner::to_yaml(planner::load_config(path)); };
  const Tally t = fuzz_yaml({std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml"}, kConfigMutations, ".yaml",
                            load, rng);
  std::printf("%s\n", t.report("server config").c_str());
  EXPECT_GT(t.refused, 0);
}

// A handful through the executables: each refuses exactly what its loader
// refuses, with exit status 1 and one line on stderr holding the loader's
// message (which names the file); what the loader takes, it takes (exit 0).
TEST(fuzz_Files, TheExecutablesRefuseWhatTheLoadersRefuse) {
#if !defined(SAFEWALK_SERVER_EXE) || !defined(SAFEWALK_SIM_EXE)
  GTEST_SKIP() << "built without DDS: no safewalk-server / safewalk-sim";
#else
  std::mt19937 rng(kSeed + 3);
  const std::string dir = temp_dir();
  struct Tool {
    const char* exe;
    const char* args;  // before the file
    std::string original;
    bool scenario;
  };
  const std::vector<Tool> tools = {
      {SAFEWALK_SERVER_EXE, "--print-config --config", std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml", false},
      {SAFEWALK_SIM_EXE, "--print-map --scenario", std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/corridor.yaml",
       true}};
  for (const Tool& tool : tools) {
    const std::string bytes = read_bytes(tool.original);
    int refused = 0;
    for (int i = -1; i < kExecutableCases; ++i) {  // -1: the original, copied
      const Mutation m = pick_mutation(rng);
      const std::string path = dir + "/exe" + std::to_string(i) + ".yaml";
      write_bytes(path, i < 0 ? bytes : mutate(bytes, m, rng));
      std::string in_process;
      try {
        if (tool.scenario)
          (void)sim::resolve_scenario_map(sim::load_scenario(path));
        else
          (void)planner::load_config(path);
      } catch (const std::exception& e) {
        in_process = e.what();
      }
      const std::string out = dir + "/out", err = dir + "/err";
      const int status = run(std::string(tool.exe) + " " + tool.args + " " + path, out, err);
      const std::string message = read_bytes(err);
      if (in_process.empty()) {
        EXPECT_EQ(status, 0) << path << ": " << message;
      } else {
        ++refused;
        EXPECT_EQ(status, 1) << path;
        EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
        EXPECT_NE(message.find(in_process), std::string::npos) << "expected '" << in_process << "' in: " << message;
      }
      fs::remove(path);
    }
    std::printf("%s: %d of %d mutations refused\n", tool.exe, refused, kExecutableCases);
  }
#endif
}
