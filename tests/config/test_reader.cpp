// The contract of the strict configuration reader (safewalk::yaml): typed
// getters, unknown and repeated keys, type and range errors, key paths and
// YAML lines in every message, in both message styles.
#include "safewalk/yaml/reader.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>

using namespace safewalk::yaml;

namespace {

// The Error thrown by `read` on the document `text` (origin "t.yaml"); fails
// the test when nothing is thrown.
Error error_of(const std::string& text, const std::function<void(const Map&)>& read,
               Style style = Style::KeyPath) {
  try {
    const Document doc(text, "t.yaml", style);
    read(doc.root());
    doc.finish();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return Error("", "", 0);
}

enum class Colour { Red, Green, Blue };
constexpr Name<Colour> kColours[] = {{Colour::Red, "red"}, {Colour::Green, "green"}, {Colour::Blue, "blue"}};

}  // namespace

TEST(config_Reader, ReadsTypedValuesAndDefaults) {
  const Document doc(
      "tau: 0.1\n"
      "n: 18\n"
      "seed: 7\n"
      "on: false\n"
      "name: walk\n"
      "colour: green\n"
      "at: [1.5, -2]\n"
      "box: [0, 1, 2]\n"
      "empty: ~\n"
      "mpc:\n"
      "  horizon: {samples: 12}\n"
      "goals:\n"
      "  - {t: 0}\n"
      "  - {t: 5.5}\n",
      "t.yaml");
  const Map root = doc.root();
  EXPECT_EQ(root.number("tau", closed(0.01, 1.0, "s")), 0.1);
  EXPECT_EQ(root.integer("n", 2, 200), 18);
  EXPECT_EQ(root.count("seed", 100), 7u);
  EXPECT_FALSE(root.boolean("on", true));
  EXPECT_EQ(root.text("name"), "walk");
  EXPECT_EQ(root.choice("colour", kColours), Colour::Green);
  EXPECT_EQ(root.choice("hue", kColours, Colour::Blue), Colour::Blue);
  EXPECT_EQ((root.numbers<2>("at")), (std::array<double, 2>{1.5, -2.0}));
  EXPECT_EQ((root.numbers<3>("box")), (std::array<double, 3>{0.0, 1.0, 2.0}));
  EXPECT_EQ(root.number("empty", finite(), 4.0), 4.0);  // null is absent
  EXPECT_EQ(root.number("missing", finite(), -1.0), -1.0);
  EXPECT_FALSE(root.has("missing"));
  EXPECT_FALSE(root.is_map("missing"));
  EXPECT_FALSE(root.is_map("tau"));
  EXPECT_TRUE(root.is_map("mpc"));
  const Map horizon = root.map("mpc").map("horizon");
  EXPECT_EQ(horizon.path(), "mpc.horizon");
  EXPECT_EQ(horizon.line(), 11);
  EXPECT_EQ(horizon.integer("samples", 1, 100), 12);
  const List goals = root.list("goals");
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_EQ(goals.map(1).path(), "goals[1]");
  EXPECT_EQ(goals.map(1).number("t", at_least(0.0)), 5.5);
  EXPECT_EQ(goals.map(0).number("t", at_least(0.0)), 0.0);
  EXPECT_NO_THROW(doc.finish());
}

TEST(config_Reader, NumbersAreReadAsYamlCppReadsThem) {
  // The reader must not change a parsed value by one bit.
  const char* texts[] = {"0.1", "1.0e-9", "1e-4", "9.81", "0.30", "1000.0", "-0.05", "2"};
  for (const char* t : texts) {
    const Document doc(std::string("x: ") + t, "t.yaml");
    EXPECT_EQ(doc.root().number("x", finite()), YAML::Load(t).as<double>()) << t;
  }
}

TEST(config_Reader, UnknownKeyIsRefusedWithTheNearestExpectedKeysFirst) {
  const Error e = error_of("mpc:\n  samples_per_step: 8\n  horizon_sampels: 18\n", [](const Map& root) {
    const Map mpc = root.map("mpc");
    (void)mpc.integer("samples_per_step", 1, 100, 8);
    (void)mpc.integer("horizon_samples", 2, 200, 18);
    (void)mpc.integer("min_horizon_samples", 1, 200, 8);
  });
  EXPECT_STREQ(e.what(),
               "t.yaml: unknown key 'mpc.horizon_sampels' (expected one of: horizon_samples, "
               "min_horizon_samples, samples_per_step) (line 3)");
  EXPECT_EQ(e.key(), "mpc.horizon_sampels");
  EXPECT_EQ(e.line(), 3);
}

TEST(config_Reader, UnknownTopLevelKeyAndKeysInLists) {
  const Error top = error_of("tau: 0.1\ncrwd: {}\n", [](const Map& root) {
    (void)root.number("tau", finite());
    (void)root.optional_map("crowd");
  });
  EXPECT_STREQ(top.what(), "t.yaml: unknown key 'crwd' (expected one of: crowd, tau) (line 2)");
  const Error listed = error_of("goals:\n  - {t: 0}\n  - {t: 1, mdoe: stop}\n", [](const Map& root) {
    const List goals = root.list("goals");
    for (std::size_t i = 0; i < goals.size(); ++i) {
      const Map g = goals.map(i);
      (void)g.number("t", finite());
      (void)g.text("mode", "velocity");
    }
  });
  EXPECT_EQ(listed.key(), "goals[1].mdoe");
  EXPECT_EQ(listed.line(), 3);
  EXPECT_NE(std::string(listed.what()).find("expected one of: mode, t"), std::string::npos) << listed.what();
}

TEST(config_Reader, AllowedKeysAreNotUnknown) {
  const Document doc("mode: stop\nposition: [1, 2]\n", "t.yaml");
  const Map root = doc.root();
  EXPECT_EQ(root.text("mode"), "stop");
  root.allow("position");
  EXPECT_NO_THROW(doc.finish());
}

TEST(config_Reader, DuplicateKeysAreRefusedAtAnyDepth) {
  try {
    const Document doc("tau: 0.1\nmpc:\n  n: 1\n  n: 2\n", "t.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "t.yaml: duplicate key 'mpc.n' (first at line 3) (line 4)");
    EXPECT_EQ(e.key(), "mpc.n");
    EXPECT_EQ(e.line(), 4);
  }
  EXPECT_THROW(Document("a: 1\nb: 2\na: 1\n", "t.yaml"), Error);
  EXPECT_THROW(Document("l:\n  - {x: 1, x: 2}\n", "t.yaml"), Error);
}

TEST(config_Reader, ADocumentThatIsNotAMapIsRefused) {
  for (const char* text : {"- 1\n- 2\n", "just text\n", ""}) {
    const Document doc(text, "t.yaml");
    EXPECT_FALSE(doc.is_map());
    try {
      (void)doc.root();
      ADD_FAILURE() << "no error for '" << text << "'";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("t.yaml: expected a mapping at the top level", 0), 0u) << e.what();
    }
  }
}

TEST(config_Reader, InvalidYamlNamesTheLine) {
  try {
    const Document doc("a: 1\nb: [1, 2\n", "t.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("t.yaml: not valid YAML: ", 0), 0u) << e.what();
    EXPECT_GT(e.line(), 0);
  }
}

TEST(config_Reader, TypeErrorsNameKeyValueAndLine) {
  EXPECT_STREQ(error_of("robot:\n  com_height: 0.8\n  gravity: strong\n",
                        [](const Map& root) {
                          const Map robot = root.map("robot");
                          (void)robot.number("com_height", finite());
                          (void)robot.number("gravity", finite());
                        })
                   .what(),
               "t.yaml: key 'robot.gravity': expected a number, got 'strong' (line 3)");
  EXPECT_STREQ(error_of("n: 1.5\n", [](const Map& root) { (void)root.integer("n", 0, 10); }).what(),
               "t.yaml: key 'n': expected an integer in [0, 10], got '1.5' (line 1)");
  EXPECT_STREQ(error_of("on: maybe\n", [](const Map& root) { (void)root.boolean("on"); }).what(),
               "t.yaml: key 'on': expected true or false, got 'maybe' (line 1)");
  EXPECT_STREQ(error_of("seed: -3\n", [](const Map& root) { (void)root.count("seed", 10); }).what(),
               "t.yaml: key 'seed': expected a non-negative integer, got '-3' (line 1)");
  EXPECT_STREQ(error_of("name: [a, b]\n", [](const Map& root) { (void)root.text("name"); }).what(),
               "t.yaml: key 'name': expected a string, got '[a, b]' (line 1)");
  EXPECT_STREQ(error_of("colour: pink\n", [](const Map& root) { (void)root.choice("colour", kColours); }).what(),
               "t.yaml: key 'colour': expected red, green or blue, got 'pink' (line 1)");
  EXPECT_STREQ(error_of("mpc: 3\n", [](const Map& root) { (void)root.map("mpc"); }).what(),
               "t.yaml: key 'mpc': expected a mapping, got '3' (line 1)");
  EXPECT_STREQ(error_of("x: .nan\n", [](const Map& root) { (void)root.number("x", finite()); }).what(),
               "t.yaml: key 'x': expected a finite number, got '.nan' (line 1)");
}

TEST(config_Reader, VectorsNameTheBadElement) {
  EXPECT_STREQ(error_of("\ncom: [0, zero]\n", [](const Map& root) { (void)root.numbers<2>("com"); }).what(),
               "t.yaml: key 'com[1]': expected a number, got 'zero' (line 2)");
  EXPECT_STREQ(error_of("com: [0]\n", [](const Map& root) { (void)root.numbers<2>("com"); }).what(),
               "t.yaml: key 'com': expected [x, y] (2 numbers), got '[0]' (line 1)");
  EXPECT_STREQ(error_of("box: [0, 1, 2, 3]\n", [](const Map& root) { (void)root.numbers<3>("box"); }).what(),
               "t.yaml: key 'box': expected [x, y, z] (3 numbers), got '[0, 1, 2, 3]' (line 1)");
}

TEST(config_Reader, OutOfRangeNamesKeyValueRangeAndLine) {
  EXPECT_STREQ(error_of("mpc:\n  tau: 100\n",
                        [](const Map& root) { (void)root.map("mpc").number("tau", closed(0.01, 1.0, "s"), 0.1); })
                   .what(),
               "t.yaml: key 'mpc.tau': expected a number in [0.01, 1] s, got '100' (line 2)");
  EXPECT_STREQ(error_of("r: 0\n", [](const Map& root) { (void)root.number("r", open(0.0, 5.0, "m")); }).what(),
               "t.yaml: key 'r': expected a number in (0, 5) m, got '0' (line 1)");
  EXPECT_STREQ(error_of("r: 5\n", [](const Map& root) { (void)root.number("r", open(0.0, 5.0, "m")); }).what(),
               "t.yaml: key 'r': expected a number in (0, 5) m, got '5' (line 1)");
  EXPECT_STREQ(error_of("w: 1e20\n", [](const Map& root) { (void)root.number("w", closed(0.0, 1e8)); }).what(),
               "t.yaml: key 'w': expected a number in [0, 1e+08], got '1e20' (line 1)");
  EXPECT_STREQ(error_of("d: -1\n", [](const Map& root) { (void)root.number("d", above(0.0, "s")); }).what(),
               "t.yaml: key 'd': expected a number > 0 s, got '-1' (line 1)");
  EXPECT_STREQ(error_of("n: 201\n", [](const Map& root) { (void)root.integer("n", 2, 200); }).what(),
               "t.yaml: key 'n': expected an integer in [2, 200], got '201' (line 1)");
  EXPECT_STREQ(error_of("n: 11\n", [](const Map& root) { (void)root.count("n", 10); }).what(),
               "t.yaml: key 'n': expected at most 10, got '11' (line 1)");
  EXPECT_STREQ(error_of("p: [0, 9]\n", [](const Map& root) { (void)root.numbers<2>("p", closed(0.0, 1.0)); }).what(),
               "t.yaml: key 'p[1]': expected a number in [0, 1], got '9' (line 1)");
}

TEST(config_Reader, RequiredKeysAndCallerRefusals) {
  EXPECT_STREQ(error_of("a: {b: 1}\n", [](const Map& root) { (void)root.map("a").number("c", finite()); }).what(),
               "t.yaml: key 'a.c': expected a number, got nothing (line 1)");
  EXPECT_STREQ(error_of("d: 3\n",
                        [](const Map& root) {
                          if (root.number("d", finite()) > 2) root.fail("d", "expected a duration <= 2 (s)");
                        })
                   .what(),
               "t.yaml: key 'd': expected a duration <= 2 (s), got '3' (line 1)");
  EXPECT_STREQ(error_of("\n\na: 1\n", [](const Map& root) { root.fail("give either 'a' or 'b'"); }).what(),
               "t.yaml: give either 'a' or 'b' (line 3)");
}

TEST(config_Reader, AMisspeltRequiredKeyIsReportedAsUnknown) {
  const Error e = error_of("{radius: 1, heigth: 2}\n", [](const Map& root) {
    (void)root.number("radius", above(0.0));
    (void)root.number("height", above(0.0));
  });
  EXPECT_STREQ(e.what(), "t.yaml: unknown key 'heigth' (expected one of: height, radius) (line 1)");
}

TEST(config_Reader, FileLineStyle) {
  const auto pillar = [](const Map& root) {
    (void)root.number("resolution", above(0.0));
    const Map p = root.list("obstacles").map(0).labelled("obstacles[0] (pillar)");
    (void)p.text("type");
    (void)p.numbers<2>("center");
    (void)p.number("radius", above(0.0));
    (void)p.number("height", above(0.0));
  };
  const std::string head = "resolution: 0.05\nobstacles:\n";
  EXPECT_STREQ(error_of(head + "  - {type: pillar, center: [1, 1], height: 1}\n", pillar, Style::FileLine).what(),
               "t.yaml:3: obstacles[0] (pillar): missing 'radius'");
  EXPECT_STREQ(error_of(head + "  - {type: pillar, center: [1, 1], radius: abc, height: 1}\n", pillar,
                        Style::FileLine)
                   .what(),
               "t.yaml:3: obstacles[0] (pillar): 'radius' must be a number (got abc)");
  EXPECT_STREQ(error_of(head + "  - {type: pillar, center: [1, 1], radius: -2, height: 1}\n", pillar,
                        Style::FileLine)
                   .what(),
               "t.yaml:3: obstacles[0] (pillar): 'radius' must be > 0 (got -2)");
  EXPECT_STREQ(error_of(head + "  - {type: pillar, center: [1], radius: 1, height: 1}\n", pillar, Style::FileLine)
                   .what(),
               "t.yaml:3: obstacles[0] (pillar): 'center' must be a list of 2 numbers (got [1])");
  EXPECT_STREQ(error_of(head + "  - {type: pillar, center: [1, 1], radius: 1, height: 1, base: 0}\n", pillar,
                        Style::FileLine)
                   .what(),
               "t.yaml:3: obstacles[0] (pillar): unknown field 'base' (expected: type, center, radius, height)");
  try {
    const Document doc("a: 1\na: 2\n", "t.yaml", Style::FileLine);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "t.yaml:2: top level: duplicate field 'a' (first at line 1)");
  }
}

TEST(config_Reader, LoadNamesAMissingFile) {
  try {
    (void)Document::load("/nonexistent/x.yaml", "config '/nonexistent/x.yaml'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "config '/nonexistent/x.yaml': cannot open the file");
  }
  const std::string path = std::string(SAFEWALK_BINARY_DIR) + "/test_config_reader.yaml";
  std::ofstream(path) << "a: 1\n";
  const Document doc = Document::load(path, path);
  EXPECT_EQ(doc.root().integer("a", 0, 1), 1);
}

// A file is one document: YAML::Load would keep what comes before a '---' or
// '...' line and drop the rest without a word.
TEST(config_Reader, ASecondDocumentIsRefused) {
  for (const char* text : {"a: 1\n---\nb: 2\n", "a: 1\n...\nb: 2\n", "a: 1\n---\n"}) {
    try {
      const Document doc(text, "t.yaml");
      FAIL() << "no error for:\n" << text;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("t.yaml: not valid YAML: a second document (after a '---' or '...' line)", 0),
                0u)
          << e.what();
    }
  }
  EXPECT_EQ(Document("---\na: 1\n...\n", "t.yaml").root().integer("a", 0, 1), 1);  // markers around one document
}

// A file cut short usually ends mid-line: a last line without a newline is
// refused, in both styles, with the line.
TEST(config_Reader, LoadRefusesAFileWhoseLastLineHasNoNewline) {
  const std::string path = std::string(SAFEWALK_BINARY_DIR) + "/test_config_reader_cut.yaml";
  std::ofstream(path, std::ios::binary) << "a: 1\nb: [1, 2";
  for (const Style style : {Style::KeyPath, Style::FileLine}) {
    try {
      (void)Document::load(path, "cut.yaml", style);
      FAIL() << "no error";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), style == Style::KeyPath
                                 ? "cut.yaml: the last line has no newline: the file may be truncated (line 2)"
                                 : "cut.yaml:2: the last line has no newline: the file may be truncated");
      EXPECT_EQ(e.line(), 2);
    }
  }
  std::ofstream(path, std::ios::binary) << "a: 1\nb: 2";  // valid YAML, still refused
  EXPECT_THROW((void)Document::load(path, "cut.yaml"), Error);
  std::ofstream(path, std::ios::binary) << "";  // empty: nothing to cut
  EXPECT_FALSE(Document::load(path, "cut.yaml").is_map());
}
