// Benchmark: ms for one whole 8-view 288x227 data set, images to floor grid, per stage; what a
// robot turning in place adds to an 18-view one (rotation from edges, profiles, loop closure).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <span>
#include <string>
#include <vector>

#include "fnv1a.hpp"
#include "marvel/core/arena.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/features/view_assembly.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

using namespace marvel;

namespace {

constexpr const core::CapacityProfile& kProfile = core::profiles::thesis_288x227;
using Arena = core::CoreArena<kProfile>;
constexpr double kGoalMs = 25.0;  // the goal for one 8-view data set, one core

/// CPU time of this thread, ms: what one core spends, whatever else the machine runs.
double now_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

/// Stage times of one data set, ms.
struct Times {
  double edges = 0.0;     ///< Edge stage alone (both images, every channel), timed apart.
  double matcher = 0.0;   ///< The matcher's whole run (edges + matching).
  double vertical = 0.0;  ///< Vertical edges (2.3.4).
  double assembly = 0.0;  ///< Rotation into the first view's frame (2.3.5).
  double grid = 0.0;      ///< Floor data set (Ch. 4).
  [[nodiscard]] double total() const { return matcher + vertical + assembly + grid; }
};

/// Robot-turning extras of one 18-view data set, ms.
struct TurnTimes {
  /// Left-image vertical edges and zero-crossing profile over every scale, every view
  /// (features::build_turn_view).
  double image_edges = 0.0;
  double edge_match = 0.0;     ///< Interval matching of the edges, every step.
  double profile_match = 0.0;  ///< Profile match, every step (the worst case).
  double closure = 0.0;        ///< Closing step, loop closure, copies into the slots.
  [[nodiscard]] double total() const { return image_edges + edge_match + profile_match + closure; }
};

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

using test::Fnv1a;

/// FNV-1a of a list: its size, then `fields` of every item.
template <class T, class Fields>
std::uint64_t fingerprint_of(std::span<const T> items, Fields fields) {
  Fnv1a f;
  f.add(items.size());
  for (const T& item : items) fields(f, item);
  return f.h;
}

std::uint64_t fingerprint(std::span<const core::features::VerticalEdge> edges) {
  return fingerprint_of(edges, [](Fnv1a& f, const core::features::VerticalEdge& e) {
    f.add(e.bottom);
    f.add(e.top);
    f.add(e.midpoint);
    f.add(e.uncertainty.min);
    f.add(e.uncertainty.max);
    f.add(e.midpoint_disparity_px);
    f.add(e.left_column_px);
    f.add(e.length_mm);
    f.add(e.tilt_deg);
    f.add(e.support);
    f.add(e.contour);
    f.add(e.view);
    f.add(e.sign);
  });
}

std::uint64_t fingerprint(std::span<const core::features::DataPoint> points) {
  return fingerprint_of(points, [](Fnv1a& f, const core::features::DataPoint& p) {
    f.add(p.x_ft);
    f.add(p.y_ft);
    f.add(p.weight);
  });
}

std::uint64_t fingerprint(std::span<const core::features::ImageEdge> edges) {
  return fingerprint_of(edges, [](Fnv1a& f, const core::features::ImageEdge& e) {
    f.add(e.column_px);
    f.add(e.sign);
    f.add(e.length_px);
    f.add(e.disparity_px);
  });
}

/// The benchmark's data set: Room 914, visit 1, 8 turntable views rendered with the thesis rig,
/// and the matcher's parameters for the rig's centres.
struct Visit {
  core::StereoRig rig;
  sim::world::SceneState state;
  sim::world::AcquisitionPlan plan;
  std::vector<sim::world::RenderedView> views;
  core::stereo::MatchParams match_params;
};

Visit render_room914_visit1() {
  Visit v;
  v.rig = sim::world::thesis_rig();
  auto scene = sim::world::load_scene(std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/room914.toml");
  REQUIRE(scene.has_value());
  auto state = sim::world::scene_for_visit(*scene, 1);
  REQUIRE(state.has_value());
  v.state = *state;
  v.plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::turntable, 8, 21u);
  auto rendered =
      sim::world::render_visit(v.state, v.rig, sim::world::RenderOptions{}, v.plan, 22u);
  REQUIRE(rendered.has_value());
  REQUIRE(rendered->size() == 8);
  v.views = std::move(*rendered);
  v.match_params.vertical_offset_px =
      static_cast<float>(v.rig.right_centre.y_px - v.rig.left_centre.y_px);
  v.match_params.centre_offset_x_px =
      static_cast<float>(v.rig.right_centre.x_px - v.rig.left_centre.x_px);
  return v;
}

}  // namespace

TEST_CASE("benchmark: one 8-view 288x227 data set from images to the floor grid", "[bench]") {
  const Visit visit = render_room914_visit1();
  const core::StereoRig& rig = visit.rig;
  const sim::world::SceneState* state = &visit.state;
  const sim::world::AcquisitionPlan& plan = visit.plan;
  const std::vector<sim::world::RenderedView>* rendered = &visit.views;
  const core::stereo::MatchParams mp = visit.match_params;
  const core::stereo::EdgeParams ep;
  const core::stereo::StereoMatcher matcher(ep, mp);
  const core::stereo::EdgeDetector detector(ep);
  static Arena a;
  const core::stereo::StereoWorkspaceView ws = a.stereo.view();

  std::size_t max_matches = 0;
  std::size_t max_points = 0;
  bool ok = true;
  const auto data_set = [&] {
    Times t;
    a.features.data_set_edges.clear();
    a.features.previous_image_edges.clear();
    for (std::size_t k = 0; k < rendered->size(); ++k) {
      const core::ConstImageU8 left = (*rendered)[k].left.view();
      const core::ConstImageU8 right = (*rendered)[k].right.view();
      double t0 = now_ms();
      for (std::uint32_t s = 0; s < ep.scale_count; ++s) {
        core::Bounded<core::EdgePoint> pts(ws.points[s]);
        core::Bounded<core::stereo::EdgeContour> cons(ws.contours[s]);
        ok = ok && detector.run(left, s, ws.edge, ws.left_maps, &pts, &cons).has_value();
        ok = ok && detector.run(right, s, ws.edge, ws.right_maps, nullptr, nullptr).has_value();
      }
      t.edges += now_ms() - t0;
      a.matches.clear();
      t0 = now_ms();
      const auto ms = matcher.run(left, right, ws, a.matches);
      t.matcher += now_ms() - t0;
      ok = ok && ms.has_value();
      if (!ms) return t;
      max_matches = std::max(max_matches, a.matches.size());
      for (std::size_t s = 0; s < ms->scales; ++s) {
        max_points = std::max(max_points, a.stereo.left_points(s).size());
      }
      a.features.view_edges.clear();
      t0 = now_ms();
      ok = ok && core::features::extract_vertical_edges(
                     a.matches.items(), rig, core::features::VerticalEdgeParams{},
                     a.features.vertical_edge_scratch(), a.features.view_edges)
                     .has_value();
      t.vertical += now_ms() - t0;
      t0 = now_ms();
      ok = ok && core::features::add_view_to_data_set(
                     a.features.view_edges.items(), plan.views[k].reported_deg,
                     static_cast<std::uint16_t>(k), a.features.data_set_edges)
                     .has_value();
      t.assembly += now_ms() - t0;
    }
    const double t0 = now_ms();
    ok = ok && core::features::build_floor_data_set(a.features.data_set_edges.items(),
                                                    core::features::FloorGridParams{},
                                                    a.features.grid_cells, a.features.data_set)
                   .has_value();
    t.grid += now_ms() - t0;
    return t;
  };

  const int runs = 5;
  (void)data_set();  // warm-up
  REQUIRE(ok);
  std::vector<Times> times;
  for (int i = 0; i < runs; ++i) times.push_back(data_set());
  REQUIRE(ok);
  const auto med = [&](double Times::*field) {
    std::vector<double> v;
    for (const Times& t : times) v.push_back(t.*field);
    return median_of(v);
  };
  std::vector<double> totals;
  for (const Times& t : times) totals.push_back(t.total());
  const double total = median_of(totals);
  const double edges = med(&Times::edges);
  const double matcher_ms = med(&Times::matcher);
  std::printf(
      "[bench] one 8-view 288x227 data set (room 914 visit 1), images to floor grid, one core "
      "(thread CPU time), median of %d runs:\n"
      "        total %.1f ms; goal %.0f ms; ratio to goal %.2f\n"
      "        edges %.1f ms, matching %.1f ms (matcher run %.1f ms minus the edges timed "
      "apart), vertical edges %.2f ms, assembly %.3f ms, grid %.3f ms\n",
      runs, total, kGoalMs, total / kGoalMs, edges, matcher_ms - edges, matcher_ms,
      med(&Times::vertical), med(&Times::assembly), med(&Times::grid));

  // What a robot turning in place adds (DataSetParams::turn.measure), on the 18-view
  // robot-turning sequence of the same room: per view the left image's edges and zero-crossing
  // profile, per step the interval match and (every step, the worst case) the profile match,
  // then the step back to the first view and the loop closure. The matcher's run is the
  // turntable's figure (per view) and is not timed here.
  const auto turn_plan =
      sim::world::acquisition_plan(sim::world::AcquisitionMode::robot_turn, 18, 23u);
  const auto turn_views =
      sim::world::render_visit(*state, rig, sim::world::RenderOptions{}, turn_plan, 24u);
  REQUIRE(turn_views.has_value());
  REQUIRE(turn_views->size() == 18);
  const core::features::IntervalMatchParams turn;
  std::size_t profile_measured = 0;
  std::size_t edges_measured = 0;
  std::vector<core::features::ViewRotation> rotations;
  rotations.reserve(turn_views->size());
  core::features::LoopClosure last_closure;
  const auto turning = [&] {
    TurnTimes t;
    rotations.clear();
    for (std::size_t k = 0; k < turn_views->size(); ++k) {
      a.matches.clear();
      const auto ms =
          matcher.run((*turn_views)[k].left.view(), (*turn_views)[k].right.view(), ws, a.matches);
      ok = ok && ms.has_value();
      if (!ms) return t;
      const double odometry =
          k > 0 ? turn_plan.views[k].reported_deg - turn_plan.views[k - 1].reported_deg : 0.0;
      double t0 = now_ms();
      ok = ok && core::features::build_turn_view(
                     ws, ms->scales, rig, core::features::ImageEdgeParams{}, turn.profile,
                     a.features.vertical_edge_scratch(), a.features.current_image_edges,
                     a.features.current_profile)
                     .has_value();
      t.image_edges += now_ms() - t0;
      t0 = now_ms();
      if (k > 0) {
        const auto r = core::features::measure_view_rotation(
            a.features.previous_image_edges.items(), a.features.current_image_edges.items(), rig,
            odometry, turn, a.features.interval_match_scratch());
        if (r) ++edges_measured;
        rotations.push_back(r ? *r
                              : core::features::ViewRotation{
                                    odometry, false, core::features::RotationSource::odometry});
      }
      t.edge_match += now_ms() - t0;
      t0 = now_ms();
      if (k > 0) {
        const auto p = core::features::measure_view_rotation_from_profiles(
            a.features.previous_profile, a.features.current_profile, odometry, turn);
        if (p) ++profile_measured;
        if (p && !rotations.back().measured) rotations.back() = *p;
      }
      t.profile_match += now_ms() - t0;
      t0 = now_ms();
      if (k == 0) {
        a.features.first_image_edges = a.features.current_image_edges;
        a.features.first_profile = a.features.current_profile;
      }
      a.features.previous_image_edges = a.features.current_image_edges;
      a.features.previous_profile = a.features.current_profile;
      t.closure += now_ms() - t0;  // the slots' copies
    }
    const double t0 = now_ms();
    rotations.push_back(core::features::measure_closing_rotation(
        rotations,
        core::features::TurnViewFeatures{a.features.previous_image_edges.items(),
                                         &a.features.previous_profile, nullptr},
        core::features::TurnViewFeatures{a.features.first_image_edges.items(),
                                         &a.features.first_profile, nullptr},
        rig, turn, core::features::LoopClosureParams{}, a.features.interval_match_scratch()));
    const auto closure = core::features::close_turn_loop(rotations, {});
    ok = ok && closure.has_value();
    t.closure += now_ms() - t0;
    if (closure) last_closure = *closure;
    return t;
  };
  (void)turning();  // warm-up
  REQUIRE(ok);
  std::vector<TurnTimes> turn_times;
  for (int i = 0; i < runs; ++i) turn_times.push_back(turning());
  REQUIRE(ok);
  const auto turn_med = [&](double TurnTimes::*field) {
    std::vector<double> v;
    for (const TurnTimes& t : turn_times) v.push_back(t.*field);
    return median_of(v);
  };
  std::vector<double> turn_totals;
  for (const TurnTimes& t : turn_times) turn_totals.push_back(t.total());
  const double turn_total = median_of(turn_totals);
  const double views = 18.0;
  std::printf(
      "        robot turning, 18-view sequence of the same room, extra per data set: %.2f ms "
      "(%.2f ms per view, %.0f %% of a turntable view's %.2f ms): left-image edges and "
      "zero-crossing profiles %.2f ms (%.2f ms per view), interval matching %.2f ms, profile "
      "match of every step %.2f ms (%.2f ms per step), closing step + loop closure + slot "
      "copies %.2f ms; %zu of %zu steps measured from edges, %zu from profiles (every step "
      "tried), loop closure residual %.3f deg (%u of %u steps measured)\n",
      turn_total, turn_total / views, 100.0 * (turn_total / views) / (total / 8.0), total / 8.0,
      turn_med(&TurnTimes::image_edges), turn_med(&TurnTimes::image_edges) / views,
      turn_med(&TurnTimes::edge_match), turn_med(&TurnTimes::profile_match),
      turn_med(&TurnTimes::profile_match) / (views - 1.0), turn_med(&TurnTimes::closure),
      edges_measured / static_cast<std::size_t>(runs + 1), static_cast<std::size_t>(views - 1.0),
      profile_measured / static_cast<std::size_t>(runs + 1), last_closure.residual_deg,
      last_closure.measured, last_closure.steps);
  CHECK(turn_total > 0.0);
  CHECK(edges_measured > 0);
  // The weak pass (BareViewParams: run only for the two views of a step with a bare view),
  // timed here on each of the sequence's left images (the worst case: every view needs it).
  std::vector<double> bare_ms;
  std::uint32_t bare_crossings = 0;
  for (int i = 0; i < runs; ++i) {
    for (const sim::world::RenderedView& v : *turn_views) {
      const double t0 = now_ms();
      const auto weak = core::features::build_weak_profile(
          v.left.view(), matcher.edge_params(), turn.bare, ws, rig, turn.profile,
          a.features.weak_points, a.features.weak_contours, a.features.weak_profiles[2]);
      bare_ms.push_back(now_ms() - t0);
      ok = ok && weak.has_value();
      if (weak) bare_crossings = std::max(bare_crossings, *weak);
    }
  }
  REQUIRE(ok);
  std::printf(
      "        weak-crossing profile of a view (edge stage at contrast %.1f over the left "
      "image): %.2f ms per view (median over %zu runs of the 18 left images), at most %u "
      "crossings voted\n",
      static_cast<double>(turn.bare.min_contrast), median_of(bare_ms), bare_ms.size(),
      bare_crossings);
  const std::size_t used = max_matches * sizeof(core::MatchedEdgel) +
                           a.features.data_set_edges.size() * sizeof(core::features::VerticalEdge) +
                           a.features.data_set.size() * sizeof(core::features::DataPoint);
  std::printf(
      "        arena: %zu bytes reserved (stereo workspace %zu, features workspace %zu, match "
      "list %zu); used at most: %zu matched edgels, %zu left contour points in one channel, "
      "%zu vertical edges, %zu data points (%zu bytes of the output lists)\n",
      core::kArenaBytes<kProfile>, sizeof(a.stereo), sizeof(a.features), sizeof(a.matches),
      max_matches, max_points, a.features.data_set_edges.size(), a.features.data_set.size(), used);
  CHECK(total > 0.0);
  CHECK(a.features.data_set.size() > 0);
  CHECK(a.matches.dropped() == 0);
}

// Run alone with `bench_pipeline "[hash]"`: fingerprints (FNV-1a over the fields) of every
// view's vertical edges, of the assembled edges and of the floor data set of the benchmark's
// 8-view data set, and of the left-image edges of the 18-view robot-turning sequence, so that a
// change meant to keep the output can be checked byte for byte; then the vertical-edge stage
// alone, timed over many repetitions of the same 8 views' matches (thread CPU time, median).
TEST_CASE("fingerprints of the vertical edges and the data set, vertical-edge stage time",
          "[.hash]") {
  const Visit visit = render_room914_visit1();
  const core::StereoRig& rig = visit.rig;
  const sim::world::SceneState* state = &visit.state;
  const sim::world::AcquisitionPlan& plan = visit.plan;
  const std::vector<sim::world::RenderedView>* rendered = &visit.views;
  const core::stereo::MatchParams mp = visit.match_params;
  const core::stereo::EdgeParams ep;
  const core::stereo::StereoMatcher matcher(ep, mp);
  static Arena a;
  const core::stereo::StereoWorkspaceView ws = a.stereo.view();

  std::vector<std::vector<core::MatchedEdgel>> matches;
  a.features.data_set_edges.clear();
  for (std::size_t k = 0; k < rendered->size(); ++k) {
    a.matches.clear();
    REQUIRE(matcher.run((*rendered)[k].left.view(), (*rendered)[k].right.view(), ws, a.matches)
                .has_value());
    matches.emplace_back(a.matches.items().begin(), a.matches.items().end());
    a.features.view_edges.clear();
    const auto st = core::features::extract_vertical_edges(
        a.matches.items(), rig, core::features::VerticalEdgeParams{},
        a.features.vertical_edge_scratch(), a.features.view_edges);
    REQUIRE(st.has_value());
    std::printf("[hash] view %zu: %zu matched edgels, %zu vertical edges, %016llx\n", k,
                a.matches.size(), a.features.view_edges.size(),
                static_cast<unsigned long long>(fingerprint(a.features.view_edges.items())));
    REQUIRE(core::features::add_view_to_data_set(
                a.features.view_edges.items(), plan.views[k].reported_deg,
                static_cast<std::uint16_t>(k), a.features.data_set_edges)
                .has_value());
  }
  REQUIRE(core::features::build_floor_data_set(a.features.data_set_edges.items(),
                                               core::features::FloorGridParams{},
                                               a.features.grid_cells, a.features.data_set)
              .has_value());
  std::printf("[hash] data set: %zu edges %016llx, %zu data points %016llx\n",
              a.features.data_set_edges.size(),
              static_cast<unsigned long long>(fingerprint(a.features.data_set_edges.items())),
              a.features.data_set.size(),
              static_cast<unsigned long long>(fingerprint(a.features.data_set.items())));

  const auto turn_plan =
      sim::world::acquisition_plan(sim::world::AcquisitionMode::robot_turn, 18, 23u);
  const auto turn_views =
      sim::world::render_visit(*state, rig, sim::world::RenderOptions{}, turn_plan, 24u);
  REQUIRE(turn_views.has_value());
  const core::features::IntervalMatchParams turn;
  Fnv1a image_edges;
  std::size_t image_edge_count = 0;
  for (const auto& v : *turn_views) {
    a.matches.clear();
    const auto ms = matcher.run(v.left.view(), v.right.view(), ws, a.matches);
    REQUIRE(ms.has_value());
    REQUIRE(core::features::build_turn_view(ws, ms->scales, rig, core::features::ImageEdgeParams{},
                                            turn.profile, a.features.vertical_edge_scratch(),
                                            a.features.current_image_edges,
                                            a.features.current_profile)
                .has_value());
    image_edge_count += a.features.current_image_edges.size();
    image_edges.add(fingerprint(a.features.current_image_edges.items()));
  }
  std::printf("[hash] robot turning: %zu left-image edges over %zu views %016llx\n",
              image_edge_count, turn_views->size(), static_cast<unsigned long long>(image_edges.h));

  // The vertical-edge stage alone: 8 views per data set, repeated.
  const int reps = 41;
  std::vector<double> per_set;
  for (int r = 0; r < reps + 1; ++r) {
    double ms_total = 0.0;
    for (const auto& m : matches) {
      a.features.view_edges.clear();
      const double t0 = now_ms();
      const auto st = core::features::extract_vertical_edges(
          m, rig, core::features::VerticalEdgeParams{}, a.features.vertical_edge_scratch(),
          a.features.view_edges);
      ms_total += now_ms() - t0;
      REQUIRE(st.has_value());
    }
    if (r > 0) per_set.push_back(ms_total);  // the first is a warm-up
  }
  std::printf("[hash] vertical-edge stage: %.3f ms per 8-view data set (median of %d, min %.3f)\n",
              median_of(per_set), reps, *std::min_element(per_set.begin(), per_set.end()));
}
