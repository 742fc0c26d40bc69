// Runs scripts/check_runlog.py on a file; returns exit status and output.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace safewalk::sim::testing {

struct CheckResult {
  int status = -1;
  std::string output;
};

inline CheckResult run_command(const std::string& command) {
  CheckResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

inline CheckResult check_runlog(const std::string& file) {
  return run_command(std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR +
                     "/scripts/check_runlog.py' '" + file + "'");
}

/// A scratch folder of this test binary, unique per process.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(SAFEWALK_BINARY_DIR) / "tests-sim-scratch" /
                   (name + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::vector<nlohmann::json> read_lines(const std::filesystem::path& file) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

inline void write_lines(const std::filesystem::path& file, const std::vector<nlohmann::json>& lines) {
  std::ofstream out(file);
  for (const auto& l : lines) out << l.dump() << '\n';
}

}  // namespace safewalk::sim::testing
