// Helpers of the safewalk-bridge tests: a shell command's exit status and
// output, JSON lines, and the real safewalk-server on a private domain.
#pragma once

#include "dds_test_support.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace safewalk::test {

struct CommandResult {
  int status = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `command` with /bin/sh; stdout and stderr apart.
inline CommandResult run_shell(const std::string& command) {
  const std::string err_file = "/tmp/safewalk-test-" + std::to_string(getpid()) + "-shell.err";
  CommandResult r;
  FILE* pipe = popen((command + " 2>'" + err_file + "'").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  std::remove(err_file.c_str());
  return r;
}

/// Every non-empty line of `text`, parsed.
inline std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

/// A scratch file path of this test process.
inline std::string scratch_file(const std::string& name) {
  const auto dir = std::filesystem::path(SAFEWALK_BINARY_DIR) / "tests-dds-scratch" / std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// safewalk-server on `domain`, stopped with SIGTERM (exit status kept).
class ServerProcess {
 public:
  explicit ServerProcess(int domain) : child_(SAFEWALK_SERVER_BIN, {"--domain", std::to_string(domain)}) {}
  /// The server's exit status after SIGTERM (-1 when it did not exit cleanly).
  int stop() {
    child_.signal(SIGTERM);
    const auto status = child_.wait_exit(std::chrono::seconds(10));
    return status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  }
  std::string output() const { return child_.stdout_text() + child_.stderr_text(); }

 private:
  ChildProcess child_;
};

}  // namespace safewalk::test
