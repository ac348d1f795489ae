// End-to-end evaluation on rendered sequences: stereo -> vertical edges -> floor data set.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/arena.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/features/geometry.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/features/view_assembly.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

using namespace marvel;
using core::features::kMmPerFoot;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const core::CapacityProfile& kProfile = core::profiles::thesis_288x227;
using Arena = core::CoreArena<kProfile>;

Arena& arena() {
  static Arena a;
  return a;
}

sim::world::Scene load(const char* room) {
  const std::string path = std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/" + room + ".toml";
  auto scene = sim::world::load_scene(path);
  if (!scene) FAIL(scene.error().describe());
  return *scene;
}

/// The matcher set up for the thesis rig's calibrated centres (render.hpp conventions).
core::stereo::StereoMatcher matcher_for(const core::StereoRig& rig) {
  core::stereo::MatchParams m;
  m.min_disparity_px = 0.0f;
  m.max_disparity_px = 64.0f;
  m.vertical_offset_px = static_cast<float>(rig.right_centre.y_px - rig.left_centre.y_px);
  m.centre_offset_x_px = static_cast<float>(rig.right_centre.x_px - rig.left_centre.x_px);
  return core::stereo::StereoMatcher(core::stereo::EdgeParams{}, m);
}

struct ViewResult {
  bool matched = false;
  bool extracted = false;
  core::features::VerticalEdgeStats stats;
};

/// Matches one pair into arena().matches and extracts its vertical edges into view_edges.
ViewResult process(const core::stereo::StereoMatcher& matcher, const core::StereoRig& rig,
                   core::ConstImageU8 left, core::ConstImageU8 right) {
  Arena& a = arena();
  a.matches.clear();
  a.features.view_edges.clear();
  ViewResult r;
  r.matched = matcher.run(left, right, a.stereo, a.matches).has_value();
  core::features::VerticalEdgeParams vp;
  if (const char* v = std::getenv("DIAG_GAP"); v != nullptr) vp.group_max_gap_px = std::atof(v);
  if (const char* v = std::getenv("DIAG_GTOL"); v != nullptr) vp.group_tolerance_px = std::atof(v);
  if (const char* v = std::getenv("DIAG_GDTOL"); v != nullptr)
    vp.group_disparity_tolerance_px = std::atof(v);
  if (const char* v = std::getenv("DIAG_FRAG"); v != nullptr)
    vp.min_fragment_support = static_cast<std::uint32_t>(std::atoi(v));
  const auto st = core::features::extract_vertical_edges(
      a.matches.items(), rig, vp, a.features.vertical_edge_scratch(), a.features.view_edges);
  r.extracted = st.has_value();
  if (st) r.stats = *st;
  return r;
}

double share(std::size_t a, std::size_t b) {
  return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Stereo accuracy at matched edgels against the renderer's ground truth (task 1).
struct DisparityScore {
  std::size_t edgels = 0;
  std::size_t scored = 0;
  std::size_t skipped_invalid = 0;
  std::size_t skipped_mixed = 0;
  std::size_t skipped_occluded = 0;
  std::size_t within_1 = 0;
  std::size_t within_2 = 0;
  std::size_t measured = 0;  ///< Scored edgels that are not interpolated.
  std::size_t measured_within_1 = 0;
  std::size_t within_1_neighbour = 0;  ///< Within 1 px of the truth at x-1, x or x+1.
  double sum_signed = 0.0;
  std::vector<double> signed_errors;

  void add(const core::MatchedEdgel& e, const sim::world::RenderedView& v) {
    ++edgels;
    const int w = v.disparity_px.width();
    const int x = static_cast<int>(std::lround(e.x_left_px));
    const int y = e.y_px;
    if (x < 0 || x >= w || y < 0 || y >= v.disparity_px.height()) {
      ++skipped_invalid;
      return;
    }
    const double gt = v.disparity_px(x, y);
    if (!std::isfinite(gt) || gt <= 0.0) {
      ++skipped_invalid;
      return;
    }
    if (v.mixed(x, y) != 0) {
      ++skipped_mixed;
      return;
    }
    if (v.occluded(x, y) != 0) {
      ++skipped_occluded;
      return;
    }
    ++scored;
    const double err = static_cast<double>(e.disparity_px) - gt;
    sum_signed += err;
    signed_errors.push_back(err);
    if (std::fabs(err) <= 1.0) ++within_1;
    if (std::fabs(err) <= 2.0) ++within_2;
    if (!e.interpolated) {
      ++measured;
      if (std::fabs(err) <= 1.0) ++measured_within_1;
    }
    bool near = false;
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx;
      if (xx < 0 || xx >= w) continue;
      const double t = v.disparity_px(xx, y);
      if (std::isfinite(t) && std::fabs(static_cast<double>(e.disparity_px) - t) <= 1.0)
        near = true;
    }
    if (near) ++within_1_neighbour;
  }
};

/// Vertical-edge depth against the ground-truth depth at its midpoint pixel (task 2).
struct EdgeScore {
  std::size_t edges = 0;
  std::size_t scored = 0;
  std::size_t skipped = 0;           ///< Midpoint outside the image or without valid truth.
  std::size_t within = 0;            ///< GT depth at the nearest pixel within the +-1 px bounds.
  std::size_t within_neighbour = 0;  ///< ... at the nearest pixel or a horizontal neighbour.
  std::vector<double> rel_errors;    ///< |measured - GT| / GT at the nearest pixel.

  void add(const core::features::VerticalEdge& e, const core::StereoRig& rig,
           const sim::world::RenderedView& v) {
    ++edges;
    const auto m = core::features::project(rig, e.midpoint);
    if (!m) {
      ++skipped;
      return;
    }
    const int x = static_cast<int>(std::lround(e.left_column_px));
    const int y = static_cast<int>(std::lround(m->y_px));
    const int w = v.depth_mm.width();
    if (x < 0 || x >= w || y < 0 || y >= v.depth_mm.height()) {
      ++skipped;
      return;
    }
    const double lo = e.uncertainty.min.y_mm;
    const double hi = e.uncertainty.max.y_mm;
    const auto ok = [&](int xx) {
      if (xx < 0 || xx >= w) return false;
      const double t = v.depth_mm(xx, y);
      return std::isfinite(t) && t > 0.0 && t >= lo && t <= hi;
    };
    const double gt = v.depth_mm(x, y);
    if (!std::isfinite(gt) || gt <= 0.0) {
      ++skipped;
      return;
    }
    ++scored;
    if (ok(x)) ++within;
    if (ok(x - 1) || ok(x) || ok(x + 1)) ++within_neighbour;
    rel_errors.push_back(std::fabs(e.midpoint.y_mm - gt) / gt);
  }
};

/// Floor data points against the scene's furniture footprints and walls (task 3).
struct FloorScore {
  std::size_t points = 0;
  std::size_t on_structure = 0;  ///< Within 1 ft of a footprint (or inside) or of a wall.
  std::size_t on_backdrop = 0;   ///< Within 1 ft of an open door's backdrop (6 ft out).
  std::size_t outside_room = 0;  ///< More than 1 ft beyond the walls, not on a backdrop.
  [[nodiscard]] double hit_share() const {
    return points == 0
               ? 0.0
               : static_cast<double>(on_structure + on_backdrop) / static_cast<double>(points);
  }

  void add(const core::features::DataPoint& p, const sim::world::SceneState& state,
           const sim::world::Pose& frame) {
    ++points;
    const double h = frame.heading_rad;
    // Robot frame: x to the right, y forward; room frame: x east, y north.
    const sim::world::Vec2 q{frame.position_ft.x + p.x_ft * std::sin(h) + p.y_ft * std::cos(h),
                             frame.position_ft.y - p.x_ft * std::cos(h) + p.y_ft * std::sin(h)};
    constexpr double kTolFt = 1.0;  // one grid square
    bool hit = sim::world::distance_to_boundary(state.room.floor_ft, q) <= kTolFt;
    for (const auto& f : state.furniture) {
      if (hit) break;
      hit = sim::world::distance_to_footprint(f, q) <= kTolFt;
    }
    if (hit) {
      ++on_structure;
      return;
    }
    const bool inside = sim::world::inside_polygon(state.room.floor_ft, q);
    const double wall = sim::world::distance_to_boundary(state.room.floor_ft, q);
    // Open doors show a backdrop 6 ft beyond the wall (render.cpp): real rendered structure.
    if (!inside && wall >= 6.0 - kTolFt && wall <= 6.0 + kTolFt) {
      ++on_backdrop;
    } else if (!inside) {
      ++outside_room;
    }
  }
};

void accumulate(core::features::VerticalEdgeStats& t, const core::features::VerticalEdgeStats& s) {
  t.contours += s.contours;
  t.segments += s.segments;
  t.edges += s.edges;
  t.edgels_invalid += s.edgels_invalid;
  t.edgels_dropped += s.edgels_dropped;
  t.segments_refused += s.segments_refused;
  t.rejected_few_edgels += s.rejected_few_edgels;
  t.rejected_tilt += s.rejected_tilt;
  t.rejected_short += s.rejected_short;
  t.rejected_below_floor += s.rejected_below_floor;
  t.rejected_ceiling += s.rejected_ceiling;
  t.rejected_geometry += s.rejected_geometry;
  t.grouped += s.grouped;
  t.fragments_dropped += s.fragments_dropped;
}

void print_vertical_edge_stats(const core::features::VerticalEdgeStats& t, std::size_t views) {
  std::printf(
      "[pipeline] 2. vertical-edge criteria over %zu views: %u contours, %u segments; rejected: "
      "%u few edgels, %u tilt > 25 deg, %u not longer than 2 ft, %u below the floor, %u at the "
      "ceiling, %u geometry; %u pieces grouped with collinear ones (%u not groupable: scratch "
      "full); %u kept (%.2f per view)\n",
      views, t.contours, t.segments, t.rejected_few_edgels, t.rejected_tilt, t.rejected_short,
      t.rejected_below_floor, t.rejected_ceiling, t.rejected_geometry, t.grouped,
      t.fragments_dropped, t.edges,
      static_cast<double>(t.edges) / static_cast<double>(std::max<std::size_t>(views, 1)));
}

enum class Angles { true_deg, commanded_deg };

double angle_of(const sim::world::ViewAngles& v, Angles which) {
  return which == Angles::true_deg ? v.true_deg : v.commanded_deg;
}

}  // namespace

TEST_CASE("turntable visits of rooms 913-915: disparity, vertical-edge and floor accuracy",
          "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  const core::stereo::StereoMatcher matcher = matcher_for(rig);
  const sim::world::RenderOptions options;
  DisparityScore disparity;
  EdgeScore edges;
  FloorScore floor_true;
  FloorScore floor_commanded;
  core::features::VerticalEdgeStats vstats;
  std::size_t views = 0;
  Arena& a = arena();

  for (const char* room : {"room913", "room914", "room915"}) {
    const sim::world::Scene scene = load(room);
    for (int visit = 1; visit <= 3; ++visit) {
      auto state = sim::world::scene_for_visit(scene, visit);
      REQUIRE(state.has_value());
      const auto plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::turntable, 8,
                                                     100u + static_cast<unsigned>(visit));
      REQUIRE(plan.views.size() == 8);
      const auto rendered = sim::world::render_visit(*state, rig, options, plan, 7u);
      REQUIRE(rendered.has_value());
      const sim::world::Pose frame = rendered->front().pose;
      for (const Angles which : {Angles::true_deg, Angles::commanded_deg}) {
        a.features.data_set_edges.clear();
        for (std::size_t k = 0; k < rendered->size(); ++k) {
          const sim::world::RenderedView& v = (*rendered)[k];
          const ViewResult r = process(matcher, rig, v.left.view(), v.right.view());
          REQUIRE(r.matched);
          REQUIRE(r.extracted);
          if (which == Angles::true_deg) {
            ++views;
            accumulate(vstats, r.stats);
            for (const core::MatchedEdgel& e : a.matches) disparity.add(e, v);
            for (const auto& e : a.features.view_edges) edges.add(e, rig, v);
          }
          REQUIRE(core::features::add_view_to_data_set(
                      a.features.view_edges.items(), angle_of(plan.views[k], which),
                      static_cast<std::uint16_t>(k), a.features.data_set_edges)
                      .has_value());
        }
        REQUIRE(core::features::build_floor_data_set(a.features.data_set_edges.items(),
                                                     core::features::FloorGridParams{},
                                                     a.features.grid_cells, a.features.data_set)
                    .has_value());
        FloorScore& fs = which == Angles::true_deg ? floor_true : floor_commanded;
        for (const auto& p : a.features.data_set) fs.add(p, *state, frame);
      }
    }
  }

  const double n = static_cast<double>(std::max<std::size_t>(disparity.scored, 1));
  const double mean_signed = disparity.sum_signed / n;
  std::vector<double> abs_err;
  for (double e : disparity.signed_errors) abs_err.push_back(std::fabs(e));
  const double within_1 = share(disparity.within_1, disparity.scored);
  const double within_2 = share(disparity.within_2, disparity.scored);
  std::printf(
      "[pipeline] 1. stereo: %zu views, %zu matched edgels, %zu scored (skipped: %zu invalid, %zu "
      "mixed, %zu occluded)\n"
      "           within 1 px %.2f%% (bad-1.0 %.2f%%), within 2 px %.2f%% (bad-2.0 %.2f%%), "
      "measured-only within 1 px %.2f%% of %zu, within 1 px of x-1..x+1 %.2f%%\n"
      "           mean signed error %+.3f px, median signed %+.3f px, median |error| %.3f px\n",
      views, disparity.edgels, disparity.scored, disparity.skipped_invalid, disparity.skipped_mixed,
      disparity.skipped_occluded, 100.0 * within_1, 100.0 * (1.0 - within_1), 100.0 * within_2,
      100.0 * (1.0 - within_2), 100.0 * share(disparity.measured_within_1, disparity.measured),
      disparity.measured, 100.0 * share(disparity.within_1_neighbour, disparity.scored),
      mean_signed, median(disparity.signed_errors), median(abs_err));
  const double edge_share = share(edges.within, edges.scored);
  const double edge_share_nb = share(edges.within_neighbour, edges.scored);
  std::printf(
      "[pipeline] 2. vertical edges: %zu edges, %zu scored, %zu skipped; GT depth within Table "
      "2.1 bounds: %.2f%% (nearest pixel), %.2f%% (x-1..x+1); median |depth error| %.2f%%\n",
      edges.edges, edges.scored, edges.skipped, 100.0 * edge_share, 100.0 * edge_share_nb,
      100.0 * median(edges.rel_errors));
  print_vertical_edge_stats(vstats, views);
  const double floor_share_true = floor_true.hit_share();
  const double floor_share_cmd = floor_commanded.hit_share();
  for (const auto* fs : {&floor_true, &floor_commanded}) {
    std::printf(
        "[pipeline] 3. floor data (%s angles): %zu points, %.2f%% on structure (%zu within 1 ft "
        "of a footprint or wall, %zu of an open door's backdrop), %zu elsewhere beyond the "
        "walls, %zu elsewhere inside\n",
        fs == &floor_true ? "true" : "commanded", fs->points, 100.0 * fs->hit_share(),
        fs->on_structure, fs->on_backdrop, fs->outside_room,
        fs->points - fs->on_structure - fs->on_backdrop - fs->outside_room);
  }

  REQUIRE(disparity.scored > 200000u);
  // Issue goal: >= 97% of scored edgels within 1 px; achieved: 98.42% (bad-2.0 0.64%), see
  // docs/pipeline-accuracy.md and docs/tools/marvel-stereo.md for each matcher step's share.
  CHECK(within_1 >= 0.975);
  CHECK(within_2 >= 0.985);
  CHECK(std::fabs(median(disparity.signed_errors)) < 0.05);
  CHECK(std::fabs(mean_signed) < 0.3);
  // Issue goal: >= 95% of vertical edges with the GT depth inside their Table 2.1 (+-1 px)
  // bounds; achieved today: 97.28% of 331 edges taking the truth at x-1..x+1 (the midpoint
  // column sits on the occlusion boundary), 91.24% at the nearest pixel only.
  CHECK(edges.scored >= 300u);
  CHECK(edge_share_nb >= 0.95);
  CHECK(edge_share >= 0.90);
  // No issue goal; achieved today: 93.81% of 210 points (true angles), 94.79% of 211
  // (commanded angles).
  CHECK(floor_true.points >= 190u);
  CHECK(floor_share_true >= 0.93);
  CHECK(floor_share_cmd >= 0.93);
}

// Robot turning in place (2.3.5) is tested over the same rendered 18-view sequences in
// tests/core/features/test_turn_rotation.cpp.

TEST_CASE("one 8-view data set from images to grid: no allocation, same bytes twice",
          "[pipeline]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  const core::stereo::StereoMatcher matcher = matcher_for(rig);
  const sim::world::Scene scene = load("room915");
  auto state = sim::world::scene_for_visit(scene, 1);
  REQUIRE(state.has_value());
  const auto plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::turntable, 8, 3u);
  const auto rendered =
      sim::world::render_visit(*state, rig, sim::world::RenderOptions{}, plan, 13u);
  REQUIRE(rendered.has_value());
  REQUIRE(rendered->size() == 8);
  std::vector<core::ConstImageU8> lefts;
  std::vector<core::ConstImageU8> rights;
  std::vector<double> headings;
  for (std::size_t k = 0; k < rendered->size(); ++k) {
    lefts.push_back((*rendered)[k].left.view());
    rights.push_back((*rendered)[k].right.view());
    headings.push_back(plan.views[k].reported_deg);
  }
  Arena& a = arena();
  const auto data_set = [&] {
    bool ok = true;
    a.features.data_set_edges.clear();
    for (std::size_t k = 0; k < lefts.size(); ++k) {
      a.matches.clear();
      a.features.view_edges.clear();
      ok = ok && matcher.run(lefts[k], rights[k], a.stereo, a.matches).has_value();
      ok = ok && core::features::extract_vertical_edges(
                     a.matches.items(), rig, core::features::VerticalEdgeParams{},
                     a.features.vertical_edge_scratch(), a.features.view_edges)
                     .has_value();
      ok = ok && core::features::add_view_to_data_set(a.features.view_edges.items(), headings[k],
                                                      static_cast<std::uint16_t>(k),
                                                      a.features.data_set_edges)
                     .has_value();
    }
    ok = ok && core::features::build_floor_data_set(a.features.data_set_edges.items(),
                                                    core::features::FloorGridParams{},
                                                    a.features.grid_cells, a.features.data_set)
                   .has_value();
    return ok;
  };
  bool first_ok = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS(first_ok = data_set());
  REQUIRE(first_ok);
  const std::vector<core::features::DataPoint> first(a.features.data_set.begin(),
                                                     a.features.data_set.end());
  const std::size_t edges_first = a.features.data_set_edges.size();
  bool second_ok = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS(second_ok = data_set());
  REQUIRE(second_ok);
  std::printf("[pipeline] 5. data set: %zu vertical edges, %zu data points; no allocation\n",
              edges_first, first.size());
  // Achieved today: 20 vertical edges and 14 data points from 8 views.
  REQUIRE(first.size() >= 12u);
  REQUIRE(a.features.data_set.size() == first.size());
  REQUIRE(a.features.data_set_edges.size() == edges_first);
  REQUIRE(std::memcmp(first.data(), a.features.data_set.begin(),
                      first.size() * sizeof(core::features::DataPoint)) == 0);
}

// Hidden diagnostic (run with "[.diagnostic]"): the error histogram and breakdowns of task 1 and
// the matcher / vertical-edge stage counters behind docs/pipeline-accuracy.md. Environment:
// DIAG_NOREFL (no floor reflections), DIAG_NONOISE (no sensor noise), DIAG_VOFF=<px> (extra
// right-camera vertical offset, e.g. 0.165 makes the centre difference a whole row).
TEST_CASE("diagnostic breakdown of the turntable errors", "[.diagnostic]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  const core::stereo::StereoMatcher matcher = matcher_for(rig);
  sim::world::RenderOptions options;
  const char* env = std::getenv("DIAG_NOREFL");
  if (env != nullptr) options.floor_reflections = false;
  if (std::getenv("DIAG_NONOISE") != nullptr) options.noise_sigma = 0.0;
  if (const char* vo = std::getenv("DIAG_VOFF"); vo != nullptr)
    options.right_vertical_offset_px = std::atof(vo);
  Arena& a = arena();
  std::array<std::size_t, 9> hist{};  // <-3,-3..-2,-2..-1,-1..0,0..1,1..2,2..3,>3
  std::size_t below_n = 0, below_bad = 0, above_n = 0, above_bad = 0, interp_n = 0, interp_bad = 0;
  std::size_t near_mixed_n = 0, near_mixed_bad = 0;
  core::features::VerticalEdgeStats tot;
  std::array<std::size_t, 16> by_d{}, by_d_bad{};
  std::size_t pts_total = 0, st_match = 0, st_ext = 0, st_fig = 0, st_grad = 0, st_sub = 0,
              st_cons = 0, st_out = 0;
  std::array<std::size_t, 10> runs{};
  std::array<std::size_t, 2> floor_n{}, floor_bad{};
  std::size_t floor_interp_n = 0, floor_interp_bad = 0;
  std::array<std::size_t, 3> by_sign{}, by_sign_bad{};
  std::array<std::size_t, 4> by_scale{}, by_scale_bad{};
  for (const char* room : {"room913", "room914", "room915"}) {
    const sim::world::Scene scene = load(room);
    auto state = sim::world::scene_for_visit(scene, 1);
    const auto plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::turntable, 8, 101u);
    const auto rendered = sim::world::render_visit(*state, rig, options, plan, 7u);
    for (const auto& v : *rendered) {
      a.matches.clear();
      a.features.view_edges.clear();
      const auto ms = matcher.run(v.left.view(), v.right.view(), a.stereo, a.matches);
      const auto& fs = ms->scale[ms->scales - 1];
      pts_total += a.stereo.left_points(ms->scales - 1).size();
      st_match += fs.after_matching;
      st_ext += fs.after_extension;
      st_fig += fs.after_figural;
      st_grad += fs.after_gradient;
      st_sub += fs.after_subsumption;
      st_cons += fs.after_consistency;
      st_out += fs.output;
      std::uint32_t run = 0;
      std::uint32_t prev = 0xFFFFFFFFu;
      for (const auto& e : a.matches) {
        if (e.contour != prev) {
          if (run > 0) ++runs[std::min<std::size_t>(run / 8, 9)];
          run = 0;
          prev = e.contour;
        }
        ++run;
      }
      if (run > 0) ++runs[std::min<std::size_t>(run / 8, 9)];
      auto st = core::features::extract_vertical_edges(
          a.matches.items(), rig, core::features::VerticalEdgeParams{},
          a.features.vertical_edge_scratch(), a.features.view_edges);
      tot.contours += st->contours;
      tot.segments += st->segments;
      tot.edges += st->edges;
      tot.rejected_few_edgels += st->rejected_few_edgels;
      tot.rejected_tilt += st->rejected_tilt;
      tot.rejected_short += st->rejected_short;
      tot.rejected_below_floor += st->rejected_below_floor;
      tot.rejected_ceiling += st->rejected_ceiling;
      tot.rejected_geometry += st->rejected_geometry;
      tot.edgels_invalid += st->edgels_invalid;
      tot.segments_refused += st->segments_refused;
      for (const auto& e : a.matches) {
        const int x = static_cast<int>(std::lround(e.x_left_px));
        const int y = e.y_px;
        const double gt = v.disparity_px(x, y);
        if (!std::isfinite(gt) || v.mixed(x, y) || v.occluded(x, y)) continue;
        const double err = e.disparity_px - gt;
        const int b = std::clamp(static_cast<int>(std::floor(err)) + 4, 0, 8);
        ++hist[static_cast<std::size_t>(b)];
        const bool bad = std::fabs(err) > 1.0;
        bool nm = false;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -3; dx <= 3; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx >= 0 && xx < 288 && yy >= 0 && yy < 227 &&
                (v.mixed(xx, yy) || v.occluded(xx, yy)))
              nm = true;
          }
        if (nm) {
          ++near_mixed_n;
          near_mixed_bad += bad;
        }
        if (e.interpolated) {
          ++interp_n;
          interp_bad += bad;
        }
        if (y > 113) {
          ++below_n;
          below_bad += bad;
        } else {
          ++above_n;
          above_bad += bad;
        }
        const auto db = static_cast<std::size_t>(std::clamp(gt / 4.0, 0.0, 15.0));
        ++by_d[db];
        by_d_bad[db] += bad;
        const auto sb = static_cast<std::size_t>(e.sign);
        ++by_sign[sb];
        by_sign_bad[sb] += bad;
        {
          const double depth = v.depth_mm(x, y);
          const double z =
              rig.pixel_height_mm * (rig.left_centre.y_px - y) * depth / rig.focal_length_mm +
              rig.camera_height_mm;
          const bool on_floor = z < 50.0;
          ++floor_n[on_floor ? 1 : 0];
          floor_bad[on_floor ? 1 : 0] += bad ? 1u : 0u;
          if (on_floor && e.interpolated) {
            ++floor_interp_n;
            floor_interp_bad += bad ? 1u : 0u;
          }
        }
        ++by_scale[e.scale];
        by_scale_bad[e.scale] += bad;
      }
    }
  }
  std::printf("hist <-3:%zu -3:%zu -2:%zu -1:%zu 0:%zu 1:%zu 2:%zu 3:%zu >=4:%zu\n", hist[0],
              hist[1], hist[2], hist[3], hist[4], hist[5], hist[6], hist[7], hist[8]);
  std::printf(
      "below horizon %zu bad %zu; above %zu bad %zu; interp %zu bad %zu; near mixed/occl %zu bad "
      "%zu\n",
      below_n, below_bad, above_n, above_bad, interp_n, interp_bad, near_mixed_n, near_mixed_bad);
  for (std::size_t i = 0; i < 16; ++i)
    std::printf("gt d %zu..%zu: %zu bad %zu\n", 4 * i, 4 * i + 4, by_d[i], by_d_bad[i]);
  for (std::size_t i = 0; i < 3; ++i)
    std::printf("sign %zu: %zu bad %zu\n", i, by_sign[i], by_sign_bad[i]);
  for (std::size_t i = 0; i < 4; ++i)
    std::printf("scale %zu: %zu bad %zu\n", i, by_scale[i], by_scale_bad[i]);
  std::printf("finest: points %zu match %zu ext %zu fig %zu grad %zu sub %zu cons %zu out %zu\n",
              pts_total, st_match, st_ext, st_fig, st_grad, st_sub, st_cons, st_out);
  std::printf("off floor %zu bad %zu; on floor %zu bad %zu (interpolated %zu bad %zu)\n",
              floor_n[0], floor_bad[0], floor_n[1], floor_bad[1], floor_interp_n, floor_interp_bad);
  for (std::size_t i = 0; i < 10; ++i) std::printf("runs %zu..: %zu\n", 8 * i, runs[i]);
  std::printf(
      "vedges: contours %u segments %u edges %u few %u tilt %u short %u below %u ceil %u geom %u "
      "invalid %u refused %u\n",
      tot.contours, tot.segments, tot.edges, tot.rejected_few_edgels, tot.rejected_tilt,
      tot.rejected_short, tot.rejected_below_floor, tot.rejected_ceiling, tot.rejected_geometry,
      tot.edgels_invalid, tot.segments_refused);
}
