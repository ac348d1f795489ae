// Disparity-space plane of one left contour: following, validity checks, disambiguation (3.3-3.5).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/stereo/edges.hpp"

namespace marvel::core::stereo {

/// Most disparity columns of one plane (disparity search range + 1).
inline constexpr std::uint32_t kMaxDisparities = 256;
/// Most candidate cells (before thinning) of one sparse plane; more are counted as dropped.
inline constexpr std::uint32_t kMaxPlaneEntries = 65536;
/// Most candidate matched contours (tracks) of one plane; more are counted as dropped.
inline constexpr std::uint32_t kMaxPlaneTracks = 512;
/// Most cells (points of all tracks) of one plane; more are counted as dropped.
inline constexpr std::uint32_t kMaxPlaneCells = 8192;
/// Largest window half-width of the matcher's disparity updating along a contour
/// (MatchParams::disparity_smoothing_points).
inline constexpr std::uint32_t kMaxSmoothingPoints = 64;
/// Surviving candidate disparities kept per ambiguous contour point for coarse-to-fine (step 6).
inline constexpr std::uint32_t kMaxRowCandidates = 4;

/// Free parameters of the disparity-space stage (thesis 3.3.1-3.5). Units: disparity in pixels,
/// arc length in contour points ("rows" of the plane).
struct PlaneParams {
  /// c (3.3.1): largest disparity jump between successive points while following a contour.
  /// The thesis only orders it (c > g, c = h typically); 2 px is our choice.
  float contour_jump_px = 2.0f;
  /// h (3.4.1): largest disparity change per point across a horizontal section (= c, 3.4.1).
  float horizontal_extension_px = 2.0f;
  /// f (3.4.2): a matched contour needs at least this many matched (non-horizontal) points.
  std::uint32_t figural_continuity_length = 6;
  /// g (3.4.3): largest |d disparity / d arc length| of a line segment of a matched contour.
  /// The thesis only orders it (g < c, h). 0.125 px per point (one plane column per 8 contour
  /// points) was chosen on the simulated rooms and Middlebury (docs/tools/marvel-stereo.md): at
  /// 1.0 the wandering matches of weak contour pieces pass (simulated 1-px share 89.9 %,
  /// tsukuba bad-1.0 8.0 %); at 0.1 96.1 % and 3.5 %, at a lower density.
  float disparity_gradient_limit = 0.125f;
  /// Deviation allowed from the straight-line (split-and-merge) approximation (3.4.3: 2 px).
  float line_tolerance_px = 2.0f;
  /// xi (3.5.1): a subsuming match may fall this many points short of one end of the other.
  std::uint32_t subsumption_relaxation = 3;
  /// epsilon of 3.5.2: an ambiguous point takes the disparity nearest an unambiguous one of its
  /// contour only if they differ by at most this much.
  float consistent_disparity_tolerance_px = 1.0f;
};

/// Stage survivor bits of a left contour point (thesis Figs. 3-11..3-16): set when, after that
/// stage, the point has exactly one surviving match. `output` is set by the matcher after
/// coarse-to-fine disambiguation and the consistency step (3.1 steps 6, 8).
namespace stage_mark {
inline constexpr std::uint8_t matched = 1u << 0;        ///< Step 4, after thinning (3-11).
inline constexpr std::uint8_t extension = 1u << 1;      ///< Step 5-2.a (Fig. 3-12).
inline constexpr std::uint8_t figural = 1u << 2;        ///< Step 5-2.b (Fig. 3-13).
inline constexpr std::uint8_t gradient = 1u << 3;       ///< Step 5-2.c (Fig. 3-14).
inline constexpr std::uint8_t subsumption = 1u << 4;    ///< Step 5-3.a (Fig. 3-15).
inline constexpr std::uint8_t consistent = 1u << 5;     ///< Step 5-3.b (Fig. 3-16).
inline constexpr std::uint8_t output = 1u << 6;         ///< Steps 6-8 (output).
inline constexpr std::uint8_t any_candidate = 1u << 7;  ///< Had >= 1 match after thinning.
}  // namespace stage_mark

/// Plane cell flags: a match on the epipolar row itself, and one only on the +-epsilon rows.
inline constexpr std::uint8_t kPlaneNearEpipolar = 1;
inline constexpr std::uint8_t kPlaneOnEpipolar = 2;

/// One nonzero cell of a disparity-space plane row.
struct PlaneEntry {
  /// The precise disparity of the match in column units (sub-pixel: from the zero crossings'
  /// sub-pixel positions on both sides); equal to `column` when not known.
  float value = 0.0f;
  std::uint16_t column = 0;  ///< Plane column delta, 0 .. disparities - 1.
  std::uint8_t flags = 0;    ///< kPlaneOnEpipolar and/or kPlaneNearEpipolar (processing adds bits).
};

/// The disparity-space plane P(delta, i) of one left contour (3.3), stored sparsely: only its
/// nonzero cells. Row i (contour point i) holds cells[offsets[i] .. offsets[i + 1]), columns
/// strictly ascending; a cell is a match of point i at disparity column delta found on the
/// epipolar row (kPlaneOnEpipolar) or only within +-epsilon of it (kPlaneNearEpipolar).
/// `offsets` has rows + 1 entries. The caller fills it; processing thins it in place, unless
/// `thinned` says the caller has thinned every row already (3.3.1, as the plane stage does; the
/// matcher thins each row as it builds it and gives the count of cells before thinning in
/// `candidates`). `horizontal[i]` != 0 marks a horizontal left point (its row must be empty,
/// 3.3).
struct DisparityPlane {
  std::span<PlaneEntry> cells;
  std::span<std::uint32_t> offsets;
  std::uint32_t rows = 0;
  std::uint32_t disparities = 0;
  std::span<const std::uint8_t> horizontal;
  bool thinned = false;
  std::uint32_t candidates = 0;  ///< With `thinned`: the nonzero cells before thinning.
};

/// Outcome for one point of the contour.
enum class RowState : std::uint8_t {
  unmatched,  ///< No surviving match.
  matched,    ///< One disparity chosen (`disparity`).
  ambiguous,  ///< Several survive and 3.5.2 could not decide (`candidates`, for step 6).
};

struct PlaneRow {
  float disparity = 0.0f;  ///< Plane column (may be fractional on horizontal points).
  float value = 0.0f;      ///< Precise disparity in column units (PlaneEntry::value).
  RowState state = RowState::unmatched;
  bool interpolated = false;  ///< Disparity from horizontal segment extension (3.4.1).
  std::uint8_t marks = 0;     ///< stage_mark bits.
  std::uint8_t candidate_count = 0;
  std::array<float, kMaxRowCandidates> candidates{};  ///< Precise values (PlaneEntry::value).
};

/// Counters of one plane (summed over planes by the matcher).
struct PlaneStats {
  std::uint32_t candidates = 0;           ///< Nonzero cells before thinning (step 4).
  std::uint32_t cells = 0;                ///< Matched cells after thinning.
  std::uint32_t tracks = 0;               ///< Candidate matched contours from following (5-1).
  std::uint32_t extensions = 0;           ///< Horizontal segment extensions made (5-2.a).
  std::uint32_t removed_figural = 0;      ///< Matched contours shorter than f (5-2.b).
  std::uint32_t removed_gradient = 0;     ///< Segments steeper than g (5-2.c).
  std::uint32_t removed_recheck = 0;      ///< Pieces failing the figural recheck after 5-2.c.
  std::uint32_t removed_subsumed = 0;     ///< Matches subsumed by another (5-3.a).
  std::uint32_t resolved_consistent = 0;  ///< Ambiguous points resolved by 5-3.b.
  std::uint32_t left_ambiguous = 0;       ///< Ambiguous points left for step 6.
  std::uint32_t tracks_dropped = 0;       ///< Tracks that did not fit kMaxPlaneTracks.
  std::uint32_t cells_dropped = 0;        ///< Cells that did not fit kMaxPlaneCells.
  std::uint32_t candidates_dropped = 0;   ///< Row candidates beyond kMaxRowCandidates.
};

/// One candidate matched contour in the plane: rows [first_row, first_row + count), cells
/// [cell_offset, cell_offset + count) of the scratch cell pool.
struct PlaneTrack {
  std::uint32_t first_row = 0;
  std::uint32_t count = 0;
  std::uint32_t cell_offset = 0;
  std::uint32_t matched_count = 0;  ///< Cells not from horizontal extension.
  std::int32_t next = -1;           ///< Linked successor (5-2.a), -1 none.
  bool has_previous = false;
  bool removed = false;
};

struct PlaneCell {
  float disparity = 0.0f;  ///< Plane column.
  float value = 0.0f;      ///< Precise disparity, column units.
  bool interpolated = false;
  bool removed = false;
};

/// Scratch storage of the plane stage (lives in the stereo workspace; about 400 KB).
struct PlaneScratch {
  FixedVector<PlaneTrack, kMaxPlaneTracks> tracks;
  FixedVector<PlaneTrack, kMaxPlaneTracks> chains;
  FixedVector<PlaneTrack, kMaxPlaneTracks> pieces;
  FixedVector<PlaneCell, kMaxPlaneCells> track_cells;
  FixedVector<PlaneCell, kMaxPlaneCells> chain_cells;
  std::array<std::uint16_t, kMaxContourLength> coverage{};
  /// Track starts - ends per row: chains, chains passing 5-2.b, pieces (the stage marks).
  std::array<std::array<std::int32_t, 3>, kMaxContourLength + 1> coverage_delta{};
  /// The matcher's disparity updating along a contour (MatchParams::disparity_smoothing_points):
  /// a contour's measured disparities with kMaxSmoothingPoints of room on each side.
  std::array<float, kMaxContourLength + 2 * kMaxSmoothingPoints> smoothing{};
  std::array<std::uint32_t, kMaxContourLength> segment_stack{};
  std::array<std::uint32_t, kMaxContourLength> breakpoints{};
  std::array<std::uint16_t, kMaxDisparities> histogram{};
  std::array<std::uint16_t, kMaxDisparities> histogram_bins{};  ///< Nonzero bins, ascending.
  std::array<std::int32_t, kMaxContourLength> best_count{};     ///< 5-3.b per ambiguous row.
  std::array<float, kMaxContourLength> near_distance{};         ///< 5-3.b per ambiguous row.
  std::array<PlaneCell, kMaxContourLength> best_cell{};
  std::array<PlaneCell, kMaxContourLength> near_cell{};
};

/// How much of a plane process_disparity_plane checks: `all` (sizes, parameters, and every row's
/// columns ascending and in range), or `sizes` (not the rows: for a caller whose planes are
/// valid by construction, the matcher; a row out of order or range is then not detected).
enum class PlaneCheck : std::uint8_t { all, sizes };

/// Runs thesis steps 5-1 (contour following with thinning biased to least disparity
/// variation), 5-2.a-c (horizontal segment extension, figural continuity, disparity gradient
/// on split-and-merge line approximations, figural recheck) and 5-3.a-b (contour subsumption,
/// consistent disparities) on one plane; writes one PlaneRow per plane row into `rows`.
/// Work is proportional to the plane's nonzero cells, not to its area.
/// Errors: invalid_argument when the plane exceeds kMaxContourLength x kMaxDisparities, its
/// spans are too short, its rows are not strictly ascending in column or a column is out of
/// range (with PlaneCheck::all), or `rows` is shorter than plane.rows.
[[nodiscard]] Result<PlaneStats> process_disparity_plane(
    const DisparityPlane& plane, const PlaneParams& params, PlaneScratch& scratch,
    std::span<PlaneRow> rows, PlaneCheck check = PlaneCheck::all) noexcept;

}  // namespace marvel::core::stereo
