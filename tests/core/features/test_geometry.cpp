// Tests of the stereo geometry: Table 2.1 of the thesis, pinhole round trips, invalid inputs.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>

#include "marvel/core/features/geometry.hpp"
#include "thesis_rig.hpp"

using namespace marvel::core;
using namespace marvel::core::features;
using marvel::test::ft;
using marvel::test::mm;
using marvel::test::thesis_rig;

namespace {

// Table 2.1 (thesis p. 2.3.3), in feet: x, y, z as (true, min, max), rows at 10, 15, 20 ft.
struct Table21Row {
  std::array<double, 3> x, y, z;
};
constexpr std::array<Table21Row, 3> kTable21{{
    {{0.167, 0.150, 0.183}, {10.000, 9.111, 11.081}, {3.719, 3.701, 3.733}},
    {{0.167, 0.142, 0.191}, {15.000, 13.085, 17.572}, {3.719, 3.691, 3.739}},
    {{0.167, 0.134, 0.199}, {20.000, 16.734, 24.850}, {3.719, 3.680, 3.745}},
}};

// Whether `value` prints as `printed` to three decimals.
bool prints_as(double value, double printed) { return std::abs(value - printed) <= 0.0005 + 1e-12; }

struct Figures {
  std::array<double, 3> x, y, z;  // true, min, max in feet
};

Figures table_figures(const StereoRig& rig, double distance_ft) {
  // A feature point centred between the cameras (2 in right of the left camera), at the
  // height of the optical axes, distance_ft ahead.
  const RobotPoint truth{rig.baseline_mm / 2.0, mm(distance_ft), rig.camera_height_mm};
  const auto m = project(rig, truth);
  REQUIRE(m.has_value());
  const auto p = to_robot(rig, *m);
  const auto b = uncertainty(rig, *m);
  REQUIRE(p.has_value());
  REQUIRE(b.has_value());
  return {{ft(p->x_mm), ft(b->min.x_mm), ft(b->max.x_mm)},
          {ft(p->y_mm), ft(b->min.y_mm), ft(b->max.y_mm)},
          {ft(p->z_mm), ft(b->min.z_mm), ft(b->max.z_mm)}};
}

}  // namespace

TEST_CASE("Table 2.1: x and z figures and the true y reproduce with the printed rig") {
  const StereoRig rig = thesis_rig();
  const double distances_ft[3] = {10.0, 15.0, 20.0};
  for (std::size_t r = 0; r < 3; ++r) {
    CAPTURE(distances_ft[r]);
    const Figures got = table_figures(rig, distances_ft[r]);
    for (std::size_t k = 0; k < 3; ++k) {
      CAPTURE(k, got.x[k], got.y[k], got.z[k]);
      CHECK(prints_as(got.x[k], kTable21[r].x[k]));
      CHECK(prints_as(got.z[k], kTable21[r].z[k]));
    }
    CHECK(prints_as(got.y[0], kTable21[r].y[0]));
    // The printed y bounds imply f b / w = 102.466..102.483 ft px where the printed rig gives
    // 102.657 ft px (0.17 % more): the depth bounds differ by up to 0.011 ft (24.839 vs 24.850).
    CHECK(std::abs(got.y[1] - kTable21[r].y[1]) < 0.006);
    CHECK(std::abs(got.y[2] - kTable21[r].y[2]) < 0.012);
  }
}

TEST_CASE("Table 2.1: all 27 figures reproduce with a 0.02765 mm pixel (printed as 0.0276)") {
  // A calibrated pixel width in [0.027647, 0.027652] mm prints as 0.0276 to the thesis' three
  // significant figures and reproduces every figure of the table.
  const StereoRig rig = thesis_rig(0.02765);
  const double distances_ft[3] = {10.0, 15.0, 20.0};
  for (std::size_t r = 0; r < 3; ++r) {
    CAPTURE(distances_ft[r]);
    const Figures got = table_figures(rig, distances_ft[r]);
    for (std::size_t k = 0; k < 3; ++k) {
      CAPTURE(k, got.x[k], got.y[k], got.z[k]);
      CHECK(prints_as(got.x[k], kTable21[r].x[k]));
      CHECK(prints_as(got.y[k], kTable21[r].y[k]));
      CHECK(prints_as(got.z[k], kTable21[r].z[k]));
    }
  }
}

TEST_CASE("the discretisation box contains the thesis bounds") {
  const StereoRig rig = thesis_rig();
  GeometryParams box;
  box.model = UncertaintyModel::discretisation_box;
  for (double d_ft : {4.0, 10.0, 20.0}) {
    const auto m = project(rig, {-600.0, mm(d_ft), 300.0});
    REQUIRE(m.has_value());
    const auto t = uncertainty(rig, *m);
    const auto b = uncertainty(rig, *m, box);
    REQUIRE(t.has_value());
    REQUIRE(b.has_value());
    CHECK(b->min.x_mm <= t->min.x_mm + 1e-9);
    CHECK(b->max.x_mm >= t->max.x_mm - 1e-9);
    CHECK(b->min.y_mm <= t->min.y_mm + 1e-9);
    CHECK(b->max.y_mm >= t->max.y_mm - 1e-9);
    CHECK(b->min.z_mm <= t->min.z_mm + 1e-9);
    CHECK(b->max.z_mm >= t->max.z_mm - 1e-9);
    const auto p = to_robot(rig, *m);
    CHECK(p->y_mm > b->min.y_mm);
    CHECK(p->y_mm < b->max.y_mm);
  }
}

TEST_CASE("pinhole projection and Eq. 2.1-2.3 are inverse to each other") {
  const StereoRig rig = thesis_rig();
  int n = 0;
  for (double x = -3000.0; x <= 3000.0; x += 750.0) {
    for (double y = 500.0; y <= 9000.0; y += 850.0) {
      for (double z = -500.0; z <= 3000.0; z += 700.0) {
        const RobotPoint p{x, y, z};
        const auto m = project(rig, p);
        REQUIRE(m.has_value());
        const auto q = to_robot(rig, *m);
        REQUIRE(q.has_value());
        CHECK(std::abs(q->x_mm - x) < 1e-6);
        CHECK(std::abs(q->y_mm - y) < 1e-6);
        CHECK(std::abs(q->z_mm - z) < 1e-6);
        const auto m2 = project(rig, *q);
        REQUIRE(m2.has_value());
        CHECK(std::abs(m2->x_left_px - m->x_left_px) < 1e-6);
        CHECK(std::abs(m2->y_px - m->y_px) < 1e-6);
        CHECK(std::abs(m2->disparity_px - m->disparity_px) < 1e-6);
        ++n;
      }
    }
  }
  CHECK(n > 300);
}

TEST_CASE("sign conventions: right is +x, up is +z, image centre is straight ahead") {
  const StereoRig rig = thesis_rig();
  const auto centre = to_robot(rig, {rig.left_centre.x_px, rig.left_centre.y_px, 10.0});
  REQUIRE(centre.has_value());
  CHECK(centre->x_mm == Approx(0.0).margin(1e-9));
  CHECK(centre->z_mm == Approx(rig.camera_height_mm));
  const auto right_up = to_robot(rig, {rig.left_centre.x_px + 20, rig.left_centre.y_px - 20, 10});
  REQUIRE(right_up.has_value());
  CHECK(right_up->x_mm > 0.0);
  CHECK(right_up->z_mm > rig.camera_height_mm);
  // Larger disparity: nearer.
  CHECK(to_robot(rig, {100, 100, 20})->y_mm < to_robot(rig, {100, 100, 10})->y_mm);
  CHECK(column_bearing_deg(rig, rig.left_centre.x_px + 10) > 0.0);
  CHECK(column_bearing_deg(rig, rig.left_centre.x_px) == Approx(0.0).margin(1e-12));
}

TEST_CASE("non-finite or non-positive inputs are rejected with an error value") {
  const StereoRig rig = thesis_rig();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(to_robot(rig, {nan, 10, 5}).error() == Error::numeric_failure);
  CHECK(to_robot(rig, {10, inf, 5}).error() == Error::numeric_failure);
  CHECK(to_robot(rig, {10, 10, nan}).error() == Error::numeric_failure);
  CHECK(to_robot(rig, {10, 10, 0.0}).error() == Error::invalid_argument);
  CHECK(to_robot(rig, {10, 10, -3.0}).error() == Error::invalid_argument);
  CHECK(project(rig, {0, -5, 0}).error() == Error::invalid_argument);
  CHECK(project(rig, {0, nan, 0}).error() == Error::numeric_failure);
  CHECK(uncertainty(rig, {10, 10, inf}).error() == Error::numeric_failure);
  StereoRig broken = rig;
  broken.focal_length_mm = 0.0;
  CHECK(to_robot(broken, {10, 10, 5}).error() == Error::invalid_argument);
  broken = rig;
  broken.pixel_width_mm = nan;
  CHECK(project(broken, {0, 1000, 0}).error() == Error::invalid_argument);
}

TEST_CASE("a far bound beyond infinity is clamped to max_range_mm") {
  const StereoRig rig = thesis_rig();
  const auto b = uncertainty(rig, {100, 100, 0.8});
  REQUIRE(b.has_value());
  CHECK(b->max.y_mm == Approx(GeometryParams{}.max_range_mm));
  CHECK(std::isfinite(b->max.z_mm));
  CHECK(std::isfinite(b->min.z_mm));
}
