// Robot turning in place (2.3.5) on rendered 18-view sequences: the view-to-view rotation from
// the significant vertical edges, then the zero-crossing profiles, then the odometry; the step
// from the last view back to the first, then the loop closure of the full turn.
// Environment (the second test case): DIAG_FIRST_VISIT / DIAG_VISITS=<n> (trials first..n; 1
// and 12 by default), DIAG_ROOMS=<room,room> (only those scenes), DIAG_TURN (per step figures of
// the steps not measured from edges), DIAG_NOEDGES (profiles only), DIAG_BIN / DIAG_SPREAD /
// DIAG_BANDS / DIAG_NOSIGNS / DIAG_MINPTS / DIAG_MINCORR / DIAG_RATIO (ProfileParams),
// DIAG_BARE_BELOW / DIAG_BARE_CONTRAST / DIAG_BARE_CORR / DIAG_BARE_RATIO (BareViewParams;
// DIAG_BARE_BELOW=0 turns the weak profiles off), DIAG_NO_SPREAD (LoopClosureParams::
// spread_measured_residual off), DIAG_DUMP="<room> visit <n>" (that sequence's
// left images as PGM files in the working directory).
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
#include "turn_trials.hpp"

using namespace marvel;
using core::features::ImageEdge;
using core::features::IntervalMatchParams;
using core::features::LoopClosureParams;
using core::features::RotationSource;
using core::features::ViewProfile;
using core::features::ViewRotation;

namespace {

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
  /// The weak-crossing profile (built for every view here; the firmware builds it only for the
  /// steps with a bare view, the only ones that use it).
  std::unique_ptr<ViewProfile> weak = std::make_unique<ViewProfile>();
  bool bare = false;

  [[nodiscard]] core::features::TurnViewFeatures features() const {
    return {edges, profile.get(), weak.get()};
  }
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

/// Renders trial `visit` of `room` with the robot turning in place (turn_trials.hpp) and
/// extracts each left image's edges, profile and weak profile.
TurnSequence render_sequence(const std::string& room, int visit, const core::StereoRig& rig,
                             const IntervalMatchParams& params) {
  const auto trial = test::render_turn_trial(MARVEL_SOURCE_DIR, room, visit);
  if (!trial) FAIL(trial.error());
  const sim::world::AcquisitionPlan& plan = trial->plan;
  const std::vector<sim::world::RenderedView>* rendered = &trial->views;
  REQUIRE(plan.views.size() == 18);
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
    view.bare = core::features::is_bare_view(*view.profile, params.bare);
    const auto weak = core::features::build_weak_profile(
        v.left.view(), matcher.edge_params(), params.bare, w.stereo.view(), rig, params.profile,
        w.features.weak_points, w.features.weak_contours, *view.weak);
    REQUIRE(weak.has_value());
    if (view.bare && std::getenv("DIAG_TURN") != nullptr) {
      std::printf("  %s view %zu bare: %u significant crossings, %u weak\n", t.name.c_str(), k,
                  view.profile->points, *weak);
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
  std::vector<double> weak;      ///< Steps measured from the weak profiles (a bare view).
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
  /// Steps with a bare view not measured from edges or profiles: their weak profiles searched
  /// 10 deg off the odometry (the true shift outside the window), and those accepted.
  std::size_t weak_off_trials = 0;
  std::size_t weak_off_accepted = 0;
};

/// The profile match's parameters without its acceptance tests (diagnosis: what they refuse).
IntervalMatchParams without_acceptance_tests(IntervalMatchParams p) {
  p.profile.min_overlap_points = 0.0;
  p.profile.min_correlation = -1.0;
  p.profile.max_runner_up_ratio = 1e9;
  return p;
}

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
    const ViewRotation r =
        s + 1 < n ? core::features::measure_view_rotation_or_odometry(
                        a.features(), b.features(), rig, odometry, params,
                        workspace().features.interval_match_scratch())
                  : core::features::measure_closing_rotation(
                        rotations, a.features(), b.features(), rig, params, LoopClosureParams{},
                        workspace().features.interval_match_scratch());
    if ((a.bare || b.bare) && r.source != RotationSource::edges &&
        r.source != RotationSource::profiles) {
      const IntervalMatchParams weak = core::features::weak_match_params(params);
      if (diag) {
        const IntervalMatchParams open = without_acceptance_tests(weak);
        const auto raw =
            core::features::measure_view_rotation_from_profiles(*a.weak, *b.weak, odometry, open);
        if (raw) {
          std::printf(
              "  %s step %2zu weak profiles: overlap %.0f correlation %.3f runner-up %.3f "
              "|error| %.3f%s\n",
              t.name.c_str(), s, raw->overlap_points, raw->profile_correlation,
              raw->profile_runner_up, std::fabs(raw->rotation_deg - truth[s]),
              r.source == RotationSource::weak_profiles ? " ACCEPTED" : "");
        }
      }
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
    if (r.source == RotationSource::weak_profiles) o.weak.push_back(e);
    if (r.source == RotationSource::odometry) o.odometry.push_back(e);
    if (diag && r.source != RotationSource::edges && r.source != RotationSource::weak_profiles) {
      // The profile match without its acceptance tests, to see what they refuse.
      const IntervalMatchParams open = without_acceptance_tests(params);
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
  LoopClosureParams closure_params;
  if (std::getenv("DIAG_NO_SPREAD") != nullptr) closure_params.spread_measured_residual = false;
  const auto closure = core::features::close_turn_loop(rotations, closure_params);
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
      if (rotations[s].measured) continue;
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
  add(from.weak, into.weak);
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
/// measurement. `weak`: the weak profiles, of the pairs with a bare view.
std::size_t false_acceptances(const TurnSequence& t, const IntervalMatchParams& params,
                              std::size_t& trials, bool weak = false) {
  std::size_t accepted = 0;
  for (const std::size_t apart : {3u, 6u, 9u}) {
    for (std::size_t k = 0; k + apart < t.views.size(); ++k) {
      const TurnView& va = t.views[k];
      const TurnView& vb = t.views[k + apart];
      if (weak && !va.bare && !vb.bare) continue;
      const ViewProfile& a = weak ? *va.weak : *va.profile;
      const ViewProfile& b = weak ? *vb.weak : *vb.profile;
      ++trials;
      const auto r = core::features::measure_view_rotation_from_profiles(a, b, 20.0, params);
      if (!r) continue;
      ++accepted;
      if (std::getenv("DIAG_TURN") != nullptr) {
        std::printf(
            "  false acceptance%s %s views %zu, %zu: overlap %.0f, correlation %.3f, runner-up "
            "%.3f\n",
            weak ? " (weak)" : "", t.name.c_str(), k, k + apart, r->overlap_points,
            r->profile_correlation, r->profile_runner_up);
      }
    }
  }
  return accepted;
}

void print(const char* what, const Outcome& o) {
  std::printf(
      "[turn] %s: %zu steps (the last back to the first view): %zu from edges (|error| median "
      "%.3f, max %.3f deg), %zu from profiles (median %.3f, max %.3f), %zu from weak "
      "profiles (max %.3f), %zu not measured "
      "(odometry max %.3f, after the loop closure max %.3f, alone in their turn %zu, max %.3f); "
      "all steps median %.3f, max %.3f deg "
      "(before the loop closure max %.3f); view headings max %.3f deg (of views with edges %.3f); "
      "loop closure residual of "
      "%zu fully measured turns max %.3f deg, %zu inconsistent; odometry alone median %.3f, max "
      "%.3f deg\n",
      what, o.steps, o.edges.size(), median(o.edges), max_of(o.edges), o.profiles.size(),
      median(o.profiles), max_of(o.profiles), o.weak.size(), max_of(o.weak), o.odometry.size(),
      max_of(o.odometry), max_of(o.closed), o.single.size(), max_of(o.single), median(o.all),
      max_of(o.all), max_of(o.before), max_of(o.headings), max_of(o.headings_with_edges),
      o.residuals.size(), max_of(o.residuals), o.inconsistent, median(o.odometry_alone),
      max_of(o.odometry_alone));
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
  if (const char* v = std::getenv("DIAG_BARE_BELOW"); v != nullptr)
    p.bare.max_crossings = static_cast<std::uint32_t>(std::atoi(v));
  if (const char* v = std::getenv("DIAG_BARE_CONTRAST"); v != nullptr)
    p.bare.min_contrast = static_cast<float>(std::atof(v));
  if (const char* v = std::getenv("DIAG_BARE_CORR"); v != nullptr)
    p.bare.min_correlation = std::atof(v);
  if (const char* v = std::getenv("DIAG_BARE_RATIO"); v != nullptr)
    p.bare.max_runner_up_ratio = std::atof(v);
  return p;
}

/// Every step of trials first..last of the five scenes (DIAG_ROOMS: only those), printed per
/// sequence, per trial and in all.
struct TurnRun {
  Outcome total;
  std::size_t false_trials = 0;
  std::size_t false_accepted = 0;
  std::size_t weak_false_trials = 0;
  std::size_t weak_false_accepted = 0;
};

TurnRun run_turns(int first, int last) {
  const core::StereoRig rig = sim::world::thesis_rig();
  const IntervalMatchParams params = params_from_environment();
  const char* only = std::getenv("DIAG_ROOMS");
  TurnRun run;
  for (int visit = first; visit <= last; ++visit) {
    Outcome all;
    for (const char* room : {"room913", "room914", "room915", "room9pr", "corridor9"}) {
      if (only != nullptr && std::string(only).find(room) == std::string::npos) continue;
      const TurnSequence t = render_sequence(room, visit, rig, params);
      Outcome o;
      evaluate(t, rig, params, o);
      print(t.name.c_str(), o);
      run.false_accepted += false_acceptances(t, params, run.false_trials);
      run.weak_false_accepted += false_acceptances(t, core::features::weak_match_params(params),
                                                   run.weak_false_trials, true);
      merge(o, all);
      merge(o, run.total);
    }
    print(("visit " + std::to_string(visit)).c_str(), all);
  }
  print("all", run.total);
  std::printf("[turn] views that do not overlap: %zu of %zu profile matches accepted\n",
              run.false_accepted, run.false_trials);
  std::printf(
      "[turn] weak profiles (pairs with a bare view): of views that do not overlap %zu of %zu "
      "accepted; searched 10 deg off the odometry %zu of %zu accepted\n",
      run.weak_false_accepted, run.weak_false_trials, run.total.weak_off_accepted,
      run.total.weak_off_trials);
  return run;
}

/// The checks every set of trials passes: the bars (median 0.5 deg, max 1.5 deg after
/// the loop closure), the measured sources' accuracy, and no false measurement. Measured over
/// trials 1-12 (1080 steps, the 18th of each turn from the last view back to the first): 819
/// steps from edges (max 0.223 deg), 198 from profiles (max 0.074), 59 from weak profiles (max
/// 0.143), 4 not measured, each alone in its turn (after the loop closure max 0.206); the fully
/// measured turns close to within 0.467 deg (corridor trial 10: the sum of 18 measured errors),
/// which the loop closure shares among their steps; all steps median 0.014, max 0.207 deg; the
/// views' headings max 0.227 deg (0.480 without the sharing, DIAG_NO_SPREAD). Without the weak
/// profiles (DIAG_BARE_BELOW=0) 63 steps are not measured, in runs of up to four along the
/// corridor's bare wall, and the max after the loop closure is 2.025 deg. The bars keep about a
/// factor of 1.3-2 over these.
void check_turns(const TurnRun& run, int trials) {
  const Outcome& total = run.total;
  CHECK(median(total.all) <= 0.05);
  CHECK(max_of(total.edges) <= 0.25);
  CHECK(max_of(total.profiles) <= 0.15);
  CHECK(median(total.profiles) <= 0.05);
  CHECK(max_of(total.weak) <= 0.3);
  CHECK(max_of(total.single) <= 0.3);
  CHECK(max_of(total.residuals) <= 0.6);
  CHECK(total.inconsistent == 0);
  CHECK(total.edges.size() + total.profiles.size() + total.weak.size() >=
        static_cast<std::size_t>(trials) * 85u);
  CHECK(max_of(total.all) <= 1.5);
  CHECK(max_of(total.headings) <= 0.4);
  // Views 60 to 180 deg apart share nothing, nor does a window 10 deg off the odometry: the
  // profile matches must refuse them (significant crossings: at most 1 %; weak ones: none).
  CHECK(run.false_accepted * 100u <= run.false_trials);
  CHECK(run.weak_false_accepted == 0u);
  CHECK(total.weak_off_accepted == 0u);
}

}  // namespace

TEST_CASE("robot turning in place: visit 1 of the five scenes (the pipeline test's sequences)",
          "[turn]") {
  const TurnRun run = run_turns(1, 1);
  REQUIRE(run.total.steps == 5u * 18u);
  check_turns(run, 1);
  CHECK(max_of(run.total.all) <= 0.3);
  CHECK(max_of(run.total.headings_with_edges) <= 0.3);
}

TEST_CASE("robot turning in place: trials 1-12 of the five scenes within the issue's bars",
          "[turn]") {
  int first = 1;
  int last = 12;
  if (const char* v = std::getenv("DIAG_FIRST_VISIT"); v != nullptr) first = std::atoi(v);
  if (const char* v = std::getenv("DIAG_VISITS"); v != nullptr) last = std::atoi(v);
  first = std::max(1, first);
  last = std::max(first, last);
  const TurnRun run = run_turns(first, last);
  check_turns(run, last - first + 1);
}
