// Benchmark of recognition: one data set against one model (goal 1 ms) and against a
// 1000-model database searched exhaustively (goal 1 s), on synthetic thesis-sized rooms.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "marvel/core/recognition/database.hpp"
#include "marvel/core/recognition/workspace.hpp"
#include "synthetic_rooms.hpp"

using namespace marvel::core;
using namespace marvel::core::recognition;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kOneModelGoalMs = 1.0;
constexpr double kDatabaseGoalMs = 1000.0;
constexpr std::size_t kDatabaseModels = 1000;

using Workspace = RecognitionWorkspace<profiles::thesis_288x227>;

// CPU time of this thread: the figure for "one core" on a machine shared with other jobs (the
// wall clock is printed too).
double now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double wall_ms() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(clock::now().time_since_epoch()).count();
}

struct Case {
  std::vector<model::ModelPoint> model;
  std::vector<features::DataPoint> data;
};

// A room of a random thesis-like size and furnishing; its model from one pose, a data set from
// another (a 360-degree view out to 25 ft: some features missing, noise, a few spurious points).
Case make_case(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  marvel::test::RoomRecipe recipe;
  recipe.width_ft = 18.0 + 22.0 * u(rng);
  recipe.depth_ft = 10.0 + 14.0 * u(rng);
  recipe.wall_density = 0.5 + 0.5 * u(rng);
  recipe.furniture = 8 + static_cast<int>(40.0 * u(rng));
  recipe.clutter = 4 + static_cast<int>(12.0 * u(rng));
  recipe.seed = seed * 7 + 1;
  const marvel::test::Room room = marvel::test::make_room(recipe);
  marvel::test::Sighting s;
  s.pose = {recipe.width_ft * (0.3 + 0.4 * u(rng)), recipe.depth_ft * (0.3 + 0.4 * u(rng)),
            2.0 * kPi * u(rng)};
  s.noise_ft = 0.1;
  s.missing = 0.1;
  s.seed = seed * 7 + 2;
  Case c;
  c.model = marvel::test::as_model(marvel::test::take_data(room, s), 0.3, seed);
  s.pose = {recipe.width_ft * (0.3 + 0.4 * u(rng)), recipe.depth_ft * (0.3 + 0.4 * u(rng)),
            2.0 * kPi * u(rng)};
  s.noise_ft = 0.15;
  s.missing = 0.7;
  s.extra = 0.05;
  s.max_range_ft = 25.0;
  s.seed = seed * 7 + 3;
  c.data = marvel::test::take_data(room, s);
  return c;
}

// One recognition of the case's data set against its model; false on an error.
bool recogniser_run(Recogniser& recogniser, const Case& c) {
  const RecognitionParams params;
  if (!recogniser.set_data(c.data, params)) return false;
  return recogniser.match(c.model).has_value();
}

// Every figure of a match, floating point in hexadecimal (exact), on one line.
void print_match(const char* tag, std::size_t i, const ModelMatch& m) {
  const RecognitionStats& st = m.stats;
  std::printf(
      "%s %zu %s t=%a,%a,%a pose=%a,%a,%a w=%a/%a mp=%u/%u md=%u/%u df=%a mf=%a v=%a best=%u "
      "lines=%u corners=%u comb=%u feas=%u kept=%u rej=%u ref=%u upd=%u stops=%u,%u,%u,%u,%u "
      "hough=%u,%u,%u,%u\n",
      tag, i, std::string(to_string(m.outcome)).c_str(), m.model_to_data.x_ft, m.model_to_data.y_ft,
      m.model_to_data.theta_rad, m.robot_pose.x_ft, m.robot_pose.y_ft, m.robot_pose.theta_rad,
      m.matched_model_weight, m.model_weight, m.matched_model_points, m.model_points,
      m.matched_data, m.data_points, m.data_fraction, m.model_fraction, m.variance_ft2,
      m.best_alignment, st.model_lines, st.model_corners, st.alignments.combinations,
      st.alignments.feasible, st.alignments.kept, st.rejected_early, st.refined, st.updates,
      st.stops[0], st.stops[1], st.stops[2], st.stops[3], st.stops[4], st.model_hough.pairs_voted,
      st.model_hough.pairs_too_far, st.model_hough.pairs_too_close, st.model_hough.buckets_used);
}

// --dump N: the results of N rooms under several parameter sets (for comparing two builds).
int dump(std::size_t n) {
  auto ws = std::make_unique<Workspace>();
  Recogniser rec(ws->scratch());
  std::vector<std::pair<const char*, RecognitionParams>> variants;
  variants.emplace_back("thesis", RecognitionParams{});
  RecognitionParams p = RecognitionParams{};
  p.variance_small_squares2 = 0.0;
  variants.emplace_back("no_delta1", p);
  p = RecognitionParams{};
  p.grid_size_ft = 0.5;
  variants.emplace_back("grid0.5", p);
  p = RecognitionParams{};
  p.grid_size_ft = 2.0;
  variants.emplace_back("grid2", p);
  p = RecognitionParams{};
  p.top_alignments = 40;
  p.duplicate_alignment_squares = 1.0;
  p.duplicate_alignment_deg = 5.0;
  variants.emplace_back("top40", p);
  int errors = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Case c = make_case(1000u + static_cast<std::uint32_t>(i));
    const Case other = make_case(90000u + static_cast<std::uint32_t>(i));
    for (const auto& [tag, params] : variants) {
      if (!rec.set_data(c.data, params)) {
        ++errors;
        continue;
      }
      const auto& lines = rec.data_features().lines;
      std::printf("%s %zu data_lines", tag, i);
      for (const Line& l : lines.items()) std::printf(" %a,%a,%a", l.theta_rad, l.rho_ft, l.votes);
      std::printf("\n");
      const auto own = rec.match(c.model);
      const auto foreign = rec.match(other.model);
      const Transform2 seeds[2] = {{0.0, 0.0, 0.0}, {1.0, -2.0, 0.5}};
      const auto seeded = rec.match(c.model, nullptr, seeds);
      if (!own || !foreign || !seeded) {
        ++errors;
        continue;
      }
      print_match(tag, i, *own);
      print_match(tag, i, *foreign);
      print_match(tag, i, *seeded);
    }
  }
  std::printf("errors %d\n", errors);
  return errors == 0 ? 0 : 1;
}

struct Sizes {
  std::size_t min = 1u << 30;
  std::size_t max = 0;
  double mean = 0.0;
  void add(std::size_t n, std::size_t count) {
    min = std::min(min, n);
    max = std::max(max, n);
    mean += static_cast<double>(n) / static_cast<double>(count);
  }
};

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  if (argc > 2 && std::strcmp(argv[1], "--dump") == 0) {
    return dump(static_cast<std::size_t>(std::atoi(argv[2])));
  }
  // --case N [reps]: only case N of the one-model benchmark, for a profiler.
  if (argc > 2 && std::strcmp(argv[1], "--case") == 0) {
    const Case c = make_case(1000u + static_cast<std::uint32_t>(std::atoi(argv[2])));
    const int reps = argc > 3 ? std::atoi(argv[3]) : 1;
    auto ws = std::make_unique<Workspace>();
    Recogniser rec(ws->scratch());
    bool ok = true;
    for (int r = 0; r < reps; ++r) {
      ok = ok && recogniser_run(rec, c);
    }
    return ok ? 0 : 1;
  }
  const int single_cases = quick ? 10 : 40;
  const int single_reps = quick ? 3 : 20;
  const int database_reps = quick ? 1 : 3;
  bool failed = false;

  auto workspace = std::make_unique<Workspace>();
  Recogniser recogniser(workspace->scratch());
  const RecognitionParams params;

  // ---- one data set against one model (its own room) ----
  std::vector<Case> cases;
  Sizes model_sizes;
  Sizes data_sizes;
  for (int i = 0; i < single_cases; ++i) {
    cases.push_back(make_case(1000u + static_cast<std::uint32_t>(i)));
  }
  for (const Case& c : cases) {
    model_sizes.add(c.model.size(), cases.size());
    data_sizes.add(c.data.size(), cases.size());
  }
  // The reference in the same process: the same recognition without the data's radius tables
  // and the carried matches (each query scans the grid cells around it, each pass searches
  // afresh). Its results must be the same bit for bit.
  auto reference_workspace = std::make_unique<Workspace>();
  RecognitionScratch reference_scratch = reference_workspace->scratch();
  reference_scratch.radius_tables = {};
  reference_scratch.refine_hits = {};
  Recogniser reference(reference_scratch);
  int recognised = 0;
  int differ = 0;
  double total_ms = 0.0;
  double worst_ms = 0.0;
  double reference_total_ms = 0.0;
  double reference_worst_ms = 0.0;
  std::size_t worst_case = 0;
  const auto same = [](const ModelMatch& a, const ModelMatch& b) {
    return a.outcome == b.outcome && a.model_to_data.x_ft == b.model_to_data.x_ft &&
           a.model_to_data.y_ft == b.model_to_data.y_ft &&
           a.model_to_data.theta_rad == b.model_to_data.theta_rad &&
           a.matched_model_weight == b.matched_model_weight && a.matched_data == b.matched_data &&
           a.variance_ft2 == b.variance_ft2 && a.best_alignment == b.best_alignment &&
           a.stats.updates == b.stats.updates;
  };
  const double wall0 = wall_ms();
  marvel::test::arm(marvel::test::Mode::abort_on_violation);
  for (const Case& c : cases) {
    double best = 1e18;
    double reference_best = 1e18;
    for (int r = 0; r < single_reps; ++r) {
      const double t0 = now_ms();
      const bool ok = recogniser.set_data(c.data, params).has_value();
      const auto match = recogniser.match(c.model);
      const double t1 = now_ms();
      const bool reference_ok = reference.set_data(c.data, params).has_value();
      const auto reference_match = reference.match(c.model);
      reference_best = std::min(reference_best, now_ms() - t1);
      best = std::min(best, t1 - t0);
      failed = failed || !ok || !match || !reference_ok || !reference_match;
      if (r == 0 && match && match->recognised()) ++recognised;
      if (r == 0 && match && reference_match && !same(*match, *reference_match)) ++differ;
    }
    total_ms += best;
    reference_total_ms += reference_best;
    reference_worst_ms = std::max(reference_worst_ms, reference_best);
    if (best > worst_ms) {
      worst_ms = best;
      worst_case = static_cast<std::size_t>(&c - cases.data());
    }
  }
  (void)marvel::test::disarm();
  const double single_wall =
      (wall_ms() - wall0) / static_cast<double>(2 * cases.size() * single_reps);
  const double mean_ms = total_ms / static_cast<double>(cases.size());
  const double reference_mean_ms = reference_total_ms / static_cast<double>(cases.size());
  std::printf(
      "recognition against one model (1 ft grid, thesis parameters; %zu rooms: models "
      "%zu-%zu points (mean %.0f), data %zu-%zu points (mean %.0f)):\n",
      cases.size(), model_sizes.min, model_sizes.max, model_sizes.mean, data_sizes.min,
      data_sizes.max, data_sizes.mean);
  std::printf(
      "  CPU per data set and model, best of %d: mean %.3f ms, worst %.3f ms; ratio to the "
      "%.0f ms goal %.2f (mean), %.2f (worst, case %zu); wall clock mean %.3f ms; recognised "
      "%d of %zu\n",
      single_reps, mean_ms, worst_ms, kOneModelGoalMs, mean_ms / kOneModelGoalMs,
      worst_ms / kOneModelGoalMs, worst_case, single_wall, recognised, cases.size());
  std::printf(
      "  reference without radius tables and carried matches: mean %.3f ms, worst %.3f ms; "
      "ratio of the above to it %.2f (mean), %.2f (worst); results differ in %d of %zu\n",
      reference_mean_ms, reference_worst_ms, mean_ms / reference_mean_ms,
      worst_ms / reference_worst_ms, differ, cases.size());
  failed = failed || differ != 0;

  // ---- a 1000-model database searched exhaustively ----
  std::vector<Case> rooms;
  for (std::size_t i = 0; i < kDatabaseModels; ++i) {
    rooms.push_back(make_case(5000u + static_cast<std::uint32_t>(i)));
  }
  std::vector<CandidateModel> candidates;
  Sizes db_sizes;
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    candidates.push_back({static_cast<std::uint32_t>(i), rooms[i].model, nullptr});
    db_sizes.add(rooms[i].model.size(), rooms.size());
  }
  std::vector<CandidateOutcome> outcomes(candidates.size());
  const std::size_t target = 417;  // the data set comes from this room
  const auto& data = rooms[target].data;
  std::vector<SetFeatures> features(candidates.size());
  struct Run {
    double cpu_ms = 1e18;
    double wall_ms = 0.0;
    DatabaseResult result;
    bool target_passed = false;
  };
  const auto search = [&](Run& run) {
    for (int r = 0; r < database_reps; ++r) {
      const double w0 = wall_ms();
      const double t0 = now_ms();
      const bool ok = recogniser.set_data(data, params).has_value();
      const auto res = recognise_candidates(recogniser, candidates, outcomes);
      const double dt = now_ms() - t0;
      if (dt < run.cpu_ms) {
        run.cpu_ms = dt;
        run.wall_ms = wall_ms() - w0;
      }
      failed = failed || !ok || !res;
      if (res) run.result = *res;
      run.target_passed = outcomes[target].passed;
    }
  };
  Run fresh;
  Run cached;
  marvel::test::arm(marvel::test::Mode::abort_on_violation);
  search(fresh);
  // Model lines kept with the models (computed once, while a model does not change).
  const double f0 = now_ms();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    failed = failed || !recogniser.compute_model_features(candidates[i].points, features[i]);
  }
  const double features_ms = now_ms() - f0;
  for (std::size_t i = 0; i < candidates.size(); ++i) candidates[i].features = &features[i];
  search(cached);
  (void)marvel::test::disarm();
  std::printf(
      "exhaustive search of a %zu-model database (models %zu-%zu points, mean %.0f; data "
      "%zu points from model %zu):\n",
      candidates.size(), db_sizes.min, db_sizes.max, db_sizes.mean, data.size(), target);
  for (const Run* run : {&fresh, &cached}) {
    std::printf(
        "  %s: CPU %.1f ms, ratio to the %.0f ms goal %.2f (wall clock %.1f ms); verdict "
        "%s, %u passed, target %s\n",
        run == &fresh ? "computing every model's lines" : "with each model's lines kept",
        run->cpu_ms, kDatabaseGoalMs, run->cpu_ms / kDatabaseGoalMs, run->wall_ms,
        std::string(to_string(run->result.verdict)).c_str(), run->result.passed,
        run->target_passed ? "passed" : "did not pass");
  }
  std::printf("  (computing and keeping the %zu models' lines: CPU %.1f ms once)\n",
              candidates.size(), features_ms);
  if (failed) std::printf("FAILED: a recognition call returned an error or results differ\n");
  return failed ? 1 : 0;
}
