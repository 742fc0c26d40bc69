// Loading OctoMap files safely and finding them by name.
//
// octomap's readers trust their input: on a truncated stream they read
// indeterminate bytes, and a corrupt node stream can recurse without bound;
// its file and header readers also print to std::cout / std::cerr. So the
// whole file is read into memory, its header is parsed and its node stream
// validated here, and octomap only parses the node stream, known to be
// complete, from an in-memory stream: loading maps is thread-safe and prints
// nothing.
#include "map_data.hpp"

#include "safewalk/paths/data_dir.hpp"

#include <octomap/OcTree.h>
#include <openssl/evp.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#ifndef SAFEWALK_MAP_DIR
#define SAFEWALK_MAP_DIR ""  // the build tree's generated OctoMaps (server/obstacles/CMakeLists.txt)
#endif

namespace safewalk::obstacles {

namespace {

constexpr const char* kBinaryHeader = "# Octomap OcTree binary file";
constexpr const char* kFullHeader = "# Octomap OcTree file";
constexpr int kTreeDepth = 16;  // octomap's fixed maximum depth
constexpr int kMaxHeaderLines = 64;       // lines between the first and 'data' (comments included)
constexpr std::size_t kMaxHeaderLineChars = 256;  // a longer header line is not an OctoMap's

[[noreturn]] void fail(const std::string& path, const std::string& why) { throw MapError("map '" + path + "': " + why); }

struct Header {
  bool binary = false;
  std::string id;
  unsigned long long size = 0;
  double res = 0.0;
  std::size_t data_offset = 0;  // first byte after the "data" line
};

// Parses the text header (AbstractOcTree::writeHeader / readHeader format).
Header parse_header(const std::string& bytes, const std::string& path) {
  Header h;
  std::size_t pos = 0;
  auto next_line = [&](std::string* line) {
    if (pos >= bytes.size()) return false;
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end - pos > kMaxHeaderLineChars) return false;
    *line = bytes.substr(pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = end + 1;
    return true;
  };
  std::string line;
  if (!next_line(&line)) fail(path, "truncated or corrupt (not an OctoMap file: no header line)");
  if (line.compare(0, std::strlen(kBinaryHeader), kBinaryHeader) == 0)
    h.binary = true;
  else if (line.compare(0, std::strlen(kFullHeader), kFullHeader) == 0)
    h.binary = false;
  else
    fail(path, "truncated or corrupt (not an OctoMap file: first line is not '" + std::string(kBinaryHeader) +
                   "' or '" + kFullHeader + "')");
  bool have_size = false, have_res = false;
  for (int lines = 0; lines < kMaxHeaderLines; ++lines) {
    if (!next_line(&line)) fail(path, "truncated or corrupt (header ends before 'data')");
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string token;
    in >> token;
    // Each field once, with one value and nothing after it.
    const auto value_ends = [&](const char* form) {
      std::string rest;
      if (in.fail() || (in >> rest))
        fail(path, std::string("truncated or corrupt (header line '") + line.substr(0, 64) + "' is not '" + form +
                       "')");
    };
    const auto once = [&](bool seen, const char* field) {
      if (seen) fail(path, std::string("truncated or corrupt (header repeats '") + field + "')");
    };
    if (token == "data") {
      value_ends("data");
      if (h.id.empty()) fail(path, "truncated or corrupt (header has no 'id')");
      if (!have_size || !have_res) fail(path, "truncated or corrupt (header lacks 'size' or 'res')");
      h.data_offset = pos;
      return h;
    } else if (token == "id") {
      once(!h.id.empty(), "id");
      in >> h.id;
      value_ends("id <type>");
    } else if (token == "size") {
      once(have_size, "size");
      in >> h.size;
      value_ends("size <nodes>");
      have_size = true;
    } else if (token == "res") {
      once(have_res, "res");
      in >> h.res;
      value_ends("res <m>");
      if (!std::isfinite(h.res) || h.res <= 0.0)
        fail(path, "truncated or corrupt (header 'res' is not a positive number)");
      if (h.res < kMinMapResolution || h.res > kMaxMapResolution) {
        std::ostringstream s;
        s << "resolution " << h.res << " m outside [" << kMinMapResolution << ", " << kMaxMapResolution
          << "] m (corrupt header?)";
        fail(path, s.str());
      }
      have_res = true;
    } else {
      fail(path, "truncated or corrupt (unknown header field '" + token.substr(0, 32) + "')");
    }
  }
  fail(path, "truncated or corrupt (header too long)");
}

// Walks a node stream without building anything. Returns "" when valid, else
// what is wrong. `count` gets the number of nodes (octomap's size()).
class StreamCheck {
 public:
  StreamCheck(const std::string& bytes, std::size_t offset) : p_(bytes.data() + offset), end_(bytes.data() + bytes.size()) {}

  // readBinaryNode format: 2 bytes per inner node, 2 bits per child:
  // 00 none, 10 free leaf, 01 occupied leaf, 11 inner node (read next).
  std::string binary(unsigned long long* count) {
    *count = 1;  // the root
    return binary_node(0, count);
  }
  // readNodesRecurs format (OcTreeNode): float log-odds, 1 byte of child bits.
  std::string full(unsigned long long* count) {
    *count = 0;
    return full_node(0, count);
  }
  // Bytes left after the node stream walked.
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  std::string binary_node(int depth, unsigned long long* count) {
    if (end_ - p_ < 2) return "data ends early";
    const unsigned bits = static_cast<unsigned char>(p_[0]) | (static_cast<unsigned>(static_cast<unsigned char>(p_[1])) << 8);
    p_ += 2;
    unsigned inner = 0;
    for (int i = 0; i < 8; ++i) {
      const unsigned two = (bits >> (2 * i)) & 3u;
      if (two != 0) ++*count;
      if (two == 3) ++inner;
    }
    if (inner > 0 && depth + 1 >= kTreeDepth) return "node below the maximum depth";
    for (unsigned i = 0; i < inner; ++i) {
      std::string e = binary_node(depth + 1, count);
      if (!e.empty()) return e;
    }
    return "";
  }
  std::string full_node(int depth, unsigned long long* count) {
    if (end_ - p_ < 5) return "data ends early";
    float value;
    std::memcpy(&value, p_, sizeof value);
    const unsigned char children = static_cast<unsigned char>(p_[4]);
    p_ += 5;
    ++*count;
    if (!std::isfinite(value)) return "node value is not a number";
    if (children != 0 && depth >= kTreeDepth) return "node below the maximum depth";
    for (int i = 0; i < 8; ++i)
      if (children & (1u << i)) {
        std::string e = full_node(depth + 1, count);
        if (!e.empty()) return e;
      }
    return "";
  }
  const char* p_;
  const char* end_;
};

// The whole file, or MapError.
std::string read_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) fail(path, "file not found");
    fail(path, std::string("not readable (") + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) fail(path, "not a regular file");
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path, std::string("not readable (") + std::strerror(errno) + ")");
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) fail(path, "not readable (read error)");
  return bytes;
}

std::unique_ptr<octomap::OcTree> read_tree(const std::string& path, const std::string& pinned_sha256) {
  const std::string bytes = read_file(path);
  if (!pinned_sha256.empty()) {
    const std::string actual = sha256_hex(bytes);
    if (actual != pinned_sha256) fail(path, "sha256 " + actual + " is not the pinned " + pinned_sha256);
  }
  if (bytes.empty()) fail(path, "empty file");

  const Header h = parse_header(bytes, path);
  if (h.id != "OcTree") fail(path, "not an OcTree (found " + h.id.substr(0, 64) + ")");
  if (h.size == 0) fail(path, "empty (no occupied voxels)");

  StreamCheck check(bytes, h.data_offset);
  unsigned long long nodes = 0;
  const std::string why = h.binary ? check.binary(&nodes) : check.full(&nodes);
  if (!why.empty()) fail(path, "truncated or corrupt (" + why + ")");
  // octomap's readers stop at the end of the node stream and never look
  // further: anything after it is garbage appended or a stream that is not
  // the one the header describes.
  if (check.remaining() > 0)
    fail(path, std::to_string(check.remaining()) + " bytes after the node stream (corrupt or not an OctoMap)");
  if (nodes != h.size) {
    std::ostringstream s;
    s << "truncated or corrupt (header says " << h.size << " nodes, data has " << nodes << ")";
    fail(path, s.str());
  }

  // The header is parsed and the node stream is complete and well formed:
  // octomap reads only the node stream, from a stream of ours, into a tree
  // made with the header's resolution (what readBinary / AbstractOcTree::read
  // do after their own header parsing, which may print). Nothing it reads can
  // make it print, and no process-wide stream is touched.
  std::istringstream in(bytes);
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  auto tree = std::make_unique<octomap::OcTree>(h.res);
  if (h.binary)
    tree->readBinaryData(in);
  else
    tree->readData(in);
  if (in.fail()) fail(path, "truncated or corrupt (octomap could not read the node stream)");
  if (tree->size() != h.size) {
    std::ostringstream s;
    s << "truncated or corrupt (header says " << h.size << " nodes, octomap read " << tree->size() << ")";
    fail(path, s.str());
  }
  return tree;
}

bool is_file(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool has_extension(const std::string& name) {
  const std::size_t slash = name.find_last_of('/');
  const std::size_t dot = name.find_last_of('.');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash);
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string sha256_hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &size, EVP_sha256(), nullptr) != 1 ||
      size * 2 != kSha256HexChars)
    throw std::runtime_error("sha256: OpenSSL's EVP_Digest failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < size; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

std::string file_sha256(const std::string& path) { return sha256_hex(read_file(path)); }

bool is_sha256_hex(const std::string& text) {
  return text.size() == kSha256HexChars &&
         std::all_of(text.begin(), text.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::shared_ptr<const ObstacleMap> load_map(const std::string& path, const MapOptions& options) {
  if (!options.sha256.empty() && !is_sha256_hex(options.sha256))
    throw std::invalid_argument("MapOptions.sha256 must be 64 lower-case hex digits (got '" + options.sha256.substr(0, 80) + "')");
  std::unique_ptr<octomap::OcTree> tree;
  try {
    tree = read_tree(path, options.sha256);
  } catch (const MapError&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail(path, "truncated or corrupt (out of memory while reading)");
  } catch (const std::exception& e) {
    fail(path, std::string("truncated or corrupt (") + e.what() + ")");
  }
  return MapFactory::make(std::move(tree), options, path);
}

std::string generated_map_dir() {
  if (paths::data_dir_is_source_tree() && *SAFEWALK_MAP_DIR) return SAFEWALK_MAP_DIR;
  return paths::data_file("maps");
}

std::vector<std::string> map_search_path() {
  std::vector<std::string> dirs{generated_map_dir()};
  const std::string descriptions = paths::data_file("maps");
  if (descriptions != dirs.front()) dirs.push_back(descriptions);
  return dirs;
}

std::string resolve_map_path(const std::string& name, const std::string& relative_to_dir) {
  if (name.empty()) throw MapError("map '': no map name given");
  if (ends_with(name, ".yaml") || ends_with(name, ".yml"))
    throw MapError("map '" + name + "': a map description, not an OctoMap; build it with safewalk-mapgen " +
                   "(the shipped ones are built into " + generated_map_dir() + ")");
  std::vector<std::string> dirs;
  if (name[0] == '/') {
    dirs.emplace_back("");
  } else {
    if (!relative_to_dir.empty()) dirs.push_back(relative_to_dir);
    dirs.emplace_back(".");
    for (auto& d : map_search_path()) dirs.push_back(std::move(d));
  }
  std::vector<std::string> names{name};
  if (!has_extension(name)) {
    names.push_back(name + ".bt");
    names.push_back(name + ".ot");
  }
  std::string looked;
  for (const auto& d : dirs) {
    for (const auto& n : names) {
      const std::string candidate = d.empty() ? n : d + "/" + n;
      if (is_file(candidate)) return candidate;
    }
    if (!d.empty()) looked += (looked.empty() ? "" : ", ") + d;
  }
  throw MapError("map '" + name + "': file not found" + (looked.empty() ? "" : " (looked in: " + looked + ")"));
}

}  // namespace safewalk::obstacles
