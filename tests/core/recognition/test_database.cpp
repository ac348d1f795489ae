// Tests of recognition against candidate models (thesis 6, 10.2): verdicts, near misses,
// invalid candidates, combining two data sets, zero allocations.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/recognition/database.hpp"
#include "recognition_fixtures.hpp"
#include "synthetic_rooms.hpp"

using namespace marvel::core;
using namespace marvel::core::recognition;
using marvel::test::angle_gap;
using marvel::test::deg;
using marvel::test::recognition_workspace;

namespace {

struct World {
  std::vector<marvel::test::Room> rooms;
  std::vector<std::vector<model::ModelPoint>> models;
};

// Rooms 913/914/915-like (same size, different furniture) and a playroom-sized room, each with
// a model taken from its own pose.
const World& world() {
  static const World w = [] {
    World out;
    out.rooms.push_back(marvel::test::make_room({17.67, 10.42, 1.0, 0.5, 6, 913}));
    out.rooms.push_back(marvel::test::make_room({17.67, 10.83, 1.0, 0.5, 6, 914}));
    out.rooms.push_back(marvel::test::make_room({17.67, 10.92, 1.0, 0.5, 6, 915}));
    out.rooms.push_back(marvel::test::make_room({32.5, 22.25, 1.0, 0.5, 10, 99}));
    for (std::size_t i = 0; i < out.rooms.size(); ++i) {
      marvel::test::Sighting s;
      s.pose = {8.0, 5.0, deg(10.0 * static_cast<double>(i))};
      s.noise_ft = 0.1;
      s.missing = 0.1;
      s.seed = 30 + static_cast<std::uint32_t>(i);
      out.models.push_back(marvel::test::as_model(marvel::test::take_data(out.rooms[i], s), 0.5));
    }
    return out;
  }();
  return w;
}

std::vector<features::DataPoint> data_in(const marvel::test::Room& room, const Transform2& pose,
                                         std::uint32_t seed = 5) {
  marvel::test::Sighting s;
  s.pose = pose;
  s.noise_ft = 0.15;
  s.missing = 0.1;
  s.extra = 0.05;
  s.seed = seed;
  return marvel::test::take_data(room, s);
}

std::vector<CandidateModel> candidates_of(const std::vector<std::size_t>& which) {
  std::vector<CandidateModel> out;
  for (std::size_t i : which) {
    out.push_back({static_cast<std::uint32_t>(100 + i), world().models[i], nullptr});
  }
  return out;
}

const Transform2 kPose{5.0, 4.0, deg(-60.0)};

// The verdict logic is under test here, so the refinement runs to convergence (S^2 and its
// change far below the thesis' delta_1 = 1, delta_2 = 0.1 ft^2, which stop after about one update
// per radius; those are covered by test_refine and test_recognise) and one model's result is
// clear-cut.
RecognitionParams converged() {
  RecognitionParams p;
  p.variance_small_squares2 = 0.01;
  p.variance_change_squares2 = 0.001;
  return p;
}

}  // namespace

TEST_CASE("database: data from room 914 against 913, 914, 915 is recognised as 914") {
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data_in(world().rooms[1], kPose), converged()).has_value());
  const auto candidates = candidates_of({0, 1, 2});
  std::vector<CandidateOutcome> outcomes(candidates.size());
  const auto result = recognise_candidates(recogniser, candidates, outcomes);
  REQUIRE(result.has_value());
  for (const auto& o : outcomes) {
    INFO("id " << o.id << " data " << o.match.data_fraction << " model " << o.match.model_fraction);
    CHECK(o.valid);
  }
  CHECK(result->verdict == Verdict::recognised);
  CHECK(result->passed == 1);
  CHECK(result->best == 1);
  CHECK(result->best_id == 101);
  CHECK(outcomes[1].passed);
  CHECK_FALSE(outcomes[0].passed);
  CHECK_FALSE(outcomes[2].passed);
  REQUIRE(result->contenders.size() >= 1);
  CHECK(result->contenders[0] == 1);
  // The pose is the robot's pose in model 914's frame.
  const Transform2 model_pose{8.0, 5.0, deg(10.0)};
  const Transform2 truth = compose(inverse(model_pose), kPose);
  CHECK(std::hypot(result->best_match.robot_pose.x_ft - truth.x_ft,
                   result->best_match.robot_pose.y_ft - truth.y_ft) < 0.6);
  CHECK(angle_gap(result->best_match.robot_pose.theta_rad, truth.theta_rad) < deg(3.0));
}

TEST_CASE("database: no candidate passes in an unknown room: a new location") {
  // The playroom's data against the three small rooms (its own model is not a candidate).
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data_in(world().rooms[3], {12.0, 9.0, deg(45.0)}), converged())
              .has_value());
  const auto result = recognise_candidates(recogniser, candidates_of({0, 1, 2}));
  REQUIRE(result.has_value());
  CHECK(result->verdict == Verdict::new_location);
  CHECK(result->passed == 0);
  CHECK(result->near_misses == 0);
  CHECK(result->best == DatabaseResult::kNone);
  // No candidates at all (an empty database): also a new location.
  const auto none = recognise_candidates(recogniser, {});
  REQUIRE(none.has_value());
  CHECK(none->verdict == Verdict::new_location);
  CHECK(none->candidates == 0);
}

TEST_CASE("database: two passing models are ambiguous") {
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data_in(world().rooms[1], kPose), converged()).has_value());
  // Model 914 twice under two ids (e.g. a room entered twice in the map before compaction).
  std::vector<CandidateModel> candidates = candidates_of({0, 1, 2, 1});
  candidates[3].id = 7;
  const auto result = recognise_candidates(recogniser, candidates);
  REQUIRE(result.has_value());
  CHECK(result->verdict == Verdict::ambiguous);
  CHECK(result->passed == 2);
  // The passes first (equal fractions: lower index first), then any near misses.
  REQUIRE(result->contenders.size() == 2 + result->near_misses);
  CHECK(result->contenders[0] == 1);
  CHECK(result->contenders[1] == 3);
}

TEST_CASE("database: a near miss is ambiguous, without a margin it is a new location") {
  Recogniser recogniser(recognition_workspace().scratch());
  const auto data = data_in(world().rooms[1], kPose);
  REQUIRE(recogniser.set_data(data, converged()).has_value());
  const auto candidates = candidates_of({1});
  const auto measured = recogniser.match(candidates[0].points);
  REQUIRE(measured.has_value());
  REQUIRE(measured->recognised());
  // Raise the model threshold just above what model 914 reaches.
  RecognitionParams p = converged();
  p.min_model_fraction = measured->model_fraction + 0.02;
  REQUIRE(p.min_model_fraction <= 1.0);
  REQUIRE(recogniser.set_data(data, p).has_value());
  auto result = recognise_candidates(recogniser, candidates);
  REQUIRE(result.has_value());
  CHECK(result->passed == 0);
  CHECK(result->near_misses == 1);
  CHECK(result->verdict == Verdict::ambiguous);
  CHECK(result->best == 0);
  p.near_miss_margin = 0.0;
  REQUIRE(recogniser.set_data(data, p).has_value());
  result = recognise_candidates(recogniser, candidates);
  REQUIRE(result.has_value());
  CHECK(result->verdict == Verdict::new_location);
}

TEST_CASE("database: an unusable candidate is reported and the others are still tested") {
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data_in(world().rooms[1], kPose), converged()).has_value());
  std::vector<model::ModelPoint> broken = world().models[0];
  broken[5].y_ft = std::nan("");
  std::vector<CandidateModel> candidates = candidates_of({1});
  candidates.insert(candidates.begin(), CandidateModel{42, broken, nullptr});
  candidates.push_back({43, {}, nullptr});
  std::vector<CandidateOutcome> outcomes(3);
  const auto result = recognise_candidates(recogniser, candidates, outcomes);
  REQUIRE(result.has_value());
  CHECK(result->invalid == 2);
  CHECK(result->first_invalid.where == "model.y_ft");
  CHECK(result->first_invalid.index == 0);
  CHECK_FALSE(outcomes[0].valid);
  CHECK(outcomes[0].error.index == 5);
  CHECK(outcomes[2].error.code == Error::empty_input);
  CHECK(result->verdict == Verdict::recognised);
  CHECK(result->best_id == 101);
  // Too few outcome slots, and no data set: errors.
  std::vector<CandidateOutcome> short_outcomes(2);
  CHECK(recognise_candidates(recogniser, candidates, short_outcomes).error().code ==
        Error::size_mismatch);
  Recogniser empty(recognition_workspace().scratch());
  CHECK(recognise_candidates(empty, candidates).error().code == Error::not_found);
}

TEST_CASE("database: cached features per candidate give the same verdict") {
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data_in(world().rooms[1], kPose), converged()).has_value());
  std::vector<CandidateModel> candidates = candidates_of({0, 1, 2, 3});
  std::vector<SetFeatures> features(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    REQUIRE(recogniser.compute_model_features(candidates[i].points, features[i]).has_value());
    candidates[i].features = &features[i];
  }
  const auto cached = recognise_candidates(recogniser, candidates);
  for (auto& c : candidates) c.features = nullptr;
  const auto fresh = recognise_candidates(recogniser, candidates);
  REQUIRE(cached.has_value());
  REQUIRE(fresh.has_value());
  CHECK(cached->verdict == fresh->verdict);
  CHECK(cached->best == fresh->best);
  CHECK(cached->best_match.model_to_data.x_ft == fresh->best_match.model_to_data.x_ft);
}

TEST_CASE("combine: the second set joins the first through the odometry, squares merged") {
  const std::vector<features::DataPoint> first{{0.5, 0.5, 1.0}, {2.5, 0.5, 1.0}};
  const std::vector<features::DataPoint> second{{0.5, 0.5, 0.4}, {1.5, 0.5, 1.0}};
  FixedVector<features::DataPoint, 16> out;
  // The second position is 2 ft along x from the first, turned by 90 deg.
  const Transform2 odometry{2.0, 0.0, deg(90.0)};
  const auto stats = combine_data_sets(first, second, odometry, 1.0, out);
  REQUIRE(stats.has_value());
  CHECK(stats->from_first == 2);
  CHECK(stats->from_second == 2);
  // Second (0.5, 0.5) -> (1.5, 0.5); (1.5, 0.5) -> (1.5, 1.5).
  REQUIRE(out.size() == 4);
  CHECK(stats->merged == 0);
  CHECK(out[0].x_ft == 0.5);
  CHECK(out[1].x_ft == 1.5);
  CHECK(out[1].y_ft == 0.5);
  CHECK(out[1].weight == 0.4);
  CHECK(out[2].x_ft == 2.5);
  CHECK(out[3].x_ft == 1.5);
  CHECK(out[3].y_ft == 1.5);
  // Without motion every square is marked twice and kept once, with the larger weight.
  const auto same = combine_data_sets(first, first, {}, 1.0, out);
  REQUIRE(same.has_value());
  CHECK(same->merged == 2);
  CHECK(out.size() == 2);
  // Errors and overflow.
  std::vector<features::DataPoint> bad = second;
  bad[1].weight = 2.0;
  const auto e = combine_data_sets(first, bad, odometry, 1.0, out);
  REQUIRE_FALSE(e.has_value());
  CHECK(e.error().where == "second.weight");
  CHECK(e.error().index == 1);
  CHECK(combine_data_sets(first, second, {std::nan(""), 0.0, 0.0}, 1.0, out).error().where ==
        "second_to_first");
  CHECK(combine_data_sets(first, second, odometry, 0.0, out).error().where == "grid_size_ft");
  FixedVector<features::DataPoint, 3> small;
  const auto over = combine_data_sets(first, second, odometry, 1.0, small);
  REQUIRE(over.has_value());
  CHECK(over->dropped == 1);
  CHECK(small.dropped() == 1);
}

TEST_CASE("combine: two partial views taken 6 ft apart are recognised from the first pose") {
  const auto& room = world().rooms[1];
  marvel::test::Sighting s;
  s.noise_ft = 0.15;
  s.missing = 0.1;
  s.max_range_ft = 9.0;  // each position sees only part of the room
  s.pose = {4.0, 4.0, deg(20.0)};
  s.seed = 1;
  const auto first = marvel::test::take_data(room, s);
  const Transform2 second_pose{10.0, 6.0, deg(-35.0)};
  s.pose = second_pose;
  s.seed = 2;
  const auto second = marvel::test::take_data(room, s);
  const Transform2 odometry = compose(inverse(Transform2{4.0, 4.0, deg(20.0)}), second_pose);
  auto& combined = recognition_workspace().combined_data;
  const auto stats = combine_data_sets(first, second, odometry, 1.0, combined);
  REQUIRE(stats.has_value());
  CHECK(combined.size() > first.size());
  CHECK(combined.size() <= first.size() + second.size());
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(combined.items(), converged()).has_value());
  const auto result = recognise_candidates(recogniser, candidates_of({0, 1, 2}));
  REQUIRE(result.has_value());
  CHECK(result->verdict == Verdict::recognised);
  CHECK(result->best_id == 101);
  const Transform2 truth = compose(inverse(Transform2{8.0, 5.0, deg(10.0)}), {4.0, 4.0, deg(20.0)});
  CHECK(std::hypot(result->best_match.robot_pose.x_ft - truth.x_ft,
                   result->best_match.robot_pose.y_ft - truth.y_ft) < 0.6);
}

TEST_CASE("zero allocations over recognition against candidates and combining") {
  const auto data = data_in(world().rooms[1], kPose);
  const auto candidates = candidates_of({0, 1, 2, 3});
  std::vector<CandidateOutcome> outcomes(candidates.size());
  auto& combined = recognition_workspace().combined_data;
  Recogniser recogniser(recognition_workspace().scratch());
  bool ok = false;
  Verdict verdict = Verdict::ambiguous;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    ok = recogniser.set_data(data, converged()).has_value();
    const auto result = recognise_candidates(recogniser, candidates, outcomes);
    if (result) verdict = result->verdict;
    ok = ok && combine_data_sets(data, data, {1.0, 0.0, 0.1}, 1.0, combined).has_value();
  });
  CHECK(ok);
  CHECK(verdict == Verdict::recognised);
}
