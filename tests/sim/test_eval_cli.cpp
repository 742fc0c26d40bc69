// safewalk-eval's command line is checked before a batch starts: a bad
// --seed, --jobs, --crowds, --shard or --out is one message naming the flag
// and exit status 2, with no crowd run and nothing written. pool and compare
// take evaluation folders and refuse folders that do not fit together.
#include "checker_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace safewalk::sim::testing;

namespace {

// A quick valid batch (one crowd, 0.5 s) with `args` added.
CheckResult eval(const std::string& out, const std::string& args) {
  return run_command(std::string(SAFEWALK_EVAL_EXE) + " --crowds 1 --persons 2 --duration 0.5 --out '" + out +
                     "' " + args);
}

}  // namespace

TEST(EvalCli, BadFlagsExit2BeforeAnyCrowdRuns) {
  const auto dir = scratch_dir("eval-cli-checks");
  const auto file = dir / "a-file";
  std::ofstream(file) << "not a folder\n";
  struct Case {
    std::string args, message;
  };
  const std::string out = (dir / "never").string();
  for (const Case& c : std::vector<Case>{
           {"--seed -1", "--seed: expects an integer in [0, 18446744073709551615], got '-1'"},
           {"--seed 18446744073709551616", "--seed: expects an integer in [0, 18446744073709551615]"},
           {"--seed 1e3", "--seed: expects an integer"},
           {"--seed many", "--seed"},
           {"--jobs 0", "--jobs: Value 0 not in range 1 to 1024"},
           {"--jobs 100000", "--jobs: Value 100000 not in range"},
           {"--jobs two", "--jobs"},
           {"--crowds 0", "--crowds: Value 0 not in range"},
           {"--lateral-std -0.1", "--lateral-std: Value -0.1 not in range"},
           {"--shard 2/2", "--shard: expects I/K with 0 <= I < K, got '2/2'"},
           {"--shard 0/0", "--shard: expects I/K with 0 <= I < K, got '0/0'"},
           {"--shard -1/2", "--shard: expects I/K with 0 <= I < K, got '-1/2'"},
           {"--shard 1/2x", "--shard: expects I/K (e.g. 0/4), got '1/2x'"},
           {"--shard 3", "--shard: expects I/K (e.g. 0/4), got '3'"},
           // crowd models (docs/crowds.md)
           {"--crowd-model helbing", "--crowd-model: expects inattentive, social_force or orca, got 'helbing'"},
           {"--standing-fraction 1.5", "--standing-fraction: Value 1.5 not in range"},
           {"--group-sizes 1 -1", "--group-sizes"},
           {"--orca-horizon 0", "--orca-horizon"},
       }) {
    const auto r = eval(out, c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << ": " << r.output;
    EXPECT_EQ(r.output.find("[safewalk-eval]"), std::string::npos) << c.args << ": a crowd ran";
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }

  const auto is_file = run_command(std::string(SAFEWALK_EVAL_EXE) + " --crowds 1 --out '" + file.string() + "'");
  EXPECT_EQ(is_file.status, 2) << is_file.output;
  EXPECT_EQ(is_file.output, "safewalk-eval: --out: '" + file.string() + "' is a file, not a folder\n");
  const auto under_file = eval((file / "sub").string(), "");
  EXPECT_EQ(under_file.status, 2) << under_file.output;
  EXPECT_EQ(under_file.output.rfind("safewalk-eval: --out: '" + (file / "sub").string() + "' cannot be created: ", 0),
            0u)
      << under_file.output;
}

TEST(EvalCli, ValidEdgeValuesRun) {
  const auto dir = scratch_dir("eval-cli-edges");
  const auto r = eval((dir / "e").string(), "--seed 18446744073709551615 --jobs 1 --shard 0/1");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "e" / "runs.csv"));
}

// --lateral-std reaches the crowd generator: the same seed draws the same
// standard normals, so the people's speeds along y scale with it (none at
// 0), and params.json records it.
TEST(EvalCli, LateralStdSetsTheSpreadOfSidewaysSpeeds) {
  const auto dir = scratch_dir("eval-cli-lateral");
  const auto sideways = [&](const std::string& name, const std::string& value) {
    const auto r = run_command(std::string(SAFEWALK_EVAL_EXE) + " --crowds 3 --persons 2 --duration 0.5 --out '" +
                               (dir / name).string() + "' --lateral-std " + value);
    EXPECT_EQ(r.status, 0) << r.output;
    std::vector<double> vy;
    std::ifstream crowds(dir / name / "crowds.jsonl");
    for (std::string line; std::getline(crowds, line);) {
      const nlohmann::json crowd = nlohmann::json::parse(line);
      for (const auto& person : crowd.at("people")) vy.push_back(person.at("vy").get<double>());
    }
    std::ifstream params(dir / name / "params.json");
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(params).at("lateral_std").get<double>(), std::stod(value));
    return vy;
  };
  const std::vector<double> none = sideways("none", "0"), base = sideways("base", "0.2"), wide = sideways("wide", "0.4");
  ASSERT_EQ(base.size(), 6u);  // 3 crowds of 2 people
  ASSERT_EQ(none.size(), base.size());
  ASSERT_EQ(wide.size(), base.size());
  for (std::size_t k = 0; k < base.size(); ++k) {
    EXPECT_EQ(none[k], 0.0) << k;
    EXPECT_NE(base[k], 0.0) << k;
    EXPECT_NEAR(wide[k], 2.0 * base[k], 1e-12) << k;
  }
}

TEST(EvalCli, PoolAndCompareTakeEvaluationFoldersAndNameWhatIsWrong) {
  const auto dir = scratch_dir("eval-cli-pool");
  const std::string exe = SAFEWALK_EVAL_EXE;
  ASSERT_EQ(eval((dir / "s1").string(), "--seed 1 --strategy mitigation").status, 0);
  ASSERT_EQ(eval((dir / "s2").string(), "--seed 2 --strategy mitigation").status, 0);
  ASSERT_EQ(eval((dir / "e1").string(), "--seed 1 --strategy emergency_stop").status, 0);
  const auto pooled = run_command(exe + " pool --out '" + (dir / "p").string() + "' '" + (dir / "s1").string() +
                                  "' '" + (dir / "s2").string() + "'");
  EXPECT_EQ(pooled.status, 0) << pooled.output;
  EXPECT_NE(pooled.output.find("runs 2,"), std::string::npos) << pooled.output;
  const auto paired = run_command(exe + " compare --a '" + (dir / "s1").string() + "' --b '" +
                                  (dir / "e1").string() + "'");
  EXPECT_EQ(paired.status, 0) << paired.output;
  EXPECT_NE(paired.output.find("\"mcnemar_p\""), std::string::npos) << paired.output;
  // Other crowds (seed 2 against seed 1): exit 1, one line naming both folders.
  const auto other = run_command(exe + " compare --a '" + (dir / "s2").string() + "' --b '" +
                                 (dir / "e1").string() + "'");
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.output.find("did not run the same crowds"), std::string::npos) << other.output;
  const auto missing = run_command(exe + " compare --a '" + (dir / "s1").string() + "'");
  EXPECT_EQ(missing.status, 2) << missing.output;
  const auto strategies = run_command(exe + " pool --out '" + (dir / "q").string() + "' '" +
                                      (dir / "s1").string() + "' '" + (dir / "e1").string() + "'");
  EXPECT_EQ(strategies.status, 1);
  EXPECT_NE(strategies.output.find("other parameters"), std::string::npos) << strategies.output;
}
