// Storage of recognition for one capacity profile (to live in the board's static arena).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "marvel/core/bounded.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/recognition/alignment.hpp"
#include "marvel/core/recognition/lines.hpp"
#include "marvel/core/recognition/point_index.hpp"
#include "marvel/core/recognition/recognise.hpp"

namespace marvel::core::recognition {

/// All storage a Recogniser needs for profile P: data sets up to P.max_data_points, models up
/// to P.max_model_points, plus a data set buffer for combining two data sets (10.2). The owner
/// (CoreArena, a tool, a test) keeps one instance with static storage duration.
template <const CapacityProfile& P>
struct RecognitionWorkspace {
  static_assert(P.max_data_points > 0 && P.max_model_points > 0);
  static constexpr std::size_t kStaging = std::max(P.max_data_points, P.max_model_points);

  std::array<PlanePoint, kStaging> staging{};
  std::array<PlanePoint, P.max_data_points> data_points{};
  std::array<std::uint32_t, kIndexCellEntries> data_cells{};
  std::array<PlanePoint, P.max_model_points> model_points{};
  std::array<std::uint32_t, kIndexCellEntries> model_cells{};
  std::array<HoughBucket, kHoughBuckets> hough_buckets{};
  std::array<std::uint32_t, kHoughBuckets> hough_touched{};
  std::array<InitialAlignment, kMaxCorners * kMaxCorners> alignment_candidates{};
  std::array<std::uint32_t, kRadiusTableCellEntries> radius_cells{};
  static_assert(P.max_data_points <= 0xFFFFu, "radius tables hold 16-bit slots");
  std::array<std::uint16_t, kRadiusSlotsPerPoint * P.max_data_points> radius_slots{};
  std::array<Nearest, 2 * P.max_model_points> refine_hits{};
  /// Two data sets combined for a second attempt (combine_data_sets()).
  FixedVector<features::DataPoint, P.max_data_points> combined_data;

  [[nodiscard]] RecognitionScratch scratch() noexcept {
    return {staging,
            data_points,
            data_cells,
            model_points,
            model_cells,
            {hough_buckets, hough_touched},
            alignment_candidates,
            {radius_cells, radius_slots},
            refine_hits};
  }
};

}  // namespace marvel::core::recognition
