// Weighted least-squares refinement of an alignment about the operating point (thesis 5.2, App. A).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "marvel/core/recognition/params.hpp"
#include "marvel/core/recognition/point_index.hpp"
#include "marvel/core/recognition/transform2.hpp"

namespace marvel::core::recognition {

/// Why the iteration at one search radius stopped.
enum class StopReason : std::uint8_t {
  variance_small,         ///< S^2 < delta_1.
  variance_change_small,  ///< S^2 decreased by less than delta_2.
  variance_rose,          ///< S^2 increased: the update was undone and the iteration stopped.
  iteration_limit,        ///< max_iterations_per_radius updates without meeting a test.
  degenerate,             ///< Fewer than two matches or a singular normal matrix.
};
inline constexpr std::size_t kStopReasonCount = 5;

[[nodiscard]] std::string_view to_string(StopReason reason) noexcept;

/// One matching pass: every model point transformed, its nearest data point within the radius.
struct MatchSums {
  double matched_weight = 0.0;  ///< Sum of the weights of the matched model points.
  std::uint32_t matched = 0;    ///< Matched model points (n).
  double weighted_sq = 0.0;     ///< Sum of w_i |d_i - m^_i|^2.
  /// S^2 = weighted_sq / (n - 1) (App. A); +infinity for n < 2.
  [[nodiscard]] double variance_ft2() const noexcept;
};

/// Matches the model (in its own frame) transformed by `model_to_data` against the data index.
[[nodiscard]] MatchSums match_model(std::span<const PlanePoint> model, const PointIndex& data,
                                    const Transform2& model_to_data, double radius_ft) noexcept;

/// The data points with a model point within `radius_ft` (the data side of the recognition test):
/// each data point is taken into the model frame and looked up in the model's index.
[[nodiscard]] std::uint32_t count_matched_data(std::span<const PlanePoint> data,
                                               const PointIndex& model,
                                               const Transform2& model_to_data,
                                               double radius_ft) noexcept;

/// One least-squares update (App. A) from the matches of `model_to_data` at `radius_ft`:
/// Delta t = (J^T W J)^-1 J^T W (d - m^) with J the Jacobian of the transformed model points in
/// (x, y, theta) at the operating point. (App. A writes h = m^ - d with the opposite sign
/// convention for the update.) Returns false (and leaves `next` unchanged) for fewer than two
/// matches or a singular normal matrix. `sums` receives the pass's matches.
bool least_squares_step(std::span<const PlanePoint> model, const PointIndex& data,
                        const Transform2& model_to_data, double radius_ft, Transform2& next,
                        MatchSums& sums) noexcept;

/// The iteration at one radius.
struct RadiusPass {
  double radius_ft = 0.0;
  std::uint32_t updates = 0;  ///< Least-squares updates accepted.
  StopReason stop = StopReason::variance_small;
  double variance_ft2 = 0.0;  ///< S^2 of the accepted transform at this radius.
  MatchSums sums{};           ///< Its matches.
};

/// The refinement of one initial alignment.
struct Refinement {
  Transform2 model_to_data{};   ///< The transform at the smallest radius (or the initial one if
                                ///< rejected early).
  bool rejected_early = false;  ///< Under early_reject_model_fraction at the largest radius.
  double initial_matched_weight = 0.0;  ///< Of the initial alignment at the largest radius.
  std::array<RadiusPass, kMaxSearchRadii> passes{};
  std::uint32_t pass_count = 0;
  std::uint32_t updates = 0;  ///< Over all radii.
};

/// Refines `initial` (5.2, App. A): for each search radius, largest first, all matches are found
/// with the current transform before each update; after each update the new S^2 is compared:
/// the iteration at that radius stops when S^2 < delta_1 or S^2 fell by less than delta_2 (the
/// update is kept), or S^2 rose (the update is undone), or after max_iterations_per_radius
/// updates. Before refinement the initial alignment must match at least
/// early_reject_model_fraction of `model_total_weight` at the largest radius. `params` must have
/// passed validate(). Bounded: at most search_radius_count x (max_iterations_per_radius + 1)
/// matching passes over the model.
[[nodiscard]] Refinement refine_alignment(std::span<const PlanePoint> model,
                                          double model_total_weight, const PointIndex& data,
                                          const Transform2& initial,
                                          const RecognitionParams& params) noexcept;

/// As above, with `hits` (at least 2 model.size() entries, else unused) keeping each model
/// point's nearest data point of the current transform: the first pass at a smaller radius then
/// takes its matches from those of the larger one (the nearest point within r is the nearest
/// within R > r when it is within r) instead of searching again. Same result.
[[nodiscard]] Refinement refine_alignment(std::span<const PlanePoint> model,
                                          double model_total_weight, const PointIndex& data,
                                          const Transform2& initial,
                                          const RecognitionParams& params,
                                          std::span<Nearest> hits) noexcept;

}  // namespace marvel::core::recognition
