// marvel-eval: the evaluation of thesis Ch. 8 on the simulated world and on real laser logs,
// written as one HTML report (docs/tools/marvel-eval.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "laser_data_sets.hpp"
#include "laser_eval.hpp"
#include "laser_report.hpp"
#include "report.hpp"
#include "sim_protocol.hpp"
#include "sim_report.hpp"
#include "summary_report.hpp"

namespace fs = std::filesystem;
using namespace marvel::eval;

namespace {

const std::vector<std::string> kLogs{"intel", "aces", "csail", "freiburg-079"};

std::string json_summary(const LaserRunSummary& s) {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "{\"data_sets\": %zu, \"true_revisits\": %zu, \"correct\": %zu, "
                "\"false_positives\": %zu, \"wrong_poses\": %zu, \"false_negatives\": %zu, "
                "\"correct_new\": %zu, \"ambiguous\": %zu, \"revisit_recall\": %.4f, "
                "\"right_place_recall\": %.4f, \"median_position_error_m\": %.4f, "
                "\"median_heading_error_deg\": %.4f, \"max_position_error_m\": %.4f, "
                "\"max_heading_error_deg\": %.4f, \"models\": %zu, \"seconds\": %.2f}",
                s.data_sets, s.true_revisits, s.correct_recognitions, s.false_positives,
                s.wrong_poses, s.false_negatives, s.correct_new, s.ambiguous, s.revisit_recall,
                s.right_place_recall, s.median_position_error_m, s.median_heading_error_deg,
                s.max_position_error_m, s.max_heading_error_deg, s.models, s.seconds);
  return buf;
}

void print_summary(const std::string& name, const LaserRunSummary& s) {
  std::printf(
      "laser %-29s data sets %4zu  revisits %4zu  correct %4zu  FP %3zu  wrong pose %2zu  FN %3zu  "
      "new %4zu  ambiguous %3zu  recall %5.1f%% (any pose %.1f%%, loose %zu, %.1f%%)  median "
      "error %.2f m %.1f deg  max %.2f m %.1f deg  %.1f s  goals %s\n",
      name.c_str(), s.data_sets, s.true_revisits, s.correct_recognitions, s.false_positives,
      s.wrong_poses, s.false_negatives, s.correct_new, s.ambiguous, 100.0 * s.revisit_recall,
      100.0 * s.right_place_recall, s.loose_revisits, 100.0 * s.loose_recall,
      s.median_position_error_m, s.median_heading_error_deg, s.max_position_error_m,
      s.max_heading_error_deg, s.seconds, laser_bars_met(s) ? "met" : "NOT met");
}

/// Runs the laser part; fills `logs` and the JSON lines. False (with a message) on bad input.
bool run_laser(const fs::path& dir, const fs::path& csv_dir, const std::vector<std::string>& names,
               const LaserDataSetParams& params, const LaserScoring& scoring,
               const LaserLoopParams& loop, std::vector<LaserLogResult>& logs,
               std::vector<std::string>& json) {
  for (const std::string& name : names) {
    const fs::path file = dir / (name + "-corrected.log.gz");
    auto scans = read_carmen_log(file.string());
    if (!scans) {
      std::cerr << "marvel-eval: " << scans.error().describe() << '\n';
      return false;
    }
    LaserLogResult r;
    r.log = name;
    r.sets = make_laser_data_sets(*scans, params);
    for (LaserMethod m : {LaserMethod::marvel, LaserMethod::baseline}) {
      auto run = run_laser_log(name, r.sets, m, scoring, params.grid_size_ft, loop);
      if (!run) {
        std::cerr << "marvel-eval: " << run.error() << '\n';
        return false;
      }
      (m == LaserMethod::marvel ? r.marvel : r.baseline) = std::move(*run);
    }
    if (!csv_dir.empty()) {
      for (const LaserRun* run : {&r.marvel, &r.baseline}) {
        std::ofstream csv(csv_dir / (name + (run == &r.marvel ? "-marvel" : "-baseline") + ".csv"));
        csv << "data_set,x_m,y_m,theta_rad,points,verdict,outcome,place,best_overlap,"
               "chosen_overlap,data_fraction,model_fraction,position_error_m,heading_error_deg,"
               "candidates,true_revisit,revisit_at_test_radius,passed,near_misses,refused,"
               "combined,prior_distance_m,prior_heading_deg,gate_m,gate_deg,closest,"
               "closest_overlap,closest_error_m,closest_error_deg,closest_prior_m,"
               "closest_prior_deg\n";
        for (const LaserDecision& d : run->decisions) {
          const LaserDataSet& set = r.sets[d.data_set];
          csv << d.data_set << ',' << set.pose.x_m << ',' << set.pose.y_m << ','
              << set.pose.theta_rad << ',' << set.points.size() << ','
              << marvel::core::pipeline::to_string(d.verdict) << ',' << to_string(d.outcome) << ','
              << d.place << ',' << d.best_overlap << ',' << d.chosen_overlap << ','
              << d.data_fraction << ',' << d.model_fraction << ',' << d.position_error_m << ','
              << d.heading_error_deg << ',' << d.candidates << ',' << d.true_revisit << ','
              << d.revisit_at_test_radius << ',' << d.passed << ',' << d.near_misses << ','
              << d.refused << ',' << d.combined << ',' << d.prior_distance_m << ','
              << d.prior_heading_deg << ',' << d.gate_m << ',' << d.gate_deg << ',' << d.closest
              << ',' << d.closest_overlap << ',' << d.closest_error_m << ',' << d.closest_error_deg
              << ',' << d.closest_prior_m << ',' << d.closest_prior_deg << '\n';
        }
      }
    }
    print_summary(name + " (MARVEL)", r.marvel.summary);
    print_summary(name + " (baseline)", r.baseline.summary);
    json.push_back("\"" + name + "\": {\"marvel\": " + json_summary(r.marvel.summary) +
                   ", \"baseline\": " + json_summary(r.baseline.summary) + "}");
    logs.push_back(std::move(r));
  }
  return true;
}

std::string json_sim(const SimSummary& s) {
  char buf[900];
  std::snprintf(buf, sizeof buf,
                "{\"grid_size_ft\": %.2f, \"trials\": %d, \"same_room_trials\": %d, "
                "\"false_positives\": %d, \"false_negatives\": %d, \"fn_rate_model1\": %.4f, "
                "\"max_fn_rate_from_model5\": %.4f, \"lowest_model_threshold_pct\": %d, "
                "\"lowest_data_threshold_pct\": %d, \"truth_fallbacks\": %d, \"seconds\": %.2f, "
                "\"bars\": {\"no_false_positive\": %s, \"fn_model1\": %s, \"fn_from_model5\": %s, "
                "\"localisation_median\": %s, \"localisation_max\": %s}}",
                s.grid_size_ft, s.trials, s.same_room_trials, s.false_positives, s.false_negatives,
                s.fn_rate_model1, s.max_fn_rate_from_model5, s.lowest_model_threshold_pct,
                s.lowest_data_threshold_pct, s.truth_fallbacks, s.seconds_total,
                s.bar_no_false_positive ? "true" : "false", s.bar_fn_model1 ? "true" : "false",
                s.bar_fn_from_model5 ? "true" : "false",
                s.bar_localisation_median ? "true" : "false",
                s.bar_localisation_max ? "true" : "false");
  return buf;
}

void print_sim(const SimSummary& s) {
  auto yes = [](bool b) { return b ? "met" : "NOT met"; };
  std::printf(
      "sim protocol: %d trials (%d same room) at %.1f ft; false positives %d (%s); false "
      "negatives %d; Model 1 FN rate %.1f%% (%s); worst FN rate from Model 5 %.1f%% (%s); "
      "lowest no-FP thresholds: model %d%%, data %d%%; %.1f s\n",
      s.trials, s.same_room_trials, s.grid_size_ft, s.false_positives, yes(s.bar_no_false_positive),
      s.false_negatives, 100.0 * s.fn_rate_model1, yes(s.bar_fn_model1),
      100.0 * s.max_fn_rate_from_model5, yes(s.bar_fn_from_model5), s.lowest_model_threshold_pct,
      s.lowest_data_threshold_pct, s.seconds_total);
  std::printf("sim localisation: median %s (%s), every accepted trial %s (%s)\n",
              s.bar_localisation_median ? "within 0.5 ft and 3 deg" : "outside 0.5 ft / 3 deg",
              yes(s.bar_localisation_median),
              s.bar_localisation_max ? "within 1 ft and 10 deg" : "not all within 1 ft / 10 deg",
              yes(s.bar_localisation_max));
}

bool write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"marvel-eval: the thesis' Chapter 8 evaluation (simulated world, real laser logs)",
               "marvel-eval"};
  app.require_subcommand(1);
  fs::path out_dir;
  fs::path logs_dir;
  std::vector<std::string> names = kLogs;
  LaserDataSetParams laser_params;
  LaserScoring scoring;
  LaserLoopParams loop;

  auto* laser = app.add_subcommand("laser", "The online loop over the real laser logs");
  SimProtocolOptions sim_options;
  sim_options.scenes_dir = "sim/scenes";
  auto* sim = app.add_subcommand("sim", "The thesis protocol (8.1-8.7) on the simulated tour");
  auto* all = app.add_subcommand("all", "Both: the simulated protocol and the laser logs");
  for (auto* sub : {sim, all}) {
    sub->add_option("--tour", sim_options.tour_dir, "Tour written by marvel-render tour")
        ->required();
    sub->add_option("--scenes", sim_options.scenes_dir, "Scene files (for the crate study)");
    sub->add_flag("--quick", sim_options.quick, "Fewer update-parameter variants (8.7)");
  }
  for (auto* sub : {laser, all}) {
    sub->add_option("--logs", logs_dir, "Directory of the CARMEN *-corrected.log.gz logs")
        ->required();
    sub->add_option("--log", names, "Logs to run (default: intel aces csail freiburg-079)");
    sub->add_option("--spacing", laser_params.spacing_m, "Path between data sets, m");
    sub->add_option("--window", laser_params.window_m, "Path merged into a data set, m");
    sub->add_option("--max-points", laser_params.max_points, "Thinning: squares per data set");
    sub->add_option("--max-range", laser_params.max_range_m, "Longest return kept, m");
    sub->add_option("--min-hits", laser_params.min_hits, "Endpoints for an occupied square");
    sub->add_option("--min-scans", laser_params.min_scans,
                    "Distinct scans an occupied square's endpoints must come from");
    sub->add_option("--beam-stride", laser_params.beam_stride, "Every n-th beam is used");
    sub->add_option("--endpoint-mean", laser_params.endpoint_mean,
                    "A point at its endpoints' mean (1) or its square's centre (0)");
    sub->add_option("--gate-sigmas", loop.gate_sigmas, "Location estimate gate, sigmas (0: off)");
    sub->add_option("--lost-after-ambiguous", loop.lost_after_ambiguous,
                    "An ambiguous decision leaves the recogniser lost (every model tried next)");
    sub->add_option("--widen-after-near-miss", loop.widen_after_near_miss,
                    "A first round with only near misses goes on to every model (1/0)");
    sub->add_option("--best-of-agreeing", loop.best_of_agreeing,
                    "Several passes agreeing with the location estimate: the best decides (1/0)");
    sub->add_option("--locate-radius", loop.locate_radius_m,
                    "Models whose frame lies this near the estimate get its prediction as an "
                    "initial alignment, m");
    sub->add_option("--noise-seed", loop.noise_seed, "Seed of the simulated odometry noise");
    sub->add_option("--combine", loop.combine_ambiguous,
                    "Combine an ambiguous data set with the next one (10.2)");
    sub->add_option("--grid", laser_params.grid_size_ft, "Grid square, ft")
        ->check(CLI::Range(0.25, 5.0));
    sub->add_option("--wrong-pose-m", scoring.wrong_pose_position_m,
                    "Scoring: a recognition of the right place more than this far from the true "
                    "pose is a wrong pose (default 1 m)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--wrong-pose-deg", scoring.wrong_pose_heading_deg,
                    "Scoring: ... or turned from it by more than this (default 15 deg)")
        ->check(CLI::PositiveNumber);
  }
  for (auto* sub : {laser, sim, all}) {
    sub->add_option("--out", out_dir, "Report directory (report.html, summary.json)")->required();
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "marvel-eval: " << out_dir.string() << ": cannot create: " << ec.message() << '\n';
    return 1;
  }
  std::vector<std::string> json;
  std::optional<SimProtocolResult> sim_result;
  if (sim->parsed() || all->parsed()) {
    auto result = run_sim_protocol(sim_options, [](const std::string& step) {
      std::fprintf(stderr, "marvel-eval: %s\n", step.c_str());
    });
    if (!result) {
      std::cerr << "marvel-eval: " << result.error() << '\n';
      return 1;
    }
    print_sim(result->summary);
    json.push_back("\"sim\": " + json_sim(result->summary));
    sim_result = std::move(*result);
  }
  std::vector<LaserLogResult> logs;
  if (laser->parsed() || all->parsed()) {
    if (!run_laser(logs_dir, out_dir, names, laser_params, scoring, loop, logs, json)) return 1;
  }
  // The goals first, then each part's sections.
  HtmlReport report("MARVEL evaluation (thesis Chapter 8)");
  add_goals_summary(report, sim_result ? &sim_result->summary : nullptr, logs, scoring);
  if (sim_result) add_sim_protocol_sections(report, *sim_result);
  if (!logs.empty()) add_laser_sections(report, logs, laser_params, scoring);
  std::string js = "{";
  for (std::size_t i = 0; i < json.size(); ++i) js += (i ? ",\n " : "\n ") + json[i];
  js += "\n}\n";
  if (!report.write((out_dir / "report.html").string()) ||
      !write_text(out_dir / "summary.json", js)) {
    std::cerr << "marvel-eval: " << out_dir.string() << ": cannot write the report\n";
    return 1;
  }
  std::cout << "report: " << (out_dir / "report.html").string() << '\n';
  return 0;
}
