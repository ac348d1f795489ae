// Weighted floor points and a uniform-grid index over them for bounded-time nearest-point search.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "marvel/core/error.hpp"

namespace marvel::core::recognition {

/// A data or model point as recognition sees it: position (feet, in its own frame), weight
/// (data: 1 unless spread, model: W_m) and its index in the caller's input.
struct PlanePoint {
  double x_ft = 0.0;
  double y_ft = 0.0;
  double weight = 1.0;
  std::uint32_t source = 0;
};

/// Longest side of an index, in cells. A point set wider than this many cells gets larger cells.
inline constexpr std::uint32_t kIndexMaxCellsPerSide = 64;
/// Cell-table entries an index needs (one past the cell count).
inline constexpr std::size_t kIndexCellEntries =
    static_cast<std::size_t>(kIndexMaxCellsPerSide) * kIndexMaxCellsPerSide + 1;

/// The result of a nearest-point query: the point's position in points() and the squared
/// distance, or found() == false.
struct Nearest {
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::uint32_t slot = kNone;
  double distance2_ft2 = 0.0;
  [[nodiscard]] bool found() const noexcept { return slot != kNone; }
};

/// Most radii of one index with a candidate table (the thesis' schedule has three: 3, 2, 1).
inline constexpr std::size_t kMaxRadiusTables = 4;
/// Cell-table entries of the radius tables (they share one grid).
inline constexpr std::size_t kRadiusTableCellEntries = kMaxRadiusTables * kIndexCellEntries;
/// Candidate slots per indexed point a workspace reserves for its radius tables: a point is a
/// candidate of about pi (r/c)^2 + 4 r/c + 1 cells of side c per radius r, 71 in all for the
/// radii 3, 2, 1 on cells of 1.
inline constexpr std::size_t kRadiusSlotsPerPoint = 80;

/// Caller-owned storage of PointIndex::add_radius_tables(): kRadiusTableCellEntries cell starts
/// and any number of candidate slots (a table that does not fit is not built).
struct RadiusTableStorage {
  std::span<std::uint32_t> cells;
  std::span<std::uint16_t> slots;
};

/// A uniform grid over a point set (counting sort of the points into square cells). Built once
/// per point set; queries visit only the cells overlapping the query square, so a query costs
/// at most (2 ceil(r / cell) + 1)^2 cells and the points in them, never a scan of the set.
/// Storage is the caller's (spans given to build()); the index keeps pointers into it.
class PointIndex {
 public:
  /// Builds the index over `points` (copied into `sorted`, ordered by cell then input order)
  /// with cells of `cell_ft` (enlarged if the set spans more than kIndexMaxCellsPerSide cells).
  /// `cells` needs kIndexCellEntries entries. Errors: capacity_exceeded if `sorted` is too
  /// small, invalid_argument for a non-positive cell size, a short `cells` table or a point
  /// with a non-finite coordinate. An empty set gives an empty index.
  [[nodiscard]] Result<void> build(std::span<const PlanePoint> points, double cell_ft,
                                   std::span<std::uint32_t> cells,
                                   std::span<PlanePoint> sorted) noexcept;

  /// Adds, for each distinct radius of `radii_ft` (at most kMaxRadiusTables; non-positive ones
  /// and the rest are ignored), a table on a grid of cells of `cell_ft` (enlarged as in build())
  /// listing per cell the points within that radius of some position in the cell. A query of a
  /// tabled radius scans one such list instead of the cells around it; the answer is the same.
  /// Tables that do not fit `storage` are not built (tables_dropped()); indexes of more than
  /// 65535 points get none. Returns the number of tables built. build() clears them.
  std::uint32_t add_radius_tables(std::span<const double> radii_ft, double cell_ft,
                                  RadiusTableStorage storage) noexcept;

  /// A table's radius and its lists: cell c's candidates are slots[start[c], start[c + 1]).
  struct RadiusTable {
    double radius_ft = 0.0;
    const std::uint32_t* start = nullptr;
    const std::uint16_t* slots = nullptr;
  };

  /// Nearest-point queries of one radius, its table looked up once.
  class Searcher {
   public:
    /// As PointIndex::nearest() with the searcher's radius.
    [[nodiscard]] Nearest nearest(double x_ft, double y_ft) const noexcept {
      return table_ != nullptr ? index_->nearest_in_table(*table_, x_ft, y_ft)
                               : index_->nearest_in_cells(x_ft, y_ft, radius_ft_);
    }

   private:
    friend class PointIndex;
    Searcher(const PointIndex* index, const RadiusTable* table, double radius_ft) noexcept
        : index_(index), table_(table), radius_ft_(radius_ft) {}
    const PointIndex* index_;
    const RadiusTable* table_;
    double radius_ft_;
  };

  /// The searcher of `radius_ft` (valid while the index is).
  [[nodiscard]] Searcher searcher(double radius_ft) const noexcept {
    for (std::uint32_t k = 0; k < n_tables_; ++k) {
      if (tables_[k].radius_ft == radius_ft) return {this, &tables_[k], radius_ft};
    }
    return {this, nullptr, radius_ft};
  }

  /// The point nearest to (x, y) within `radius_ft` (inclusive), ties to the lowest `source`.
  [[nodiscard]] Nearest nearest(double x_ft, double y_ft, double radius_ft) const noexcept {
    return searcher(radius_ft).nearest(x_ft, y_ft);
  }

  /// Radius tables built and those that did not fit their storage.
  [[nodiscard]] std::uint32_t tables() const noexcept { return n_tables_; }
  [[nodiscard]] std::uint32_t tables_dropped() const noexcept { return tables_dropped_; }

  /// The indexed points (in cell order; `source` gives the input index).
  [[nodiscard]] std::span<const PlanePoint> points() const noexcept { return points_; }
  [[nodiscard]] double cell_ft() const noexcept { return cell_; }
  [[nodiscard]] std::uint32_t columns() const noexcept { return nx_; }
  [[nodiscard]] std::uint32_t rows() const noexcept { return ny_; }

 private:
  // Scan of the cells overlapping the query square.
  [[nodiscard]] Nearest nearest_in_cells(double x_ft, double y_ft, double radius_ft) const noexcept;
  // Scan of the candidate list of the query's table cell.
  [[nodiscard]] Nearest nearest_in_table(const RadiusTable& table, double x_ft,
                                         double y_ft) const noexcept {
    Nearest best;
    const double fx = (x_ft - tx0_) * t_inv_cell_;
    const double fy = (y_ft - ty0_) * t_inv_cell_;
    // Beyond the grid no point is within the radius (also catches NaN queries).
    if (!(fx >= 0.0 && fy >= 0.0 && fx < t_columns_ && fy < t_rows_)) return best;
    const std::uint32_t cell =
        static_cast<std::uint32_t>(fy) * tnx_ + static_cast<std::uint32_t>(fx);
    const double r2 = table.radius_ft * table.radius_ft;
    double best_d2 = r2;
    std::uint32_t best_source = 0;
    const std::uint32_t end = table.start[cell + 1];
    for (std::uint32_t k = table.start[cell]; k < end; ++k) {
      const std::uint32_t slot = table.slots[k];
      const PlanePoint& p = points_[slot];
      const double dx = p.x_ft - x_ft;
      const double dy = p.y_ft - y_ft;
      const double d2 = dx * dx + dy * dy;
      // best_d2 <= r2 throughout, so a closer point is within the radius; one comparison
      // rejects the farther points.
      if (d2 <= best_d2 && (d2 < best_d2 || !best.found() || p.source < best_source)) {
        best_d2 = d2;
        best_source = p.source;
        best.slot = slot;
      }
    }
    best.distance2_ft2 = best_d2;
    return best;
  }

  std::span<const PlanePoint> points_{};
  const std::uint32_t* cell_start_ = nullptr;
  double x0_ = 0.0;
  double y0_ = 0.0;
  double cell_ = 1.0;
  double inv_cell_ = 1.0;
  std::uint32_t nx_ = 0;
  std::uint32_t ny_ = 0;
  // The radius tables' grid: origin, cell, columns and rows (also as doubles).
  std::array<RadiusTable, kMaxRadiusTables> tables_{};
  std::uint32_t n_tables_ = 0;
  std::uint32_t tables_dropped_ = 0;
  double tx0_ = 0.0;
  double ty0_ = 0.0;
  double t_inv_cell_ = 1.0;
  double t_columns_ = 0.0;
  double t_rows_ = 0.0;
  std::uint32_t tnx_ = 0;
};

}  // namespace marvel::core::recognition
