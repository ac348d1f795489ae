// The goals at the top of the evaluation report (see summary_report.hpp).
#include "summary_report.hpp"

#include <functional>
#include <string>

namespace marvel::eval {

namespace {

std::string pct(double f) { return fixed(100.0 * f, 1) + " %"; }

/// "intel 0", "aces 5", ... over the logs for one method, one per line.
std::string per_log(const std::vector<LaserLogResult>& logs, bool baseline,
                    const std::function<std::string(const LaserRunSummary&)>& figure) {
  std::string s;
  for (const auto& l : logs) {
    if (!s.empty()) s += '\n';
    s += l.log + " " + figure(baseline ? l.baseline.summary : l.marvel.summary);
  }
  return s;
}

bool all_logs(const std::vector<LaserLogResult>& logs,
              const std::function<bool(const LaserRunSummary&)>& bar) {
  for (const auto& l : logs) {
    if (!bar(l.marvel.summary)) return false;
  }
  return !logs.empty();
}

}  // namespace

void add_goals_summary(HtmlReport& report, const SimSummary* sim,
                       const std::vector<LaserLogResult>& laser, const LaserScoring& scoring) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> classes;
  auto add = [&](std::vector<std::string> row, bool met) {
    row.emplace_back(met ? "met" : "not met");
    rows.push_back(std::move(row));
    classes.emplace_back(met ? "met" : "not-met");
  };
  if (sim != nullptr) {
    const SimSummary& s = *sim;
    const std::string where = "Simulated rooms: ";
    add({where + "no false positive in the " + std::to_string(s.trials) + " trials",
         std::to_string(s.false_positives), "0"},
        s.bar_no_false_positive);
    add({where + "false negatives of the Model 1 trials <= 14 %", pct(s.fn_rate_model1), "27 %"},
        s.bar_fn_model1);
    add({where + "false negatives <= 5 % for every model from Model 5",
         "worst " + pct(s.max_fn_rate_from_model5), "10 %"},
        s.bar_fn_from_model5);
    add({where + "localisation median within 0.5 ft and 3 deg",
         fixed(s.localisation.median_ft, 2) + " ft " + fixed(s.localisation.median_deg, 1) + " deg",
         "not given"},
        s.bar_localisation_median);
    add({where + "every accepted trial within 1 ft and 10 deg",
         "max " + fixed(s.localisation.max_ft, 2) + " ft " + fixed(s.localisation.max_deg, 1) +
             " deg",
         "within 1 ft and 10 deg"},
        s.bar_localisation_max);
  }
  if (!laser.empty()) {
    const std::string where = "Laser logs: ";
    auto fp = [](const LaserRunSummary& s) {
      return std::to_string(s.false_positives) +
             (s.wrong_poses > 0 ? " + " + std::to_string(s.wrong_poses) + " wrong pose" : "");
    };
    auto recall = [](const LaserRunSummary& s) { return pct(s.revisit_recall); };
    auto pose = [](const LaserRunSummary& s) {
      return s.correct_recognitions == 0
                 ? std::string("-")
                 : pose_error_text(s.median_position_error_m, s.median_heading_error_deg);
    };
    add({where + "no false positive (wrong place or wrong pose)", per_log(laser, false, fp),
         per_log(laser, true, fp)},
        all_logs(laser, laser_bar_no_false_positive));
    add({where + "at least 80 % of true revisits recognised", per_log(laser, false, recall),
         per_log(laser, true, recall)},
        all_logs(laser, laser_bar_recall));
    add({where + "median pose error within 0.3 m and 3 deg", per_log(laser, false, pose),
         per_log(laser, true, pose)},
        all_logs(laser, laser_bar_pose));
  }
  report.heading("Summary: the goals");
  report.table({"Goal", "Ours", "Thesis / baseline", "Result"}, rows, kGoalsTableId, classes);
  std::string note;
  if (sim != nullptr) {
    note =
        "Simulated rooms: the thesis' figures on its rooms (8.2-8.3) beside ours, at the "
        "thesis thresholds on the 1 ft grid.";
  }
  if (!laser.empty()) {
    note += std::string(note.empty() ? "" : " ") +
            "Laser logs, per log: the baseline (the same refinement from the identity "
            "transform, in the same run) beside ours; a wrong pose is a recognition of the right "
            "place whose pose is more than " +
            fixed(scoring.wrong_pose_position_m, 1) + " m or " +
            fixed(scoring.wrong_pose_heading_deg, 0) +
            " deg off, counted against the no-false-positive goal; pose errors are those of the "
            "correct recognitions.";
  }
  if (!note.empty()) report.paragraph(note);
}

}  // namespace marvel::eval
