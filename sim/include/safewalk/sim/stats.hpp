// safewalk::sim — the statistics helpers of safewalk/planner/stats.hpp, under
// the simulator's namespace (the run summary and the evaluator use them).
#pragma once

#include "safewalk/planner/stats.hpp"

namespace safewalk::sim {

using planner::median;
using planner::percentile;
using planner::time_stats;
using planner::TimeStats;

}  // namespace safewalk::sim
