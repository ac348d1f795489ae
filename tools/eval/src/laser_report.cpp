// The laser-log part of the evaluation report (see laser_report.hpp).
#include "laser_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "marvel/core/recognition/params.hpp"

namespace marvel::eval {

bool laser_bar_no_false_positive(const LaserRunSummary& s) noexcept {
  return s.false_positives == 0 && s.wrong_poses == 0;
}
bool laser_bar_recall(const LaserRunSummary& s) noexcept { return s.revisit_recall >= 0.8; }
bool laser_bar_pose(const LaserRunSummary& s) noexcept {
  return s.correct_recognitions > 0 && s.median_position_error_m <= 0.3 &&
         s.median_heading_error_deg <= 3.0;
}
bool laser_bars_met(const LaserRunSummary& s) noexcept {
  return laser_bar_no_false_positive(s) && laser_bar_recall(s) && laser_bar_pose(s);
}

std::string pose_error_text(double m, double deg) {
  return fixed(m, 2) + " m " + fixed(deg, 1) + " deg";
}

namespace {

std::vector<std::string> row_of(const std::string& name, const LaserRunSummary& s) {
  const bool any = s.correct_recognitions > 0;
  return {name,
          std::to_string(s.data_sets),
          std::to_string(s.true_revisits),
          std::to_string(s.correct_recognitions),
          std::to_string(s.false_positives),
          std::to_string(s.wrong_poses),
          std::to_string(s.false_negatives),
          std::to_string(s.correct_new),
          std::to_string(s.ambiguous),
          fixed(100.0 * s.revisit_recall, 1) + " %",
          any ? pose_error_text(s.median_position_error_m, s.median_heading_error_deg) : "-",
          any ? pose_error_text(s.max_position_error_m, s.max_heading_error_deg) : "-",
          laser_bars_met(s) ? "met" : "not met"};
}

std::vector<std::string> detail_row_of(const std::string& name, const LaserRunSummary& s) {
  return {name,
          fixed(s.mean_points, 0),
          std::to_string(s.correct_recognitions + s.wrong_poses),
          fixed(100.0 * s.right_place_recall, 1) + " %",
          std::to_string(s.loose_revisits) + " / " + fixed(100.0 * s.loose_recall, 1) + " %",
          std::to_string(s.strict_revisits) + " / " + fixed(100.0 * s.strict_recall, 1) + " %",
          std::to_string(s.models),
          fixed(s.seconds, 1) + " s"};
}

/// The log's path with each data set's pose coloured by its outcome.
std::string trajectory_svg(const LaserLogResult& r, const LaserRun& run, const std::string& title) {
  double lo_x = std::numeric_limits<double>::max(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  for (const auto& d : r.sets) {
    lo_x = std::min(lo_x, d.pose.x_m), hi_x = std::max(hi_x, d.pose.x_m);
    lo_y = std::min(lo_y, d.pose.y_m), hi_y = std::max(hi_y, d.pose.y_m);
  }
  if (r.sets.empty()) lo_x = lo_y = 0, hi_x = hi_y = 1;
  const double span = std::max({hi_x - lo_x, hi_y - lo_y, 1.0});
  const int size = 300;
  auto X = [&](double x) { return 10 + (x - lo_x) / span * (size - 20); };
  auto Y = [&](double y) { return 30 + (hi_y - y) / span * (size - 20); };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(size) +
                  "\" height=\"" + std::to_string(size + 40) +
                  "\" font-family=\"sans-serif\" font-size=\"11\"><rect width=\"100%\" "
                  "height=\"100%\" fill=\"white\" stroke=\"#ccc\"/>";
  s += "<text x=\"6\" y=\"14\">" + html_escape(title) + "</text>";
  std::string path;
  for (const auto& d : r.sets) {
    path += (path.empty() ? "M" : " L") + fixed(X(d.pose.x_m), 1) + "," + fixed(Y(d.pose.y_m), 1);
  }
  s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"#bbb\"/>";
  for (const auto& dec : run.decisions) {
    if (dec.data_set >= r.sets.size()) continue;
    const auto& p = r.sets[dec.data_set].pose;
    const char* colour = "#999";
    switch (dec.outcome) {
      case LaserOutcome::correct_recognition: colour = "#2ca02c"; break;
      case LaserOutcome::false_positive: colour = "#d62728"; break;
      case LaserOutcome::wrong_pose: colour = "#000000"; break;
      case LaserOutcome::false_negative: colour = "#ff7f0e"; break;
      case LaserOutcome::correct_new: colour = "#1f77b4"; break;
      case LaserOutcome::ambiguous: colour = "#9467bd"; break;
    }
    s += "<circle cx=\"" + fixed(X(p.x_m), 1) + "\" cy=\"" + fixed(Y(p.y_m), 1) +
         "\" r=\"2.5\" fill=\"" + colour + "\"/>";
  }
  s += "<text x=\"6\" y=\"" + std::to_string(size + 20) +
       "\" font-size=\"10\"><tspan fill=\"#2ca02c\">correct</tspan> <tspan "
       "fill=\"#d62728\">false pos.</tspan> <tspan fill=\"#000000\">wrong pose</tspan> <tspan "
       "fill=\"#ff7f0e\">false neg.</tspan></text>";
  s += "<text x=\"6\" y=\"" + std::to_string(size + 33) +
       "\" font-size=\"10\"><tspan fill=\"#1f77b4\">new place</tspan> <tspan "
       "fill=\"#9467bd\">ambiguous</tspan></text>";
  return s + "</svg>";
}

}  // namespace

void add_laser_sections(HtmlReport& report, const std::vector<LaserLogResult>& logs,
                        const LaserDataSetParams& p, const LaserScoring& sc) {
  report.heading("Real data: office laser logs");
  report.paragraph(
      "Each log's scans become MARVEL data sets: a data set is taken every " +
      fixed(p.spacing_m, 1) + " m of path (or " +
      fixed(p.turn_spacing_rad * 180.0 / 3.14159265358979, 0) + " deg of turn); the endpoints (" +
      fixed(p.min_range_m, 2) + " to " + fixed(p.max_range_m, 1) + " m) of the scans within " +
      fixed(p.window_m, 1) +
      " m of path before and after its pose are put in that pose's frame (x to the right, y "
      "forward) "
      "on the " +
      fixed(p.grid_size_ft, 1) + " ft grid; a square needs " + std::to_string(p.min_hits) +
      " endpoints, and the " + std::to_string(p.max_points) +
      " squares with most endpoints are kept (thinning to the size of a stereo data set), each "
      "as one point of weight 1 " +
      std::string(p.endpoint_mean ? "at the mean of its endpoints (as the stereo data sets place "
                                    "a square's point at its edges' mean floor position)"
                                  : "at the square's centre") +
      ". The online loop then takes the data sets in time order: recognise against the current "
      "place and "
      "its neighbours in the topological map (every model when none passes), update the model on "
      "success, else create a new model. A location estimate follows the odometry between data "
      "sets (the corrected motion with noise of " +
      fixed(100 * LaserLoopParams{}.odometry_noise_fraction, 0) + "% of the distance and " +
      fixed(LaserLoopParams{}.odometry_noise_deg_per_m, 1) +
      " deg per metre: the logs carry no raw odometry) and is re-anchored at every recognition; "
      "after an ambiguous decision the model nearest the estimate (within " +
      fixed(LaserLoopParams{}.locate_radius_m, 0) +
      " m) is taken as the current place, so its neighbours are tried first. The estimate's "
      "prediction of the robot's pose in each model within that distance is also refined as an "
      "initial alignment (10.1), and decides an ambiguous search when exactly one passing model "
      "agrees with it. " +
      std::string(LaserLoopParams{}.gate_sigmas > 0.0
                      ? "A pass whose pose contradicts the prediction (farther than " +
                            fixed(LaserLoopParams{}.gate_sigmas, 0) +
                            " standard deviations of the odometry noise along the chain of "
                            "frames from that model to the estimate, plus " +
                            fixed(LaserLoopParams{}.gate_floor_m, 1) + " m and " +
                            fixed(LaserLoopParams{}.gate_floor_deg, 0) +
                            " deg) is refused: a look-alike place. "
                      : std::string()) +
      std::string(LaserLoopParams{}.widen_after_near_miss
                      ? "A first round (the current place and its neighbours) that only nearly "
                        "passes goes on to every model, as one that fails does. "
                      : std::string()) +
      std::string(LaserLoopParams{}.best_of_agreeing
                      ? "Several passing models that all agree with the prediction (one place "
                        "modelled twice) are decided for the best of them. "
                      : std::string()) +
      std::string(LaserLoopParams{}.combine_ambiguous
                      ? "An ambiguous data set is combined with the next one by the odometry "
                        "(10.2) and the two are recognised as one; the ambiguous data set itself "
                        "stays counted as ambiguous."
                      : "An ambiguous data set changes nothing (it is not combined with the "
                        "next one: measured no better on these logs)."));
  report.paragraph(
      "Scoring uses the logs' corrected poses as truth. The overlap of a data set with a model is "
      "the "
      "fraction of the data set's points that lie within " +
      fixed(sc.match_squares, 1) +
      " grid squares of a model point, both placed in the world with the true poses (the "
      "model-side "
      "overlap is the fraction of the model's weight near a data point). A data set is a true "
      "revisit when, for a model existing before it, the recognition test of 6.1 passes at the "
      "true transform with the data set's own points (also when it was recognised combined with "
      "an earlier ambiguous one) (data overlap at least the data threshold, model overlap at least "
      "the model "
      "threshold): recognition was possible, as the thesis counts trials with correct recognition "
      "possible. The looser count of data sets overlapping a model by at least " +
      fixed(100 * sc.loose_revisit_overlap, 0) +
      "% is given beside it. A recognition is of the right place when the recognised model "
      "overlaps the data set by at least " +
      fixed(100 * sc.correct_overlap, 0) +
      "%; otherwise it is a false positive (a model whose place is elsewhere). Its pose error is "
      "the distance and the heading difference between the recognised robot pose and the true "
      "pose of the data set in the model's frame. A recognition of the right place is correct "
      "when its pose error is within " +
      fixed(sc.wrong_pose_position_m, 1) + " m and " + fixed(sc.wrong_pose_heading_deg, 0) +
      " deg; beyond either it is a wrong-pose recognition (e.g. a corridor matched 180 deg "
      "around), counted on its own and against the no-false-positive goal, since the model "
      "update then merges the data set at the wrong pose. The recall counts correct "
      "recognitions of true revisits; the pose errors (median, max) are those of the correct "
      "recognitions. A new model for a true revisit is a false negative; for other data sets a "
      "correct new place. The baseline runs the same refinement from the identity transform "
      "only, without the line-pair alignments of Chapter 5, in the same run.");
  std::vector<std::vector<std::string>> rows, details;
  std::vector<std::string> classes;
  for (const auto& l : logs) {
    for (const LaserRun* run : {&l.marvel, &l.baseline}) {
      const std::string name = l.log + (run == &l.marvel ? " (MARVEL)" : " (baseline)");
      rows.push_back(row_of(name, run->summary));
      details.push_back(detail_row_of(name, run->summary));
      classes.emplace_back(laser_bars_met(run->summary) ? "met" : "not-met");
    }
  }
  report.table({"log / method", "data sets", "true revisits", "correct", "false pos.", "wrong pose",
                "false neg.", "correct new", "ambiguous", "recall", "median pose error",
                "max pose error", "goals"},
               rows, kLaserSummaryTableId, classes);
  report.paragraph(
      "Details: points per data set; recognitions of the right place and the recall when "
      "wrong-pose recognitions are counted as correct (the scoring without the pose limits); the "
      "loose revisits and their recall; the stricter count of true revisits, the recognition "
      "test passing at the true transform within the test's own radius (" +
      fixed(core::recognition::RecognitionParams{}.recognition_radius_squares, 0) +
      " square) instead of the scoring's " + fixed(sc.match_squares, 1) +
      ", and its recall; models at the end; the loop's wall time.");
  report.table({"log / method", "points", "right place", "recall, any pose",
                "loose revisits / recall", "test-radius revisits / recall", "models", "time"},
               details, "laser-details");
  std::vector<std::pair<std::string, std::string>> figs;
  for (const auto& l : logs) {
    figs.emplace_back(trajectory_svg(l, l.marvel, l.log + ": MARVEL"),
                      l.log + ": data-set poses on the true path, by outcome (MARVEL)");
    figs.emplace_back(trajectory_svg(l, l.baseline, l.log + ": baseline"),
                      l.log + ": the same with the identity-start baseline");
  }
  report.figures(figs);
}

}  // namespace marvel::eval
