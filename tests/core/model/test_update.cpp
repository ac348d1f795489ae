// Model update tests: Appendix B by hand-worked examples, the crate of 8.6, determinism.
#include "marvel/core/model/update.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/model/transform.hpp"
#include "marvel/core/model/workspace.hpp"
#include "model_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::model;
using namespace marvel::test::model;
using features::DataPoint;

namespace {

using Workspace = ModelWorkspace<kMedium>;

Workspace& workspace() {
  static Workspace w;
  return w;
}

/// Runs one update of `model` with `data` (already in the model frame) and returns the new model.
std::vector<ModelPoint> update(const std::vector<ModelPoint>& model,
                               const std::vector<DataPoint>& d, const UpdateParams& params = {},
                               double grid_ft = 1.0, UpdateStats* stats = nullptr) {
  Workspace& w = workspace();
  auto r = update_model(model, d, grid_ft, params, w.update_scratch(), w.updated);
  REQUIRE(r.has_value());
  if (stats != nullptr) *stats = *r;
  return {w.updated.begin(), w.updated.end()};
}

std::vector<ModelPoint> initial(const std::vector<DataPoint>& d, const UpdateParams& params = {}) {
  Workspace& w = workspace();
  auto r = initialize_model(d, params, w.updated);
  REQUIRE(r.has_value());
  return {w.updated.begin(), w.updated.end()};
}

}  // namespace

TEST_CASE("linear weights are c / t_r up to the rise time (Eq. 7.1)", "[model][update]") {
  // t_r = 4: 0, 1/4, 2/4, 3/4, then 1 from c = 4 on.
  CHECK(model_point_weight(0, 4, WeightFunction::linear) == 0.0);
  CHECK(model_point_weight(1, 4, WeightFunction::linear) == 0.25);
  CHECK(model_point_weight(2, 4, WeightFunction::linear) == 0.5);
  CHECK(model_point_weight(3, 4, WeightFunction::linear) == 0.75);
  CHECK(model_point_weight(4, 4, WeightFunction::linear) == 1.0);
  CHECK(model_point_weight(9, 4, WeightFunction::linear) == 1.0);
  // t_r = 1: a point is at full weight as soon as it is seen.
  CHECK(model_point_weight(1, 1, WeightFunction::linear) == 1.0);
}

TEST_CASE("exponential weights join two exponentials (Eq. 7.2)", "[model][update]") {
  // t_r = 4: t_r / 2 = 2, t_r / 6 = 2/3.
  // c = 1 < 2: 0.5 e^((1 - 2) / (2/3)) = 0.5 e^-1.5 = 0.5 * 0.2231302 = 0.1115651
  // c = 2:     1 - 0.5 e^0 = 0.5
  // c = 3:     1 - 0.5 e^-1.5 = 0.8884349
  const auto e = WeightFunction::exponential;
  CHECK(model_point_weight(0, 4, e) == 0.0);
  CHECK(model_point_weight(1, 4, e) == Approx(0.1115651).epsilon(1e-6));
  CHECK(model_point_weight(2, 4, e) == Approx(0.5).epsilon(1e-12));
  CHECK(model_point_weight(3, 4, e) == Approx(0.8884349).epsilon(1e-6));
  CHECK(model_point_weight(4, 4, e) == 1.0);
  // t_r = 6: t_r / 2 = 3, t_r / 6 = 1: 0.5 e^-2 = 0.0676676, 0.5 e^-1 = 0.1839397, 0.5,
  // 1 - 0.5 e^-1 = 0.8160603, 1 - 0.5 e^-2 = 0.9323324, 1.
  CHECK(model_point_weight(1, 6, e) == Approx(0.0676676).epsilon(1e-6));
  CHECK(model_point_weight(2, 6, e) == Approx(0.1839397).epsilon(1e-6));
  CHECK(model_point_weight(3, 6, e) == Approx(0.5).epsilon(1e-12));
  CHECK(model_point_weight(4, 6, e) == Approx(0.8160603).epsilon(1e-6));
  CHECK(model_point_weight(5, 6, e) == Approx(0.9323324).epsilon(1e-6));
  CHECK(model_point_weight(6, 6, e) == 1.0);
}

TEST_CASE("the initial model is the first data set with W(1, t_r), a = 0, c = 1 (B.1)",
          "[model][update]") {
  const auto m = initial({data(2.5, 0.5), data(0.5, 3.5), data(0.5, 0.5)});
  REQUIRE(m.size() == 3);
  // Canonical order: ascending y, then x.
  CHECK(same(m[0], point(0.5, 0.5, 0.25, 0, 1)));
  CHECK(same(m[1], point(2.5, 0.5, 0.25, 0, 1)));
  CHECK(same(m[2], point(0.5, 3.5, 0.25, 0, 1)));
  UpdateParams exp;
  exp.weight_function = WeightFunction::exponential;
  const auto e = initial({data(0.5, 0.5)}, exp);
  CHECK(e[0].weight == Approx(0.1115651).epsilon(1e-6));
}

TEST_CASE("a point's life: build-up to full weight, hysteresis, fading, retraction (B.2)",
          "[model][update]") {
  // t_r = 4, h = 4, linear. P = (0.5, 0.5) is seen in data sets 1-5 and then never again; the
  // anchor A = (5.5, 5.5) is seen in every data set. Worked by hand from Eq. 7.3, 7.4, 7.1:
  //  set:       1    2    3    4    5  |  6    7    8    9    10   11   12
  //  a(P):      0    0    0    0    0  |  1    2    3    4    5    6    7
  //  c(P):      1    2    3    4    4  |  4    4    4    3    2    1    0 -> retracted
  //  W(P):    .25   .5  .75    1    1  |  1    1    1  .75   .5  .25    -
  // So a fully weighted point is gone after t_r + h - 1 = 7 data sets without it.
  const DataPoint p = data(0.5, 0.5);
  const DataPoint a = data(5.5, 5.5);
  auto m = initial({p, a});
  struct Expect {
    std::uint32_t age, count;
    double weight;
  };
  const Expect seen[] = {{0, 2, 0.5}, {0, 3, 0.75}, {0, 4, 1.0}, {0, 4, 1.0}};  // sets 2-5
  for (const Expect& x : seen) {
    m = update(m, {p, a});
    REQUIRE(m.size() == 2);
    CHECK(same(*at(m, 0.5, 0.5), point(0.5, 0.5, x.weight, x.age, x.count)));
  }
  const Expect unseen[] = {{1, 4, 1.0},  {2, 4, 1.0}, {3, 4, 1.0},
                           {4, 3, 0.75}, {5, 2, 0.5}, {6, 1, 0.25}};  // sets 6-11
  for (const Expect& x : unseen) {
    UpdateStats s;
    m = update(m, {a}, {}, 1.0, &s);
    REQUIRE(at(m, 0.5, 0.5) != nullptr);
    CHECK(same(*at(m, 0.5, 0.5), point(0.5, 0.5, x.weight, x.age, x.count)));
    CHECK(s.matched == 1);  // the anchor
    CHECK(s.kept + s.faded == 1);
    CHECK(s.faded == (x.age >= 4 ? 1u : 0u));
  }
  UpdateStats s;
  m = update(m, {a}, {}, 1.0, &s);  // set 12
  CHECK(at(m, 0.5, 0.5) == nullptr);
  CHECK(s.retracted == 1);
  REQUIRE(m.size() == 1);
  CHECK(same(m[0], point(5.5, 5.5, 1.0, 0, 4)));
}

TEST_CASE("a point seen once is retracted after h data sets without it", "[model][update]") {
  // c = 1, h = 4: ages 1, 2, 3 keep it (models 2-4), age 4 >= h takes c to 0 (model 5): "no
  // model points could be retracted until the fifth model" (8.2).
  auto m = initial({data(0.5, 0.5), data(3.5, 0.5)});
  for (int set = 2; set <= 4; ++set) {
    m = update(m, {data(3.5, 0.5)});
    REQUIRE(at(m, 0.5, 0.5) != nullptr);
    CHECK(at(m, 0.5, 0.5)->age == static_cast<std::uint32_t>(set - 1));
    CHECK(at(m, 0.5, 0.5)->weight == 0.25);
  }
  m = update(m, {data(3.5, 0.5)});
  CHECK(at(m, 0.5, 0.5) == nullptr);
}

TEST_CASE("h = 0 and t_r = 1 replace the model by the data (7.2)", "[model][update]") {
  UpdateParams p;
  p.rise_time = 1;
  p.hysteresis = 0;
  // Model A, B; data A' (0.3 ft from A) and C. A is matched (keeps its position), B is removed at
  // once (a = 1 >= 0, c = 1 - 1 = 0), C is added; every weight is W(1; 1) = 1.
  const auto m0 = initial({data(0.5, 0.5), data(4.5, 0.5)}, p);
  UpdateStats s;
  const auto m = update(m0, {data(0.8, 0.5), data(8.5, 2.5)}, p, 1.0, &s);
  REQUIRE(m.size() == 2);
  CHECK(same(m[0], point(0.5, 0.5, 1.0, 0, 1)));
  CHECK(same(m[1], point(8.5, 2.5, 1.0, 0, 1)));
  CHECK(s.matched == 1);
  CHECK(s.retracted == 1);
  CHECK(s.added == 1);
}

TEST_CASE("exponential update: slow start, slow fade", "[model][update]") {
  UpdateParams p;
  p.weight_function = WeightFunction::exponential;
  // t_r = 4, h = 4: seen 3 times -> c = 3, W = 0.8884349; then ages 1-3 keep it, age 4 gives
  // c = 2, W = 0.5; age 5 c = 1, W = 0.1115651; age 6 c = 0: retracted.
  const DataPoint q = data(-2.5, 1.5);
  const DataPoint a = data(6.5, 6.5);
  auto m = initial({q, a}, p);
  m = update(m, {q, a}, p);
  m = update(m, {q, a}, p);
  CHECK(at(m, -2.5, 1.5)->weight == Approx(0.8884349).epsilon(1e-6));
  for (int i = 0; i < 3; ++i) m = update(m, {a}, p);
  CHECK(at(m, -2.5, 1.5)->count == 3);
  m = update(m, {a}, p);
  CHECK(at(m, -2.5, 1.5)->weight == Approx(0.5).epsilon(1e-12));
  m = update(m, {a}, p);
  CHECK(at(m, -2.5, 1.5)->weight == Approx(0.1115651).epsilon(1e-6));
  m = update(m, {a}, p);
  CHECK(at(m, -2.5, 1.5) == nullptr);
}

TEST_CASE("the match distance is strict and scales with the grid", "[model][update]") {
  const auto m0 = initial({data(0.5, 0.5)});
  // Exactly 1 ft away at the 1 ft grid: ||m - d|| < epsilon fails, d becomes a new point.
  UpdateStats s;
  auto m = update(m0, {data(1.5, 0.5)}, {}, 1.0, &s);
  CHECK(s.matched == 0);
  CHECK(s.added == 1);
  CHECK(m.size() == 2);
  // 0.99 ft away: matched.
  m = update(m0, {data(1.49, 0.5)}, {}, 1.0, &s);
  CHECK(s.matched == 1);
  CHECK(m.size() == 1);
  // 0.6 ft away: matched at the 1 ft grid, not at the 1/2 ft grid (epsilon = 0.5 ft).
  update(m0, {data(1.1, 0.5)}, {}, 1.0, &s);
  CHECK(s.matched == 1);
  update(m0, {data(1.1, 0.5)}, {}, 0.5, &s);
  CHECK(s.matched == 0);
  // ... and at the 1/2 ft grid with a 2-square match distance.
  UpdateParams wide;
  wide.match_distance_squares = 2.0;
  update(m0, {data(1.1, 0.5)}, wide, 0.5, &s);
  CHECK(s.matched == 1);
}

TEST_CASE("each data point matches one model point, the closest pair first", "[model][update]") {
  // Model M1 (0, 0) and M2 (0.8, 0); one data point D (0.5, 0) at 0.5 from M1 and 0.3 from M2.
  // The closest pair (M2, D) is matched; M1 is unmatched (kept, a = 1); D is not added.
  const std::vector<ModelPoint> model{point(0.0, 0.0, 0.25, 0, 1), point(0.8, 0.0, 0.25, 0, 1)};
  for (int order = 0; order < 2; ++order) {
    std::vector<ModelPoint> mo = model;
    if (order == 1) std::swap(mo[0], mo[1]);
    UpdateStats s;
    const auto m = update(mo, {data(0.5, 0.0)}, {}, 1.0, &s);
    REQUIRE(m.size() == 2);
    CHECK(same(*at(m, 0.8, 0.0), point(0.8, 0.0, 0.5, 0, 2)));
    CHECK(same(*at(m, 0.0, 0.0), point(0.0, 0.0, 0.25, 1, 1)));
    CHECK(s.added == 0);
  }
  // One model point, two data points in range: it takes the closer (0.2, 0.1) at 0.224 ft; the
  // other (0.3, 0) becomes a new point.
  const auto m = update({point(0.0, 0.0, 0.25, 0, 1)}, {data(0.3, 0.0), data(0.2, 0.1)});
  REQUIRE(m.size() == 2);
  CHECK(same(*at(m, 0.0, 0.0), point(0.0, 0.0, 0.5, 0, 2)));
  CHECK(same(*at(m, 0.3, 0.0), point(0.3, 0.0, 0.25, 0, 1)));
}

TEST_CASE("the crate of Section 8.6 builds up, moves, fades out and is retracted",
          "[model][update]") {
  // Room 914 in miniature: 24 wall points present in every data set; a crate (4 points) appears
  // at data set 4, stays through set 8 and is pushed 3 ft back into the corner from set 9 on.
  // Each data set is taken from another robot pose: the points are seen in the robot's frame and
  // brought back into the model frame with the pose recognition would have found (here: the true
  // pose, so they return to within rounding of the room's points).
  std::vector<DataPoint> walls;
  for (int i = 0; i < 8; ++i) {
    walls.push_back(data(2.0 * i + 0.5, 0.5));
    walls.push_back(data(2.0 * i + 0.5, 10.5));
  }
  for (int j = 1; j < 5; ++j) {
    walls.push_back(data(0.5, 2.0 * j + 0.5));
    walls.push_back(data(16.5, 2.0 * j + 0.5));
  }
  const std::vector<DataPoint> crate_a{data(10.5, 6.5), data(12.5, 6.5), data(10.5, 8.5),
                                       data(12.5, 8.5)};
  const std::vector<DataPoint> crate_b{data(13.5, 6.5), data(15.5, 6.5), data(13.5, 8.5),
                                       data(15.5, 8.5)};
  auto data_set = [&](int set) {
    std::vector<DataPoint> world = walls;
    if (set >= 4 && set <= 8) world.insert(world.end(), crate_a.begin(), crate_a.end());
    if (set >= 9) world.insert(world.end(), crate_b.begin(), crate_b.end());
    // The robot stands near the middle, turned by a different angle each time.
    const Transform2 pose{.x_ft = 8.0 + 0.1 * set, .y_ft = 5.0, .theta_rad = 0.37 * set};
    std::vector<DataPoint> robot(world.size());
    REQUIRE(transform_data_set(world, inverse(pose), robot));
    std::vector<DataPoint> in_model(robot.size());
    REQUIRE(transform_data_set(robot, pose, in_model));
    return in_model;
  };
  // Weight of the model point nearest to a crate corner (0 if none within 1 ft).
  auto weight_near = [](const std::vector<ModelPoint>& m, const DataPoint& c) {
    double best = 1.0;
    double w = 0.0;
    for (const ModelPoint& p : m) {
      const double d = std::hypot(p.x_ft - c.x_ft, p.y_ft - c.y_ft);
      if (d < best) {
        best = d;
        w = p.weight;
      }
    }
    return w;
  };
  auto m = initial(data_set(1));
  std::vector<double> a_weight{0.0};  // index = model number
  std::vector<double> b_weight{0.0};
  a_weight.push_back(weight_near(m, crate_a[0]));
  b_weight.push_back(weight_near(m, crate_b[0]));
  for (int set = 2; set <= 16; ++set) {
    m = update(m, data_set(set));
    double a = 0.0;
    double b = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      a += weight_near(m, crate_a[k]) / 4.0;
      b += weight_near(m, crate_b[k]) / 4.0;
    }
    a_weight.push_back(a);
    b_weight.push_back(b);
  }
  // Crate A: absent in models 1-3, builds up 1/4, 2/4, 3/4, 1 over models 4-7, full in 8; not seen
  // from set 9: kept at 1 while a < 4 (models 9-11), then 3/4, 2/4, 1/4 (12-14), retracted at 15.
  const double a_expect[] = {0, 0, 0, 0, 0.25, 0.5, 0.75, 1, 1, 1, 1, 1, 0.75, 0.5, 0.25, 0, 0};
  const double b_expect[] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0.25, 0.5, 0.75, 1, 1, 1, 1, 1};
  for (int model = 1; model <= 16; ++model) {
    INFO("model " << model);
    CHECK(a_weight[static_cast<std::size_t>(model)] == Approx(a_expect[model]));
    CHECK(b_weight[static_cast<std::size_t>(model)] == Approx(b_expect[model]));
  }
  // The walls are fully weighted and nothing else remains: 24 walls + crate B.
  CHECK(m.size() == walls.size() + 4);
}

TEST_CASE("the update agrees with a literal Appendix B where no points compete",
          "[model][update]") {
  // Model points on a 2.5 ft lattice (so at most one is within 1 ft of any data point), with
  // random ages and counts, across negative and positive coordinates; data near some lattice
  // points (within 0.95 ft) and far from others.
  Lcg rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    UpdateParams p;
    p.rise_time = 1 + rng.next() % 6;
    p.hysteresis = rng.next() % 5;
    p.weight_function = (trial % 2) != 0 ? WeightFunction::exponential : WeightFunction::linear;
    std::vector<ModelPoint> model;
    std::vector<DataPoint> d;
    for (int i = -10; i < 10; ++i) {
      for (int j = -8; j < 8; ++j) {
        const double x = 2.5 * i;
        const double y = 2.5 * j;
        const std::uint32_t count = 1 + rng.next() % p.rise_time;
        if (rng.next() % 3 != 0) {
          model.push_back(point(x, y, model_point_weight(count, p.rise_time, p.weight_function),
                                rng.next() % 6, count));
        }
        if (rng.next() % 2 != 0) {
          const double r = rng.uniform(0.0, 0.95);
          const double t = rng.uniform(0.0, 6.283);
          d.push_back(data(x + r * std::cos(t), y + r * std::sin(t)));
        }
      }
    }
    const auto got = update(model, d, p);
    const auto want = appendix_b_reference(model, d, p, 1.0);
    CHECK(same(got, want));
  }
}

TEST_CASE("the update is deterministic and independent of input order", "[model][update]") {
  // Dense random model and data (points compete for matches): the same sets in any order give
  // the same model, bit for bit.
  Lcg rng(11);
  std::vector<ModelPoint> model;
  for (int i = 0; i < 300; ++i) {
    const std::uint32_t c = 1 + rng.next() % 4;
    model.push_back(point(rng.uniform(-15, 15), rng.uniform(-10, 10), 0.25 * c, rng.next() % 7, c));
  }
  std::vector<DataPoint> d;
  for (int i = 0; i < 80; ++i) d.push_back(data(rng.uniform(-15, 15), rng.uniform(-10, 10)));
  UpdateStats s0;
  const auto reference = update(model, d, {}, 1.0, &s0);
  CHECK(s0.matched > 10);  // the case does exercise matching
  CHECK(s0.matched + s0.kept + s0.faded + s0.retracted == model.size());
  CHECK(s0.matched + s0.added == d.size());
  CHECK(std::is_sorted(reference.begin(), reference.end(), canonical_less));
  for (int trial = 0; trial < 10; ++trial) {
    rng.shuffle(model);
    rng.shuffle(d);
    CHECK(same(update(model, d), reference));
  }
}

TEST_CASE("update overflow keeps the existing points and drops new ones, counted",
          "[model][update]") {
  const std::vector<ModelPoint> model{point(0.5, 0.5, 0.25, 0, 1), point(2.5, 0.5, 0.25, 0, 1),
                                      point(4.5, 0.5, 0.25, 0, 1)};
  FixedVector<ModelPoint, 4> out;
  Workspace& w = workspace();
  auto r = update_model(model, {{data(0.5, 5.5), data(2.5, 5.5), data(4.5, 5.5)}}, 1.0, {},
                        w.update_scratch(), out);
  REQUIRE(r);
  CHECK(r->points_dropped == 2);
  CHECK(r->added == 1);
  CHECK(out.size() == 4);
  for (const ModelPoint& m : model) CHECK(at(out.items(), m.x_ft, m.y_ft) != nullptr);
}

TEST_CASE("update rejects bad parameters and inputs", "[model][update]") {
  Workspace& w = workspace();
  const std::vector<ModelPoint> model{point(0.5, 0.5, 0.25, 0, 1)};
  const std::vector<DataPoint> d{data(0.5, 0.5)};
  auto run = [&](const UpdateParams& p, double grid, std::span<const ModelPoint> m) {
    return update_model(m, d, grid, p, w.update_scratch(), w.updated);
  };
  UpdateParams p;
  p.rise_time = 0;
  CHECK(run(p, 1.0, model).error() == Error::invalid_argument);
  p = {};
  p.match_distance_squares = 0.0;
  CHECK(run(p, 1.0, model).error() == Error::invalid_argument);
  p.match_distance_squares = std::nan("");
  CHECK(run(p, 1.0, model).error() == Error::invalid_argument);
  CHECK(run({}, 0.0, model).error() == Error::invalid_argument);
  p.match_distance_squares = 1e-4;  // epsilon 0.0001 ft at the 1 ft grid
  CHECK(run(p, 1.0, model).error() == Error::invalid_argument);
  CHECK(run({}, std::nan(""), model).error() == Error::invalid_argument);
  const std::vector<ModelPoint> bad{point(std::nan(""), 0.5, 0.25, 0, 1)};
  CHECK(run({}, 1.0, bad).error() == Error::invalid_argument);
  // The output may not alias the model.
  w.updated.clear();
  w.updated.push(model[0]);
  CHECK(run({}, 1.0, w.updated.items()).error() == Error::invalid_argument);
  // Scratch too small for the input.
  UpdateScratch small = w.update_scratch();
  small.candidates = small.candidates.first(4);
  CHECK(update_model(model, d, 1.0, {}, small, w.updated).error() == Error::capacity_exceeded);
  // Non-finite data points are skipped and counted.
  auto r = update_model(model, {{data(std::nan(""), 1.0), data(0.5, 0.5)}}, 1.0, {},
                        w.update_scratch(), w.updated);
  REQUIRE(r);
  CHECK(r->invalid_data == 1);
  CHECK(r->matched == 1);
}

TEST_CASE("transform_data_set applies x' = R x + t and its inverse undoes it", "[model][update]") {
  const Transform2 t{.x_ft = 2.0, .y_ft = -1.0, .theta_rad = std::acos(0.0)};  // 90 deg
  std::vector<DataPoint> in{{.x_ft = 1.0, .y_ft = 0.0, .weight = 0.5}, data(0.0, 3.0)};
  std::vector<DataPoint> out(2);
  REQUIRE(transform_data_set(in, t, out));
  // R(90) (1, 0) = (0, 1), + (2, -1) = (2, 0); R(90) (0, 3) = (-3, 0), + t = (-1, -1).
  CHECK(out[0].x_ft == Approx(2.0));
  CHECK(out[0].y_ft == Approx(0.0).margin(1e-12));
  CHECK(out[0].weight == 0.5);
  CHECK(out[1].x_ft == Approx(-1.0));
  CHECK(out[1].y_ft == Approx(-1.0));
  REQUIRE(transform_data_set(out, inverse(t), out));  // in place
  CHECK(out[1].x_ft == Approx(0.0).margin(1e-12));
  CHECK(out[1].y_ft == Approx(3.0));
  const Transform2 id = compose(inverse(t), t);
  CHECK(id.theta_rad == Approx(0.0).margin(1e-12));
  CHECK(id.x_ft == Approx(0.0).margin(1e-12));
  std::vector<DataPoint> short_out(1);
  CHECK(transform_data_set(in, t, short_out).error() == Error::size_mismatch);
  CHECK(transform_data_set(in, {.x_ft = 0, .y_ft = 0, .theta_rad = std::nan("")}, out).error() ==
        Error::invalid_argument);
}

TEST_CASE("model update allocates nothing", "[model][update][alloc]") {
  Workspace& w = workspace();
  Lcg rng(3);
  std::vector<ModelPoint> model;
  for (int i = 0; i < 300; ++i)
    model.push_back(point(rng.uniform(-15, 15), rng.uniform(-10, 10), 0.5, 1, 2));
  std::vector<DataPoint> d;
  for (int i = 0; i < 80; ++i) d.push_back(data(rng.uniform(-15, 15), rng.uniform(-10, 10)));
  bool ok = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    const Transform2 t{.x_ft = 1.0, .y_ft = 2.0, .theta_rad = 0.3};
    auto moved = transform_data_set(d, t, std::span<DataPoint>(d));
    auto a = update_model(model, d, 1.0, {}, w.update_scratch(), w.updated);
    auto b = initialize_model(d, {}, w.updated);
    ok = moved.has_value() && a.has_value() && b.has_value();
  });
  CHECK(ok);
}
