// Whole files as bytes, for tests that corrupt and compare files.
#pragma once

#include <fstream>
#include <iterator>
#include <string>

namespace safewalk::test {

/// The file's bytes ("" when it cannot be read).
inline std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

/// Writes `bytes` as the whole file.
inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
}

}  // namespace safewalk::test
