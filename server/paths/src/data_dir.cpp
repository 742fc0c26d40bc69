// safewalk::paths — the data directory (see data_dir.hpp).
#include "safewalk/paths/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

// Set by paths/CMakeLists.txt.
#ifndef SAFEWALK_SOURCE_DATA_DIR
#error "SAFEWALK_SOURCE_DATA_DIR (the source tree's config/) must be defined"
#endif
#ifndef SAFEWALK_INSTALL_DATA_DIR
#error "SAFEWALK_INSTALL_DATA_DIR (<prefix>/share/safewalk) must be defined"
#endif
#ifndef SAFEWALK_BIN_TO_DATA_DIR
#error "SAFEWALK_BIN_TO_DATA_DIR (bin/ to share/safewalk, relative) must be defined"
#endif

namespace safewalk::paths {

namespace fs = std::filesystem;

namespace {

bool directory_exists(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

std::string normal(const fs::path& p) {
  std::error_code ec;
  fs::path n = fs::weakly_canonical(p, ec);
  if (ec) n = p.lexically_normal();
  std::string s = n.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

std::string executable_path() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

DataDir find_data_dir(const char* env_value, const std::string& executable, const std::string& source_dir,
                      const std::string& install_dir) {
  if (env_value != nullptr && *env_value != '\0') return {normal(env_value), DataDirRule::Environment};
  if (!executable.empty()) {
    const fs::path beside = fs::path(executable).parent_path() / SAFEWALK_BIN_TO_DATA_DIR;
    if (directory_exists(beside)) return {normal(beside), DataDirRule::Installed};
  }
  if (directory_exists(source_dir)) return {normal(source_dir), DataDirRule::SourceTree};
  if (directory_exists(install_dir)) return {normal(install_dir), DataDirRule::InstallPrefix};
  return {normal(source_dir), DataDirRule::Fallback};
}

const DataDir& data_dir() {
  static const DataDir dir = find_data_dir(std::getenv("SAFEWALK_DATA_DIR"), executable_path(),
                                           SAFEWALK_SOURCE_DATA_DIR, SAFEWALK_INSTALL_DATA_DIR);
  return dir;
}

std::string data_file(const std::string& relative) { return data_dir().path + "/" + relative; }

std::string describe(DataDirRule rule) {
  switch (rule) {
    case DataDirRule::Environment: return "from $SAFEWALK_DATA_DIR";
    case DataDirRule::Installed: return "installed beside the executable";
    case DataDirRule::SourceTree: return "the source tree's config/";
    case DataDirRule::InstallPrefix: return "the configured install prefix";
    case DataDirRule::Fallback: return "the source tree's config/, which does not exist";
  }
  return "unknown";
}

const char* server_config_file() {
  static const std::string file = data_file("server.yaml");
  return file.c_str();
}

const char* qos_file() {
  static const std::string file = data_file("qos.xml");
  return file.c_str();
}

bool data_dir_is_source_tree() {
  const DataDirRule rule = data_dir().rule;
  return rule == DataDirRule::SourceTree || rule == DataDirRule::Fallback;
}

}  // namespace safewalk::paths
