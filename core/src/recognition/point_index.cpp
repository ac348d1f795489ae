// Uniform-grid index over floor points: counting sort into cells, bounded nearest-point queries.
#include "marvel/core/recognition/point_index.hpp"

#include <algorithm>
#include <cmath>

namespace marvel::core::recognition {
namespace {

std::uint32_t clamp_cell(double v, std::uint32_t n) noexcept {
  if (!(v > 0.0)) return 0;
  const double top = static_cast<double>(n - 1);
  return v >= top ? n - 1 : static_cast<std::uint32_t>(v);
}

}  // namespace

Result<void> PointIndex::build(std::span<const PlanePoint> points, double cell_ft,
                               std::span<std::uint32_t> cells,
                               std::span<PlanePoint> sorted) noexcept {
  *this = PointIndex{};
  if (!std::isfinite(cell_ft) || !(cell_ft > 0.0) || cells.size() < kIndexCellEntries) {
    return std::unexpected(Error::invalid_argument);
  }
  if (points.size() > sorted.size()) return std::unexpected(Error::capacity_exceeded);
  if (points.empty()) {
    cells[0] = 0;
    cell_start_ = cells.data();
    return {};
  }
  double x_min = points[0].x_ft;
  double x_max = x_min;
  double y_min = points[0].y_ft;
  double y_max = y_min;
  for (const PlanePoint& p : points) {
    if (!std::isfinite(p.x_ft) || !std::isfinite(p.y_ft)) {
      return std::unexpected(Error::invalid_argument);
    }
    x_min = std::min(x_min, p.x_ft);
    x_max = std::max(x_max, p.x_ft);
    y_min = std::min(y_min, p.y_ft);
    y_max = std::max(y_max, p.y_ft);
  }
  const double extent = std::max(x_max - x_min, y_max - y_min);
  double cell = cell_ft;
  constexpr double kSide = static_cast<double>(kIndexMaxCellsPerSide);
  if (extent / cell >= kSide) cell = extent / (kSide - 1.0);
  const auto side = [&](double span_ft) {
    const double n = std::floor(span_ft / cell) + 1.0;
    return n >= kSide ? kIndexMaxCellsPerSide : static_cast<std::uint32_t>(n);
  };
  nx_ = side(x_max - x_min);
  ny_ = side(y_max - y_min);
  x0_ = x_min;
  y0_ = y_min;
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  const std::uint32_t n_cells = nx_ * ny_;
  const auto cell_of = [&](const PlanePoint& p) {
    const std::uint32_t ix = clamp_cell((p.x_ft - x0_) * inv_cell_, nx_);
    const std::uint32_t iy = clamp_cell((p.y_ft - y0_) * inv_cell_, ny_);
    return iy * nx_ + ix;
  };
  // Counting sort, stable: counts, exclusive prefix sums, placement, shift back by one cell.
  std::fill(cells.begin(), cells.begin() + n_cells + 1, 0u);
  for (const PlanePoint& p : points) ++cells[cell_of(p) + 1];
  for (std::uint32_t c = 0; c < n_cells; ++c) cells[c + 1] += cells[c];
  for (const PlanePoint& p : points) sorted[cells[cell_of(p)]++] = p;
  for (std::uint32_t c = n_cells; c > 0; --c) cells[c] = cells[c - 1];
  cells[0] = 0;
  points_ = sorted.first(points.size());
  cell_start_ = cells.data();
  return {};
}

Nearest PointIndex::nearest_in_cells(double x_ft, double y_ft, double radius_ft) const noexcept {
  Nearest best;
  if (points_.empty() || !(radius_ft >= 0.0)) return best;
  const double lx = (x_ft - radius_ft - x0_) * inv_cell_;
  const double hx = (x_ft + radius_ft - x0_) * inv_cell_;
  const double ly = (y_ft - radius_ft - y0_) * inv_cell_;
  const double hy = (y_ft + radius_ft - y0_) * inv_cell_;
  // Outside the occupied box (also catches NaN queries, whose comparisons are all false).
  if (!(hx >= 0.0 && hy >= 0.0 && lx < static_cast<double>(nx_) && ly < static_cast<double>(ny_))) {
    return best;
  }
  const std::uint32_t ix0 = clamp_cell(lx, nx_);
  const std::uint32_t ix1 = clamp_cell(hx, nx_);
  const std::uint32_t iy0 = clamp_cell(ly, ny_);
  const std::uint32_t iy1 = clamp_cell(hy, ny_);
  const double r2 = radius_ft * radius_ft;
  double best_d2 = r2;
  std::uint32_t best_source = 0;
  for (std::uint32_t iy = iy0; iy <= iy1; ++iy) {
    const std::uint32_t row = iy * nx_;
    // Cells ix0..ix1 of one row are contiguous in the sorted points.
    const std::uint32_t begin = cell_start_[row + ix0];
    const std::uint32_t end = cell_start_[row + ix1 + 1];
    for (std::uint32_t k = begin; k < end; ++k) {
      const PlanePoint& p = points_[k];
      const double dx = p.x_ft - x_ft;
      const double dy = p.y_ft - y_ft;
      const double d2 = dx * dx + dy * dy;
      if (d2 < best_d2 || (d2 == best_d2 && (!best.found() || p.source < best_source))) {
        if (d2 <= r2) {
          best_d2 = d2;
          best_source = p.source;
          best.slot = k;
        }
      }
    }
  }
  best.distance2_ft2 = best_d2;
  return best;
}

std::uint32_t PointIndex::add_radius_tables(std::span<const double> radii_ft, double cell_ft,
                                            RadiusTableStorage storage) noexcept {
  n_tables_ = 0;
  tables_dropped_ = 0;
  if (points_.empty() || points_.size() > 0xFFFFu || !std::isfinite(cell_ft) || !(cell_ft > 0.0)) {
    return 0;
  }
  // The distinct radii, in the given order.
  std::array<double, kMaxRadiusTables> radii{};
  std::size_t n_radii = 0;
  double r_max = 0.0;
  for (const double r : radii_ft) {
    if (!std::isfinite(r) || !(r > 0.0) || n_radii == kMaxRadiusTables) continue;
    if (std::find(radii.begin(), radii.begin() + n_radii, r) != radii.begin() + n_radii) continue;
    radii[n_radii++] = r;
    r_max = std::max(r_max, r);
  }
  if (n_radii == 0) return 0;
  double x_min = points_[0].x_ft;
  double x_max = x_min;
  double y_min = points_[0].y_ft;
  double y_max = y_min;
  double coord_max = 0.0;
  for (const PlanePoint& p : points_) {
    x_min = std::min(x_min, p.x_ft);
    x_max = std::max(x_max, p.x_ft);
    y_min = std::min(y_min, p.y_ft);
    y_max = std::max(y_max, p.y_ft);
    coord_max = std::max({coord_max, std::abs(p.x_ft), std::abs(p.y_ft)});
  }
  // Slack on every bound for the rounding of positions, distances and cell numbers (a few
  // units in the last place of the coordinates): a candidate too many costs a comparison, one
  // too few would change an answer.
  const double slack = 1e-9 * coord_max + 1e-6 * (r_max + cell_ft);
  // The grid covers the points' box grown by the largest radius (and the slack): a query
  // outside it has no point within any tabled radius.
  const double reach = r_max + 2.0 * slack;
  const double extent = std::max(x_max - x_min, y_max - y_min) + 2.0 * reach;
  double cell = cell_ft;
  constexpr double kSide = static_cast<double>(kIndexMaxCellsPerSide);
  if (extent / cell >= kSide - 1.0) cell = extent / (kSide - 2.0);
  const auto side = [&](double span_ft) {
    const double n = std::floor((span_ft + 2.0 * reach) / cell) + 1.0;
    return n >= kSide ? kIndexMaxCellsPerSide : static_cast<std::uint32_t>(n);
  };
  tnx_ = side(x_max - x_min);
  const std::uint32_t tny = side(y_max - y_min);
  tx0_ = x_min - reach;
  ty0_ = y_min - reach;
  t_inv_cell_ = 1.0 / cell;
  t_columns_ = static_cast<double>(tnx_);
  t_rows_ = static_cast<double>(tny);
  const std::uint32_t n_cells = tnx_ * tny;
  std::size_t used = 0;
  for (std::size_t t = 0; t < n_radii; ++t) {
    const double r = radii[t];
    const double reach_r = r + slack;
    const double reach2 = reach_r * reach_r;
    std::uint32_t* start = storage.cells.data() + t * kIndexCellEntries;
    if (storage.cells.size() < (t + 1) * kIndexCellEntries) {
      ++tables_dropped_;
      continue;
    }
    // Calls `visit(cell)` for every cell within r (and the slack) of p: per row of cells the
    // columns the disc's chord over the row spans.
    const auto for_cells = [&](const PlanePoint& p, auto&& visit) {
      const double gx = p.x_ft - tx0_;
      const double gy = p.y_ft - ty0_;
      const std::uint32_t iy0 = clamp_cell((gy - reach_r) * t_inv_cell_, tny);
      const std::uint32_t iy1 = clamp_cell((gy + reach_r) * t_inv_cell_, tny);
      for (std::uint32_t iy = iy0; iy <= iy1; ++iy) {
        const double cy0 = static_cast<double>(iy) * cell;
        const double ey = std::max({0.0, cy0 - gy, gy - (cy0 + cell)});
        const double h2 = reach2 - ey * ey;
        if (!(h2 >= 0.0)) continue;
        const double half = std::sqrt(h2);
        const std::uint32_t row = iy * tnx_;
        const std::uint32_t ix1 = row + clamp_cell((gx + half) * t_inv_cell_, tnx_);
        for (std::uint32_t c = row + clamp_cell((gx - half) * t_inv_cell_, tnx_); c <= ix1; ++c) {
          visit(c);
        }
      }
    };
    // Counting sort of (cell, slot) pairs, as in build().
    std::fill(start, start + n_cells + 1, 0u);
    for (const PlanePoint& p : points_) for_cells(p, [&](std::uint32_t c) { ++start[c + 1]; });
    for (std::uint32_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
    const std::size_t entries = start[n_cells];
    if (entries > storage.slots.size() - used) {
      ++tables_dropped_;
      continue;
    }
    std::uint16_t* slots = storage.slots.data() + used;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      for_cells(points_[k],
                [&](std::uint32_t c) { slots[start[c]++] = static_cast<std::uint16_t>(k); });
    }
    for (std::uint32_t c = n_cells; c > 0; --c) start[c] = start[c - 1];
    start[0] = 0;
    used += entries;
    tables_[n_tables_++] = {r, start, slots};
  }
  return n_tables_;
}

}  // namespace marvel::core::recognition
