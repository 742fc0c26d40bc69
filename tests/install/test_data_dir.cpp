// safewalk::paths::find_data_dir: the rules in their order, on folders made
// here ($SAFEWALK_DATA_DIR, installed beside the executable, the source
// tree, the configured install prefix, the fallback).
#include "safewalk/paths/data_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace fs = std::filesystem;
using safewalk::paths::DataDirRule;
using safewalk::paths::find_data_dir;

namespace {

struct Tree {
  fs::path root = fs::temp_directory_path() / ("safewalk-data-dir-" + std::to_string(getpid()));
  fs::path prefix = root / "prefix";
  fs::path exe = prefix / "bin/safewalk-server";
  fs::path installed = prefix / "share/safewalk";
  fs::path source = root / "source/config";
  fs::path other_exe = root / "elsewhere/bin/robot";
  Tree() {
    fs::create_directories(installed);
    fs::create_directories(exe.parent_path());
    fs::create_directories(source);
    fs::create_directories(other_exe.parent_path());
  }
  ~Tree() { fs::remove_all(root); }
};

}  // namespace

TEST(paths_data_dir, the_environment_wins) {
  Tree t;
  const auto d = find_data_dir("/somewhere/data/", t.exe.string(), t.source.string(), t.installed.string());
  EXPECT_EQ(d.rule, DataDirRule::Environment);
  EXPECT_EQ(d.path, "/somewhere/data");
}

TEST(paths_data_dir, an_installed_executable_uses_its_prefix) {
  Tree t;
  const auto d = find_data_dir("", t.exe.string(), t.source.string(), "/nonexistent");
  EXPECT_EQ(d.rule, DataDirRule::Installed);
  EXPECT_EQ(d.path, t.installed.string());
}

TEST(paths_data_dir, elsewhere_the_source_tree_then_the_install_prefix) {
  Tree t;
  auto d = find_data_dir(nullptr, t.other_exe.string(), t.source.string(), t.installed.string());
  EXPECT_EQ(d.rule, DataDirRule::SourceTree);
  EXPECT_EQ(d.path, t.source.string());
  d = find_data_dir(nullptr, t.other_exe.string(), (t.root / "gone").string(), t.installed.string());
  EXPECT_EQ(d.rule, DataDirRule::InstallPrefix);
  EXPECT_EQ(d.path, t.installed.string());
  d = find_data_dir(nullptr, t.other_exe.string(), (t.root / "gone").string(), (t.root / "none").string());
  EXPECT_EQ(d.rule, DataDirRule::Fallback);
  EXPECT_EQ(d.path, (t.root / "gone").string());
}

// This test executable runs from the build tree: the source tree's config/.
TEST(paths_data_dir, the_build_tree_uses_the_source_config) {
  if (std::getenv("SAFEWALK_DATA_DIR")) GTEST_SKIP() << "$SAFEWALK_DATA_DIR is set";
  EXPECT_EQ(safewalk::paths::data_dir().rule, DataDirRule::SourceTree);
  EXPECT_EQ(fs::path(safewalk::paths::qos_file()), fs::path(SAFEWALK_SOURCE_DIR) / "config/qos.xml");
  EXPECT_EQ(fs::path(safewalk::paths::server_config_file()), fs::path(SAFEWALK_SOURCE_DIR) / "config/server.yaml");
}
