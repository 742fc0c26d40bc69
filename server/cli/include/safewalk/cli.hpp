// safewalk::cli — the command-line conventions of every safewalk executable.
//
//   CLI::App app{"safewalk-thing: what it does"};
//   safewalk::cli::add_version_flag(app, "safewalk-thing");
//   ... app.add_option(...) ...
//   if (const auto done = safewalk::cli::parse(app, argc, argv)) return *done;
//
// Exit statuses: 0 when the work is done (and for --help / --version), 1 when
// an input's content is wrong (a file, a value checked after parsing), 2 when
// the command line itself is wrong (unknown flag, missing or malformed
// argument): CLI11's own codes (100 and up) are folded into 2.
#pragma once

#include "safewalk/version.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <ctime>
#include <iostream>
#include <optional>
#include <string>

namespace safewalk::cli {

inline constexpr int kExitContent = 1;  ///< bad file or value
inline constexpr int kExitUsage = 2;    ///< bad command line

/// "<program> <version>", what --version prints.
inline std::string version_line(const std::string& program) { return program + " " + kVersion; }

/// Adds --version (prints version_line(program), exits 0).
inline void add_version_flag(CLI::App& app, const std::string& program) {
  app.set_version_flag("--version", version_line(program), "print the version and exit");
}

/// Parses; nullopt when the program is to go on, else its exit status (0
/// after --help / --version, kExitUsage after a usage error, whose message
/// has been printed on stderr with a pointer to --help).
inline std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  return std::nullopt;
}

/// Blocks SIGINT and SIGTERM in the calling thread and in every thread it
/// starts later (the DDS threads inherit the mask), so that one place can
/// take them: stop_requested() polling, or sigwait/sigtimedwait on the set.
/// Call it before the first DDS entity exists.
inline sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

/// Takes a pending SIGINT/SIGTERM of `set` if there is one, waiting up to
/// `wait` (zero: not at all); true when one was taken.
inline bool stop_requested(const sigset_t& set, timespec wait = timespec{0, 0}) {
  return sigtimedwait(&set, nullptr, &wait) > 0;
}

}  // namespace safewalk::cli
