// Thinning of one disparity-space plane row (thesis 3.3.1): shared by the plane stage, which
// thins a caller's plane in place, and the matcher's plane building, which thins each row as it
// lists the row's candidate cells.
#pragma once

#include <cstdint>

#include "marvel/core/stereo/disparity_space.hpp"

namespace marvel::core::stereo::detail {

/// Thinning (3.3.1) of one plane row: each run of adjacent cells of row[0 .. count) (columns
/// strictly ascending; adjacent = columns differing by one) becomes one cell: among the run's
/// epipolar-row cells (all its cells if it has none), the one nearest the previous row's kept
/// cell within c = `jump` of the run (least disparity variation; prev[0 .. prev_count), columns
/// ascending), else the one nearest the run's centre; the first (lowest column) on ties. The
/// kept cells are written to out[0 ..) in order and their number returned. `out` may be `row`
/// itself or lie before it (a kept cell is written at or before its own index, so no unread cell
/// is overwritten); `prev` must not lie in out[0 .. count).
inline std::uint32_t thin_row(const PlaneEntry* row, std::uint32_t count, const PlaneEntry* prev,
                              std::uint32_t prev_count, int jump, PlaneEntry* out) noexcept {
  std::uint32_t written = 0;
  // The previous row's kept cells from the first one within c of the current run (runs ascend,
  // so this only moves forward).
  std::uint32_t pq = 0;
  std::uint32_t k = 0;
  while (k < count) {
    const std::uint32_t a = k;
    std::uint32_t on_count = (row[k].flags & kPlaneOnEpipolar) != 0 ? 1u : 0u;
    while (k + 1 < count && row[k + 1].column == row[k].column + 1) {
      ++k;
      on_count += (row[k].flags & kPlaneOnEpipolar) != 0 ? 1u : 0u;
    }
    const std::uint32_t b = k;
    ++k;
    const bool any_on = on_count > 0;
    const int ca = row[a].column;
    const int cb = row[b].column;
    while (pq < prev_count && prev[pq].column < ca - jump) ++pq;
    // One eligible cell (a single-cell run, or one epipolar-row cell): it is kept whatever the
    // target.
    const std::uint32_t eligible = any_on ? on_count : b - a + 1;
    std::uint32_t keep = a;
    if (eligible == 1) {
      if (any_on) {
        while ((row[keep].flags & kPlaneOnEpipolar) == 0) ++keep;
      }
      out[written++] = row[keep];
      continue;
    }
    // Target: the previous row's nearest kept cell within c, else the run centre (twice the
    // target, so the centre of an even run is exact).
    int target2 = ca + cb;
    int best = jump + 1;
    for (std::uint32_t q = pq; q < prev_count; ++q) {
      const int c = prev[q].column;
      if (c > cb + jump) break;
      const int dist = c < ca ? ca - c : (c > cb ? c - cb : 0);
      if (dist < best) {
        best = dist;
        target2 = 2 * c;
      }
    }
    int keep_dist = -1;
    for (std::uint32_t q = a; q <= b; ++q) {
      if (any_on && (row[q].flags & kPlaneOnEpipolar) == 0) continue;
      const int c2 = 2 * row[q].column;
      const int dist = c2 > target2 ? c2 - target2 : target2 - c2;
      if (keep_dist < 0 || dist < keep_dist) {
        keep_dist = dist;
        keep = q;
      }
    }
    out[written++] = row[keep];
  }
  return written;
}

/// The stage marks of thinning (Fig. 3-11) from a row's kept cells: any_candidate with one or
/// more, matched with exactly one.
constexpr std::uint8_t thinned_row_marks(std::uint32_t kept) noexcept {
  return static_cast<std::uint8_t>((kept >= 1 ? stage_mark::any_candidate : 0) |
                                   (kept == 1 ? stage_mark::matched : 0));
}

}  // namespace marvel::core::stereo::detail
