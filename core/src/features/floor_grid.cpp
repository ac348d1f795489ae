// Floor data set (thesis 4.2-4.4): occupied grid squares from vertical-edge midpoints.
#include "marvel/core/features/floor_grid.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace marvel::core::features {
namespace {

constexpr double kMaxIndex = 1.0e6;  // |coordinate / grid| beyond this is out of range

bool key_less(const GridCell& a, const GridCell& b) noexcept {
  return a.iy < b.iy || (a.iy == b.iy && a.ix < b.ix);
}

// Heap sort by (iy, ix): in place, O(n log n), no recursion.
void sift_down(std::span<GridCell> c, std::size_t root, std::size_t n) noexcept {
  // Each step moves one level down: at most log2(n) steps.
  while (2 * root + 1 < n) {
    std::size_t child = 2 * root + 1;
    if (child + 1 < n && key_less(c[child], c[child + 1])) ++child;
    if (!key_less(c[root], c[child])) return;
    const GridCell t = c[root];
    c[root] = c[child];
    c[child] = t;
    root = child;
  }
}

void heap_sort(std::span<GridCell> c) noexcept {
  const std::size_t n = c.size();
  if (n < 2) return;
  for (std::size_t i = n / 2; i-- > 0;) sift_down(c, i, n);
  for (std::size_t end = n - 1; end > 0; --end) {
    const GridCell t = c[0];
    c[0] = c[end];
    c[end] = t;
    sift_down(c, 0, end);
  }
}

bool cell_of(double x_ft, double y_ft, double g, GridCell& cell) noexcept {
  const double fx = std::floor(x_ft / g);
  const double fy = std::floor(y_ft / g);
  if (!std::isfinite(fx) || !std::isfinite(fy) || std::abs(fx) > kMaxIndex ||
      std::abs(fy) > kMaxIndex) {
    return false;
  }
  cell.ix = static_cast<std::int32_t>(fx);
  cell.iy = static_cast<std::int32_t>(fy);
  return true;
}

// Adds weight w to the feature's local cell list (merging equal squares).
void add_local(std::array<GridCell, kMaxSpreadSamples>& local, std::uint32_t& n, GridCell c,
               double w) noexcept {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (local[i].ix == c.ix && local[i].iy == c.iy) {
      local[i].weight += w;
      return;
    }
  }
  if (n < kMaxSpreadSamples) {
    c.weight = w;
    local[n++] = c;
  }
}

}  // namespace

Result<FloorGridStats> build_floor_data_set(std::span<const VerticalEdge> edges,
                                            const FloorGridParams& params,
                                            std::span<GridCell> scratch,
                                            Bounded<DataPoint>& out) noexcept {
  out.clear();
  const double g = params.grid_size_ft;
  if (!std::isfinite(g) || !(g > 0.0) || g > 100.0 || scratch.empty()) {
    return std::unexpected(Error::invalid_argument);
  }
  if (params.spread_uncertain_features &&
      (params.spread_samples < 1 || params.spread_samples > kMaxSpreadSamples ||
       !std::isfinite(params.spread_threshold_squares) || params.spread_threshold_squares < 0.0 ||
       !std::isfinite(params.disparity_uncertainty_px) ||
       !(params.disparity_uncertainty_px > 0.0) || !std::isfinite(params.min_disparity_px))) {
    return std::unexpected(Error::invalid_argument);
  }

  FloorGridStats stats;
  stats.grid_size_ft = g;
  std::size_t n_cells = 0;
  const auto append = [&](GridCell c) {
    if (n_cells < scratch.size()) {
      scratch[n_cells++] = c;
    } else {
      ++stats.cells_dropped;
    }
  };

  for (const VerticalEdge& e : edges) {
    const double x_ft = e.midpoint.x_mm / kMmPerFoot;
    const double y_ft = e.midpoint.y_mm / kMmPerFoot;
    GridCell centre;
    if (!cell_of(x_ft, y_ft, g, centre)) {
      ++stats.features_invalid;
      continue;
    }
    ++stats.features;
    const double delta = e.midpoint_disparity_px;
    const double du = params.disparity_uncertainty_px;
    bool spread = false;
    if (params.spread_uncertain_features && std::isfinite(delta) && delta > 0.0) {
      // Along the viewing ray the floor position scales about the origin (the left focal point
      // is above it) as delta / (delta + u) for a disparity error u.
      const double near_scale = delta / (delta + du);
      const double far_scale = delta - du > params.min_disparity_px
                                   ? delta / (delta - du)
                                   : delta / params.min_disparity_px;
      const double r_ft = std::sqrt(x_ft * x_ft + y_ft * y_ft);
      spread = (far_scale - near_scale) * r_ft > params.spread_threshold_squares * g;
    }
    if (!spread) {
      centre.weight = 1.0;
      append(centre);
      continue;
    }
    std::array<GridCell, kMaxSpreadSamples> local{};
    std::uint32_t n_local = 0;
    double total = 0.0;
    const std::uint32_t k = params.spread_samples;
    for (std::uint32_t s = 0; s < k; ++s) {
      // Sample midpoints of k equal slices of [-du, du]; triangular weights.
      const double u = du * (-1.0 + (2.0 * s + 1.0) / static_cast<double>(k));
      const double w = 1.0 - std::abs(u) / du;
      if (!(delta + u > params.min_disparity_px) || !(w > 0.0)) continue;
      const double scale = delta / (delta + u);
      GridCell c;
      if (!cell_of(x_ft * scale, y_ft * scale, g, c)) continue;
      add_local(local, n_local, c, w);
      total += w;
    }
    if (!(total > 0.0)) {
      centre.weight = 1.0;
      append(centre);
      continue;
    }
    ++stats.features_spread;
    for (std::uint32_t i = 0; i < n_local; ++i) {
      local[i].weight /= total;
      append(local[i]);
    }
  }

  const std::span<GridCell> cells = scratch.first(n_cells);
  heap_sort(cells);
  std::size_t i = 0;
  while (i < cells.size()) {
    GridCell best = cells[i];
    std::size_t j = i + 1;
    for (; j < cells.size() && cells[j].ix == best.ix && cells[j].iy == best.iy; ++j) {
      if (cells[j].weight > best.weight) best.weight = cells[j].weight;
      ++stats.duplicates;
    }
    out.push(DataPoint{(best.ix + 0.5) * g, (best.iy + 0.5) * g, best.weight});
    i = j;
  }
  return stats;
}

}  // namespace marvel::core::features
