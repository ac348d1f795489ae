// Laser logs to MARVEL data sets: the CARMEN reader's errors, the beam convention checked on the
// real logs, the frame conventions, and the data sets' size and determinism.
#include <catch2/catch.hpp>

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "carmen_log.hpp"
#include "laser_data_sets.hpp"
#include "laser_eval.hpp"
#include "marvel/core/arena.hpp"
#include "marvel/core/pipeline/place_recognition.hpp"
#include "marvel/core/transform2.hpp"

using namespace marvel;

namespace {

std::string log_path(const char* name) {
  return std::string(MARVEL_SHARED_DATA_DIR) + "/laser/carmen/" + name + "-corrected.log.gz";
}

/// The place-recognition tests' data: the aces log's third data set (default parameters).
std::vector<core::features::DataPoint> aces_data_set() {
  auto scans = eval::read_carmen_log(log_path("aces"));
  if (!scans) FAIL(scans.error().describe());
  const auto sets = eval::make_laser_data_sets(*scans, eval::LaserDataSetParams{});
  REQUIRE(sets.size() > 3);
  return sets[2].points;
}

std::string line_with(int beams, const std::string& range, const std::string& theta = "0.5") {
  std::string s = "FLASER ";
  s += std::to_string(beams);
  for (int i = 0; i < beams; ++i) {
    s += ' ';
    s += i == 1 ? range : std::string("1.5");
  }
  for (const std::string& f : {std::string("1.0"), std::string("2.0"), theta, std::string("1.0"),
                               std::string("2.0"), theta}) {
    s += ' ';
    s += f;
  }
  s += " 12.5 host 12.5";
  return s;
}

/// Fraction of scan set B's endpoints (in the world) that land in 10 cm cells hit by set A,
/// with beam bearings mirrored or not.
double overlap(const std::vector<eval::LaserScan>& scans, std::size_t a0, std::size_t b0,
               std::size_t n, bool mirrored) {
  auto cells_of = [&](std::size_t first, auto&& sink) {
    for (std::size_t k = first; k < first + n && k < scans.size(); ++k) {
      const auto& s = scans[k];
      for (std::size_t b = 0; b < s.ranges_m.size(); ++b) {
        const double r = s.ranges_m[b];
        if (r < 0.1 || r > 8.0) continue;
        double bearing = s.first_angle_rad + s.angle_step_rad * static_cast<double>(b);
        if (mirrored) bearing = -bearing;
        const double a = s.theta_rad + bearing;
        sink(std::make_pair(std::lround((s.x_m + r * std::cos(a)) / 0.1),
                            std::lround((s.y_m + r * std::sin(a)) / 0.1)));
      }
    }
  };
  std::set<std::pair<long, long>> occupied;
  cells_of(a0, [&](auto c) {
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) occupied.insert({c.first + dx, c.second + dy});
  });
  std::size_t hit = 0, total = 0;
  cells_of(b0, [&](auto c) {
    ++total;
    hit += occupied.count(c);
  });
  return total == 0 ? 0.0 : static_cast<double>(hit) / static_cast<double>(total);
}

}  // namespace

TEST_CASE("CARMEN reader: FLASER fields, beam geometry and named errors", "[eval][laser]") {
  auto ok = eval::parse_carmen_log(
      std::string("# comment\nODOM 0 0 0 0 0 0 1 h 1\n").append(line_with(180, "2.25")), "t.log");
  REQUIRE(ok.has_value());
  REQUIRE(ok->size() == 1);
  const auto& s = ok->front();
  CHECK(s.line == 3);
  CHECK(s.ranges_m.size() == 180);
  CHECK(s.ranges_m[1] == Approx(2.25));
  CHECK(s.x_m == 1.0);
  CHECK(s.y_m == 2.0);
  CHECK(s.theta_rad == 0.5);
  CHECK(s.timestamp_s == 12.5);
  CHECK(s.first_angle_rad == Approx(-std::numbers::pi / 2));
  CHECK(s.angle_step_rad == Approx(std::numbers::pi / 180));
  CHECK(eval::beam_geometry(361).angle_step_rad == Approx(std::numbers::pi / 360));
  CHECK(eval::beam_geometry(360).angle_step_rad == Approx(std::numbers::pi / 360));

  auto bad_range = eval::parse_carmen_log(std::string("\n").append(line_with(180, "-1")), "t.log");
  REQUIRE_FALSE(bad_range.has_value());
  CHECK(bad_range.error().describe().find("t.log:2:") == 0);
  CHECK(bad_range.error().what.find("range 2") != std::string::npos);

  auto bad_theta = eval::parse_carmen_log(line_with(180, "1", "nan"), "t.log");
  REQUIRE_FALSE(bad_theta.has_value());
  CHECK(bad_theta.error().what.find("pose field 3") != std::string::npos);

  auto short_line = eval::parse_carmen_log("FLASER 180 1 2 3\n", "t.log");
  REQUIRE_FALSE(short_line.has_value());
  CHECK(short_line.error().what.find("expected 191 fields") != std::string::npos);

  auto no_count = eval::parse_carmen_log("FLASER x\n", "t.log");
  REQUIRE_FALSE(no_count.has_value());
  CHECK(eval::parse_carmen_log("PARAM a b\n", "t.log").error().what == "no FLASER lines");
}

TEST_CASE("CARMEN reader: missing and truncated compressed files are errors", "[eval][laser]") {
  CHECK_FALSE(eval::read_carmen_log("no-such-file.log.gz").has_value());
  // A real log cut in the middle of its compressed stream.
  const auto dir = std::filesystem::temp_directory_path() / "marvel-test-laser";
  std::filesystem::create_directories(dir);
  const auto cut = dir / "cut.log.gz";
  {
    std::ifstream in(log_path("aces"), std::ios::binary);
    REQUIRE(in.good());
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  auto r = eval::read_carmen_log(cut.string());
  REQUIRE_FALSE(r.has_value());
  INFO(r.error().describe());
  CHECK(r.error().what.find("decompression failed") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the real logs read completely and their beams run from right to left", "[eval][laser]") {
  const std::pair<const char*, std::size_t> logs[] = {
      {"intel", 910}, {"aces", 440}, {"csail", 406}, {"freiburg-079", 4791}};
  for (const auto& [name, count] : logs) {
    auto scans = eval::read_carmen_log(log_path(name));
    if (!scans) FAIL(scans.error().describe());
    INFO(name);
    CHECK(scans->size() == count);
    // Walls seen from poses a few scans apart coincide with the documented convention, and much
    // less with the mirrored one.
    const std::size_t mid = scans->size() / 2;
    const double right = overlap(*scans, mid, mid + 3, 3, false);
    const double mirrored = overlap(*scans, mid, mid + 3, 3, true);
    std::printf("[laser] %s: endpoint overlap %.3f (mirrored beams %.3f)\n", name, right, mirrored);
    CHECK(right > 0.5);
    CHECK(right > mirrored + 0.1);
  }
}

TEST_CASE("MARVEL frames: x to the right, y forward, and true transforms compose",
          "[eval][laser]") {
  const eval::WorldPose frame{2.0, 1.0, std::numbers::pi / 2};  // facing +y of the world
  // A point 1 m ahead of the robot and 1 m to its left.
  const auto p = eval::world_to_marvel(frame, 1.0, 2.0);
  CHECK(p.y_ft == Approx(1.0 / 0.3048));
  CHECK(p.x_ft == Approx(-1.0 / 0.3048));

  const eval::WorldPose data{3.0, -1.0, 0.7};
  const eval::WorldPose model{-1.0, 2.0, -2.1};
  const auto t = eval::true_transform(data, model);
  for (const auto& w : {std::pair{0.5, 0.5}, std::pair{-3.0, 4.0}, std::pair{10.0, -2.0}}) {
    const auto pd = eval::world_to_marvel(data, w.first, w.second);
    const auto pm = eval::world_to_marvel(model, w.first, w.second);
    const double c = std::cos(t.theta_rad), s = std::sin(t.theta_rad);
    CHECK(c * pd.x_ft - s * pd.y_ft + t.x_ft == Approx(pm.x_ft).margin(1e-9));
    CHECK(s * pd.x_ft + c * pd.y_ft + t.y_ft == Approx(pm.y_ft).margin(1e-9));
    // The frame as a pose in the world (feet) takes the MARVEL point back to the world point.
    const auto back = core::apply(eval::marvel_frame_in_world(data), {pd.x_ft, pd.y_ft});
    CHECK(back.x_ft * 0.3048 == Approx(w.first).margin(1e-9));
    CHECK(back.y_ft * 0.3048 == Approx(w.second).margin(1e-9));
  }
  // The rotation is the heading difference, wrapped into (-pi, pi].
  CHECK(t.theta_rad == Approx(0.7 + 2.1));
  CHECK(eval::true_transform({0.0, 0.0, 2.5}, {0.0, 0.0, -2.1}).theta_rad ==
        Approx(4.6 - 2.0 * std::numbers::pi));
  // A frame seen from itself is the identity.
  const auto self = eval::true_transform(model, model);
  CHECK(self.x_ft == Approx(0.0).margin(1e-12));
  CHECK(self.y_ft == Approx(0.0).margin(1e-12));
  CHECK(self.theta_rad == Approx(0.0).margin(1e-12));
}

TEST_CASE("laser scoring: a recognition of the right place with a far-off pose is a wrong pose",
          "[eval][laser]") {
  const eval::LaserScoring sc;  // 30 % overlap; 1 m, 15 deg
  constexpr double kDegToRad = std::numbers::pi / 180.0;
  auto err = [&](double m, double deg) {
    return core::PoseDifference{m / 0.3048, deg * kDegToRad};
  };
  using O = eval::LaserOutcome;
  CHECK(eval::score_recognition(0.9, err(0.1, 1.0), sc) == O::correct_recognition);
  CHECK(eval::score_recognition(0.3, err(0.99, 14.9), sc) == O::correct_recognition);
  CHECK(eval::score_recognition(0.9, err(1.01, 0.0), sc) == O::wrong_pose);
  CHECK(eval::score_recognition(0.9, err(0.0, 15.1), sc) == O::wrong_pose);
  CHECK(eval::score_recognition(0.9, err(0.05, 180.0), sc) == O::wrong_pose);  // turned around
  CHECK(eval::score_recognition(0.9, err(std::numeric_limits<double>::quiet_NaN(), 0.0), sc) ==
        O::wrong_pose);
  // The wrong place is a false positive whatever its pose.
  CHECK(eval::score_recognition(0.29, err(0.0, 0.0), sc) == O::false_positive);
  CHECK(eval::score_recognition(0.1, err(5.0, 180.0), sc) == O::false_positive);
  eval::LaserScoring loose = sc;
  loose.wrong_pose_position_m = 10.0;
  loose.wrong_pose_heading_deg = 181.0;
  CHECK(eval::score_recognition(0.9, err(8.0, 180.0), loose) == O::correct_recognition);
  CHECK(std::string(eval::to_string(O::wrong_pose)) == "wrong pose");

  // Pose differences: the heading difference wraps (350 deg apart is 10 deg).
  const core::Transform2 a{1.0, 2.0, 175.0 * kDegToRad};
  const core::Transform2 b{4.0, 6.0, -175.0 * kDegToRad};
  const auto d = core::pose_difference(a, b);
  CHECK(d.distance_ft == Approx(5.0));
  CHECK(d.angle_rad == Approx(10.0 * kDegToRad));
  CHECK(core::pose_difference(b, a).angle_rad == Approx(d.angle_rad));
}

TEST_CASE("laser data sets: spacing, window, thinning, determinism", "[eval][laser]") {
  auto scans = eval::read_carmen_log(log_path("intel"));
  if (!scans) FAIL(scans.error().describe());
  eval::LaserDataSetParams p;
  const auto sets = eval::make_laser_data_sets(*scans, p);
  REQUIRE(sets.size() > 20);
  std::size_t total = 0;
  for (const auto& d : sets) {
    CHECK(d.points.size() <= p.max_points);
    CHECK(d.first_scan <= d.centre_scan);
    CHECK(d.centre_scan <= d.last_scan);
    total += d.points.size();
    for (const auto& q : d.points) {
      // Within the range cut.
      CHECK(std::hypot(q.x_ft, q.y_ft) < (p.max_range_m + p.window_m) / 0.3048 + 1.0);
    }
  }
  // Square centres, or the endpoints' mean inside the same squares: the same squares kept.
  eval::LaserDataSetParams centre = p;
  centre.endpoint_mean = false;
  eval::LaserDataSetParams mean_params = p;
  mean_params.endpoint_mean = true;
  const auto at_centre = eval::make_laser_data_sets(*scans, centre);
  const auto at_mean = eval::make_laser_data_sets(*scans, mean_params);
  REQUIRE(at_centre.size() == at_mean.size());
  std::size_t off_centre = 0;
  for (std::size_t i = 0; i < at_centre.size(); ++i) {
    REQUIRE(at_centre[i].points.size() == at_mean[i].points.size());
    for (std::size_t k = 0; k < at_centre[i].points.size(); ++k) {
      const auto& c = at_centre[i].points[k];
      const auto& m = at_mean[i].points[k];
      CHECK(std::fabs(c.x_ft - (std::floor(c.x_ft) + 0.5)) < 1e-9);
      CHECK(std::fabs(c.y_ft - (std::floor(c.y_ft) + 0.5)) < 1e-9);
      CHECK(std::floor(m.x_ft) == std::floor(c.x_ft));
      CHECK(std::floor(m.y_ft) == std::floor(c.y_ft));
      off_centre += std::hypot(m.x_ft - c.x_ft, m.y_ft - c.y_ft) > 0.05 ? 1 : 0;
    }
  }
  CHECK(off_centre > total / 2);  // the means are not the centres
  const double mean = static_cast<double>(total) / static_cast<double>(sets.size());
  std::printf("[laser] intel: %zu data sets, %.1f points each on average\n", sets.size(), mean);
  CHECK(mean > 40.0);
  const auto again = eval::make_laser_data_sets(*scans, p);
  REQUIRE(again.size() == sets.size());
  for (std::size_t i = 0; i < sets.size(); ++i) {
    REQUIRE(again[i].points.size() == sets[i].points.size());
    for (std::size_t k = 0; k < sets[i].points.size(); ++k) {
      CHECK(again[i].points[k].x_ft == sets[i].points[k].x_ft);
      CHECK(again[i].points[k].y_ft == sets[i].points[k].y_ft);
    }
  }
}

// The online loop over one real log (a hidden case, run as an integration test): every decision
// falls in exactly one category, the counts add up, and the pose limits split the recognitions
// of the right place into correct ones (errors within the limits, those in the medians) and
// wrong poses.
TEST_CASE("laser loop over aces: outcomes add up and the pose limits hold", "[.laser-run]") {
  auto scans = eval::read_carmen_log(log_path("aces"));
  if (!scans) FAIL(scans.error().describe());
  const eval::LaserDataSetParams p;
  const auto sets = eval::make_laser_data_sets(*scans, p);
  const eval::LaserScoring sc;
  for (const auto method : {eval::LaserMethod::marvel, eval::LaserMethod::baseline}) {
    const auto run = eval::run_laser_log("aces", sets, method, sc, p.grid_size_ft);
    if (!run) FAIL(run.error());
    const auto& s = run->summary;
    INFO((method == eval::LaserMethod::marvel ? "MARVEL" : "baseline"));
    std::printf(
        "[laser] aces %s: %zu data sets, %zu true revisits, correct %zu, FP %zu, wrong pose %zu, "
        "FN %zu, new %zu, ambiguous %zu; recall %.1f%% (any pose %.1f%%); median %.2f m %.1f deg, "
        "max %.2f m %.1f deg\n",
        method == eval::LaserMethod::marvel ? "MARVEL" : "baseline", s.data_sets, s.true_revisits,
        s.correct_recognitions, s.false_positives, s.wrong_poses, s.false_negatives, s.correct_new,
        s.ambiguous, 100.0 * s.revisit_recall, 100.0 * s.right_place_recall,
        s.median_position_error_m, s.median_heading_error_deg, s.max_position_error_m,
        s.max_heading_error_deg);
    CHECK(s.data_sets == run->decisions.size());
    CHECK(s.correct_recognitions + s.false_positives + s.wrong_poses + s.false_negatives +
              s.correct_new + s.ambiguous ==
          s.data_sets);
    std::size_t correct = 0, wrong = 0, right_place_revisits = 0;
    double max_m = 0.0, max_deg = 0.0;
    for (const auto& d : run->decisions) {
      const bool recognised = d.verdict == core::pipeline::PlaceVerdict::recognised;
      const bool right_place = d.outcome == eval::LaserOutcome::correct_recognition ||
                               d.outcome == eval::LaserOutcome::wrong_pose;
      CHECK(recognised == (right_place || d.outcome == eval::LaserOutcome::false_positive));
      if (right_place) CHECK(d.chosen_overlap >= sc.correct_overlap);
      if (right_place && d.true_revisit) ++right_place_revisits;
      const bool within = d.position_error_m <= sc.wrong_pose_position_m &&
                          d.heading_error_deg <= sc.wrong_pose_heading_deg;
      if (d.outcome == eval::LaserOutcome::correct_recognition) {
        ++correct;
        CHECK(within);
        max_m = std::max(max_m, d.position_error_m);
        max_deg = std::max(max_deg, d.heading_error_deg);
      }
      if (d.outcome == eval::LaserOutcome::wrong_pose) {
        ++wrong;
        CHECK_FALSE(within);
      }
    }
    CHECK(correct == s.correct_recognitions);
    CHECK(wrong == s.wrong_poses);
    CHECK(s.max_position_error_m == max_m);
    CHECK(s.max_heading_error_deg == max_deg);
    CHECK(s.median_position_error_m <= s.max_position_error_m);
    CHECK(s.right_place_revisits == right_place_revisits);
    CHECK(s.right_place_recall >= s.revisit_recall);
    if (method == eval::LaserMethod::marvel) {
      // The goals on this log, all met: no false positive and no wrong pose (the location
      // estimate's seeds and its gate); at least 80 % of the true revisits recognised (84.5 %
      // with the 5 m window, the current place in the first round and the 12 m reach of the
      // prediction; 81.4-84.5 % over odometry noise seeds 1-3); median pose error within 0.3 m and
      // 3 deg.
      CHECK(s.false_positives == 0);
      CHECK(s.wrong_poses == 0);
      CHECK(s.revisit_recall >= 0.80);
      CHECK(s.median_position_error_m <= 0.3);
      CHECK(s.median_heading_error_deg <= 3.0);
    }
  }
}

// The loop's location estimate and second data set (LaserLoopParams): with the ambiguous data
// sets combined with the next one, the outcomes still add up, a combined data set is only ever
// the one right after an ambiguous decision, and the run (odometry noise included) repeats
// exactly; a different noise seed changes the odometry, not the bookkeeping.
TEST_CASE("laser loop over aces: location estimate and second data set", "[.laser-run]") {
  auto scans = eval::read_carmen_log(log_path("aces"));
  if (!scans) FAIL(scans.error().describe());
  const eval::LaserDataSetParams p;
  const auto sets = eval::make_laser_data_sets(*scans, p);
  const eval::LaserScoring sc;
  eval::LaserLoopParams loop;
  loop.combine_ambiguous = true;
  const auto a =
      eval::run_laser_log("aces", sets, eval::LaserMethod::marvel, sc, p.grid_size_ft, loop);
  const auto b =
      eval::run_laser_log("aces", sets, eval::LaserMethod::marvel, sc, p.grid_size_ft, loop);
  if (!a) FAIL(a.error());
  if (!b) FAIL(b.error());
  const auto& s = a->summary;
  std::printf(
      "[laser] aces, second data set: correct %zu, FP %zu, wrong pose %zu, FN %zu, "
      "ambiguous %zu, recall %.1f%%\n",
      s.correct_recognitions, s.false_positives, s.wrong_poses, s.false_negatives, s.ambiguous,
      100.0 * s.revisit_recall);
  CHECK(s.correct_recognitions + s.false_positives + s.wrong_poses + s.false_negatives +
            s.correct_new + s.ambiguous ==
        s.data_sets);
  CHECK(s.ambiguous > 0);  // aces has ambiguous decisions, so the combination ran
  REQUIRE(a->decisions.size() == b->decisions.size());
  std::size_t same = 0;
  for (std::size_t i = 0; i < a->decisions.size(); ++i) {
    same += a->decisions[i].outcome == b->decisions[i].outcome &&
                    a->decisions[i].place == b->decisions[i].place
                ? 1
                : 0;
  }
  CHECK(same == a->decisions.size());
  loop.noise_seed = 7;
  const auto c =
      eval::run_laser_log("aces", sets, eval::LaserMethod::marvel, sc, p.grid_size_ft, loop);
  if (!c) FAIL(c.error());
  CHECK(c->summary.data_sets == s.data_sets);
}

// The location estimate's gate (PlaceSeed::gate_ft): a data set recognised against its own model
// passes at the identity; the same pass is refused when the caller's prediction lies 10 ft away
// with a 3 ft gate (a new place instead), and kept when the prediction agrees.
TEST_CASE("place recognition: a pass that contradicts the prediction's gate is refused",
          "[eval][laser]") {
  const auto data = aces_data_set();
  for (const bool contradicts : {false, true}) {
    auto arena = std::make_unique<core::CoreArena<core::profiles::thesis_288x227>>();
    core::pipeline::PlaceRecogniser places(*arena, core::pipeline::PlaceParams{});
    auto first = places.process(data, 1);
    REQUIRE(first.has_value());
    REQUIRE(first->verdict == core::pipeline::PlaceVerdict::new_place);
    const core::pipeline::PlaceSeed seed{.place = first->place,
                                         .model_to_data = {contradicts ? 10.0 : 0.0, 0.0, 0.0},
                                         .align = false,
                                         .gate_ft = 3.0,
                                         .gate_rad = 0.2};
    auto second = places.process(data, 2, std::span(&seed, 1));
    REQUIRE(second.has_value());
    INFO("prediction " << (contradicts ? "10 ft off" : "at the identity"));
    if (contradicts) {
      CHECK(second->refused == 1);
      CHECK(second->verdict == core::pipeline::PlaceVerdict::new_place);
    } else {
      CHECK(second->refused == 0);
      CHECK(second->verdict == core::pipeline::PlaceVerdict::recognised);
      CHECK(second->place == first->place);
    }
  }
}

namespace {

std::vector<core::model::ModelPoint> as_model(const std::vector<core::features::DataPoint>& data) {
  std::vector<core::model::ModelPoint> out;
  for (const auto& p : data) out.push_back({.x_ft = p.x_ft, .y_ft = p.y_ft, .weight = 1.0});
  return out;
}

}  // namespace

// PlaceParams::best_of_agreeing: two models of one place (the same points) both pass and both
// agree with their predictions: ambiguous without the option, the best-ranked one with it.
TEST_CASE("place recognition: several passes agreeing with the prediction, the best decides",
          "[eval][laser]") {
  const auto data = aces_data_set();
  const auto model = as_model(data);
  for (const bool best : {false, true}) {
    auto arena = std::make_unique<core::CoreArena<core::profiles::thesis_288x227>>();
    core::pipeline::PlaceParams params;
    params.best_of_agreeing = best;
    core::pipeline::PlaceRecogniser places(*arena, params);
    auto a = places.database().add("a", 1.0, model, 1);
    auto b = places.database().add("b", 1.0, model, 1);
    REQUIRE(a.has_value());
    REQUIRE(b.has_value());
    const std::array<core::pipeline::PlaceSeed, 2> seeds{
        core::pipeline::PlaceSeed{.place = *a, .align = false},
        core::pipeline::PlaceSeed{.place = *b, .align = false}};
    auto d = places.process(data, 2, seeds);
    REQUIRE(d.has_value());
    INFO("best_of_agreeing " << best);
    CHECK(d->passed == 2);
    if (best) {
      CHECK(d->verdict == core::pipeline::PlaceVerdict::recognised);
      CHECK(d->place == *a);  // a tie in both fractions: the lower index ranks first
    } else {
      CHECK(d->verdict == core::pipeline::PlaceVerdict::ambiguous);
    }
    // A prediction 10 ft off for one of them: only one agrees, which decides either way (lost:
    // both are tried).
    places.set_current_place(std::nullopt);
    const std::array<core::pipeline::PlaceSeed, 2> one{
        core::pipeline::PlaceSeed{.place = *a, .model_to_data = {10.0, 0.0, 0.0}, .align = false},
        core::pipeline::PlaceSeed{.place = *b, .align = false}};
    auto e = places.process(data, 3, one);
    REQUIRE(e.has_value());
    CHECK(e->verdict == core::pipeline::PlaceVerdict::recognised);
    CHECK(e->place == *b);
  }
}

// PlaceParams::widen_after_near_miss: the current place holds only part of the data (a near
// miss), another model outside its neighbourhood all of it: the search ends ambiguous in the
// neighbourhood without the option, and goes on to recognise the other model with it.
TEST_CASE("place recognition: a near miss in the neighbourhood widens the search",
          "[eval][laser]") {
  const auto data = aces_data_set();
  // The part: the data without the points of largest x, cut so that the data fraction falls
  // just below the 0.8 threshold (found by trying cuts; the test needs one near miss).
  std::vector<core::features::DataPoint> sorted = data;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& p, const auto& q) { return p.x_ft < q.x_ft; });
  bool found = false;
  for (double keep = 0.80; keep >= 0.70 && !found; keep -= 0.01) {
    const std::vector<core::features::DataPoint> part(
        sorted.begin(),
        sorted.begin() + static_cast<std::ptrdiff_t>(keep * static_cast<double>(sorted.size())));
    for (const bool widen : {false, true}) {
      auto arena = std::make_unique<core::CoreArena<core::profiles::thesis_288x227>>();
      core::pipeline::PlaceParams params;
      params.widen_after_near_miss = widen;
      core::pipeline::PlaceRecogniser places(*arena, params);
      auto near = places.database().add("part", 1.0, as_model(part), 1);
      auto whole = places.database().add("whole", 1.0, as_model(data), 1);
      REQUIRE(near.has_value());
      REQUIRE(whole.has_value());
      places.set_current_place(*near);
      auto d = places.process(data, 2);
      REQUIRE(d.has_value());
      if (!widen) {
        // Only the part was tried; go on when this cut is not a single near miss.
        if (d->passed != 0 || d->near_misses != 1) break;
        found = true;
        INFO("kept " << keep);
        CHECK(d->verdict == core::pipeline::PlaceVerdict::ambiguous);
        CHECK_FALSE(d->widened);
        CHECK(d->candidates == 1);
      } else {
        INFO("kept " << keep);
        CHECK(d->widened);
        CHECK(d->verdict == core::pipeline::PlaceVerdict::recognised);
        CHECK(d->place == *whole);
      }
    }
  }
  CHECK(found);
}

// Ch. 6's first round is the current place and its neighbours: the current place stays a
// candidate when its neighbour list is full (65 neighbours, 64 listed), and it is recognised in
// the first round without widening the search to every model.
TEST_CASE("place recognition: the current place is a first-round candidate beside 65 neighbours",
          "[eval][laser]") {
  const auto data = aces_data_set();
  auto arena = std::make_unique<core::CoreArena<core::profiles::thesis_288x227>>();
  core::pipeline::PlaceRecogniser places(*arena, core::pipeline::PlaceParams{});
  auto here = places.database().add("here", 1.0, as_model(data), 1);
  REQUIRE(here.has_value());
  for (int i = 0; i < 65; ++i) {
    // Two points far from the data: a model that cannot pass.
    const double at = 500.0 + 10.0 * i;
    const std::vector<core::model::ModelPoint> elsewhere{
        {.x_ft = at, .y_ft = at, .weight = 1.0}, {.x_ft = at + 3, .y_ft = at, .weight = 1.0}};
    auto other = places.database().add("other", 1.0, elsewhere, 1);
    REQUIRE(other.has_value());
    REQUIRE(places.map().record_traversal(*here, *other, std::nullopt).has_value());
  }
  places.set_current_place(*here);
  auto d = places.process(data, 2);
  REQUIRE(d.has_value());
  CHECK(d->verdict == core::pipeline::PlaceVerdict::recognised);
  CHECK(d->place == *here);
  CHECK_FALSE(d->widened);
  CHECK(d->candidates == 65);  // the current place and the 64 neighbours the list holds
}

// The goals on every log (MARVEL method, the default parameters): no false positive, no wrong
// pose, at least 80 % of the true revisits recognised, median pose error within 0.3 m and
// 3 deg (laser_bars_met's definitions, checked here one by one).
TEST_CASE("laser loop over the four logs: the goals hold on each", "[.laser-all]") {
  const eval::LaserDataSetParams p;
  const eval::LaserScoring sc;
  for (const char* name : {"intel", "aces", "csail", "freiburg-079"}) {
    auto scans = eval::read_carmen_log(log_path(name));
    if (!scans) FAIL(scans.error().describe());
    const auto sets = eval::make_laser_data_sets(*scans, p);
    const auto run = eval::run_laser_log(name, sets, eval::LaserMethod::marvel, sc, p.grid_size_ft);
    if (!run) FAIL(run.error());
    const auto& s = run->summary;
    std::printf(
        "[laser] %s: %zu true revisits, correct %zu, FP %zu, wrong pose %zu, recall %.1f%%, "
        "median %.2f m %.1f deg\n",
        name, s.true_revisits, s.correct_recognitions, s.false_positives, s.wrong_poses,
        100.0 * s.revisit_recall, s.median_position_error_m, s.median_heading_error_deg);
    INFO(name);
    CHECK(s.true_revisits > 0);
    CHECK(s.false_positives == 0);
    CHECK(s.wrong_poses == 0);
    CHECK(s.revisit_recall >= 0.80);
    CHECK(s.median_position_error_m <= 0.3);
    CHECK(s.median_heading_error_deg <= 3.0);
  }
}
