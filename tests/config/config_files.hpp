// Test support for the configuration tests: config files written into a
// folder of this test process (ctest runs cases in parallel, and they write
// configs under the same names), the refusal of loading one.
#pragma once

#include "safewalk/planner/config.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace safewalk::planner::test {

/// <build>/<test>/<pid>, created.
inline std::string temp_dir(const std::string& test) {
  const std::filesystem::path d = std::filesystem::path(SAFEWALK_BINARY_DIR) / test / std::to_string(::getpid());
  std::filesystem::create_directories(d);
  return d.string();
}

/// Writes `text` to <folder>/<name>.yaml; returns the path.
inline std::string write_file(const std::string& folder, const std::string& name, const std::string& text) {
  const std::string path = folder + "/" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

/// The ConfigError message of loading `path` ("" when it loads).
inline std::string refusal(const std::string& path) {
  try {
    (void)load_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace safewalk::planner::test
