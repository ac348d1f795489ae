// The images-to-data-set chain (core/pipeline): parameters from the rig, the stage order, errors,
// zero allocations and determinism over an 8-view rendered visit; the robot-turning rotations
// (edges, profiles, loop closure) over an 18-view one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/arena.hpp"
#include "marvel/core/pipeline/data_set_builder.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"
#include "turn_trials.hpp"

using namespace marvel;
using Arena = core::CoreArena<core::profiles::thesis_288x227>;

namespace {

Arena& arena() {
  static Arena a;
  return a;
}

const std::vector<sim::world::RenderedView>& visit_views() {
  static const std::vector<sim::world::RenderedView> views = [] {
    auto scene =
        sim::world::load_scene(std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/room915.toml");
    if (!scene) FAIL(scene.error().describe());
    auto state = sim::world::scene_for_visit(*scene, 1);
    REQUIRE(state.has_value());
    const auto plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::turntable, 8, 11u);
    auto rendered = sim::world::render_visit(*state, sim::world::thesis_rig(),
                                             sim::world::RenderOptions{}, plan, 3u);
    REQUIRE(rendered.has_value());
    return *rendered;
  }();
  return views;
}

/// Runs the chain over the views at 45-degree headings; returns false on any stage error.
bool build(core::pipeline::DataSetBuilder& b, const std::vector<sim::world::RenderedView>& views) {
  if (!b.begin()) return false;
  for (std::size_t k = 0; k < views.size(); ++k) {
    if (!b.match(views[k].left.view(), views[k].right.view())) return false;
    if (!b.extract()) return false;
    if (!b.add(45.0 * static_cast<double>(k))) return false;
  }
  return b.finish().has_value();
}

}  // namespace

TEST_CASE("data set parameters take the rig's centre offsets and the board's grid", "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  auto p = core::pipeline::data_set_params_for(rig, 0.5);
  REQUIRE(p.has_value());
  CHECK(p->match.vertical_offset_px ==
        Approx(rig.right_centre.y_px - rig.left_centre.y_px).margin(1e-6));
  CHECK(p->match.centre_offset_x_px ==
        Approx(rig.right_centre.x_px - rig.left_centre.x_px).margin(1e-6));
  CHECK(p->grid.grid_size_ft == 0.5);

  CHECK(core::pipeline::data_set_params_for(rig, 0.0).error() == core::Error::invalid_argument);
  CHECK(core::pipeline::data_set_params_for(rig, NAN).error() == core::Error::invalid_argument);
  core::StereoRig bad = rig;
  bad.focal_length_mm = 0.0;
  CHECK(core::pipeline::data_set_params_for(bad, 1.0).error() == core::Error::invalid_argument);
}

TEST_CASE("the chain turns an 8-view visit into a floor data set without allocating",
          "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  auto params = core::pipeline::data_set_params_for(rig, 1.0);
  REQUIRE(params.has_value());
  const auto& views = visit_views();
  REQUIRE(views.size() == 8);

  core::pipeline::DataSetBuilder b(arena(), rig, *params);
  bool ok = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({ ok = build(b, views); });
  REQUIRE(ok);
  CHECK(b.views() == 8);
  const std::vector<core::features::DataPoint> first(b.data_set().begin(), b.data_set().end());
  CHECK(first.size() >= 5);
  // One point per occupied 1 ft square, weight one (4.4), at the mean of the edge midpoints
  // in it (feature_mean): inside its square, and not every one at the centre.
  int off_centre = 0;
  for (std::size_t i = 0; i < first.size(); ++i) {
    const auto& d = first[i];
    CHECK(d.weight == 1.0);
    if (std::fabs(d.x_ft - (std::floor(d.x_ft) + 0.5)) > 1e-6) ++off_centre;
    for (std::size_t j = 0; j < i; ++j) {
      CHECK_FALSE((std::floor(first[j].x_ft) == std::floor(d.x_ft) &&
                   std::floor(first[j].y_ft) == std::floor(d.y_ft)));
    }
  }
  CHECK(off_centre > 0);
  int inside_edge_square = 0;
  for (const auto& d : first) {
    for (const auto& e : b.data_set_edges()) {
      if (std::floor(e.midpoint.x_mm / 304.8) == std::floor(d.x_ft) &&
          std::floor(e.midpoint.y_mm / 304.8) == std::floor(d.y_ft)) {
        ++inside_edge_square;
        break;
      }
    }
  }
  CHECK(inside_edge_square == static_cast<int>(first.size()));
  // Edges of every view carry their view index.
  std::vector<int> per_view(8, 0);
  for (const auto& e : b.data_set_edges()) {
    REQUIRE(e.view < 8);
    ++per_view[e.view];
  }
  int views_with_edges = 0;
  for (int n : per_view) views_with_edges += n > 0 ? 1 : 0;
  CHECK(views_with_edges >= 4);

  // Same bytes out for the same images in.
  REQUIRE(build(b, views));
  REQUIRE(b.data_set().size() == first.size());
  CHECK(std::memcmp(b.data_set().data(), first.data(),
                    first.size() * sizeof(core::features::DataPoint)) == 0);
}

TEST_CASE("the chain reports misuse and bad input as errors, blank views as empty", "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  auto params = core::pipeline::data_set_params_for(rig, 1.0);
  REQUIRE(params.has_value());
  const auto& views = visit_views();

  core::pipeline::DataSetBuilder b(arena(), rig, *params);
  // Steps before begin() are refused.
  CHECK(b.match(views[0].left.view(), views[0].right.view()).error() ==
        core::Error::invalid_argument);
  REQUIRE(b.begin().has_value());
  // A right image of another size.
  const core::ConstImageU8 left = views[0].left.view();
  const core::ConstImageU8 smaller(left.data(), left.width() - 1, left.height(), left.stride());
  CHECK(b.match(left, smaller).error() == core::Error::size_mismatch);
  CHECK(b.add(NAN).error() == core::Error::invalid_argument);

  // Blank pairs: a valid, empty data set.
  static std::vector<std::uint8_t> grey(static_cast<std::size_t>(288 * 227), 128);
  const core::ConstImageU8 blank(grey.data(), 288, 227, 288);
  REQUIRE(b.begin().has_value());
  for (int k = 0; k < 8; ++k) {
    REQUIRE(b.match(blank, blank).has_value());
    REQUIRE(b.extract().has_value());
    REQUIRE(b.add(45.0 * k).has_value());
  }
  auto grid = b.finish();
  REQUIRE(grid.has_value());
  CHECK(grid->features == 0);
  CHECK(b.data_set().empty());

  // Bad parameters are caught at begin().
  core::pipeline::DataSetParams broken = *params;
  broken.match.max_disparity_px = -1.0f;
  core::pipeline::DataSetBuilder bad(arena(), rig, broken);
  CHECK(bad.begin().error() == core::Error::invalid_argument);
  for (const double limit : {-1.0, static_cast<double>(NAN)}) {
    core::pipeline::DataSetParams p = *params;
    p.max_position_uncertainty_ft = limit;
    core::pipeline::DataSetBuilder b2(arena(), rig, p);
    CHECK(b2.begin().error() == core::Error::invalid_argument);
  }
}

namespace {

/// A vertical edge with its midpoint at (x, y) ft and uncertainty bounds `span_ft` long in y.
core::features::VerticalEdge edge_at(double x_ft, double y_ft, double span_ft = 0.5) {
  core::features::VerticalEdge e;
  e.midpoint = {x_ft * 304.8, y_ft * 304.8, 1000.0};
  e.uncertainty.min = {e.midpoint.x_mm, e.midpoint.y_mm - 0.5 * span_ft * 304.8, 1000.0};
  e.uncertainty.max = {e.midpoint.x_mm, e.midpoint.y_mm + 0.5 * span_ft * 304.8, 1000.0};
  e.midpoint_disparity_px = 10.0;
  return e;
}

}  // namespace

TEST_CASE("data points lie at the square centre or at the mean of their edges", "[pipeline]") {
  // Two edges in square (2, 3), one in (-1, 0); the same square is marked once (4.4).
  const std::vector<core::features::VerticalEdge> edges{edge_at(2.2, 3.1), edge_at(2.6, 3.5),
                                                        edge_at(-0.75, 0.25)};
  std::vector<core::features::GridCell> cells(16);
  std::vector<core::features::DataPoint> storage(16);
  core::Bounded<core::features::DataPoint> out(storage);
  core::features::FloorGridParams grid;

  auto stats = core::pipeline::build_data_set(
      edges, grid, core::pipeline::PointPosition::square_centre, cells, out);
  REQUIRE(stats.has_value());
  CHECK(stats->duplicates == 1);
  REQUIRE(out.size() == 2);
  // Sorted by (y, x) square: (-1, 0) first.
  CHECK(out[0].x_ft == Approx(-0.5));
  CHECK(out[0].y_ft == Approx(0.5));
  CHECK(out[1].x_ft == Approx(2.5));
  CHECK(out[1].y_ft == Approx(3.5));

  stats = core::pipeline::build_data_set(edges, grid, core::pipeline::PointPosition::feature_mean,
                                         cells, out);
  REQUIRE(stats.has_value());
  REQUIRE(out.size() == 2);
  CHECK(out[0].x_ft == Approx(-0.75));
  CHECK(out[0].y_ft == Approx(0.25));
  CHECK(out[1].x_ft == Approx(2.4));
  CHECK(out[1].y_ft == Approx(3.3));
  CHECK(out[1].weight == 1.0);

  // At a 2 ft grid the squares are (-1, 0) and (1, 1).
  grid.grid_size_ft = 2.0;
  stats = core::pipeline::build_data_set(edges, grid, core::pipeline::PointPosition::feature_mean,
                                         cells, out);
  REQUIRE(stats.has_value());
  REQUIRE(out.size() == 2);
  CHECK(out[1].x_ft == Approx(2.4));

  // Bad grid parameters are the grid stage's errors.
  grid.grid_size_ft = 0.0;
  CHECK(core::pipeline::build_data_set(edges, grid, core::pipeline::PointPosition::feature_mean,
                                       cells, out)
            .error() == core::Error::invalid_argument);
}

TEST_CASE("edges with too uncertain a floor position are left out of the data set", "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  auto params = core::pipeline::data_set_params_for(rig, 1.0);
  REQUIRE(params.has_value());
  const auto& views = visit_views();
  auto edges_with = [&](double limit_ft, std::uint32_t& left_out) {
    core::pipeline::DataSetParams p = *params;
    p.max_position_uncertainty_ft = limit_ft;
    core::pipeline::DataSetBuilder b(arena(), rig, p);
    left_out = 0;
    REQUIRE(b.begin().has_value());
    for (std::size_t k = 0; k < views.size(); ++k) {
      REQUIRE(b.match(views[k].left.view(), views[k].right.view()).has_value());
      REQUIRE(b.extract().has_value());
      const auto report = b.add(45.0 * static_cast<double>(k));
      REQUIRE(report.has_value());
      left_out += report->uncertain_edges;
    }
    REQUIRE(b.finish().has_value());
    for (const auto& e : b.data_set_edges()) {
      const double span_ft = std::hypot(e.uncertainty.max.x_mm - e.uncertainty.min.x_mm,
                                        e.uncertainty.max.y_mm - e.uncertainty.min.y_mm) /
                             304.8;
      if (limit_ft > 0.0) CHECK(span_ft <= limit_ft);
    }
    return b.data_set_edges().size();
  };
  std::uint32_t none = 0, some = 0, all = 0;
  const std::size_t kept_all = edges_with(0.0, none);  // 0: the thesis, every edge kept
  CHECK(none == 0);
  REQUIRE(kept_all > 0);
  // Half a foot: the nearer edges stay, the farther ones go.
  const std::size_t kept_some = edges_with(0.5, some);
  CHECK(kept_some + some == kept_all);
  CHECK(some > 0);
  CHECK(kept_some > 0);
  const std::size_t kept_none = edges_with(1e-6, all);
  CHECK(kept_none == 0);
  CHECK(all == kept_all);
}

namespace {

/// 18-view robot-turning trials of corridor 9 (the turning test's seeds, turn_trials.hpp).
/// Trial 1: a bare wall where the vertical edges, then the profiles, then the weak profiles,
/// then only the loop closure are left. Trial 12: a bare first view, so the first step and the
/// step from the last view back to the first need the weak profiles.
using TurnVisit = test::TurnTrial;

const TurnVisit& turn_visit(int trial = 1) {
  static std::map<int, TurnVisit> visits;
  if (auto it = visits.find(trial); it != visits.end()) return it->second;
  auto rendered = test::render_turn_trial(MARVEL_SOURCE_DIR, "corridor9", trial);
  if (!rendered) FAIL(rendered.error());
  return visits.emplace(trial, std::move(*rendered)).first->second;
}

}  // namespace

TEST_CASE(
    "robot turning: rotations from edges, then profiles, then bare views' weak profiles, then the "
    "loop closure, no heap",
    "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  auto params = core::pipeline::data_set_params_for(rig, 1.0);
  REQUIRE(params.has_value());
  params->turn.measure = true;
  const TurnVisit& visit = turn_visit();
  REQUIRE(visit.views.size() == 18);
  core::pipeline::DataSetBuilder b(arena(), rig, *params);
  // Each view at its odometry's heading.
  std::size_t bare_views = 0;
  std::uint32_t min_bare_crossings = 0xFFFFFFFFu;
  const auto build_turn = [&] {
    bare_views = 0;
    if (!b.begin()) return false;
    for (std::size_t k = 0; k < visit.views.size(); ++k) {
      if (!b.match(visit.views[k].left.view(), visit.views[k].right.view())) return false;
      if (!b.extract()) return false;
      const auto report = b.add(visit.plan.views[k].reported_deg);
      if (!report) return false;
      if (report->bare_view) {
        ++bare_views;
        min_bare_crossings = std::min(min_bare_crossings, report->weak_crossings);
      }
      if (k > 0 && report->rotation.rotation_deg != b.view_rotations().back().rotation_deg) {
        return false;
      }
    }
    return b.finish().has_value();
  };
  bool ok = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({ ok = build_turn(); });
  REQUIRE(ok);
  REQUIRE(b.view_rotations().size() == 18);
  REQUIRE(b.view_headings().size() == 18);
  // Per step (the last from view 17 back to view 0) the error of the rotation used.
  int from_edges = 0, from_profiles = 0, from_bare = 0, closed = 0;
  double max_measured = 0.0, max_closed = 0.0, max_heading = 0.0, max_odometry = 0.0;
  for (std::size_t s = 0; s < 18; ++s) {
    const double truth = s + 1 < 18
                             ? visit.plan.views[s + 1].true_deg - visit.plan.views[s].true_deg
                             : 360.0 - visit.plan.views[17].true_deg;
    const core::features::ViewRotation& r = b.view_rotations()[s];
    const double e = std::fabs(r.rotation_deg - truth);
    switch (r.source) {
      case core::features::RotationSource::edges: ++from_edges; break;
      case core::features::RotationSource::profiles: ++from_profiles; break;
      case core::features::RotationSource::weak_profiles: ++from_bare; break;
      case core::features::RotationSource::loop_closure: ++closed; break;
      case core::features::RotationSource::odometry: break;
    }
    if (r.measured) max_measured = std::max(max_measured, e);
    if (!r.measured) max_closed = std::max(max_closed, e);
    if (s + 1 < 18) {
      const double odometry =
          visit.plan.views[s + 1].reported_deg - visit.plan.views[s].reported_deg;
      max_odometry = std::max(max_odometry, std::fabs(odometry - truth));
      max_heading = std::max(
          max_heading, std::fabs(b.view_headings()[s + 1] - visit.plan.views[s + 1].true_deg));
    }
  }
  std::printf(
      "[pipeline] robot turning, corridor 9 visit 1: %d steps from edges, %d from profiles, %d "
      "from weak profiles (%zu bare views, at least %u weak crossings each), %d by "
      "the loop closure (residual %.3f deg); |error| measured max %.3f, closed max %.3f, "
      "odometry alone max %.3f; view headings max %.3f deg\n",
      from_edges, from_profiles, from_bare, bare_views, min_bare_crossings, closed,
      b.loop_closure().residual_deg, max_measured, max_closed, max_odometry, max_heading);
  CHECK(from_edges >= 3);
  CHECK(from_profiles >= 3);
  CHECK(from_bare >= 1);
  CHECK(bare_views >= 2);
  CHECK(min_bare_crossings >= 1000u);
  CHECK(from_edges + from_profiles + from_bare + closed == 18);
  CHECK(b.loop_closure().consistent);
  CHECK(b.loop_closure().corrected == static_cast<std::uint32_t>(closed));
  CHECK(b.loop_closure().steps == 18);
  CHECK(max_measured <= 0.2);
  CHECK(max_closed <= 1.5);
  CHECK(max_heading <= 1.5);
  CHECK(b.view_headings()[0] == 0.0);
  // The edges of each view were rotated by its heading once: same data set on a second run.
  const std::vector<core::features::DataPoint> first(b.data_set().begin(), b.data_set().end());
  CHECK(first.size() >= 5);
  REQUIRE(b.finish().has_value());  // a second finish() only projects again
  REQUIRE(b.data_set().size() == first.size());
  CHECK(std::memcmp(b.data_set().data(), first.data(),
                    first.size() * sizeof(core::features::DataPoint)) == 0);
  CHECK(b.add(0.0).error() == core::Error::invalid_argument);  // after finish()

  // Without the loop closure the headings are the sums of the rotations as measured, and
  // the unmeasured steps keep their odometry. (The builders share the arena.)
  const bool closing_measured = b.view_rotations()[17].measured;
  params->turn.close_loop = false;
  core::pipeline::DataSetBuilder open(arena(), rig, *params);
  REQUIRE(open.begin().has_value());
  for (std::size_t k = 0; k < visit.views.size(); ++k) {
    REQUIRE(open.match(visit.views[k].left.view(), visit.views[k].right.view()).has_value());
    REQUIRE(open.extract().has_value());
    REQUIRE(open.add(visit.plan.views[k].reported_deg).has_value());
  }
  REQUIRE(open.finish().has_value());
  REQUIRE(open.view_rotations().size() == 17);
  CHECK(open.loop_closure().steps == 0);
  double heading = 0.0;
  int odometry = 0;
  for (std::size_t s = 0; s < 17; ++s) {
    heading += open.view_rotations()[s].rotation_deg;
    CHECK(open.view_headings()[s + 1] == Approx(heading).margin(1e-9));
    if (open.view_rotations()[s].source == core::features::RotationSource::odometry) ++odometry;
  }
  CHECK(odometry == closed - (closing_measured ? 0 : 1));

  // A view without matcher scales gives no edges and an empty profile; more scales than the
  // workspace has are an error.
  Arena& ar = arena();
  const core::stereo::StereoWorkspaceView ws = ar.stereo.view();
  const auto none =
      core::features::build_turn_view(ws, 0, rig, {}, {}, ar.features.vertical_edge_scratch(),
                                      ar.features.current_image_edges, ar.features.current_profile);
  REQUIRE(none.has_value());
  CHECK(none->edges == 0);
  CHECK(ar.features.current_image_edges.empty());
  CHECK(ar.features.current_profile.points == 0);
  CHECK(ar.features.current_profile.bins > 0);
  CHECK(core::features::build_turn_view(
            ws, ws.point_counts.size() + 1, rig, {}, {}, ar.features.vertical_edge_scratch(),
            ar.features.current_image_edges, ar.features.current_profile)
            .error() == core::Error::invalid_argument);

  // Bad turning parameters are caught at begin().
  for (int which = 0; which < 3; ++which) {
    core::pipeline::DataSetParams p = *params;
    if (which == 0) p.turn.rotation.odometry_tolerance_deg = -1.0;
    if (which == 1) p.turn.rotation.profile.bin_deg = 0.0;
    if (which == 2) p.turn.closure.full_turn_deg = 0.0;
    core::pipeline::DataSetBuilder bad(arena(), rig, p);
    CHECK(bad.begin().error() == core::Error::invalid_argument);
  }
}

TEST_CASE(
    "robot turning, a bare first view: its weak profile from the kept left image for the first "
    "step and for the step back to it, no heap",
    "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  auto params = core::pipeline::data_set_params_for(rig, 1.0);
  REQUIRE(params.has_value());
  params->turn.measure = true;
  const TurnVisit& visit = turn_visit(12);
  REQUIRE(visit.views.size() == 18);
  core::pipeline::DataSetBuilder b(arena(), rig, *params);
  std::vector<core::pipeline::ViewReport> reports;
  reports.reserve(18);
  bool ok = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    ok = b.begin().has_value();
    for (std::size_t k = 0; ok && k < visit.views.size(); ++k) {
      ok = b.match(visit.views[k].left.view(), visit.views[k].right.view()).has_value() &&
           b.extract().has_value();
      if (!ok) break;
      const auto report = b.add(visit.plan.views[k].reported_deg);
      ok = report.has_value();
      if (ok) reports.push_back(*report);
    }
    ok = ok && b.finish().has_value();
  });
  REQUIRE(ok);
  REQUIRE(b.view_rotations().size() == 18);
  double max_error = 0.0;
  int weak = 0;
  for (std::size_t s = 0; s < 18; ++s) {
    const double truth = s + 1 < 18
                             ? visit.plan.views[s + 1].true_deg - visit.plan.views[s].true_deg
                             : 360.0 - visit.plan.views[17].true_deg;
    const core::features::ViewRotation& r = b.view_rotations()[s];
    max_error = std::max(max_error, std::fabs(r.rotation_deg - truth));
    if (r.source == core::features::RotationSource::weak_profiles) ++weak;
  }
  std::printf(
      "[pipeline] robot turning, corridor 9 trial 12: %d steps from weak profiles, %u of 18 "
      "measured, |error| max %.3f deg; view 0 %s (%u vertical edges in its left image), weak "
      "passes "
      "at view 1: %u\n",
      weak, b.loop_closure().measured, max_error, reports[0].bare_view ? "bare" : "not bare",
      reports[0].image_edges.edges, reports[1].weak_passes);
  // View 0 is bare: nothing is built for it at its own match (no step yet); view 1's match
  // builds view 0's weak profile from the kept image, then its own.
  CHECK(reports[0].bare_view);
  CHECK(reports[0].weak_passes == 0u);
  CHECK(reports[1].weak_passes == 2u);
  CHECK(b.view_rotations()[0].source == core::features::RotationSource::weak_profiles);
  // The step from the last view back to the first: the first view's weak profile, kept from
  // view 1's pass (finish() builds it from the kept image when no earlier step needed it).
  CHECK(b.view_rotations()[17].source == core::features::RotationSource::weak_profiles);
  CHECK(b.loop_closure().measured == 18u);
  CHECK(b.loop_closure().consistent);
  CHECK(max_error <= 0.3);
  // An odometry that reports its heading modulo 360, from 350 deg on (it wraps after view 0):
  // the same rotations. (The builders share the arena: keep the first one's.)
  const std::vector<core::features::ViewRotation> first(b.view_rotations().begin(),
                                                        b.view_rotations().end());
  core::pipeline::DataSetBuilder wrapped(arena(), rig, *params);
  REQUIRE(wrapped.begin().has_value());
  for (std::size_t k = 0; k < visit.views.size(); ++k) {
    REQUIRE(wrapped.match(visit.views[k].left.view(), visit.views[k].right.view()).has_value());
    REQUIRE(wrapped.extract().has_value());
    REQUIRE(wrapped.add(std::fmod(visit.plan.views[k].reported_deg + 350.0, 360.0)).has_value());
  }
  REQUIRE(wrapped.finish().has_value());
  REQUIRE(wrapped.view_rotations().size() == 18);
  for (std::size_t s = 0; s < 18; ++s) {
    CHECK(wrapped.view_rotations()[s].rotation_deg == Approx(first[s].rotation_deg).margin(1e-6));
    CHECK(wrapped.view_rotations()[s].source == first[s].source);
  }
  // Without the weak profiles the same trial leaves those steps to the odometry.
  params->turn.rotation.bare.max_crossings = 0;
  core::pipeline::DataSetBuilder plain(arena(), rig, *params);
  REQUIRE(plain.begin().has_value());
  for (std::size_t k = 0; k < visit.views.size(); ++k) {
    REQUIRE(plain.match(visit.views[k].left.view(), visit.views[k].right.view()).has_value());
    REQUIRE(plain.extract().has_value());
    const auto report = plain.add(visit.plan.views[k].reported_deg);
    REQUIRE(report.has_value());
    CHECK(report->weak_passes == 0u);
  }
  REQUIRE(plain.finish().has_value());
  CHECK(plain.loop_closure().measured < 18u);
  CHECK(plain.view_rotations()[17].source != core::features::RotationSource::weak_profiles);
}
