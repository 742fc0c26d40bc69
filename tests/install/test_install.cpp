// The installed package as a user sees it:
// - `cmake --install` to a temporary prefix, examples/ configured and built
//   against it (find_package(safewalk CONFIG REQUIRED)), the installed
//   safewalk-server started with no --config or --qos (it finds its data
//   under the prefix), the example robot walking a few seconds against it;
// - a program compiled with `pkg-config --cflags --libs safewalk` and
//   installed into the prefix's bin/: it finds the prefix's qos.xml;
// - a parent project adding the source tree with add_subdirectory, built up
//   to a program linking safewalk::client.
#include "dds_test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using safewalk::test::ChildProcess;

namespace {

constexpr auto kBuildTimeout = std::chrono::minutes(8);  // configure or build of a small project
constexpr auto kRunTimeout = std::chrono::seconds(60);   // the example's walk (lockstep: well under a second)

struct Outcome {
  int status = -1;  // exit status, -1 when killed or timed out
  std::string out, err;
};

Outcome run(const std::string& program, const std::vector<std::string>& args,
        std::chrono::milliseconds timeout = kBuildTimeout) {
  ChildProcess p(program, args);
  Outcome r;
  const auto status = p.wait_exit(timeout);
  r.out = p.stdout_text();
  r.err = p.stderr_text();
  if (status && WIFEXITED(*status)) r.status = WEXITSTATUS(*status);
  return r;
}

std::string describe(const std::string& what, const Outcome& r) {
  return what + ": exit " + std::to_string(r.status) + "\n--- stdout (end)\n" +
         r.out.substr(r.out.size() > 3000 ? r.out.size() - 3000 : 0) + "\n--- stderr (end)\n" +
         r.err.substr(r.err.size() > 3000 ? r.err.size() - 3000 : 0);
}

std::vector<std::string> launcher_args() {
  std::vector<std::string> a{std::string("-DCMAKE_CXX_COMPILER=") + SAFEWALK_CXX, "-DCMAKE_BUILD_TYPE=Release"};
  if (*SAFEWALK_CCACHE) a.push_back(std::string("-DCMAKE_CXX_COMPILER_LAUNCHER=") + SAFEWALK_CCACHE);
  return a;
}

// The build installed once per process into <scratch>/prefix.
const fs::path& installed_prefix() {
  static const fs::path prefix = [] {
    const fs::path p = fs::path(SAFEWALK_SCRATCH) / "prefix";
    fs::remove_all(p);
    const Outcome r = run(SAFEWALK_CMAKE, {"--install", SAFEWALK_BINARY_DIR, "--prefix", p.string()});
    if (r.status != 0) throw std::runtime_error(describe("cmake --install", r));
    return p;
  }();
  return prefix;
}

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

}  // namespace

TEST(install_package, installs_the_libraries_headers_executables_and_data) {
  const fs::path& p = installed_prefix();
  for (const char* f :
       {"lib/libsafewalk_client.a", "lib/libsafewalk_idl.a", "lib/libsafewalk_paths.a",
        "include/safewalk/client/node.hpp", "include/safewalk/client/robot.hpp", "include/safewalk/idl/safewalk.h",
        "include/safewalk/idl/safewalkPubSubTypes.h", "include/safewalk/planner/types.hpp",
        "include/safewalk/planner/step_end.hpp",
        "include/safewalk/version.hpp", "include/safewalk/paths/data_dir.hpp", "bin/safewalk-server",
        "bin/safewalk-sim", "bin/safewalk-eval", "bin/safewalk-listen", "bin/safewalk-bridge", "bin/safewalk-ros2-bridge", "bin/safewalk-mapgen",
        "share/safewalk/qos.xml", "share/safewalk/server.yaml", "share/safewalk/idl/safewalk.idl",
        "share/safewalk/maps/corridor.bt", "share/safewalk/maps/corridor.yaml", "share/safewalk/scenarios/crowd.yaml",
        "lib/cmake/safewalk/safewalkConfig.cmake", "lib/cmake/safewalk/safewalkConfigVersion.cmake",
        "lib/cmake/safewalk/safewalkTargets.cmake", "lib/pkgconfig/safewalk.pc"})
    EXPECT_TRUE(fs::exists(p / f)) << f;
  for (const char* f : {"bin/safewalk-bench-solver", "bin/safewalk-bench-dds", "bin/test_dds_client"})
    EXPECT_FALSE(fs::exists(p / f)) << f;
  // The installed server's default config is the prefix's, not the source tree's.
  const Outcome help = run((p / "bin/safewalk-server").string(), {"--help"}, 10s);
  EXPECT_NE(help.out.find((p / "share/safewalk/server.yaml").string()), std::string::npos) << help.out;
}

// examples/ against the prefix; the installed server finds its own data.
TEST(install_package, the_example_robot_walks_against_the_installed_server) {
  const fs::path& p = installed_prefix();
  const fs::path build = fs::path(SAFEWALK_SCRATCH) / "examples-build";
  fs::remove_all(build);
  std::vector<std::string> configure{"-S", std::string(SAFEWALK_SOURCE_DIR) + "/examples", "-B", build.string(),
                                     "-DCMAKE_PREFIX_PATH=" + p.string()};
  for (auto& a : launcher_args()) configure.push_back(a);
  const Outcome c = run(SAFEWALK_CMAKE, configure);
  ASSERT_EQ(c.status, 0) << describe("configure examples/", c);
  const Outcome b = run(SAFEWALK_CMAKE, {"--build", build.string(), "-j2"});
  ASSERT_EQ(b.status, 0) << describe("build examples/", b);

  const int domain = safewalk::test::private_domain_id();
  ChildProcess server((p / "bin/safewalk-server").string(), {"--domain", std::to_string(domain)});
  const Outcome robot = run((build / "minimal_robot").string(), {"--domain", std::to_string(domain), "--walk", "3"},
                        kRunTimeout);
  ASSERT_EQ(robot.status, 0) << describe("minimal_robot", robot) << "\n--- server stderr\n" << server.stderr_text();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(robot.out, m,
                                std::regex(R"(minimal_robot: (\d+) plans, walked ([-0-9.]+) m forward, (\d+) steps)")))
      << robot.out;
  EXPECT_GE(std::stoi(m[1]), 50);  // 3 s walking + 3 s stopping, one plan per 0.1 s
  EXPECT_GT(std::stod(m[2]), 0.3); // 3 s at 0.3 m/s, less the start
  EXPECT_GE(std::stoi(m[3]), 2);   // it switched feet
  EXPECT_EQ(robot.out.find("PLAN_INVALID_INPUT"), std::string::npos) << robot.out;

  server.signal(SIGTERM);
  const auto status = server.wait_exit(10s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << server.stderr_text();
}

// A program compiled and linked with pkg-config's flags alone; installed
// beside safewalk-server, it finds the prefix's data directory.
TEST(install_package, pkg_config_compiles_and_links_a_client) {
  const fs::path& p = installed_prefix();
  const fs::path dir = fs::path(SAFEWALK_SCRATCH) / "pkg-config";
  write_file(dir / "client.cpp", R"(#include "safewalk/client/node.hpp"
#include "safewalk/client/robot.hpp"
#include <cstdio>
int main() {
  safewalk::WalkPlan plan;  // no samples
  std::printf("%s %d\n", safewalk::client::default_qos_file(), safewalk::client::has_samples(plan) ? 1 : 0);
  return 0;
}
)");
  const fs::path exe = p / "bin/pkg_config_client";
  const std::string command = "PKG_CONFIG_PATH='" + (p / "lib/pkgconfig").string() + "' && export PKG_CONFIG_PATH && " +
                              SAFEWALK_CXX + " -std=c++17 '" + (dir / "client.cpp").string() + "' -o '" +
                              exe.string() + "' $(" + SAFEWALK_PKG_CONFIG + " --cflags --libs safewalk)";
  const Outcome build = run("/bin/sh", {"-c", command});
  ASSERT_EQ(build.status, 0) << describe(command, build);
  const Outcome r = run(exe.string(), {}, 10s);
  ASSERT_EQ(r.status, 0) << describe("pkg_config_client", r);
  EXPECT_EQ(r.out, (p / "share/safewalk/qos.xml").string() + " 0\n");
  fs::remove(exe);
}

// add_subdirectory(<source tree>) from a parent project: configured, and a
// program linking safewalk::client built (the rest of safewalk is not built).
TEST(install_package, a_parent_project_adds_the_source_tree) {
  const fs::path dir = fs::path(SAFEWALK_SCRATCH) / "parent";
  fs::remove_all(dir);
  write_file(dir / "src/CMakeLists.txt", std::string(R"(cmake_minimum_required(VERSION 3.22)
project(parent LANGUAGES CXX)
add_subdirectory()") + SAFEWALK_SOURCE_DIR + R"( safewalk)
if(SAFEWALK_BUILD_TESTS OR SAFEWALK_BUILD_BENCH OR SAFEWALK_INSTALL)
  message(FATAL_ERROR "tests, benchmarks or install rules on in a subproject")
endif()
add_executable(app app.cpp)
target_link_libraries(app PRIVATE safewalk::client)
)");
  write_file(dir / "src/app.cpp", R"(#include "safewalk/client/robot.hpp"
int main() { return safewalk::client::has_samples(safewalk::WalkPlan()) ? 1 : 0; }
)");
  std::vector<std::string> configure{"-S", (dir / "src").string(), "-B", (dir / "build").string()};
  for (auto& a : launcher_args()) configure.push_back(a);
  const Outcome c = run(SAFEWALK_CMAKE, configure);
  ASSERT_EQ(c.status, 0) << describe("configure the parent", c);
  const Outcome b = run(SAFEWALK_CMAKE, {"--build", (dir / "build").string(), "--target", "app", "-j2"});
  ASSERT_EQ(b.status, 0) << describe("build the parent's app", b);
  const Outcome r = run((dir / "build/app").string(), {}, 10s);
  EXPECT_EQ(r.status, 0) << describe("app", r);
}
