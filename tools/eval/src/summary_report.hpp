// The top of the evaluation report: the goals at a glance, ours beside the thesis' (or
// the baseline's) figures, met or not.
#pragma once

#include <vector>

#include "laser_report.hpp"
#include "report.hpp"
#include "sim_protocol.hpp"

namespace marvel::eval {

/// The id of the goals table (for tests and screenshots).
inline constexpr const char* kGoalsTableId = "goals-summary";

/// Appends the goals table: the simulated protocol's goals when `sim` is given, the laser
/// logs' goals when `laser` is non-empty (scored with `scoring`, whose pose limits the note
/// under the table names).
void add_goals_summary(HtmlReport& report, const SimSummary* sim,
                       const std::vector<LaserLogResult>& laser, const LaserScoring& scoring);

}  // namespace marvel::eval
