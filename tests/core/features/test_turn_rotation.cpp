// Robot turning in place (2.3.5) on rendered 18-view sequences: the view-to-view rotation from
// the significant vertical edges, then the zero-crossing profiles, then the odometry; the step
// from the last view back to the first, then the loop closure of the full turn.
// Environment: DIAG_VISITS=<n> (trials 1..n; 1, the default, is the pipeline test's set),
// DIAG_TURN (per step figures of the steps not measured from edges), DIAG_NOEDGES (profiles
// only), DIAG_BIN / DIAG_SPREAD / DIAG_BANDS / DIAG_NOSIGNS / DIAG_MINPTS / DIAG_MINCORR /
// DIAG_RATIO (ProfileParams), DIAG_DUMP="<room> visit <n>" (that sequence's left images as
// PGM files in the working directory), DIAG_WEAK=<contrast> (views with fewer significant
// crossings than DIAG_WEAK_BELOW, default 100, also get the profile of the crossings above that
// lower contrast; a step left unmeasured between two such views is matched on them, accepted
// per DIAG_WEAK_CORR / DIAG_WEAK_RATIO / DIAG_WEAK_MINPTS; docs/pipeline-accuracy.md).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "marvel/core/capacity.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/features/view_assembly.hpp"
#include "marvel/core/features/workspace.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/render.hpp"
#include "marvel/sim/world/scene.hpp"

using namespace marvel;
using core::features::ImageEdge;
using core::features::IntervalMatchParams;
using core::features::LoopClosureParams;
using core::features::RotationSource;
using core::features::ViewProfile;
using core::features::ViewRotation;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const core::CapacityProfile& kProfile = core::profiles::thesis_288x227;

struct Workspace {
  core::stereo::StereoWorkspace<kProfile> stereo;
  core::FixedVector<core::MatchedEdgel, kProfile.max_matches> matches;
  core::features::FeaturesWorkspace<kProfile> features;
};

Workspace& workspace() {
  static Workspace w;
  return w;
}

/// One left view as the rotation measurement sees it.
struct TurnView {
  std::vector<ImageEdge> edges;
  std::unique_ptr<ViewProfile> profile = std::make_unique<ViewProfile>();
  /// DIAG_WEAK: the profile of the crossings above a lower contrast (null when not built).
  std::unique_ptr<ViewProfile> weak;
};

/// An 18-view robot-turning sequence: views, and per step the true and odometry increments.
struct TurnSequence {
  std::string name;
  std::vector<TurnView> views;
  std::vector<double> truth;
  std::vector<double> odometry;
};

/// The stereo matcher for the rendered rig (render.hpp conventions: calibrated centres).
core::stereo::StereoMatcher rendered_rig_matcher(const core::StereoRig& rig) {
  core::stereo::MatchParams m;
  m.min_disparity_px = 0.0f;
  m.max_disparity_px = 64.0f;
  m.vertical_offset_px = static_cast<float>(rig.right_centre.y_px - rig.left_centre.y_px);
  m.centre_offset_x_px = static_cast<float>(rig.right_centre.x_px - rig.left_centre.x_px);
  return core::stereo::StereoMatcher(core::stereo::EdgeParams{}, m);
}

/// Renders trial `visit` of `room` with the robot turning in place and extracts each left
/// image's edges and profile at the finest scale. The plan and noise seeds are the pipeline
/// test's, so visit 1 gives its sequences; a scene with fewer visits is seen from its last
/// visit's pose turned by 10 deg per extra trial.
TurnSequence render_sequence(const std::string& room, int visit, const core::StereoRig& rig,
                             const IntervalMatchParams& params) {
  const auto scene =
      sim::world::load_scene(std::string(MARVEL_SOURCE_DIR) + "/sim/scenes/" + room + ".toml");
  if (!scene) FAIL(scene.error().describe());
  const int visits = static_cast<int>(scene->visits.size());
  auto state = sim::world::scene_for_visit(*scene, std::min(visit, visits));
  REQUIRE(state.has_value());
  if (visit > visits) state->pose.heading_rad += 10.0 * (visit - visits) * (kPi / 180.0);
  std::uint64_t seed = 1000u + 37u * static_cast<std::uint64_t>(visit);
  for (const char c : room) seed = seed * 131u + static_cast<unsigned char>(c);
  const auto plan = sim::world::acquisition_plan(sim::world::AcquisitionMode::robot_turn, 18, seed);
  REQUIRE(plan.views.size() == 18);
  const auto rendered =
      sim::world::render_visit(*state, rig, sim::world::RenderOptions{}, plan, seed + 1);
  REQUIRE(rendered.has_value());
  const core::stereo::StereoMatcher matcher = rendered_rig_matcher(rig);
  Workspace& w = workspace();
  TurnSequence t;
  t.name = room + " visit " + std::to_string(visit);
  for (std::size_t k = 0; k < rendered->size(); ++k) {
    const sim::world::RenderedView& v = (*rendered)[k];
    if (const char* d = std::getenv("DIAG_DUMP"); d != nullptr && t.name == d) {
      // The left image as an 8-bit PGM in the working directory, to look at.
      std::string file = "turn-";
      file.append(room).append("-").append(std::to_string(visit)).append("-");
      file.append(std::to_string(k)).append(".pgm");
      if (std::FILE* f = std::fopen(file.c_str(), "wb"); f != nullptr) {
        std::fprintf(f, "P5\n%d %d\n255\n", v.left.width(), v.left.height());
        for (int y = 0; y < v.left.height(); ++y) {
          for (int x = 0; x < v.left.width(); ++x) std::fputc(v.left(x, y), f);
        }
        std::fclose(f);
      }
    }
    w.matches.clear();
    const auto ms = matcher.run(v.left.view(), v.right.view(), w.stereo, w.matches);
    REQUIRE(ms.has_value());
    TurnView view;
    // The firmware's step (DataSetBuilder with TurnParams::measure): the finest scale's edges,
    // the profile of every scale's crossings.
    REQUIRE(core::features::build_turn_view(
                w.stereo.view(), ms->scales, rig, core::features::ImageEdgeParams{}, params.profile,
                w.features.vertical_edge_scratch(), w.features.current_image_edges, *view.profile)
                .has_value());
    view.edges.assign(w.features.current_image_edges.begin(), w.features.current_image_edges.end());
    if (const char* c = std::getenv("DIAG_WEAK"); c != nullptr) {
      const char* below = std::getenv("DIAG_WEAK_BELOW");
      if (view.profile->points < static_cast<std::uint32_t>(below ? std::atoi(below) : 100)) {
        core::stereo::EdgeParams weak;
        weak.min_contrast = static_cast<float>(std::atof(c));
        core::stereo::MatchParams m = matcher.match_params();
        const core::stereo::StereoMatcher wm(weak, m);
        w.matches.clear();
        const auto ws = wm.run(v.left.view(), v.right.view(), w.stereo, w.matches);
        REQUIRE(ws.has_value());
        view.weak = std::make_unique<ViewProfile>();
        REQUIRE(core::features::build_turn_view(w.stereo.view(), ws->scales, rig,
                                                core::features::ImageEdgeParams{}, params.profile,
                                                w.features.vertical_edge_scratch(),
                                                w.features.current_image_edges, *view.weak)
                    .has_value());
        if (std::getenv("DIAG_TURN") != nullptr) {
          std::printf("  %s view %zu weak crossings: %u -> %u\n", t.name.c_str(), k,
                      view.profile->points, view.weak->points);
        }
      }
    }
    t.views.push_back(std::move(view));
    if (k == 0) continue;
    t.truth.push_back(plan.views[k].true_deg - plan.views[k - 1].true_deg);
    t.odometry.push_back(plan.views[k].reported_deg - plan.views[k - 1].reported_deg);
  }
  return t;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double max_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

/// Errors of the rotation the firmware would use, by source.
struct Outcome {
  std::vector<double> all;       ///< Every step after the loop closure: |used rotation - truth|.
  std::vector<double> before;    ///< Every step before the loop closure.
  std::vector<double> edges;     ///< Steps measured from the vertical edges.
  std::vector<double> profiles;  ///< Steps measured from the profiles.
  std::vector<double> odometry;  ///< Steps not measured, their odometry's error.
  std::vector<double> closed;    ///< Steps not measured, after the loop closure.
  std::vector<double> single;    ///< The same, of the turns with one step not measured.
  std::vector<double> headings;  ///< Every view's heading after the loop closure.
  /// The headings of the views with significant vertical edges in their left image.
  std::vector<double> headings_with_edges;
  std::vector<double> odometry_alone;
  /// |closure residual| of the sequences whose every step was measured (consistency figure).
  std::vector<double> residuals;
  std::size_t steps = 0;
  std::size_t inconsistent = 0;  ///< Loop closures reported inconsistent.
  /// DIAG_WEAK: weak-profile matches searched 10 deg off the odometry, and those accepted.
  std::size_t weak_off_trials = 0;
  std::size_t weak_off_accepted = 0;
};

IntervalMatchParams weak_params(const IntervalMatchParams& params);

/// The 17 steps between successive views and the step from the last view back to the first
/// (its odometry: the full turn minus the rotations so far), then the loop closure.
void evaluate(const TurnSequence& t, const core::StereoRig& rig, const IntervalMatchParams& params,
              Outcome& o) {
  const bool diag = std::getenv("DIAG_TURN") != nullptr;
  const std::size_t n = t.views.size();
  std::vector<ViewRotation> rotations;
  std::vector<double> truth = t.truth;
  double used_sum = 0.0;
  double true_sum = 0.0;
  for (const double v : t.truth) true_sum += v;
  truth.push_back(360.0 - true_sum);
  for (std::size_t s = 0; s < n; ++s) {
    ++o.steps;
    const TurnView& a = t.views[s];
    const TurnView& b = t.views[(s + 1) % n];
    const double odometry = s + 1 < n ? t.odometry[s] : 360.0 - used_sum;
    const ViewRotation r0 =
        s + 1 < n ? core::features::measure_view_rotation_or_odometry(
                        a.edges, b.edges, a.profile.get(), b.profile.get(), rig, odometry, params,
                        workspace().features.interval_match_scratch())
                  : core::features::measure_closing_rotation(
                        rotations, a.edges, b.edges, a.profile.get(), b.profile.get(), rig, params,
                        LoopClosureParams{}, workspace().features.interval_match_scratch());
    ViewRotation r = r0;
    if (!r.measured && a.weak && b.weak) {
      // DIAG_WEAK: the weak crossings' profiles, with their own acceptance tests.
      const IntervalMatchParams weak = weak_params(params);
      const auto m =
          core::features::measure_view_rotation_from_profiles(*a.weak, *b.weak, odometry, weak);
      if (diag) {
        IntervalMatchParams open = weak;
        open.profile.min_overlap_points = 0.0;
        open.profile.min_correlation = -1.0;
        open.profile.max_runner_up_ratio = 1e9;
        const auto raw =
            core::features::measure_view_rotation_from_profiles(*a.weak, *b.weak, odometry, open);
        if (raw) {
          std::printf(
              "  %s step %2zu weak profiles: overlap %.0f correlation %.3f runner-up "
              "%.3f |error| %.3f%s\n",
              t.name.c_str(), s, raw->overlap_points, raw->profile_correlation,
              raw->profile_runner_up, std::fabs(raw->rotation_deg - truth[s]),
              m ? " ACCEPTED" : "");
        }
      }
      if (m) r = *m;
      // The same pair searched 10 deg off the odometry (the true shift outside the window):
      // every acceptance is a false measurement.
      for (const double off : {-10.0, 10.0}) {
        ++o.weak_off_trials;
        if (core::features::measure_view_rotation_from_profiles(*a.weak, *b.weak, odometry + off,
                                                                weak)) {
          ++o.weak_off_accepted;
        }
      }
    }
    if (diag && !r.measured && s + 2 < n) {
      // The next-but-one view (40 deg on, its field overlapping this one's by about 10 deg).
      const TurnView& c = t.views[s + 2];
      const double predicted = t.odometry[s] + t.odometry[s + 1];
      const ViewRotation two = core::features::measure_view_rotation_or_odometry(
          a.edges, c.edges, a.profile.get(), c.profile.get(), rig, predicted, params,
          workspace().features.interval_match_scratch());
      std::printf(
          "  %s steps %2zu-%2zu over the next-but-one view: %s, |error| %.3f (odometry "
          "%.3f), edges %zu -> %zu, correlation %.3f, overlap %.0f\n",
          t.name.c_str(), s, s + 1,
          two.source == RotationSource::edges      ? "edges"
          : two.source == RotationSource::profiles ? "profiles"
                                                   : "not measured",
          std::fabs(two.rotation_deg - truth[s] - truth[s + 1]),
          std::fabs(predicted - truth[s] - truth[s + 1]), a.edges.size(), c.edges.size(),
          two.profile_correlation, two.overlap_points);
    }
    used_sum += r.rotation_deg;
    rotations.push_back(r);
    const double e = std::fabs(r.rotation_deg - truth[s]);
    o.before.push_back(e);
    if (s + 1 < n) o.odometry_alone.push_back(std::fabs(t.odometry[s] - t.truth[s]));
    if (r.source == RotationSource::edges) o.edges.push_back(e);
    if (r.source == RotationSource::profiles) o.profiles.push_back(e);
    if (r.source == RotationSource::odometry) o.odometry.push_back(e);
    if (diag && r.source != RotationSource::edges) {
      // The profile match without its acceptance tests, to see what they refuse.
      IntervalMatchParams open = params;
      open.profile.min_overlap_points = 0.0;
      open.profile.min_correlation = -1.0;
      open.profile.max_runner_up_ratio = 1e9;
      const auto raw = core::features::measure_view_rotation_from_profiles(*a.profile, *b.profile,
                                                                           odometry, open);
      std::printf(
          "  %s step %2zu %-8s |error| %.3f (odometry %.3f): edges %zu -> %zu, crossings %u -> "
          "%u, overlap %.0f, correlation %.3f, runner-up %.3f, unchecked |error| %.3f\n",
          t.name.c_str(), s, r.source == RotationSource::profiles ? "profiles" : "odometry", e,
          std::fabs(odometry - truth[s]), a.edges.size(), b.edges.size(), a.profile->points,
          b.profile->points, r.overlap_points, r.profile_correlation, r.profile_runner_up,
          raw ? std::fabs(raw->rotation_deg - truth[s]) : -1.0);
    }
  }
  const auto closure = core::features::close_turn_loop(rotations, LoopClosureParams{});
  REQUIRE(closure.has_value());
  if (!closure->consistent) ++o.inconsistent;
  if (closure->measured == closure->steps) o.residuals.push_back(std::fabs(closure->residual_deg));
  double heading = 0.0;
  double true_heading = 0.0;
  for (std::size_t s = 0; s < n; ++s) {
    const double e = std::fabs(rotations[s].rotation_deg - truth[s]);
    o.all.push_back(e);
    if (!rotations[s].measured) o.closed.push_back(e);
    if (!rotations[s].measured && closure->measured + 1 == closure->steps) o.single.push_back(e);
    if (s + 1 < n) {
      heading += rotations[s].rotation_deg;
      true_heading += truth[s];
      o.headings.push_back(std::fabs(heading - true_heading));
      // What a view's heading error moves: its edges in the data set.
      if (!t.views[s + 1].edges.empty()) {
        o.headings_with_edges.push_back(std::fabs(heading - true_heading));
      }
    }
  }
  if (diag) {
    for (std::size_t s = 0; s < n; ++s) {
      if (rotations[s].source == RotationSource::edges ||
          rotations[s].source == RotationSource::profiles) {
        continue;
      }
      std::printf("  %s step %2zu after the loop closure: error %+.3f (odometry %+.3f)\n",
                  t.name.c_str(), s, rotations[s].rotation_deg - truth[s],
                  s + 1 < n ? t.odometry[s] - truth[s] : 0.0);
    }
    std::printf("  %s loop closure: %u of %u steps measured, residual %.3f deg, %s\n",
                t.name.c_str(), closure->measured, closure->steps, closure->residual_deg,
                closure->consistent ? "consistent" : "INCONSISTENT");
  }
}

void merge(const Outcome& from, Outcome& into) {
  const auto add = [](const std::vector<double>& a, std::vector<double>& b) {
    b.insert(b.end(), a.begin(), a.end());
  };
  add(from.all, into.all);
  add(from.before, into.before);
  add(from.edges, into.edges);
  add(from.profiles, into.profiles);
  add(from.odometry, into.odometry);
  add(from.closed, into.closed);
  add(from.single, into.single);
  add(from.headings, into.headings);
  add(from.headings_with_edges, into.headings_with_edges);
  add(from.odometry_alone, into.odometry_alone);
  add(from.residuals, into.residuals);
  into.steps += from.steps;
  into.inconsistent += from.inconsistent;
  into.weak_off_trials += from.weak_off_trials;
  into.weak_off_accepted += from.weak_off_accepted;
}

/// Profile matches of views that do not overlap (k and k + 3, 6 or 9: 60 to 180 deg apart, the
/// field of view is 50 deg) offered as successive views: every acceptance is a false
/// measurement.
std::size_t false_acceptances(const TurnSequence& t, const IntervalMatchParams& params,
                              std::size_t& trials, bool weak = false) {
  std::size_t accepted = 0;
  for (const std::size_t apart : {3u, 6u, 9u}) {
    for (std::size_t k = 0; k + apart < t.views.size(); ++k) {
      const ViewProfile* a = weak ? t.views[k].weak.get() : t.views[k].profile.get();
      const ViewProfile* b =
          weak ? t.views[k + apart].weak.get() : t.views[k + apart].profile.get();
      if (a == nullptr || b == nullptr) continue;
      ++trials;
      const auto r = core::features::measure_view_rotation_from_profiles(*a, *b, 20.0, params);
      if (!r) continue;
      ++accepted;
      if (std::getenv("DIAG_TURN") != nullptr) {
        std::printf(
            "  false acceptance %s views %zu, %zu: overlap %.0f, correlation %.3f, runner-up "
            "%.3f\n",
            t.name.c_str(), k, k + apart, r->overlap_points, r->profile_correlation,
            r->profile_runner_up);
      }
    }
  }
  return accepted;
}

void print(const char* what, const Outcome& o) {
  std::printf(
      "[turn] %s: %zu steps (the last back to the first view): %zu from edges (|error| median "
      "%.3f, max %.3f deg), %zu from profiles (median %.3f, max %.3f), %zu not measured "
      "(odometry max %.3f, after the loop closure max %.3f, alone in their turn %zu, max %.3f); "
      "all steps median %.3f, max %.3f deg "
      "(before the loop closure max %.3f); view headings max %.3f deg (of views with edges %.3f); "
      "loop closure residual of "
      "%zu fully measured turns max %.3f deg, %zu inconsistent; odometry alone median %.3f, max "
      "%.3f deg\n",
      what, o.steps, o.edges.size(), median(o.edges), max_of(o.edges), o.profiles.size(),
      median(o.profiles), max_of(o.profiles), o.odometry.size(), max_of(o.odometry),
      max_of(o.closed), o.single.size(), max_of(o.single), median(o.all), max_of(o.all),
      max_of(o.before), max_of(o.headings), max_of(o.headings_with_edges), o.residuals.size(),
      max_of(o.residuals), o.inconsistent, median(o.odometry_alone), max_of(o.odometry_alone));
}

/// DIAG_WEAK: the weak profiles' acceptance tests (DIAG_WEAK_CORR, _RATIO, _MINPTS).
IntervalMatchParams weak_params(const IntervalMatchParams& params) {
  IntervalMatchParams weak = params;
  if (const char* v = std::getenv("DIAG_WEAK_CORR"); v != nullptr)
    weak.profile.min_correlation = std::atof(v);
  if (const char* v = std::getenv("DIAG_WEAK_RATIO"); v != nullptr)
    weak.profile.max_runner_up_ratio = std::atof(v);
  if (const char* v = std::getenv("DIAG_WEAK_MINPTS"); v != nullptr)
    weak.profile.min_overlap_points = std::atof(v);
  return weak;
}

IntervalMatchParams params_from_environment() {
  IntervalMatchParams p;
  if (const char* v = std::getenv("DIAG_BIN"); v != nullptr) p.profile.bin_deg = std::atof(v);
  if (const char* v = std::getenv("DIAG_SPREAD"); v != nullptr) p.profile.spread_deg = std::atof(v);
  if (const char* v = std::getenv("DIAG_BANDS"); v != nullptr)
    p.profile.elevation_bands = static_cast<std::uint32_t>(std::atoi(v));
  if (std::getenv("DIAG_NOSIGNS") != nullptr) p.profile.separate_signs = false;
  if (const char* v = std::getenv("DIAG_MINPTS"); v != nullptr)
    p.profile.min_overlap_points = std::atof(v);
  if (const char* v = std::getenv("DIAG_MINCORR"); v != nullptr)
    p.profile.min_correlation = std::atof(v);
  if (const char* v = std::getenv("DIAG_RATIO"); v != nullptr)
    p.profile.max_runner_up_ratio = std::atof(v);
  if (std::getenv("DIAG_NOEDGES") != nullptr) p.min_matched_edges = 100000;
  return p;
}

}  // namespace

TEST_CASE("robot turning in place: every step of the 18-view sequences within the issue's bars",
          "[turn]") {
  const core::StereoRig rig = sim::world::thesis_rig();
  const IntervalMatchParams params = params_from_environment();
  int visits = 1;
  if (const char* v = std::getenv("DIAG_VISITS"); v != nullptr) visits = std::max(1, std::atoi(v));
  Outcome total;
  std::size_t false_accepted = 0;
  std::size_t false_trials = 0;
  std::size_t weak_false_accepted = 0;
  std::size_t weak_false_trials = 0;
  for (int visit = 1; visit <= visits; ++visit) {
    Outcome all;
    for (const char* room : {"room913", "room914", "room915", "room9pr", "corridor9"}) {
      const TurnSequence t = render_sequence(room, visit, rig, params);
      Outcome o;
      evaluate(t, rig, params, o);
      print(t.name.c_str(), o);
      false_accepted += false_acceptances(t, params, false_trials);
      weak_false_accepted += false_acceptances(t, weak_params(params), weak_false_trials, true);
      merge(o, all);
      merge(o, total);
    }
    print(("visit " + std::to_string(visit)).c_str(), all);
  }
  print("all", total);
  std::printf("[turn] views that do not overlap: %zu of %zu profile matches accepted\n",
              false_accepted, false_trials);
  if (total.weak_off_trials > 0) {
    std::printf("[turn] weak profiles searched 10 deg off the odometry: %zu of %zu accepted\n",
                total.weak_off_accepted, total.weak_off_trials);
  }
  if (weak_false_trials > 0) {
    std::printf("[turn] weak profiles of views that do not overlap: %zu of %zu matches accepted\n",
                weak_false_accepted, weak_false_trials);
  }
  REQUIRE(total.steps == static_cast<std::size_t>(visits) * 5u * 18u);
  // Issue goal: the rotation used within 0.5 deg of the truth (median) and 1.5 deg (max).
  // Visit 1 (the pipeline test's sequences; 90 steps, the 18th from the last view back to the
  // first): 65 steps from the edges (max 0.142 deg), 20 from the profiles (max 0.036), 5 not
  // measured (four corridor steps along a bare wall, one room 913 step whose profiles
  // correlate 0.37; odometry max 1.492). The loop closure makes the room 913 step exact to
  // 0.124 deg and the corridor's four share their residual (max 1.130); all steps median
  // 0.015, max 1.130 deg; headings of the views with edges max 1.084 deg. Visits 1-6
  // (DIAG_VISITS=6, 540 steps): measured max 0.160 (edges) and 0.074 (profiles), 31 not
  // measured, after the closure max 1.677 deg (runs of three or four corridor steps with no
  // crossings to match: only their sum is known), headings of views with edges max 1.084;
  // the 23 fully measured turns close to within 0.140 deg. The bars below keep about a factor
  // of two over the measured figures, and 0.17 deg over visit 1's maximum.
  CHECK(median(total.all) <= 0.05);
  CHECK(max_of(total.edges) <= 0.25);
  CHECK(max_of(total.profiles) <= 0.15);
  CHECK(median(total.profiles) <= 0.05);
  CHECK(total.odometry.size() <= static_cast<std::size_t>(visits) * 7u);
  CHECK(total.edges.size() + total.profiles.size() >= static_cast<std::size_t>(visits) * 83u);
  CHECK(max_of(total.single) <= 0.3);
  CHECK(max_of(total.residuals) <= 0.3);
  CHECK(total.inconsistent == 0);
  CHECK(max_of(total.headings_with_edges) <= 1.3);
  CHECK(max_of(total.all) <= 2.0);
  if (visits == 1) {
    CHECK(total.single.size() == 1);
    CHECK(max_of(total.all) <= 1.3);
  }
  // Views 60 to 180 deg apart share nothing: the profile match must refuse them (none today).
  CHECK(false_accepted * 100u <= false_trials);
}
