// Files cut short and pinned maps:
//   - a scenario cut exactly at a line end: refused when its last key is
//     left without its block, and every such cut of a file framed by the
//     YAML document markers '---' ... '...' is refused, while the whole
//     framed file loads as the unframed one; the cuts an unframed file
//     cannot tell are counted and printed (safewalk::yaml::Document::load);
//   - safewalk-server hashes a pinned map once: ServerApp leaves the pin to
//     the map's loading (the map loader's refusal, not the config's), while
//     --print-config's load_server_config checks it at the key's line.
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/service/server_app.hpp"
#include "safewalk/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string scratch_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("safewalk-files-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// "" when the scenario text loads, else the refusal.
std::string refusal_of_scenario(const std::string& text, const std::string& name) {
  try {
    (void)safewalk::sim::load_scenario(scratch_file(name, text));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Every proper prefix of `text` that ends at a line end and has some content.
std::vector<std::string> line_end_cuts(const std::string& text) {
  std::vector<std::string> cuts;
  for (std::size_t i = 0; i + 1 < text.size(); ++i)
    if (text[i] == '\n') cuts.push_back(text.substr(0, i + 1));
  return cuts;
}

const std::string kScenario = std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/crossing.yaml";

}  // namespace

TEST(files, AScenarioWhoseLastKeyLostItsBlockIsRefused) {
  const std::string text = "name: cut\nduration: 5.0\ngoal:\n";
  const std::string why = refusal_of_scenario(text, "dangling.yaml");
  EXPECT_NE(why.find("the last key 'goal' has no value: the file may be truncated"), std::string::npos) << why;
  EXPECT_NE(why.find("(line 3)"), std::string::npos) << why;
  // An absent value at the end, written explicitly, is not a cut.
  EXPECT_EQ(refusal_of_scenario("name: whole\nduration: 5.0\ngoal: ~\n", "explicit_null.yaml"), "");
}

TEST(files, EveryLineEndCutOfAFramedScenarioIsRefused) {
  // The shipped files are framed by '---' ... '...', so that a cut at a line
  // end is told from a whole file; the same scenario unframed is not.
  const std::string framed = read_text(kScenario);
  ASSERT_FALSE(framed.empty()) << kScenario;
  ASSERT_NE(framed.find("\n---\n"), std::string::npos) << kScenario << " is not framed";
  ASSERT_EQ(framed.substr(framed.size() - 4), "...\n") << kScenario << " is not framed";
  std::string body = framed;
  body.erase(body.find("\n---\n") + 1, 4);
  body.erase(body.size() - 4);
  // The whole unframed file is the same scenario as the framed one.
  const auto shipped = safewalk::sim::load_scenario(kScenario);
  const auto plain = safewalk::sim::load_scenario(scratch_file("plain.yaml", body));
  EXPECT_EQ(plain.name, shipped.name);
  EXPECT_EQ(plain.duration, shipped.duration);
  EXPECT_EQ(plain.people.size(), shipped.people.size());
  EXPECT_EQ(plain.goals.size(), shipped.goals.size());

  int framed_refused = 0, plain_refused = 0, framed_cuts = 0, plain_cuts = 0;
  for (const std::string& cut : line_end_cuts(framed)) {
    ++framed_cuts;
    const std::string why = refusal_of_scenario(cut, "framed_cut.yaml");
    if (!why.empty()) ++framed_refused;
    EXPECT_FALSE(why.empty()) << "a framed file cut after " << cut.size() << " bytes loads";
  }
  for (const std::string& cut : line_end_cuts(body)) {
    ++plain_cuts;
    if (!refusal_of_scenario(cut, "plain_cut.yaml").empty()) ++plain_refused;
  }
  std::printf("[ files ] %s cut at each line end: %d of %d cuts refused unframed, %d of %d framed by '---' ... '...'\n",
              fs::path(kScenario).filename().c_str(), plain_refused, plain_cuts, framed_refused, framed_cuts);
  EXPECT_EQ(framed_refused, framed_cuts);
  EXPECT_LT(plain_refused, plain_cuts);  // the frame is what tells the cuts
}

// A pin that does not match: ServerApp refuses it with the map loader's
// message (the bytes parsed were hashed, the config's check was not run
// before them), --print-config's loading with the config's message.
TEST(files, TheServerHashesAPinnedMapOnce) {
  const std::string map = safewalk::obstacles::resolve_map_path("corridor");
  const std::string actual = safewalk::obstacles::file_sha256(map);
  const std::string wrong(64, '0');
  safewalk::service::ServerOptions options;
  options.config_file = scratch_file("pinned.yaml", "map: " + map + "\nmap_sha256: " + wrong + "\n");

  std::string server_refusal;
  try {
    safewalk::service::ServerApp app(options);
  } catch (const std::exception& e) {
    server_refusal = e.what();
  }
  EXPECT_EQ(server_refusal, "map '" + map + "': sha256 " + actual + " is not the pinned " + wrong);

  std::string print_refusal;
  try {
    (void)safewalk::service::load_server_config(options);
  } catch (const std::exception& e) {
    print_refusal = e.what();
  }
  EXPECT_NE(print_refusal.find("key 'map_sha256': expected the SHA-256 of map"), std::string::npos) << print_refusal;
  // Deferred, the pin's form is still checked, its digest is not.
  EXPECT_NO_THROW((void)safewalk::service::load_server_config(options, safewalk::planner::MapPin::Defer));
  options.config_file = scratch_file("short_pin.yaml", "map: " + map + "\nmap_sha256: abc\n");
  EXPECT_THROW((void)safewalk::service::load_server_config(options, safewalk::planner::MapPin::Defer),
               safewalk::planner::ConfigError);
}
