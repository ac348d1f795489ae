// Model update (thesis Ch. 7, Appendix B): ages, hysteresis counts, weights, retraction, growth.
#pragma once

#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/model/model_point.hpp"

namespace marvel::core::model {

/// The weight update function W(c; t_r) of a model point (Section 7.2, Figure 7-1).
enum class WeightFunction : std::uint8_t {
  linear,       ///< Eq. 7.1: c / t_r below the rise time, 1 from it on (the thesis' main tests).
  exponential,  ///< Eq. 7.2: two joined exponentials, 0 at c = 0 and 1 from c = t_r on.
};

/// Parameters of the model update (thesis 7.2-7.3, 8.7-8.8). Defaults are the thesis' values:
/// linear weights, t_r = 4, h = 4, and the match distance equal to the smallest search radius of
/// recognition's least-squares refinement (Section 5.2: radii 3, 2, 1 grid squares).
struct UpdateParams {
  /// t_r: the number of times a point must be seen to reach full weight (1..kMaxRiseTime).
  std::uint32_t rise_time = 4;
  /// h: a point not seen in the current data set keeps its count while its age a < h and loses
  /// one count per data set once a >= h (Eq. 7.4; 0..kMaxHysteresis). With h = 0 and t_r = 1 the
  /// update replaces the model by the data.
  std::uint32_t hysteresis = 4;
  WeightFunction weight_function = WeightFunction::linear;
  /// epsilon = delta_min, in grid squares: a model point is matched by a data point closer than
  /// match_distance_squares * grid size (strictly). 1 = 1 ft at the thesis' 1 ft grid; it scales
  /// with the grid. In (0, 16].
  double match_distance_squares = 1.0;
};

inline constexpr std::uint32_t kMaxRiseTime = 1000;
inline constexpr std::uint32_t kMaxHysteresis = 1000;
/// Candidate data points kept per model point for the matching (the nearest ones; farther ones
/// are counted in UpdateStats::candidates_dropped). Data points are distinct grid squares (one
/// grid apart), so at most 4 lie closer than one grid to any point; 8 covers epsilon up to
/// sqrt(2) squares without drops.
inline constexpr std::uint32_t kMaxCandidatesPerModelPoint = 8;

/// W(c; t_r) of Eq. 7.1 or 7.2, in [0, 1]. rise_time 0 is treated as 1.
[[nodiscard]] double model_point_weight(std::uint32_t count, std::uint32_t rise_time,
                                        WeightFunction function) noexcept;

/// Whether `params` are in range (see UpdateParams). Error: invalid_argument.
[[nodiscard]] Result<void> validate(const UpdateParams& params) noexcept;

/// What an update did. Every input model point is counted in exactly one of matched, kept, faded
/// or retracted; every valid data point in matched or added, or in points_dropped if it did not
/// fit the output (existing points that did not fit are counted there too).
struct UpdateStats {
  std::uint32_t matched = 0;       ///< Model points matched by a data point (a = 0, c + 1).
  std::uint32_t kept = 0;          ///< Unmatched, within the hysteresis (a < h): unchanged count.
  std::uint32_t faded = 0;         ///< Unmatched, a >= h: count lowered, still above zero.
  std::uint32_t retracted = 0;     ///< Unmatched, a >= h, count reached zero: removed.
  std::uint32_t added = 0;         ///< Unmatched data points that were added as model points.
  std::uint32_t invalid_data = 0;  ///< Non-finite or far out-of-range data points (ignored).
  std::uint32_t candidates_dropped = 0;  ///< Candidate pairs beyond kMaxCandidatesPerModelPoint.
  std::uint32_t points_dropped = 0;      ///< Points that did not fit `out` (added ones first).
  std::uint32_t model_points = 0;        ///< Size of the updated model.
};

/// Scratch entry: one data point in the search index (a sorted list of epsilon-sized cells).
struct DataIndexEntry {
  std::int32_t cx = 0;
  std::int32_t cy = 0;
  std::uint32_t point = 0;  ///< Index into the data span.
};

/// Scratch entry: a (model point, data point) pair closer than epsilon.
struct MatchCandidate {
  double distance_sq = 0.0;
  std::uint32_t model_rank = 0;  ///< Position of the model point in canonical order.
  std::uint32_t data_rank = 0;   ///< Position of the data point in the index.
};

/// Scratch of update_model(). Sizes: data_index and data_matched >= data points; model_order and
/// model_match >= model points; candidates >= kMaxCandidatesPerModelPoint * model points.
struct UpdateScratch {
  std::span<DataIndexEntry> data_index;
  std::span<std::uint8_t> data_matched;
  std::span<std::uint32_t> model_order;
  std::span<std::uint32_t> model_match;
  std::span<MatchCandidate> candidates;
};

/// Appendix B.1: the initial model from the first data set of a room. Every valid data point
/// becomes a model point with a = 0, c = 1, weight W(1; t_r). `out` is cleared and receives the
/// points in canonical order (ascending y, then x). Non-finite data points are skipped and
/// counted. Errors: invalid_argument (params).
[[nodiscard]] Result<UpdateStats> initialize_model(std::span<const features::DataPoint> data,
                                                   const UpdateParams& params,
                                                   Bounded<ModelPoint>& out) noexcept;

/// Appendix B.2: merges a data set, already transformed into the model's frame (see
/// transform.hpp), into `model`; the new model goes to `out` (cleared first; must not alias
/// `model`), in canonical order (ascending y, then x).
///
/// Correspondence: model point m is matched by data point d if ||m - d|| < epsilon =
/// match_distance_squares * grid_size_ft; each data point matches at most one model point. As in
/// Appendix B, each model point takes its closest remaining data point; the model points are
/// taken in the order of their best pair's distance (closest pairs first; ties by canonical
/// position), which is an ordering Appendix B allows and makes the result independent of the
/// order of the model and data spans (for distinct coordinates) and bit-for-bit deterministic.
/// Then per model point: a += 1; matched: a = 0, c = min(t_r, c + 1), W = W(c); not matched and
/// a < h: unchanged; not matched and a >= h: c -= 1 and W = W(c), removed at c = 0. Unmatched
/// data points are added with a = 0, c = 1, W(1; t_r). Model point positions are not moved.
/// Data weights are not used (the thesis weighs model points only, 4.4).
///
/// Bounded time: O((n + m) log(n + m)) for n model and m data points (sorted cell index;
/// each model point looks at the 3 x 3 cells around it). If the new model does not fit `out`,
/// new data points are dropped first (counted). Errors: invalid_argument (params, grid size not
/// in (0, 100] ft, epsilon below 0.001 ft, a non-finite model point, `out` aliasing `model`),
/// capacity_exceeded (scratch too small for the input).
[[nodiscard]] Result<UpdateStats> update_model(std::span<const ModelPoint> model,
                                               std::span<const features::DataPoint> data,
                                               double grid_size_ft, const UpdateParams& params,
                                               const UpdateScratch& scratch,
                                               Bounded<ModelPoint>& out) noexcept;

/// Canonical order of model points: ascending y_ft, then x_ft (then weight, count, age).
[[nodiscard]] bool canonical_less(const ModelPoint& a, const ModelPoint& b) noexcept;

}  // namespace marvel::core::model
