// load_map refuses missing, truncated, corrupt, empty and wrong-type files
// with the documented one-line message; resolve_map_path's search order.
#include "file_bytes.hpp"
#include "oracle.hpp"

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTreeStamped.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

using namespace safewalk::obstacles;
namespace fs = std::filesystem;

namespace {

// A folder of the running test's own: ctest runs the cases of this file as
// processes side by side, and they write files of the same names.
std::string dir() {
  const std::string d =
      oracle::temp_path("io") + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(d);
  return d;
}

using safewalk::test::read_bytes;
using safewalk::test::write_bytes;

// A valid map with one wall; returns its .bt path.
std::string valid_bt() {
  const std::string path = dir() + "/valid.bt";
  auto tree = oracle::random_map(11, 0.05);
  EXPECT_TRUE(tree->writeBinary(path));
  return path;
}

// The message load_map throws, or "" when it loads.
std::string refusal(const std::string& path) {
  try {
    load_map(path);
  } catch (const MapError& e) {
    return e.what();
  }
  return "";
}

TEST(obstacles_LoadMap, ValidBinaryAndFullFilesLoadTheSameMap) {
  const std::string bt = valid_bt();
  auto tree = oracle::random_map(11, 0.05);
  const std::string ot = dir() + "/valid.ot";
  ASSERT_TRUE(tree->write(ot));
  auto a = load_map(bt), b = load_map(ot);
  EXPECT_EQ(a->source(), bt);
  EXPECT_DOUBLE_EQ(a->resolution(), 0.05);
  std::size_t voxels = 0;  // leaf-resolution voxels of the oracle's boxes
  for (const auto& box : oracle::obstacle_boxes(*tree))
    voxels += static_cast<std::size_t>(std::lround((box.x1 - box.x0) / 0.05) * std::lround((box.y1 - box.y0) / 0.05));
  EXPECT_EQ(a->obstacle_voxels(), voxels);
  EXPECT_EQ(a->obstacle_voxels(), b->obstacle_voxels());
  EXPECT_EQ(a->obstacle_cells(), b->obstacle_cells());
}

TEST(obstacles_LoadMap, MissingFile) {
  const std::string p = dir() + "/nope.bt";
  EXPECT_EQ(refusal(p), "map '" + p + "': file not found");
}

TEST(obstacles_LoadMap, DirectoryIsRefused) { EXPECT_EQ(refusal(dir()), "map '" + dir() + "': not a regular file"); }

TEST(obstacles_LoadMap, EmptyFile) {
  const std::string p = dir() + "/empty.bt";
  write_bytes(p, "");
  EXPECT_EQ(refusal(p), "map '" + p + "': empty file");
}

TEST(obstacles_LoadMap, TruncatedFilesAreRefusedAtEveryCut) {
  const std::string bytes = read_bytes(valid_bt());
  const std::string p = dir() + "/truncated.bt";
  for (std::size_t cut : {bytes.size() / 2, bytes.size() - 1, std::size_t{20}, std::size_t{70}, bytes.size() * 9 / 10}) {
    write_bytes(p, bytes.substr(0, cut));
    const std::string m = refusal(p);
    EXPECT_EQ(m.rfind("map '" + p + "': truncated or corrupt", 0), 0u) << "cut " << cut << ": " << m;
  }
  // the same for the full format
  auto tree = oracle::random_map(11, 0.05);
  const std::string ot = dir() + "/full.ot";
  ASSERT_TRUE(tree->write(ot));
  const std::string full = read_bytes(ot);
  write_bytes(p, full.substr(0, full.size() / 2));
  EXPECT_EQ(refusal(p).rfind("map '" + p + "': truncated or corrupt", 0), 0u) << refusal(p);
}

TEST(obstacles_LoadMap, RandomBytesAreRefused) {
  std::mt19937 rng(5);
  const std::string p = dir() + "/random.bt";
  std::string header = read_bytes(valid_bt());
  header = header.substr(0, header.find("data\n") + 5);  // a valid header ...
  for (int trial = 0; trial < 20; ++trial) {
    std::string junk(4096, '\0');
    for (char& c : junk) c = static_cast<char>(rng() & 0xff);
    write_bytes(p, junk);
    EXPECT_EQ(refusal(p).rfind("map '" + p + "': truncated or corrupt", 0), 0u) << refusal(p);
    write_bytes(p, header + junk);  // ... followed by garbage: a stream that ends early or too soon
    const std::string m = refusal(p);
    EXPECT_TRUE(m.rfind("map '" + p + "': truncated or corrupt", 0) == 0 ||
                std::regex_match(m, std::regex("map '.*': [0-9]+ bytes after the node stream \\(corrupt or not an OctoMap\\)")))
        << m;
  }
  // a text file that is not an octree
  write_bytes(p, "resolution: 0.05\nobstacles: []\n");
  EXPECT_EQ(refusal(p).rfind("map '" + p + "': truncated or corrupt (not an OctoMap file", 0), 0u) << refusal(p);
}

TEST(obstacles_LoadMap, WrongTreeTypesAreRefused) {
  const std::string color = dir() + "/color.ot", stamped = dir() + "/stamped.ot", color_bt = dir() + "/color.bt";
  octomap::ColorOcTree c(0.1);
  c.updateNode(octomap::point3d(1, 1, 1), true);
  ASSERT_TRUE(c.write(color));
  ASSERT_TRUE(c.writeBinary(color_bt));
  octomap::OcTreeStamped s(0.1);
  s.updateNode(octomap::point3d(1, 1, 1), true);
  ASSERT_TRUE(s.write(stamped));
  EXPECT_EQ(refusal(color), "map '" + color + "': not an OcTree (found ColorOcTree)");
  EXPECT_EQ(refusal(stamped), "map '" + stamped + "': not an OcTree (found OcTreeStamped)");
  EXPECT_EQ(refusal(color_bt), "map '" + color_bt + "': not an OcTree (found ColorOcTree)");
}

TEST(obstacles_LoadMap, EmptyTreeAndFloorOnlyAreRefused) {
  const std::string empty = dir() + "/empty_tree.bt", floor = dir() + "/floor.bt", freeonly = dir() + "/free.bt";
  octomap::OcTree e(0.05);
  ASSERT_TRUE(e.writeBinary(empty));
  EXPECT_EQ(refusal(empty), "map '" + empty + "': empty (no occupied voxels)");
  octomap::OcTree f(0.05);
  for (double x = 0.025; x < 2; x += 0.05)
    for (double y = 0.025; y < 2; y += 0.05) f.updateNode(octomap::point3d(x, y, -0.025), true);
  ASSERT_TRUE(f.writeBinary(floor));
  EXPECT_EQ(refusal(floor).rfind("map '" + floor + "': no occupied voxels above the floor", 0), 0u) << refusal(floor);
  octomap::OcTree fr(0.05);
  fr.updateNode(octomap::point3d(1, 1, 1), false);
  ASSERT_TRUE(fr.writeBinary(freeonly));
  EXPECT_EQ(refusal(freeonly), "map '" + freeonly + "': empty (no occupied voxels)");
}

// `bytes` with the header line starting with `field` replaced by `line`.
std::string with_header_line(const std::string& bytes, const std::string& field, const std::string& line) {
  const std::size_t at = bytes.find("\n" + field + " ") + 1;
  const std::size_t end = bytes.find('\n', at);
  return bytes.substr(0, at) + line + bytes.substr(end);
}

TEST(obstacles_LoadMap, BytesAfterTheNodeStreamAreRefused) {
  const std::string bt = valid_bt();
  const std::string bytes = read_bytes(bt);
  const std::string p = dir() + "/appended.bt";
  for (const std::string& tail : {std::string("x"), std::string("garbage\n"), std::string(4096, '\0'), bytes}) {
    write_bytes(p, bytes + tail);
    EXPECT_EQ(refusal(p), "map '" + p + "': " + std::to_string(tail.size()) +
                              " bytes after the node stream (corrupt or not an OctoMap)");
  }
  // the full format likewise
  const std::string ot = dir() + "/appended.ot";
  ASSERT_TRUE(oracle::random_map(11, 0.05)->write(ot));
  write_bytes(ot, read_bytes(ot) + "\n");
  EXPECT_EQ(refusal(ot), "map '" + ot + "': 1 bytes after the node stream (corrupt or not an OctoMap)");
}

TEST(obstacles_LoadMap, ResolutionOutsideThePlausibleRangeIsRefused) {
  const std::string bytes = read_bytes(valid_bt());
  const std::string p = dir() + "/res.bt";
  for (const char* res : {"8.05", "1.05", "0.0005", "100"}) {
    write_bytes(p, with_header_line(bytes, "res", std::string("res ") + res));
    std::ostringstream expected;
    expected << "map '" << p << "': resolution " << std::stod(res) << " m outside [0.001, 1] m (corrupt header?)";
    EXPECT_EQ(refusal(p), expected.str());
  }
  for (const char* res : {"0.1", "0.25"}) {  // inside: loads, at that resolution
    write_bytes(p, with_header_line(bytes, "res", std::string("res ") + res));
    EXPECT_DOUBLE_EQ(load_map(p)->resolution(), std::stod(res));
  }
}

TEST(obstacles_LoadMap, HeaderFieldsAreGivenOnceWithNothingAfterTheirValue) {
  const std::string bytes = read_bytes(valid_bt());
  const std::string p = dir() + "/header.bt";
  const auto refused = [&](const std::string& text, const std::string& why) {
    write_bytes(p, text);
    EXPECT_EQ(refusal(p), "map '" + p + "': truncated or corrupt (" + why + ")");
  };
  refused(with_header_line(bytes, "res", "res 0.05 0.1"), "header line 'res 0.05 0.1' is not 'res <m>'");
  refused(with_header_line(bytes, "res", "res 0.05x"), "header line 'res 0.05x' is not 'res <m>'");
  refused(with_header_line(bytes, "res", "res 0.05\nres 0.05"), "header repeats 'res'");
  refused(with_header_line(bytes, "id", "id OcTree\nid OcTree"), "header repeats 'id'");
  // The node count of the header is the stream's.
  const std::size_t at = bytes.find("\nsize ") + 6;
  const unsigned long long size = std::stoull(bytes.substr(at));
  refused(with_header_line(bytes, "size", "size " + std::to_string(size + 1)),
          "header says " + std::to_string(size + 1) + " nodes, data has " + std::to_string(size));
  refused(with_header_line(bytes, "size", "size " + std::to_string(size) + "\nsize " + std::to_string(size)),
          "header repeats 'size'");
  // A comment line added or changed is no change.
  write_bytes(p, with_header_line(bytes, "res", "# a comment\nres 0.05"));
  EXPECT_EQ(refusal(p), "");
}

TEST(obstacles_LoadMap, APinnedDigestMustMatch) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");  // FIPS 180-2
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  const std::string bt = valid_bt();
  const std::string digest = file_sha256(bt);
  EXPECT_TRUE(is_sha256_hex(digest));
  MapOptions pinned;
  pinned.sha256 = digest;
  EXPECT_GT(load_map(bt, pinned)->obstacle_voxels(), 0u);
  // One byte changed (a valid map still: the resolution 0.05 -> 0.04): refused with both digests.
  const std::string p = dir() + "/changed.bt";
  write_bytes(p, with_header_line(read_bytes(bt), "res", "res 0.04"));
  EXPECT_DOUBLE_EQ(load_map(p)->resolution(), 0.04);  // unpinned, nothing can tell
  try {
    load_map(p, pinned);
    FAIL() << "a pinned map with another digest loaded";
  } catch (const MapError& e) {
    EXPECT_EQ(std::string(e.what()), "map '" + p + "': sha256 " + file_sha256(p) + " is not the pinned " + digest);
  }
  for (const std::string& bad : {std::string("abc"), std::string(64, 'g'), std::string(64, 'A'), digest + "0"}) {
    pinned.sha256 = bad;
    EXPECT_THROW(load_map(bt, pinned), std::invalid_argument) << bad;
    EXPECT_FALSE(is_sha256_hex(bad)) << bad;
  }
  EXPECT_THROW(file_sha256(dir() + "/nope.bt"), MapError);
}

TEST(obstacles_LoadMap, NothingIsPrintedWhileRefusing) {
  const std::string bytes = read_bytes(valid_bt());
  const std::string p = dir() + "/quiet.bt";
  write_bytes(p, bytes.substr(0, bytes.size() / 2));
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  EXPECT_FALSE(refusal(p).empty());
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

// Loading never swaps std::cout / std::cerr (other threads may be printing):
// a watcher sees the process's stream buffers unchanged all along while
// several threads load valid and corrupt maps, and nothing is printed.
TEST(obstacles_LoadMap, ConcurrentLoadsLeaveTheProcessStreamsAlone) {
  constexpr int kThreads = 4;
  constexpr int kLoadsPerThread = 6;
  const std::string bt = dir() + "/concurrent.bt", ot = dir() + "/concurrent.ot";
  ASSERT_TRUE(oracle::random_map(11, 0.05)->writeBinary(bt));
  ASSERT_TRUE(oracle::random_map(11, 0.05)->write(ot));
  const std::string bytes = read_bytes(bt);
  const std::string cut = dir() + "/concurrent_cut.bt";
  write_bytes(cut, bytes.substr(0, bytes.size() - 7));
  std::streambuf* const out = std::cout.rdbuf();
  std::streambuf* const err = std::cerr.rdbuf();
  std::atomic<bool> done{false};
  std::atomic<int> swapped{0};
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  std::thread watcher([&] {
    while (!done) {
      if (std::cout.rdbuf() != out || std::cerr.rdbuf() != err) ++swapped;
    }
  });
  std::vector<std::thread> loaders;
  std::atomic<int> loaded{0}, refused{0};
  for (int t = 0; t < kThreads; ++t)
    loaders.emplace_back([&] {
      for (int i = 0; i < kLoadsPerThread; ++i) {
        try {
          if (load_map(i % 2 ? ot : bt)->obstacle_voxels() > 0) ++loaded;
        } catch (const MapError&) {
        }
        if (!refusal(cut).empty()) ++refused;
      }
    });
  for (auto& t : loaders) t.join();
  done = true;
  watcher.join();
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(swapped.load(), 0);
  EXPECT_EQ(loaded.load(), kThreads * kLoadsPerThread);
  EXPECT_EQ(refused.load(), kThreads * kLoadsPerThread);
}

TEST(obstacles_ResolveMapPath, SearchOrder) {
  const std::string d = dir() + "/resolve";
  fs::create_directories(d);
  const std::string bt = valid_bt();
  fs::copy_file(bt, d + "/here.bt", fs::copy_options::overwrite_existing);
  // absolute
  EXPECT_EQ(resolve_map_path(bt), bt);
  // relative to the referring file's folder, with and without extension
  EXPECT_EQ(resolve_map_path("here.bt", d), d + "/here.bt");
  EXPECT_EQ(resolve_map_path("here", d), d + "/here.bt");
  // the build's generated maps (safewalk_maps)
  EXPECT_EQ(resolve_map_path("corridor"), generated_map_dir() + "/corridor.bt");
  EXPECT_EQ(resolve_map_path("hall.bt", d), generated_map_dir() + "/hall.bt");
  // not found: one line naming where it looked
  try {
    resolve_map_path("nowhere.bt", d);
    FAIL();
  } catch (const MapError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("map 'nowhere.bt': file not found (looked in: " + d + ", .", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(resolve_map_path("/abs/nowhere.bt"), MapError);
  try {
    resolve_map_path("corridor.yaml");
    FAIL();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("build it with safewalk-mapgen"), std::string::npos) << e.what();
  }
}

TEST(obstacles_ShippedMaps, LoadAndHaveObstacles) {
  for (const char* name : {"corridor", "doorway", "hall"}) {
    auto map = load_map(resolve_map_path(name));
    EXPECT_GT(map->obstacle_voxels(), 1000u) << name;
    EXPECT_DOUBLE_EQ(map->resolution(), 0.05);
  }
  auto hall = load_map(resolve_map_path("hall"));
  const Bounds2d b = hall->obstacle_bounds();  // 30 x 20 m inside, walls outside
  EXPECT_NEAR(b.max.x() - b.min.x(), 30.4, 1e-9);
  EXPECT_NEAR(b.max.y() - b.min.y(), 20.4, 1e-9);
}

}  // namespace
