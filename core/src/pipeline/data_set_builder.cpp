// Images to floor data set: the chain of core stages (see data_set_builder.hpp).
#include "marvel/core/pipeline/data_set_builder.hpp"

#include <cmath>

namespace marvel::core::pipeline {

namespace {

bool positive_finite(double v) noexcept { return std::isfinite(v) && v > 0.0; }

// The square index of a floor position, as build_floor_data_set() assigns it.
bool same_square(double x_ft, double y_ft, double ix, double iy, double g) noexcept {
  return std::floor(x_ft / g) == ix && std::floor(y_ft / g) == iy;
}

// Moves each point of `out` (square centres) to the mean midpoint of the edges in its square.
void place_at_feature_mean(std::span<const features::VerticalEdge> edges, double g,
                           std::span<features::DataPoint> out) noexcept {
  for (features::DataPoint& p : out) {
    const double ix = std::floor(p.x_ft / g);
    const double iy = std::floor(p.y_ft / g);
    double sx = 0.0;
    double sy = 0.0;
    std::uint32_t n = 0;
    for (const features::VerticalEdge& e : edges) {
      const double x_ft = e.midpoint.x_mm / features::kMmPerFoot;
      const double y_ft = e.midpoint.y_mm / features::kMmPerFoot;
      if (!same_square(x_ft, y_ft, ix, iy, g)) continue;
      sx += x_ft;
      sy += y_ft;
      ++n;
    }
    if (n == 0) continue;  // marked by spreading only: the centre stays
    p.x_ft = sx / n;
    p.y_ft = sy / n;
  }
}

// Removes the edges whose uncertainty bounds are longer than `max_ft` (0: none); returns how many.
std::uint32_t drop_uncertain(double max_ft, Bounded<features::VerticalEdge>& edges) noexcept {
  if (!(max_ft > 0.0)) return 0;
  const double max_mm = max_ft * features::kMmPerFoot;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const features::PointBounds& b = edges[i].uncertainty;
    const double span_mm = std::hypot(b.max.x_mm - b.min.x_mm, b.max.y_mm - b.min.y_mm);
    if (span_mm > max_mm) continue;
    edges[kept++] = edges[i];
  }
  const auto removed = static_cast<std::uint32_t>(edges.size() - kept);
  edges.truncate(kept);
  return removed;
}

}  // namespace

Result<features::FloorGridStats> build_data_set(std::span<const features::VerticalEdge> edges,
                                                const features::FloorGridParams& grid,
                                                PointPosition position,
                                                std::span<features::GridCell> scratch,
                                                Bounded<features::DataPoint>& out) noexcept {
  auto stats = features::build_floor_data_set(edges, grid, scratch, out);
  if (!stats) return stats;
  if (position == PointPosition::feature_mean) {
    place_at_feature_mean(edges, grid.grid_size_ft, out.items());
  }
  return stats;
}

Result<DataSetParams> data_set_params_for(const StereoRig& rig, double grid_size_ft) noexcept {
  if (rig.image.width <= 0 || rig.image.height <= 0 || !positive_finite(rig.focal_length_mm) ||
      !positive_finite(rig.pixel_width_mm) || !positive_finite(rig.pixel_height_mm) ||
      !positive_finite(rig.baseline_mm)) {
    return std::unexpected(Error::invalid_argument);
  }
  if (!positive_finite(grid_size_ft) || grid_size_ft > 100.0) {
    return std::unexpected(Error::invalid_argument);
  }
  const double dy = rig.right_centre.y_px - rig.left_centre.y_px;
  const double dx = rig.right_centre.x_px - rig.left_centre.x_px;
  if (!std::isfinite(dy) || !std::isfinite(dx)) return std::unexpected(Error::invalid_argument);
  DataSetParams p;
  p.match.vertical_offset_px = static_cast<float>(dy);
  p.match.centre_offset_x_px = static_cast<float>(dx);
  p.grid.grid_size_ft = grid_size_ft;
  return p;
}

Result<void> DataSetBuilder::begin() noexcept {
  if (auto ok = stereo::StereoMatcher::validate(params_.edges, params_.match); !ok) return ok;
  if (!std::isfinite(params_.max_position_uncertainty_ft) ||
      params_.max_position_uncertainty_ft < 0.0) {
    return std::unexpected(Error::invalid_argument);
  }
  data_set_edges_.reset();
  data_set_.reset();
  matches_.reset();
  view_edges_.reset();
  current_ = {};
  views_ = 0;
  begun_ = true;
  return {};
}

Result<void> DataSetBuilder::match(ConstImageU8 left, ConstImageU8 right) noexcept {
  if (!begun_) return std::unexpected(Error::invalid_argument);
  current_ = {};
  matches_.reset();
  view_edges_.reset();
  auto stats = matcher_.run(left, right, stereo_, matches_);
  if (!stats) return std::unexpected(stats.error());
  current_.match = *stats;
  current_.matched_edgels = static_cast<std::uint32_t>(matches_.size());
  return {};
}

Result<void> DataSetBuilder::extract() noexcept {
  if (!begun_) return std::unexpected(Error::invalid_argument);
  auto stats = features::extract_vertical_edges(matches_.items(), rig_, params_.vertical,
                                                vertical_scratch_, view_edges_);
  if (!stats) return std::unexpected(stats.error());
  current_.vertical = *stats;
  return {};
}

Result<ViewReport> DataSetBuilder::add(double heading_deg) noexcept {
  if (!begun_) return std::unexpected(Error::invalid_argument);
  current_.uncertain_edges = drop_uncertain(params_.max_position_uncertainty_ft, view_edges_);
  auto added = features::add_view_to_data_set(view_edges_.items(), heading_deg,
                                              static_cast<std::uint16_t>(views_), data_set_edges_);
  if (!added) return std::unexpected(added.error());
  current_.vertical_edges = *added;
  current_.heading_deg = heading_deg;
  ++views_;
  return current_;
}

Result<features::FloorGridStats> DataSetBuilder::finish() noexcept {
  if (!begun_) return std::unexpected(Error::invalid_argument);
  return build_data_set(data_set_edges_.items(), params_.grid, params_.point_position, grid_cells_,
                        data_set_);
}

}  // namespace marvel::core::pipeline
