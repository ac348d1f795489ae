// The laser-log part of the evaluation report.
#pragma once

#include <string>
#include <vector>

#include "laser_data_sets.hpp"
#include "laser_eval.hpp"
#include "report.hpp"

namespace marvel::eval {

struct LaserLogResult {
  std::string log;
  std::vector<LaserDataSet> sets;
  LaserRun marvel;
  LaserRun baseline;
};

/// The id of the laser summary table (for tests and screenshots).
inline constexpr const char* kLaserSummaryTableId = "laser-summary";

/// The goals for the real logs, one by one: no false positive (neither a wrong place
/// nor a wrong pose), >= 80 % of true revisits recognised, median pose error of the correct
/// recognitions within 0.3 m and 3 deg (none recognised: not met); and all three.
[[nodiscard]] bool laser_bar_no_false_positive(const LaserRunSummary& s) noexcept;
[[nodiscard]] bool laser_bar_recall(const LaserRunSummary& s) noexcept;
[[nodiscard]] bool laser_bar_pose(const LaserRunSummary& s) noexcept;
[[nodiscard]] bool laser_bars_met(const LaserRunSummary& s) noexcept;

/// "0.07 m 0.7 deg".
[[nodiscard]] std::string pose_error_text(double m, double deg);

void add_laser_sections(HtmlReport& report, const std::vector<LaserLogResult>& logs,
                        const LaserDataSetParams& data_params, const LaserScoring& scoring);

}  // namespace marvel::eval
