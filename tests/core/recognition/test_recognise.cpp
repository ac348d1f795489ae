// Tests of recognition against one model (thesis 5.3, 6.1): the transform test's order, the
// recognition test, the robot's pose, synthetic rooms, malformed inputs, zero allocations.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/recognition/recognise.hpp"
#include "recognition_fixtures.hpp"
#include "synthetic_rooms.hpp"

using namespace marvel::core;
using namespace marvel::core::recognition;
using marvel::test::angle_gap;
using marvel::test::deg;
using marvel::test::kPi;
using marvel::test::recognition_workspace;

namespace {

// Room 914-like: 17'8" x 10'10" with four pieces of furniture.
marvel::test::Room room_a() { return marvel::test::make_room({17.67, 10.83, 1.0, 0.5, 6, 914}); }
// A different room: the playroom's size (32'6" x 22'3"), other furniture.
marvel::test::Room room_b() { return marvel::test::make_room({32.5, 22.25, 1.0, 0.5, 10, 99}); }

const Transform2 kModelPose{8.2, 5.1, deg(12.0)};  // where the model's data set was taken
const Transform2 kDataPose{5.3, 3.6, deg(-70.0)};  // where the new data set is taken

std::vector<features::DataPoint> data_in(const marvel::test::Room& room, const Transform2& pose,
                                         std::uint32_t seed = 7) {
  marvel::test::Sighting s;
  s.pose = pose;
  s.noise_ft = 0.15;
  s.missing = 0.1;
  s.extra = 0.05;
  s.seed = seed;
  return marvel::test::take_data(room, s);
}

std::vector<model::ModelPoint> model_of(const marvel::test::Room& room, double min_weight = 1.0) {
  marvel::test::Sighting s;
  s.pose = kModelPose;
  s.noise_ft = 0.1;
  s.missing = 0.1;
  s.seed = 21;
  return marvel::test::as_model(marvel::test::take_data(room, s), min_weight);
}

TEST_CASE("transform test: model weight first, then S^2, then matched data, then rank") {
  const AlignmentScore base{10.0, 0.5, 40, 3};
  AlignmentScore more_weight = base;
  more_weight.matched_weight = 10.5;
  more_weight.variance_ft2 = 0.9;  // worse S^2 and fewer data do not matter
  more_weight.matched_data = 10;
  CHECK(better(more_weight, base));
  CHECK_FALSE(better(base, more_weight));
  AlignmentScore lower_variance = base;
  lower_variance.variance_ft2 = 0.4;
  lower_variance.matched_data = 30;
  CHECK(better(lower_variance, base));
  AlignmentScore more_data = base;
  more_data.matched_data = 41;
  more_data.order = 9;
  CHECK(better(more_data, base));
  AlignmentScore earlier = base;
  earlier.order = 2;
  CHECK(better(earlier, base));
  CHECK_FALSE(better(base, base));
}

TEST_CASE("recognition test: 80 % of the data and 50 % of the weighted model, configurable") {
  RecognitionParams p;
  CHECK(passes_recognition_test(0.8, 0.5, p));
  CHECK_FALSE(passes_recognition_test(0.79, 0.9, p));
  CHECK_FALSE(passes_recognition_test(0.95, 0.49, p));
  CHECK(is_near_miss(0.78, 0.6, p));
  CHECK(is_near_miss(0.9, 0.46, p));
  CHECK_FALSE(is_near_miss(0.74, 0.6, p));
  CHECK_FALSE(is_near_miss(0.9, 0.6, p));  // a pass is not a near miss
  p.min_data_fraction = 0.7;
  p.min_model_fraction = 0.4;
  CHECK(passes_recognition_test(0.7, 0.4, p));
  p.near_miss_margin = 0.0;
  CHECK_FALSE(is_near_miss(0.69, 0.4, p));
}

TEST_CASE("pose: the robot's pose in the model frame is the inverse of the transform") {
  const Transform2 model_pose{2.0, 1.0, deg(30.0)};
  const Transform2 data_pose{-1.0, 4.0, deg(-50.0)};
  const Transform2 t = marvel::test::true_model_to_data(model_pose, data_pose);
  const Transform2 pose = robot_pose_in_model(t);
  // The robot (data origin) seen from the model frame is the data pose seen from the model pose.
  const Transform2 expected = compose(inverse(model_pose), data_pose);
  CHECK(pose.x_ft == Approx(expected.x_ft));
  CHECK(pose.y_ft == Approx(expected.y_ft));
  CHECK(angle_gap(pose.theta_rad, deg(-80.0)) < 1e-12);
  const Point2 origin = apply(t, {pose.x_ft, pose.y_ft});
  CHECK(origin.x_ft == Approx(0.0).margin(1e-12));
  CHECK(origin.y_ft == Approx(0.0).margin(1e-12));
}

// The refinement run to convergence instead of the thesis' early stop (delta_1 = 1 ft^2 is met
// after about one update per radius on these data sets).
RecognitionParams converged() {
  RecognitionParams p;
  p.variance_small_squares2 = 0.01;
  p.variance_change_squares2 = 0.001;
  return p;
}

// The thesis' stopping rules (delta_1 = 1 ft^2, delta_2 = 0.1 ft^2), the defaults.
RecognitionParams thesis_stopping() {
  RecognitionParams p;
  p.variance_small_squares2 = 1.0;
  p.variance_change_squares2 = 0.1;
  return p;
}

double position_error_ft(const ModelMatch& m, const Transform2& model_pose,
                         const Transform2& data_pose) {
  const Transform2 truth =
      robot_pose_in_model(marvel::test::true_model_to_data(model_pose, data_pose));
  return std::hypot(m.robot_pose.x_ft - truth.x_ft, m.robot_pose.y_ft - truth.y_ft);
}

double heading_error_rad(const ModelMatch& m, const Transform2& model_pose,
                         const Transform2& data_pose) {
  const Transform2 truth =
      robot_pose_in_model(marvel::test::true_model_to_data(model_pose, data_pose));
  return angle_gap(m.robot_pose.theta_rad, truth.theta_rad);
}

}  // namespace

TEST_CASE("synthetic room: data from another pose is recognised with the right pose") {
  const auto room = room_a();
  const auto model = model_of(room);
  const auto data = data_in(room, kDataPose);
  INFO("model " << model.size() << " points, data " << data.size() << " points");
  Recogniser recogniser(recognition_workspace().scratch());
  // Thesis parameters: recognised, localised within 1 ft and 10 deg (8.3).
  REQUIRE(recogniser.set_data(data, RecognitionParams{}).has_value());
  auto match = recogniser.match(model);
  REQUIRE(match.has_value());
  INFO("data " << match->data_fraction << " model " << match->model_fraction << " S2 "
               << match->variance_ft2 << " alignments " << match->stats.alignments.kept
               << " refined " << match->stats.refined << " rejected "
               << match->stats.rejected_early);
  CHECK(match->recognised());
  CHECK(position_error_ft(*match, kModelPose, kDataPose) < 1.0);
  CHECK(heading_error_rad(*match, kModelPose, kDataPose) < deg(10.0));
  CHECK(match->data_fraction >= 0.8);
  CHECK(match->model_fraction >= 0.5);
  CHECK(match->model_points == model.size());
  CHECK(match->data_points == data.size());
  CHECK(match->stats.model_lines == 10);
  // Refined to convergence the pose is within half a square and 2 deg.
  REQUIRE(recogniser.set_data(data, converged()).has_value());
  match = recogniser.match(model);
  REQUIRE(match.has_value());
  CHECK(match->recognised());
  CHECK(position_error_ft(*match, kModelPose, kDataPose) < 0.5);
  CHECK(heading_error_rad(*match, kModelPose, kDataPose) < deg(2.0));
}

TEST_CASE("synthetic room: localised at grids of 0.5 and 1 ft, with weighted models") {
  // (At 2 ft this data set is matched 180 deg around: the thesis found 2 ft grids unreliable,
  // 8.5.)
  const auto room = room_a();
  for (double g : {0.5, 1.0}) {
    CAPTURE(g);
    // The same stereo noise at every grid; the model's weights are spread over [0.3, 1] as an
    // updated model's would be.
    marvel::test::Sighting ms;
    ms.pose = kModelPose;
    ms.grid_ft = g;
    ms.noise_ft = 0.1;
    ms.missing = 0.1;
    ms.seed = 21;
    const auto model = marvel::test::as_model(marvel::test::take_data(room, ms), 0.3);
    marvel::test::Sighting ds = ms;
    ds.pose = kDataPose;
    ds.noise_ft = 0.15;
    ds.extra = 0.05;
    ds.seed = 8;
    const auto data = marvel::test::take_data(room, ds);
    RecognitionParams p;
    p.grid_size_ft = g;
    Recogniser recogniser(recognition_workspace().scratch());
    REQUIRE(recogniser.set_data(data, p).has_value());
    const auto match = recogniser.match(model);
    REQUIRE(match.has_value());
    INFO("data " << match->data_fraction << " model " << match->model_fraction);
    // At 0.5 ft the 0.5 ft recognition radius is tight for 0.15 ft noise: 79 % of the data.
    CHECK(match->data_fraction >= (g < 1.0 ? 0.75 : 0.8));
    CHECK(match->model_fraction >= 0.5);
    CHECK(position_error_ft(*match, kModelPose, kDataPose) < 1.0);
    CHECK(heading_error_rad(*match, kModelPose, kDataPose) < deg(10.0));
  }
}

TEST_CASE("synthetic rooms: recognition rate over 20 poses and false positives") {
  // Twenty 914-like rooms, each with a model from one random pose and data from another,
  // and a same-size room with other furniture (as Rooms 913-915). Measured (docs/recognition.md):
  // 7/20 recognised with the thesis' stopping rules, 13/20 refined to convergence, which also
  // lets one wrong room pass; the checks leave a margin.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int recognised_thesis = 0;
  int recognised_converged = 0;
  int false_positives_thesis = 0;
  int false_positives_converged = 0;
  int badly_localised = 0;
  Recogniser recogniser(recognition_workspace().scratch());
  for (std::uint32_t i = 0; i < 20; ++i) {
    const auto room = marvel::test::make_room({17.67, 10.83, 1.0, 0.5, 6, 914 + i});
    const auto other = marvel::test::make_room({17.67, 10.83, 1.0, 0.5, 6, 5000 + i});
    const Transform2 model_pose{7.0 + 2.0 * u(rng), 4.0 + 2.0 * u(rng), 2.0 * kPi * u(rng)};
    const Transform2 data_pose{3.0 + 12.0 * u(rng), 2.0 + 7.0 * u(rng), 2.0 * kPi * u(rng)};
    marvel::test::Sighting ms;
    ms.pose = model_pose;
    ms.noise_ft = 0.1;
    ms.missing = 0.1;
    ms.seed = 21 + i;
    const auto model = marvel::test::as_model(marvel::test::take_data(room, ms), 0.5);
    const auto other_model = marvel::test::as_model(marvel::test::take_data(other, ms), 0.5);
    const auto data = data_in(room, data_pose, 7 + i);
    for (const bool thesis : {true, false}) {
      REQUIRE(recogniser.set_data(data, thesis ? thesis_stopping() : converged()).has_value());
      const auto match = recogniser.match(model);
      const auto wrong = recogniser.match(other_model);
      REQUIRE(match.has_value());
      REQUIRE(wrong.has_value());
      if (match->recognised()) {
        ++(thesis ? recognised_thesis : recognised_converged);
        if (position_error_ft(*match, model_pose, data_pose) > 1.0 ||
            heading_error_rad(*match, model_pose, data_pose) > deg(10.0)) {
          ++badly_localised;
        }
      }
      if (wrong->recognised()) {
        ++(thesis ? false_positives_thesis : false_positives_converged);
        UNSCOPED_INFO("false positive: room " << i << (thesis ? " thesis" : " converged")
                                              << " data " << wrong->data_fraction << " model "
                                              << wrong->model_fraction);
      }
    }
  }
  INFO("thesis " << recognised_thesis << "/20, converged " << recognised_converged << "/20");
  CHECK(recognised_thesis >= 5);
  CHECK(recognised_converged >= 10);
  CHECK(false_positives_thesis == 0);
  CHECK(false_positives_converged <= 2);
  CHECK(badly_localised == 0);
}

TEST_CASE("synthetic room: a different room is not recognised") {
  const auto model = model_of(room_b());
  Recogniser recogniser(recognition_workspace().scratch());
  for (std::uint32_t seed : {7u, 8u, 9u}) {
    CAPTURE(seed);
    const auto data = data_in(room_a(), kDataPose, seed);
    REQUIRE(recogniser.set_data(data, RecognitionParams{}).has_value());
    const auto match = recogniser.match(model);
    REQUIRE(match.has_value());
    INFO("data " << match->data_fraction << " model " << match->model_fraction);
    CHECK_FALSE(match->recognised());
    CHECK(match->model_fraction < 0.5);
  }
}

TEST_CASE("seeds: an odometry alignment is refined when the lines give none") {
  // Three collinear walls' worth of points on one line: no line pair, so no line alignment.
  std::vector<features::DataPoint> data;
  std::vector<model::ModelPoint> model;
  for (int i = 0; i < 12; ++i) {
    data.push_back({i + 0.5, 2.5, 1.0});
    model::ModelPoint m;
    m.x_ft = i + 0.5;
    m.y_ft = 2.5;
    model.push_back(m);
  }
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data, RecognitionParams{}).has_value());
  auto match = recogniser.match(model);
  REQUIRE(match.has_value());
  CHECK(match->outcome == MatchOutcome::no_alignment);
  CHECK_FALSE(match->has_transform());
  const std::vector<Transform2> seeds{{0.3, -0.2, deg(1.0)}};
  match = recogniser.match(model, nullptr, seeds);
  REQUIRE(match.has_value());
  CHECK(match->stats.seeds == 1);
  CHECK(match->recognised());
  CHECK(match->data_fraction == 1.0);
}

TEST_CASE("cached model features give the same result as computing them") {
  const auto room = room_a();
  const auto model = model_of(room, 0.4);
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data_in(room, kDataPose), RecognitionParams{}).has_value());
  SetFeatures features;
  REQUIRE(recogniser.compute_model_features(model, features).has_value());
  const auto fresh = recogniser.match(model);
  const auto cached = recogniser.match(model, &features);
  REQUIRE(fresh.has_value());
  REQUIRE(cached.has_value());
  CHECK(fresh->model_to_data.x_ft == cached->model_to_data.x_ft);
  CHECK(fresh->model_to_data.theta_rad == cached->model_to_data.theta_rad);
  CHECK(fresh->matched_model_weight == cached->matched_model_weight);
  CHECK(cached->stats.model_hough.pairs_voted == 0);
  CHECK(fresh->stats.model_hough.pairs_voted > 0);
}

TEST_CASE("malformed inputs give errors naming the input, the field and the index") {
  Recogniser recogniser(recognition_workspace().scratch());
  std::vector<model::ModelPoint> model(5);
  for (std::size_t i = 0; i < model.size(); ++i) model[i].x_ft = static_cast<double>(i);
  SECTION("no data set yet") {
    const auto r = recogniser.match(model);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == Error::not_found);
    CHECK(r.error().where == "data");
  }
  SECTION("empty data and empty model") {
    auto r = recogniser.set_data({}, RecognitionParams{});
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == Error::empty_input);
    CHECK(r.error().where == "data");
    const std::vector<features::DataPoint> one{{0.5, 0.5, 1.0}};
    REQUIRE(recogniser.set_data(one, RecognitionParams{}).has_value());
    const auto m = recogniser.match({});
    REQUIRE_FALSE(m.has_value());
    CHECK(m.error().code == Error::empty_input);
    CHECK(m.error().where == "model");
  }
  SECTION("over capacity") {
    const std::vector<features::DataPoint> big(profiles::thesis_288x227.max_data_points + 1);
    auto r = recogniser.set_data(big, RecognitionParams{});
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == Error::capacity_exceeded);
    CHECK(r.error().index == big.size());
    const std::vector<features::DataPoint> one{{0.5, 0.5, 1.0}};
    REQUIRE(recogniser.set_data(one, RecognitionParams{}).has_value());
    const std::vector<model::ModelPoint> huge(profiles::thesis_288x227.max_model_points + 1);
    const auto m = recogniser.match(huge);
    REQUIRE_FALSE(m.has_value());
    CHECK(m.error().code == Error::capacity_exceeded);
    CHECK(m.error().where == "model");
  }
  SECTION("NaN coordinates and bad weights") {
    std::vector<features::DataPoint> data(6, {1.5, 2.5, 1.0});
    data[3].y_ft = std::numeric_limits<double>::quiet_NaN();
    auto r = recogniser.set_data(data, RecognitionParams{});
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == Error::invalid_argument);
    CHECK(r.error().where == "data.y_ft");
    CHECK(r.error().index == 3);
    CHECK_FALSE(recogniser.has_data());
    data[3].y_ft = 0.0;
    data[4].weight = 1.5;
    r = recogniser.set_data(data, RecognitionParams{});
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().where == "data.weight");
    CHECK(r.error().index == 4);
    data[4].weight = 1.0;
    REQUIRE(recogniser.set_data(data, RecognitionParams{}).has_value());
    model[2].x_ft = std::numeric_limits<double>::infinity();
    auto m = recogniser.match(model);
    REQUIRE_FALSE(m.has_value());
    CHECK(m.error().where == "model.x_ft");
    CHECK(m.error().index == 2);
    model[2].x_ft = 0.0;
    model[1].weight = 0.0;
    m = recogniser.match(model);
    REQUIRE_FALSE(m.has_value());
    CHECK(m.error().where == "model.weight");
    CHECK(m.error().index == 1);
  }
  SECTION("bad parameters") {
    const std::vector<features::DataPoint> one{{0.5, 0.5, 1.0}};
    RecognitionParams p;
    p.search_radii_squares = {3.0, 3.0, 1.0};
    auto r = recogniser.set_data(one, p);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().where == "params.search_radii_squares");
    CHECK(r.error().index == 1);
    p = {};
    p.grid_size_ft = -1.0;
    CHECK(recogniser.set_data(one, p).error().where == "params.grid_size_ft");
    p = {};
    p.top_lines = 99;
    CHECK(recogniser.set_data(one, p).error().where == "params.top_lines");
    p = {};
    p.min_data_fraction = 1.2;
    CHECK(recogniser.set_data(one, p).error().where == "params.min_data_fraction");
    p = {};
    p.variance_small_squares2 = std::nan("");
    CHECK(recogniser.set_data(one, p).error().where == "params.variance_small_squares2");
  }
  SECTION("short scratch") {
    RecognitionScratch scratch = recognition_workspace().scratch();
    scratch.data_cells = scratch.data_cells.first(10);
    Recogniser short_scratch(scratch);
    const std::vector<features::DataPoint> one{{0.5, 0.5, 1.0}};
    const auto r = short_scratch.set_data(one, RecognitionParams{});
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().where == "scratch.data_cells");
  }
}

TEST_CASE("degenerate sets give defined results, not errors") {
  Recogniser recogniser(recognition_workspace().scratch());
  // One data point, one model point at the same place: no lines, no alignment.
  const std::vector<features::DataPoint> one{{0.5, 0.5, 1.0}};
  REQUIRE(recogniser.set_data(one, RecognitionParams{}).has_value());
  std::vector<model::ModelPoint> m(1);
  m[0].x_ft = 0.5;
  m[0].y_ft = 0.5;
  const auto match = recogniser.match(m);
  REQUIRE(match.has_value());
  CHECK(match->outcome == MatchOutcome::no_alignment);
  // All points in one square (duplicates) and far-away points are handled.
  std::vector<features::DataPoint> same(50, {3.5, 3.5, 1.0});
  same.push_back({1.0e5, -1.0e5, 1.0});
  REQUIRE(recogniser.set_data(same, RecognitionParams{}).has_value());
  const auto far = recogniser.match(m);
  REQUIRE(far.has_value());
  CHECK_FALSE(far->recognised());
  CHECK(recogniser.data_features().hough.pairs_voted == 0);
  // Beyond 10^6 ft a coordinate is not a floor position.
  same.back().x_ft = 2.0e6;
  const auto too_far = recogniser.set_data(same, RecognitionParams{});
  REQUIRE_FALSE(too_far.has_value());
  CHECK(too_far.error().where == "data.x_ft");
  CHECK(too_far.error().index == 50);
}

TEST_CASE("deterministic: the same inputs give bit-identical results") {
  const auto room = room_a();
  const auto model = model_of(room, 0.5);
  const auto data = data_in(room, kDataPose);
  Recogniser recogniser(recognition_workspace().scratch());
  REQUIRE(recogniser.set_data(data, RecognitionParams{}).has_value());
  const auto a = recogniser.match(model);
  REQUIRE(recogniser.set_data(data, RecognitionParams{}).has_value());
  const auto b = recogniser.match(model);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  CHECK(a->model_to_data.x_ft == b->model_to_data.x_ft);
  CHECK(a->model_to_data.y_ft == b->model_to_data.y_ft);
  CHECK(a->model_to_data.theta_rad == b->model_to_data.theta_rad);
  CHECK(a->variance_ft2 == b->variance_ft2);
  CHECK(a->stats.updates == b->stats.updates);
}

TEST_CASE("zero allocations over recognition against one model") {
  const auto room = room_a();
  const auto model = model_of(room, 0.4);
  const auto data = data_in(room, kDataPose);
  Recogniser recogniser(recognition_workspace().scratch());
  SetFeatures features;
  bool ok = false;
  bool recognised = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    const RecognitionParams params;
    ok = recogniser.set_data(data, params).has_value() &&
         recogniser.compute_model_features(model, features).has_value();
    const auto match = recogniser.match(model, &features);
    recognised = match.has_value() && match->recognised();
  });
  CHECK(ok);
  CHECK(recognised);
}
