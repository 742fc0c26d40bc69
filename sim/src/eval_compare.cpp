// Pooled summaries of several seeds and paired comparisons of two strategies
// on the same crowds (eval_io.hpp).
#include "safewalk/sim/eval_io.hpp"

#include "safewalk/sim/intervals.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace safewalk::sim {

namespace {

using nlohmann::json;

constexpr std::uint64_t kPairedBootstrapSeed = 0x9a1bed;  // seed of the paired bootstrap

// The parameters that make the crowds of an evaluation.
json crowd_key(const EvalParams& p) {
  return {{"seed", p.seed},         {"crowds", p.crowds},       {"persons", p.persons},
          {"crowd_speed", p.crowd_speed}, {"lateral_std", p.lateral_std}, {"duration", p.duration},
          {"reference_speed", p.reference_speed}, {"perception_range", p.perception_range}};
}

// Everything but the seed and the crowd count.
json setting_key(const EvalParams& p) {
  return {{"strategy", p.strategy}, {"persons", p.persons}, {"crowd_speed", p.crowd_speed},
          {"lateral_std", p.lateral_std}, {"horizon", p.horizon}, {"fov", p.fov},
          {"position_uncertainty", p.position_uncertainty}, {"velocity_uncertainty", p.velocity_uncertainty},
          {"duration", p.duration}, {"reference_speed", p.reference_speed},
          {"perception_range", p.perception_range}, {"config_file", p.config_file}, {"map", p.map}};
}

json interval_json(const std::optional<Interval>& i) {
  return i ? json::array({i->low, i->high}) : json(nullptr);
}

}  // namespace

void pool_outputs(const std::string& out, const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw EvalError("pool: no evaluation folder given");
  std::vector<RunRow> rows;
  json seeds = json::array();
  const EvalParams first = read_params(dirs.front());
  for (const auto& dir : dirs) {
    const EvalParams p = read_params(dir);
    if (setting_key(p) != setting_key(first))
      throw EvalError("pool: " + dir + " was run with other parameters than " + dirs.front() + " (" +
                      setting_key(p).dump() + " vs " + setting_key(first).dump() + ")");
    seeds.push_back(p.seed);
    for (auto& r : read_rows(dir)) rows.push_back(std::move(r));
  }
  json summary = json::parse(summary_json(first, rows));
  summary["pooled_from"] = dirs;
  summary["seeds"] = seeds;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw EvalError(out + ": cannot create the output folder: " + ec.message());
  std::ofstream file(std::filesystem::path(out) / "summary.json");
  file << summary.dump(2) << "\n";
  if (!file) throw EvalError(out + "/summary.json: cannot write");
}

std::string compare_outputs_json(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  if (a.empty() || a.size() != b.size())
    throw EvalError("compare: give as many folders for a as for b (at least one each)");
  std::vector<bool> a_failed, b_failed;
  json strategies = {{"a", json::array()}, {"b", json::array()}};
  for (std::size_t f = 0; f < a.size(); ++f) {
    const EvalParams pa = read_params(a[f]), pb = read_params(b[f]);
    if (crowd_key(pa) != crowd_key(pb))
      throw EvalError("compare: " + a[f] + " and " + b[f] + " did not run the same crowds (" +
                      crowd_key(pa).dump() + " vs " + crowd_key(pb).dump() + ")");
    strategies["a"].push_back(pa.strategy);
    strategies["b"].push_back(pb.strategy);
    const auto ra = read_rows(a[f]), rb = read_rows(b[f]);
    if (ra.size() != rb.size())
      throw EvalError("compare: " + a[f] + " and " + b[f] + " hold different numbers of runs");
    for (std::size_t i = 0; i < ra.size(); ++i) {
      if (ra[i].index != rb[i].index || ra[i].seed != rb[i].seed)
        throw EvalError("compare: run " + std::to_string(i) + " of " + a[f] + " and of " + b[f] +
                        " are not the same crowd");
      a_failed.push_back(ra[i].result.failed());
      b_failed.push_back(rb[i].result.failed());
    }
  }
  const PairedComparison c = compare_paired(a_failed, b_failed, kPairedBootstrapSeed);
  const double n = static_cast<double>(c.pairs);
  const json j = {{"a", a},
                  {"b", b},
                  {"a_strategies", strategies["a"]},
                  {"b_strategies", strategies["b"]},
                  {"pairs", c.pairs},
                  {"a_failures", c.a_only + c.both},
                  {"b_failures", c.b_only + c.both},
                  {"a_failure_rate", n > 0 ? json(static_cast<double>(c.a_only + c.both) / n) : json(nullptr)},
                  {"b_failure_rate", n > 0 ? json(static_cast<double>(c.b_only + c.both) / n) : json(nullptr)},
                  {"a_only", c.a_only},
                  {"b_only", c.b_only},
                  {"both", c.both},
                  {"neither", c.neither},
                  {"mcnemar_p", c.mcnemar_p},
                  {"rate_difference", c.difference ? json(c.difference->estimate) : json(nullptr)},
                  {"rate_difference_ci95", interval_json(c.difference)}};
  return j.dump(2) + "\n";
}

}  // namespace safewalk::sim
