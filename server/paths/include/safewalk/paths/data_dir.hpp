// safewalk::paths — where the shipped data is: qos.xml, server.yaml, maps/,
// scenarios/, idl/. One rule for every executable and for the client library.
//
// The data directory is, first that applies:
//  1. $SAFEWALK_DATA_DIR, when set and not empty;
//  2. installed: <folder of this executable>/../share/safewalk (the
//     executable's own path from /proc/self/exe, symbolic links resolved),
//     when that folder exists — an executable installed in <prefix>/bin, or
//     any program in the same bin/ as an installed safewalk;
//  3. build tree: the source tree's config/, when it exists (executables
//     run from the build tree, and programs built against it);
//  4. the install prefix chosen at configure time, <CMAKE_INSTALL_PREFIX>/
//     share/safewalk, when it exists (a program elsewhere linking an
//     installed libsafewalk_client.a after its source tree is gone);
//  5. otherwise the source tree's config/ (the files are then reported
//     missing by whoever opens them, naming the path).
// Files that have their own override keep it: --qos / $SAFEWALK_QOS_FILE,
// --config, --map.
#pragma once

#include <string>
#include <vector>

namespace safewalk::paths {

/// Which rule chose the data directory (the numbers above).
enum class DataDirRule { Environment, Installed, SourceTree, InstallPrefix, Fallback };

struct DataDir {
  std::string path;  ///< absolute folder, no trailing slash
  DataDirRule rule = DataDirRule::Fallback;
};

/// The data directory of this process, found once (thread-safe).
const DataDir& data_dir();

/// Finds it from explicit inputs (what data_dir() does with the environment,
/// this executable's path and the configured folders); for tests.
DataDir find_data_dir(const char* env_value, const std::string& executable, const std::string& source_dir,
                      const std::string& install_dir);

/// data_dir().path + "/" + relative.
std::string data_file(const std::string& relative);

/// The rule in words, for messages: "from $SAFEWALK_DATA_DIR", "installed
/// next to the executable", "the source tree", "the install prefix", ...
std::string describe(DataDirRule rule);

/// The shipped planner configuration, data_file("server.yaml"); a C string
/// with the process's lifetime (for the executables' defaults).
const char* server_config_file();
/// The shipped QoS profiles, data_file("qos.xml"); same lifetime.
const char* qos_file();

/// True when the data directory is the source tree's config/: its maps/
/// holds the descriptions only, the OctoMaps are built into the build tree.
bool data_dir_is_source_tree();

/// The path of the running executable (/proc/self/exe), "" when unknown.
std::string executable_path();

}  // namespace safewalk::paths
