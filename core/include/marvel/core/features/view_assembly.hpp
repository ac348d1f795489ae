// 360-degree views (thesis 2.3.5): view rotation and interval matching between views.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/features/geometry.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/image.hpp"
#include "marvel/core/rig.hpp"
#include "marvel/core/stereo/edges.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "marvel/core/stereo_types.hpp"

namespace marvel::core::features {

/// Rotates a robot-frame point about the z axis (through the left focal point) by heading_deg,
/// positive counter-clockwise seen from above (a left turn). A point p seen in a view whose
/// heading is theta relative to the first view is rotate_about_z(p, theta) in the first view's
/// frame.
[[nodiscard]] RobotPoint rotate_about_z(const RobotPoint& p, double heading_deg) noexcept;

/// The edge as seen from the first view's frame: end points and midpoint rotated; the bounds
/// become the axis-aligned box around the rotated bounds; column, disparity and ids unchanged.
[[nodiscard]] VerticalEdge rotate_edge(const VerticalEdge& edge, double heading_deg) noexcept;

/// Appends the edges of one view, rotated by the view's heading (degrees, counter-clockwise from
/// the first view) and tagged with `view`, to the data set's edges `out` (not cleared; overflow
/// counted by `out`). Errors: invalid_argument for a non-finite heading.
[[nodiscard]] Result<std::uint32_t> add_view_to_data_set(std::span<const VerticalEdge> view_edges,
                                                         double heading_deg, std::uint16_t view,
                                                         Bounded<VerticalEdge>& out) noexcept;

/// Parameters of the zero-crossing profile of a left image and of the profile match, the
/// measurement used when too few significant vertical edges agree (the thesis gives no values).
/// Every non-horizontal zero crossing of the image votes at its azimuth (column bearing) and
/// elevation: a rotation of the rig about the left focal point shifts every azimuth by the
/// rotation and keeps every elevation, whatever the crossing belongs to.
struct ProfileParams {
  /// Azimuth bin width, degrees (0.1 deg is about half a pixel of the thesis rig).
  double bin_deg = 0.1;
  /// Each crossing's vote is a tent of this half-width in azimuth, degrees (>= bin_deg).
  double spread_deg = 0.2;
  /// Elevation bands over the image's vertical field of view (a crossing's vote is shared
  /// linearly between the two nearest bands); 1 makes a plain column profile.
  std::uint32_t elevation_bands = 16;
  /// Keep positive and negative crossings in separate channels.
  bool separate_signs = true;
  /// Crossings within this many pixels of the image's border do not vote: the filters' border
  /// handling makes crossings along the first and last columns that are no scene feature.
  double border_margin_px = 3.0;
  /// Fewer non-horizontal crossings than this in the overlap of either image (at the best
  /// shift) is no measurement.
  double min_overlap_points = 40.0;
  /// The normalised correlation of the two profiles over the overlap at the best shift must
  /// reach this.
  double min_correlation = 0.55;
  /// The best correlation at shifts at least peak_separation_deg from the best one (local maxima
  /// only) must stay below this share of the best: a second shift nearly as good is ambiguity
  /// (repeated structure), not a measurement.
  double max_runner_up_ratio = 0.7;
  double peak_separation_deg = 1.0;
};

/// Bare views (robot turning, 2.3.5): a left image facing a blank wall has too few significant
/// zero crossings for either match. A step with a bare view at either end that neither match
/// measured is matched on the two views' weak-crossing profiles (the edge stage again at a lower
/// contrast threshold), with their own acceptance tests. Between two textured views weak
/// crossings are not used: their texture correlates across unrelated views (up to 0.42 between
/// rooms' views 60-180 deg apart). Not in the thesis; docs/pipeline-accuracy.md gives the
/// measurements.
struct BareViewParams {
  /// A view whose profile (ProfileParams) has fewer voting crossings than this is bare; 0
  /// turns the weak profiles off.
  std::uint32_t max_crossings = 400;
  /// Edge contrast threshold of the weak pass, grey levels (stereo::EdgeParams::min_contrast;
  /// the significant crossings' threshold is 4).
  float min_contrast = 1.5f;
  /// The weak profiles' match: ProfileParams::min_correlation and max_runner_up_ratio instead
  /// of the significant profiles' (min_overlap_points and the rest are shared).
  double min_correlation = 0.12;
  double max_runner_up_ratio = 0.4;
};

/// Parameters of the view-rotation measurement (2.3.5; the thesis gives no values).
struct IntervalMatchParams {
  /// The measured rotation lies within this of the odometry's rough rotation (wheel slip).
  double odometry_tolerance_deg = 5.0;
  /// Scale of the interval-consistency cost: a matched pair whose interval to the previous
  /// matched pair differs by e between the two images costs (e / interval_sigma_deg)^2 against
  /// a reward of one per matched edge. About the bearing noise of a difference of differences
  /// of edge columns (0.5 px of the thesis rig is 0.09 deg).
  double interval_sigma_deg = 0.25;
  /// Two matched pairs whose intervals differ by more than this cannot be consecutive.
  double max_interval_mismatch_deg = 1.0;
  /// Cost of each edge skipped (missing in the other image) between consecutive matches.
  double skip_penalty = 0.05;
  /// Cost of a pair per unit of |ln(length ratio)| of its two edges (when both lengths are
  /// known): the same edge keeps roughly its image length from one view to the next (it
  /// changes with occlusion and at the image border, so the cost is mild).
  double length_weight = 0.2;
  /// When both edges have a stereo disparity, a pair whose disparities disagree by more than
  /// this (after the exact change of depth with bearing, d' = d cos(b) / cos(b')) is no
  /// candidate. Pixels; 0 disables the test.
  double max_disparity_mismatch_px = 3.0;
  /// Fewer matched edges than this is not a measurement (Error::not_found: keep odometry).
  std::uint32_t min_matched_edges = 3;
  /// Match only edges of the same contrast sign.
  bool match_signs = true;
  /// The zero-crossing profile match (measure_view_rotation_from_profiles), searched over the
  /// same odometry_tolerance_deg.
  ProfileParams profile;
  /// The weak-crossing profiles of steps with a bare view (measure_view_rotation_or_odometry
  /// with TurnViewFeatures).
  BareViewParams bare;
};

/// Where a view rotation came from.
enum class RotationSource : std::uint8_t {
  edges,     ///< Interval matching of significant vertical edges.
  profiles,  ///< Correlation of the zero-crossing profiles.
  /// Correlation of the weak-crossing profiles of a step with a bare view (BareViewParams).
  weak_profiles,
  odometry,  ///< Not measured: the odometry's rotation.
  /// Not measured: the odometry's rotation rescaled so that the steps of a full turn sum to the
  /// full turn (close_turn_loop).
  loop_closure,
};

/// The measured rotation between two successive views.
struct ViewRotation {
  double rotation_deg = 0.0;  ///< Counter-clockwise from the previous view to this one.
  /// False when the rotation is the odometry's (measure_view_rotation_or_odometry: too few
  /// edges agreed and the profiles, when given, did not measure either); `why` then says what
  /// failed last.
  bool measured = true;
  RotationSource source = RotationSource::edges;
  Error why = Error::not_found;
  std::uint32_t matched_edges = 0;  ///< Pairs on the chosen interval chain used for the estimate.
  std::uint32_t overlap_edges = 0;  ///< min(previous, current) edges with any candidate partner.
  /// Edges: matched_edges / overlap_edges; profiles: profile_correlation; in [0, 1].
  double confidence = 0.0;
  double residual_rms_deg = 0.0;  ///< Edges: RMS of the matched pairs' offsets about rotation_deg.
  /// Edges: candidate pairs the dynamic programme considered; profiles: shifts tried.
  std::uint32_t candidates = 0;
  std::uint32_t candidates_dropped = 0;  ///< Candidates beyond the workspace capacity.
  std::uint32_t edges_dropped = 0;       ///< Input edges beyond the workspace capacity (ignored).
  std::uint32_t edges_invalid = 0;       ///< Non-finite columns (ignored).
  /// Profile match (source profiles, or tried and refused): the normalised correlation at the
  /// best shift, the best one at least peak_separation_deg away (0: none), and the smaller of
  /// the two images' crossings (vote weight) in the overlap at the best shift.
  double profile_correlation = 0.0;
  double profile_runner_up = 0.0;
  double overlap_points = 0.0;
};

/// The zero-crossing profile of one left image (build_view_profile): per channel (elevation
/// band x sign) the crossings' votes over azimuth bins. Fixed size (about 96 KB); the caller
/// keeps the previous view's profile while the current one is built.
struct ViewProfile {
  static constexpr std::size_t kMaxBins = 768;
  static constexpr std::size_t kMaxChannels = 32;
  std::uint32_t bins = 0;               ///< Azimuth bins in use.
  std::uint32_t channels = 0;           ///< Channels in use: bands x (2 or 1 signs).
  double first_bearing_deg = 0.0;       ///< Azimuth of bin 0's centre.
  double bin_deg = 0.0;                 ///< As built (ProfileParams::bin_deg).
  std::uint32_t points = 0;             ///< Crossings that voted.
  std::uint32_t points_horizontal = 0;  ///< Horizontal crossings (no vote: no column).
  std::uint32_t points_invalid = 0;     ///< Non-finite or outside the image (no vote).
  std::uint32_t points_border = 0;      ///< Within border_margin_px of the border (no vote).
  /// weight[channel * kMaxBins + bin].
  std::array<float, kMaxBins * kMaxChannels> weight{};
};

/// What one view gives the robot-turning measurement: its left image's significant vertical
/// edges (build_turn_view), its zero-crossing profile (null: edges only) and the profile of its
/// weak crossings (build_weak_profile; null when not built: the firmware builds it only for the
/// views of a step with a bare view).
struct TurnViewFeatures {
  std::span<const ImageEdge> edges;
  const ViewProfile* profile = nullptr;
  const ViewProfile* weak_profile = nullptr;
};

/// One candidate pairing of a previous-image edge with a current-image edge.
struct IntervalCandidate {
  std::uint16_t previous = 0;  ///< Index into the sorted previous bearings.
  std::uint16_t current = 0;   ///< Index into the sorted current bearings.
  double offset_deg = 0.0;     ///< current bearing - previous bearing.
  double cost = 0.0;           ///< Attribute cost of the pair (lengths).
  double score = 0.0;          ///< Best chain score ending here.
  std::int32_t predecessor = -1;
};

/// A bearing with its edge's attributes (scratch entry).
struct SignedBearing {
  double bearing_deg = 0.0;
  double length_px = 0.0;
  double disparity_px = 0.0;
  EdgeSign sign = EdgeSign::positive;
};

/// Caller-owned scratch of the matcher; sized by the workspace (workspace.hpp). Edges beyond
/// `previous` / `current` capacity (at most 65535 each) and candidates beyond `candidates` are
/// counted and ignored.
struct IntervalMatchScratch {
  std::span<SignedBearing> previous;
  std::span<SignedBearing> current;
  std::span<IntervalCandidate> candidates;
};

/// Measures the rotation of the rig about the left focal point between the previous view and
/// the current one, from the columns of the significant vertical edges of the two left images.
/// Columns become bearings (column_bearing_deg), so a rotation is an exact shift of every
/// bearing (the thesis approximates it by a translation of the image); the two bearing sequences
/// are sorted and every pairing whose shift is within odometry_tolerance_deg of
/// `odometry_rotation_deg` (and whose signs, and disparities when known, agree) is a candidate.
/// A dynamic programme over the candidates in order (Ohta-Kanade-like) picks the
/// order-preserving chain of pairings whose successive intervals agree best (reward 1 per pair,
/// interval cost, skip penalty, length cost), tolerating edges missing from either image. The
/// rotation is the mean shift of the chain's pairs within three robust standard deviations (1.4826
/// MAD, clamped to [0.5, 2] interval_sigma_deg) of their median. Bounded: O(candidates^2). Errors:
/// invalid_argument (rig, parameters, empty scratch), not_found if fewer than min_matched_edges
/// pairs agree (use the odometry).
[[nodiscard]] Result<ViewRotation> measure_view_rotation(std::span<const ImageEdge> previous,
                                                         std::span<const ImageEdge> current,
                                                         const StereoRig& rig,
                                                         double odometry_rotation_deg,
                                                         const IntervalMatchParams& params,
                                                         IntervalMatchScratch scratch) noexcept;

/// Builds the zero-crossing profile of a left image from its zero crossings at one filter scale
/// (stereo/edges.hpp, any order; add_to_view_profile adds the other scales): every
/// non-horizontal crossing away from the border votes 1 at its azimuth (column_bearing_deg) and
/// its elevation (atan of the row's height over the distance from the focal point to the
/// column on the sensor), spread per `params`. `out` is overwritten. Returns the crossings that
/// voted; the others are counted in `out`. Deterministic, O(points). Errors: invalid_argument
/// for an unusable rig or parameters, or a field of view needing more than
/// ViewProfile::kMaxBins bins or kMaxChannels channels.
[[nodiscard]] Result<std::uint32_t> build_view_profile(std::span<const EdgePoint> points,
                                                       const StereoRig& rig,
                                                       const ProfileParams& params,
                                                       ViewProfile& out) noexcept;

/// Adds more crossings of the same left image (another filter scale) to a profile built by
/// build_view_profile with the same rig and parameters. Errors: invalid_argument for an
/// unusable rig or parameters, or a profile of another layout (then `out` is unchanged).
[[nodiscard]] Result<std::uint32_t> add_to_view_profile(std::span<const EdgePoint> points,
                                                        const StereoRig& rig,
                                                        const ProfileParams& params,
                                                        ViewProfile& out) noexcept;

/// What one view gives the robot-turning measurement, from the stereo matcher's run on it
/// (`stereo` after StereoMatcher::run, `scales` its MatchStats::scales): the left image's
/// significant vertical edges at the finest scale (extract_image_edges with that scale's
/// contours and disparities; `edges` is cleared first, overflow counted by it) and its
/// zero-crossing profile over every scale (build_view_profile, then add_to_view_profile).
/// No scales: no edges and an empty profile. Errors are those stages' errors.
[[nodiscard]] Result<ImageEdgeStats> build_turn_view(
    const stereo::StereoWorkspaceView& stereo, std::size_t scales, const StereoRig& rig,
    const ImageEdgeParams& edge_params, const ProfileParams& profile_params,
    VerticalEdgeScratch scratch, Bounded<ImageEdge>& edges, ViewProfile& profile) noexcept;

/// The weak profiles' match parameters: `params` with BareViewParams' acceptance tests.
[[nodiscard]] IntervalMatchParams weak_match_params(const IntervalMatchParams& params) noexcept;

/// True when a view whose zero-crossing profile is `profile` is bare (BareViewParams): fewer
/// voting crossings than params.max_crossings.
[[nodiscard]] bool is_bare_view(const ViewProfile& profile, const BareViewParams& params) noexcept;

/// The profile of a view's weak crossings: the edge stage again over the left image `left`
/// with `edges` at params.min_contrast, every scale of `edges`, each scale's crossings into
/// `points` / `contours` (cleared per scale; overflow counted there, the crossings that fit
/// still vote) and then into `out` (build_view_profile, add_to_view_profile). The filter planes
/// `stereo.edge` and the right-image maps `stereo.right_maps` are its scratch: after a matcher
/// run the left image's contours, maps and disparities stay as the matcher left them. Returns
/// the crossings that voted. Errors: invalid_argument (parameters, rig), capacity_exceeded (an
/// image larger than the workspace), and those of the profile.
[[nodiscard]] Result<std::uint32_t> build_weak_profile(
    ConstImageU8 left, const stereo::EdgeParams& edges, const BareViewParams& params,
    const stereo::StereoWorkspaceView& stereo, const StereoRig& rig,
    const ProfileParams& profile_params, Bounded<EdgePoint>& points,
    Bounded<stereo::EdgeContour>& contours, ViewProfile& out) noexcept;

/// Measures the rotation between two views from their zero-crossing profiles (built with the
/// same rig and parameters): the shift within odometry_tolerance_deg of the odometry's rotation
/// that maximises the normalised (zero-mean) correlation of the two profiles over their overlap,
/// refined by a parabola through its neighbours. The 1-D matching of the thesis' idea (features
/// of the left images in the overlap) with every zero crossing instead of the significant edges
/// only. Bounded: O(shifts x bins x channels). Errors: invalid_argument (parameters, non-finite
/// odometry, profiles of different layouts), not_found when the overlap has fewer than
/// min_overlap_points crossings, the correlation stays below min_correlation or a second shift
/// is nearly as good (measure_view_rotation_or_odometry keeps the refused match's figures).
[[nodiscard]] Result<ViewRotation> measure_view_rotation_from_profiles(
    const ViewProfile& previous, const ViewProfile& current, double odometry_rotation_deg,
    const IntervalMatchParams& params) noexcept;

/// measure_view_rotation, or the odometry's rotation when it cannot measure one: then
/// `measured` is false, `why` the reason (not_found: too few edges agree; invalid_argument: bad
/// rig, parameters, scratch, or a non-finite odometry, whose rotation is then reported as 0).
[[nodiscard]] ViewRotation measure_view_rotation_or_odometry(std::span<const ImageEdge> previous,
                                                             std::span<const ImageEdge> current,
                                                             const StereoRig& rig,
                                                             double odometry_rotation_deg,
                                                             const IntervalMatchParams& params,
                                                             IntervalMatchScratch scratch) noexcept;

/// The rotation the firmware uses for a robot turning in place: the interval match of the
/// significant vertical edges; when it finds too few, the profile match of the zero-crossing
/// profiles (when both are given); when that refuses, either view is bare and both weak
/// profiles are given, the match of the weak profiles with BareViewParams' acceptance tests;
/// when none measures, the odometry (`measured` false, `source` odometry, `why` the last reason,
/// the last refused profile match's figures kept).
[[nodiscard]] ViewRotation measure_view_rotation_or_odometry(const TurnViewFeatures& previous,
                                                             const TurnViewFeatures& current,
                                                             const StereoRig& rig,
                                                             double odometry_rotation_deg,
                                                             const IntervalMatchParams& params,
                                                             IntervalMatchScratch scratch) noexcept;

/// The same without weak profiles.
[[nodiscard]] ViewRotation measure_view_rotation_or_odometry(
    std::span<const ImageEdge> previous, std::span<const ImageEdge> current,
    const ViewProfile* previous_profile, const ViewProfile* current_profile, const StereoRig& rig,
    double odometry_rotation_deg, const IntervalMatchParams& params,
    IntervalMatchScratch scratch) noexcept;

/// Parameters of the loop closure of a robot turning in place through a full circle (2.3.5; not
/// in the thesis).
struct LoopClosureParams {
  /// What the steps of one full turn sum to, degrees: 360 for a left (counter-clockwise) turn,
  /// -360 for a right one.
  double full_turn_deg = 360.0;
  /// Every step measured: a closure residual beyond this is inconsistent (a wrong measurement;
  /// the measured steps of the rendered sequences sum to within 0.3 deg of a full turn).
  double max_residual_deg = 1.0;
  /// Some steps unmeasured: a change of an unmeasured step's odometry rotation beyond this is
  /// inconsistent (a wrong measurement, or odometry worse than the measurement's own search
  /// window, IntervalMatchParams::odometry_tolerance_deg).
  double max_correction_deg = 5.0;
  /// Every step measured and the residual within max_residual_deg: share the residual equally
  /// among the steps (the least-squares split for measurement errors of equal variance, which
  /// keeps the headings of the later views from collecting the earlier steps' errors: over
  /// trials 1-12 of the rendered turns the views' heading error max 0.480 -> 0.227 deg); false
  /// keeps the measured steps as they are.
  bool spread_measured_residual = true;
};

/// What close_turn_loop found and did.
struct LoopClosure {
  std::uint32_t steps = 0;
  std::uint32_t measured = 0;   ///< Steps with `measured` true (kept as they are).
  std::uint32_t corrected = 0;  ///< Unmeasured steps given their share of the residual.
  double measured_sum_deg = 0.0;
  /// full_turn_deg minus the sum of every step's rotation as given (measured steps and the
  /// odometry of the unmeasured ones): with every step measured, the consistency figure of the
  /// measurements; otherwise what the unmeasured steps share.
  double residual_deg = 0.0;
  /// Every step measured and spread_measured_residual: what each step was given (residual_deg
  /// / steps); 0 otherwise.
  double spread_deg = 0.0;
  /// Largest |change| made (or, when inconsistent, that would have been made) to an unmeasured
  /// step's rotation; 0 when every step is measured.
  double max_correction_deg = 0.0;
  /// False: |residual_deg| > max_residual_deg (all measured) or max_correction_deg above its
  /// limit; then no step is changed.
  bool consistent = true;
};

/// Loop closure of a robot turning in place through a full circle: `steps` are the view-to-view
/// rotations of the whole turn, the step from the last view back to the first included, so they
/// sum to full_turn_deg. The measured steps are kept; the unmeasured ones (`measured` false,
/// rotation_deg their odometry) share the remaining angle (full_turn_deg minus the measured sum)
/// in proportion to their odometry rotations: one unmeasured step becomes exact up to the sum
/// of the measurement errors, several keep the ratios of their odometry (wheel slip scales a
/// turn). Changed steps get source loop_closure (`measured` stays false). With every step
/// measured the residual is the consistency figure, and with spread_measured_residual each step
/// gets an equal share of it (sources unchanged). An inconsistent closure
/// is reported (`consistent` false) and changes nothing. O(steps), no storage. Errors:
/// invalid_argument for no steps, a non-finite rotation, bad parameters, or an unmeasured step
/// whose odometry rotation is zero or turns against full_turn_deg (no weight).
[[nodiscard]] Result<LoopClosure> close_turn_loop(std::span<ViewRotation> steps,
                                                  const LoopClosureParams& params) noexcept;

/// The step from the last view of a full turn back to the first, measured as
/// measure_view_rotation_or_odometry does (the last view as the previous one, the first view as
/// the current one). Its odometry rotation is full_turn_deg minus the
/// rotations of `steps` (the turn's steps so far), and its search window
/// odometry_tolerance_deg x sqrt(1 + the unmeasured steps among them) (at most 45 deg): their
/// odometry errors add up in that prediction. Not measured: `rotation_deg` is that prediction,
/// `measured` false (invalid_argument in `why` for non-finite steps or bad parameters).
[[nodiscard]] ViewRotation measure_closing_rotation(
    std::span<const ViewRotation> steps, const TurnViewFeatures& last,
    const TurnViewFeatures& first, const StereoRig& rig, const IntervalMatchParams& params,
    const LoopClosureParams& closure, IntervalMatchScratch scratch) noexcept;

}  // namespace marvel::core::features
