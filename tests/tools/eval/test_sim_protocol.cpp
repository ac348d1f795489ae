// The thesis' evaluation protocol on the simulated world (Ch. 8): the pure pieces on hand-made
// trials (threshold re-application, lowest-threshold search, pose errors), and the whole
// protocol over the rendered tour (hidden case "[.protocol]", run as an integration test).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "marvel/sim/sequence/sequence_reader.hpp"
#include "report.hpp"
#include "run_program.hpp"
#include "sim_protocol.hpp"
#include "sim_report.hpp"

using namespace marvel;
using eval::Trial;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Trial trial(int model, bool same, double data_fraction, double model_fraction,
            bool has_transform = true) {
  Trial t;
  t.model_number = model;
  t.same_room = same;
  t.has_transform = has_transform;
  t.data_fraction = data_fraction;
  t.model_fraction = model_fraction;
  return t;
}

}  // namespace

TEST_CASE("sim protocol: thresholds are re-applied to the kept fractions", "[eval][sim]") {
  CHECK(eval::accepted(trial(1, true, 0.8, 0.5), 0.5, 0.8));  // inclusive
  CHECK_FALSE(eval::accepted(trial(1, true, 0.79, 0.9), 0.5, 0.8));
  CHECK_FALSE(eval::accepted(trial(1, true, 0.9, 0.49), 0.5, 0.8));
  CHECK_FALSE(eval::accepted(trial(1, true, 1.0, 1.0, false), 0.0, 0.0));  // no transform

  const std::vector<Trial> trials = {
      trial(1, true, 0.85, 0.55),   // accepted at 50/80, rejected at 60 model
      trial(1, true, 0.75, 0.70),   // rejected at data 80, accepted at 70
      trial(1, false, 0.82, 0.45),  // false positive at model 40
      trial(2, false, 0.95, 0.30),  // never a false positive above 30 %
      trial(2, true, 0.90, 0.90),  trial(3, true, 0.0, 0.0, false),
  };
  const auto at = eval::counts_per_model(trials, 0.5, 0.8);
  REQUIRE(at.size() == 3);
  CHECK(at[0].trials == 3);
  CHECK(at[0].same_room == 2);
  CHECK(at[0].false_negatives == 1);
  CHECK(at[0].false_positives == 0);
  CHECK(at[0].fn_rate_same() == Approx(0.5));
  CHECK(at[0].fn_rate_all() == Approx(1.0 / 3.0));
  CHECK(at[1].false_negatives == 0);
  CHECK(at[2].false_negatives == 1);

  const auto low_model = eval::counts_per_model(trials, 0.4, 0.8);
  CHECK(low_model[0].false_positives == 1);
  const auto high_model = eval::counts_per_model(trials, 0.6, 0.8);
  CHECK(high_model[0].false_negatives == 2);
  const auto low_data = eval::counts_per_model(trials, 0.5, 0.7);
  CHECK(low_data[0].false_negatives == 0);

  const auto all = eval::count_trials(trials, 0.5, 0.8);
  CHECK(all.trials == 6);
  CHECK(all.same_room == 4);
  CHECK(all.false_negatives == 2);
  CHECK(all.true_positives == 2);
}

TEST_CASE("sim protocol: the lowest thresholds without a false positive", "[eval][sim]") {
  std::vector<Trial> trials = {trial(1, false, 0.82, 0.45), trial(2, false, 0.95, 0.30),
                               trial(1, true, 0.99, 0.99)};
  // At data 80 %: both different-room trials pass the data test; the larger model fraction
  // (45 %) must be exceeded.
  CHECK(eval::lowest_model_threshold_pct(trials, 0.8) == 46);
  // At data 90 % only the 30 % one passes the data test.
  CHECK(eval::lowest_model_threshold_pct(trials, 0.9) == 31);
  // At model 40 %: only the first passes the model test; its data fraction is 82 %.
  CHECK(eval::lowest_data_threshold_pct(trials, 0.4) == 83);
  // At model 50 %: no different-room trial passes whatever the data threshold.
  CHECK(eval::lowest_data_threshold_pct(trials, 0.5) == 0);
  // A different-room trial matching everything: no threshold helps.
  trials.push_back(trial(3, false, 1.0, 1.0));
  CHECK(eval::lowest_model_threshold_pct(trials, 0.8) == 101);
  // Same-room trials never limit the threshold.
  CHECK(eval::lowest_model_threshold_pct({trial(1, true, 1.0, 1.0)}, 0.8) == 0);
}

TEST_CASE("sim protocol: true poses compose and pose errors wrap", "[eval][sim]") {
  // Model home at (10, 5) facing +90 deg; data home 2 ft along the model's +y axis (i.e. at
  // (8, 5) in the room), turned 30 deg more.
  const eval::Transform2 model_home{10.0, 5.0, 90.0 * kDeg};
  const eval::Transform2 data_home{8.0, 5.0, 120.0 * kDeg};
  const auto t = eval::true_pose_in_model(model_home, data_home);
  CHECK(t.x_ft == Approx(0.0).margin(1e-9));
  CHECK(t.y_ft == Approx(2.0));
  CHECK(t.theta_rad == Approx(30.0 * kDeg));
  // Identity for the same home.
  const auto same = eval::true_pose_in_model(model_home, model_home);
  CHECK(std::hypot(same.x_ft, same.y_ft) == Approx(0.0).margin(1e-9));
  CHECK(same.theta_rad == Approx(0.0).margin(1e-12));

  const auto e = eval::pose_error({3.0, 4.0, 179.0 * kDeg}, {0.0, 0.0, -179.0 * kDeg});
  CHECK(e.position_ft == Approx(5.0));
  CHECK(e.heading_deg == Approx(2.0));  // across the +-180 seam

  std::vector<Trial> trials = {trial(1, true, 0.9, 0.9), trial(1, true, 0.9, 0.9),
                               trial(1, true, 0.9, 0.9), trial(1, true, 0.5, 0.9),
                               trial(1, false, 0.9, 0.9)};
  const double ft[] = {0.2, 0.4, 0.9, 5.0, 7.0};
  const double deg[] = {1.0, 3.0, 2.0, 40.0, 50.0};
  for (std::size_t i = 0; i < trials.size(); ++i) {
    trials[i].position_error_ft = ft[i];
    trials[i].heading_error_deg = deg[i];
  }
  const auto s = eval::localisation_stats(trials, 0.5, 0.8);
  CHECK(s.accepted == 3);  // rejected same-room and different-room trials are left out
  CHECK(s.median_ft == Approx(0.4));
  CHECK(s.median_deg == Approx(2.0));
  CHECK(s.max_ft == Approx(0.9));
  CHECK(s.max_deg == Approx(3.0));
}

TEST_CASE("sim protocol: a missing tour is an error naming it", "[eval][sim]") {
  eval::SimProtocolOptions o;
  o.tour_dir = std::filesystem::temp_directory_path() / "marvel-no-such-tour";
  const auto r = eval::run_sim_protocol(o);
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().find("marvel-no-such-tour") != std::string::npos);
}

TEST_CASE("sim protocol: a broken visit is an error naming its manifest", "[eval][sim]") {
  namespace fs = std::filesystem;
  const fs::path tour = fs::temp_directory_path() / "marvel-eval-broken-tour";
  fs::remove_all(tour);
  fs::create_directories(tour / "913" / "visit-01");
  {
    std::FILE* f = std::fopen((tour / "913" / "visit-01" / "sequence.toml").string().c_str(), "w");
    REQUIRE(f != nullptr);
    std::fputs("format_version = 1\nview_count = \"eight\"\n", f);
    std::fclose(f);
  }
  eval::SimProtocolOptions o;
  o.tour_dir = tour;
  const auto r = eval::run_sim_protocol(o);
  REQUIRE_FALSE(r.has_value());
  INFO(r.error());
  CHECK(r.error().find("visit-01") != std::string::npos);
  CHECK(r.error().find("sequence.toml") != std::string::npos);
  fs::remove_all(tour);
}

namespace {

namespace fs = std::filesystem;

/// The tour in the build tree, rendered unless all 37 sequences are there.
fs::path tour_dir() {
  const fs::path out = fs::path(MARVEL_BINARY_DIR) / "var" / "sequences" / "tour";
  int complete = 0;
  std::error_code ec;
  if (fs::is_directory(out, ec)) {
    for (const auto& room : fs::directory_iterator(out)) {
      if (!room.is_directory()) continue;
      for (const auto& visit : fs::directory_iterator(room.path())) {
        if (sim::read_sequence(visit.path(), {.check_image_headers = false})) ++complete;
      }
    }
  }
  if (complete != 37) {
    const auto r = marvel::test::run_program(
        MARVEL_RENDER_EXE, {"tour", "--scenes", std::string(MARVEL_SOURCE_DIR) + "/sim/scenes",
                            "--out", out.string(), "--jobs", "2", "--force", "--no-truth"});
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  return out;
}

std::string pct(double f) { return eval::fixed(100.0 * f, 1) + " %"; }

}  // namespace

TEST_CASE("sim protocol: the 1059 trials of thesis 8.1 over the rendered tour", "[.protocol]") {
  eval::SimProtocolOptions o;
  o.tour_dir = tour_dir();
  o.scenes_dir = fs::path(MARVEL_SOURCE_DIR) / "sim" / "scenes";
  o.grid_sizes_ft = {1.0, 0.5, 2.0, 3.0};  // the main run first
  const auto r = eval::run_sim_protocol(o);
  if (!r) FAIL(r.error());
  const auto& s = r->summary;

  // Structure (8.1): 37 visits; 3 x 11 + 1 models; Model k tested against 37 - k data sets.
  REQUIRE(r->visits.size() == 37);
  REQUIRE(r->grids.size() == 4);
  const auto& run = r->grids.front();
  CHECK(run.trials.size() == 1059);
  CHECK(s.trials == 1059);
  const auto per = eval::counts_per_model(run.trials, 0.5, 0.8);
  REQUIRE(per.size() == 11);
  CHECK(per[0].trials == 144);
  CHECK(per[1].trials == 105);
  for (int k = 2; k <= 11; ++k) {
    CHECK(per[static_cast<std::size_t>(k - 1)].trials == 3 * (37 - k));
    CHECK(per[static_cast<std::size_t>(k - 1)].same_room == 3 * (12 - k));
  }
  CHECK(per[0].same_room == 33);
  CHECK(s.same_room_trials == 3 * (11 + 10 + 9 + 8 + 7 + 6 + 5 + 4 + 3 + 2 + 1));

  std::printf("sim protocol at %.1f ft: %d trials, %d same room, FP %d, FN %d (%s of same-room)\n",
              s.grid_size_ft, s.trials, s.same_room_trials, s.false_positives, s.false_negatives,
              pct(static_cast<double>(s.false_negatives) / s.same_room_trials).c_str());
  for (std::size_t k = 0; k < per.size(); ++k) {
    std::printf("  Model %2zu: %3d trials, %2d same room, FN %2d (%s), FP %d\n", k + 1,
                per[k].trials, per[k].same_room, per[k].false_negatives,
                pct(per[k].fn_rate_same()).c_str(), per[k].false_positives);
  }
  std::printf(
      "  lowest thresholds without FP: model %d %% (data 80 %%), data %d %% (model 50 %%)\n",
      s.lowest_model_threshold_pct, s.lowest_data_threshold_pct);
  std::printf("  localisation over %d accepted: median %.2f ft %.2f deg, max %.2f ft %.2f deg\n",
              s.localisation.accepted, s.localisation.median_ft, s.localisation.median_deg,
              s.localisation.max_ft, s.localisation.max_deg);
  std::printf("  updates by true transform: %d; data sets %.1f s, total %.1f s\n",
              s.truth_fallbacks, s.seconds_data_sets, s.seconds_total);

  // What limits the figures: the false positives and how the false negatives failed.
  int fn_no_transform = 0, fn_data = 0, fn_model = 0;
  for (const auto& t : run.trials) {
    const auto& v = r->visits[t.data_visit];
    if (!t.same_room && t.recognised) {
      std::printf("  false positive: Room %s Model %d vs Room %s data set %d: model %s data %s\n",
                  run.rooms[t.model_room].room.c_str(), t.model_number, v.room.c_str(), v.visit,
                  pct(t.model_fraction).c_str(), pct(t.data_fraction).c_str());
    }
    if (t.same_room && !t.recognised) {
      if (!t.has_transform) {
        ++fn_no_transform;
      } else if (t.data_fraction < 0.8) {
        ++fn_data;
      } else {
        ++fn_model;
      }
    }
  }
  std::size_t fewest = 1u << 30, most = 0, total = 0;
  for (const auto& d : run.data) {
    fewest = std::min(fewest, d.size());
    most = std::max(most, d.size());
    total += d.size();
  }
  std::printf("  data set points at %.1f ft: %zu..%zu, mean %.1f\n", run.grid_size_ft, fewest, most,
              static_cast<double>(total) / static_cast<double>(run.data.size()));
  std::vector<double> fn_data_fractions;
  for (const auto& t : run.trials) {
    if (t.same_room && !t.recognised) fn_data_fractions.push_back(t.data_fraction);
  }
  std::sort(fn_data_fractions.begin(), fn_data_fractions.end());
  if (!fn_data_fractions.empty()) {
    std::printf("  data fraction of the false negatives: %s..%s, median %s\n",
                pct(fn_data_fractions.front()).c_str(), pct(fn_data_fractions.back()).c_str(),
                pct(fn_data_fractions[fn_data_fractions.size() / 2]).c_str());
  }
  std::printf(
      "  false negatives: %d without a transform, %d under the data threshold, %d under "
      "the model threshold only\n",
      fn_no_transform, fn_data, fn_model);
  for (const auto& g : r->grids) {
    const auto c = eval::count_trials(g.trials, 0.5, 0.8);
    const auto loc = eval::localisation_stats(g.trials, 0.5, 0.8);
    CHECK(g.trials.size() == 1059);
    std::printf(
        "  grid %.1f ft: FP %d, FN %d (%s), localisation median %.2f ft %.1f deg, max "
        "%.2f ft %.1f deg, %.1f s\n",
        g.grid_size_ft, c.false_positives, c.false_negatives, pct(c.fn_rate_same()).c_str(),
        loc.median_ft, loc.median_deg, loc.max_ft, loc.max_deg, g.seconds);
  }
  CHECK(r->update_variants.size() == 8 * 5 * 2);

  // The report renders with its summary table; written into the build tree for a look.
  eval::HtmlReport report("MARVEL: thesis protocol on the simulated world");
  eval::add_sim_protocol_sections(report, *r);
  CHECK(report.html().find(std::string("id=\"") + eval::kSimSummaryTableId + "\"") !=
        std::string::npos);
  const fs::path html = fs::path(MARVEL_BINARY_DIR) / "var" / "eval" / "sim-protocol.html";
  fs::create_directories(html.parent_path());
  CHECK(report.write(html.string()));

  // The crate study found its footprints.
  CHECK(r->crate.available);
  std::printf("  crate (appears at visit %d, moved at visit %d), weight old / new per model:",
              r->crate.appears_at_visit, r->crate.moved_at_visit);
  for (std::size_t k = 0; k < r->crate.old_weight.size(); ++k) {
    std::printf(" %zu: %.2f/%.2f", k + 1, r->crate.old_weight[k], r->crate.new_weight[k]);
  }
  std::printf("\n");

  // The bars (thesis 8.2-8.3), printed with whether they are met. All five are met
  // (no false positive, Model 1 at 9.1 %, 0 % from Model 5 on, localisation within both
  // limits) and held at the goals, so the test fails if one regresses.
  auto met = [](bool b) { return b ? "met" : "NOT met"; };
  std::printf("[protocol] goal: no false positive in 1059 trials: %d (%s)\n", s.false_positives,
              met(s.false_positives == 0));
  std::printf("[protocol] goal: Model 1 false-negative rate <= 14%%: %.1f%% (%s)\n",
              100.0 * s.fn_rate_model1, met(s.fn_rate_model1 <= 0.14));
  std::printf(
      "[protocol] goal: false-negative rate <= 5%% for every model from 5 on: worst %.1f%% (%s)\n",
      100.0 * s.max_fn_rate_from_model5, met(s.max_fn_rate_from_model5 <= 0.05));
  CHECK(s.false_positives == 0);
  CHECK(s.fn_rate_model1 <= 0.14);
  CHECK(s.max_fn_rate_from_model5 <= 0.05);
  CHECK(s.bar_no_false_positive);
  CHECK(s.bar_fn_model1);
  CHECK(s.bar_fn_from_model5);
  CHECK(s.bar_localisation_median);
  CHECK(s.bar_localisation_max);
  CHECK(s.localisation.accepted > 0);
  CHECK(s.localisation.median_ft <= 0.5);
  CHECK(s.localisation.median_deg <= 3.0);
  CHECK(s.localisation.max_ft <= 1.0);
  CHECK(s.localisation.max_deg <= 10.0);
}
