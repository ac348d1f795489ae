// Images to floor data set: the chain of core stages (see data_set_builder.hpp).
#include "marvel/core/pipeline/data_set_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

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

void copy_edges(const Bounded<features::ImageEdge>& from,
                Bounded<features::ImageEdge>& to) noexcept {
  to.reset();
  for (const features::ImageEdge& e : from) (void)to.push(e);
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
  const TurnParams& t = params_.turn;
  if (t.measure) {
    // Each stage checks its parameters first; empty inputs leave only that check.
    Bounded<features::ImageEdge>& none = current_image_edges_;
    none.reset();
    if (!features::extract_image_edges({}, {}, {}, rig_, t.image_edges, vertical_scratch_, none)) {
      return std::unexpected(Error::invalid_argument);
    }
    if (features::measure_view_rotation({}, {}, rig_, 0.0, t.rotation, interval_scratch_).error() !=
        Error::not_found) {
      return std::unexpected(Error::invalid_argument);
    }
    if (!features::build_view_profile({}, rig_, t.rotation.profile, current_profile_)) {
      return std::unexpected(Error::invalid_argument);
    }
    // The weak profiles' edge threshold and acceptance tests.
    stereo::EdgeParams weak = params_.edges;
    weak.min_contrast = t.rotation.bare.min_contrast;
    if (!stereo::EdgeDetector::validate(weak) ||
        !features::build_view_profile({}, rig_, features::weak_match_params(t.rotation).profile,
                                      *current_weak_.profile)) {
      return std::unexpected(Error::invalid_argument);
    }
    features::ViewRotation full{};
    full.rotation_deg = t.closure.full_turn_deg;
    if (!features::close_turn_loop(std::span<features::ViewRotation>(&full, 1), t.closure)) {
      return std::unexpected(Error::invalid_argument);
    }
  }
  data_set_edges_.reset();
  data_set_.reset();
  matches_.reset();
  view_edges_.reset();
  first_image_edges_.reset();
  previous_image_edges_.reset();
  current_image_edges_.reset();
  view_headings_.reset();
  view_rotations_.reset();
  current_ = {};
  closure_ = {};
  previous_reported_deg_ = 0.0;
  views_ = 0;
  begun_ = true;
  placed_ = false;
  for (WeakSlot* slot : {&first_weak_, &previous_weak_, &current_weak_}) {
    slot->width = 0;
    slot->height = 0;
    slot->bare = false;
    slot->built = false;
  }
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
  if (params_.turn.measure) return build_turn_view(left);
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

Result<void> DataSetBuilder::build_turn_view(ConstImageU8 left) noexcept {
  const TurnParams& t = params_.turn;
  auto edges = features::build_turn_view(stereo_, current_.match.scales, rig_, t.image_edges,
                                         t.rotation.profile, vertical_scratch_,
                                         current_image_edges_, current_profile_);
  if (!edges) return std::unexpected(edges.error());
  current_.image_edges = *edges;
  // The left image is kept: a step with a bare view needs the weak profiles of both views, and
  // the next view (or the last one, for the step back to the first) may be the bare one.
  const auto w = static_cast<std::size_t>(left.width());
  const auto h = static_cast<std::size_t>(left.height());
  if (w * h > current_weak_.pixels.size()) return std::unexpected(Error::capacity_exceeded);
  for (std::size_t y = 0; y < h; ++y) {
    const auto row = left.row(static_cast<int>(y));
    std::copy(row.begin(), row.end(),
              current_weak_.pixels.begin() + static_cast<std::ptrdiff_t>(y * w));
  }
  current_weak_.width = left.width();
  current_weak_.height = left.height();
  current_weak_.view = views_;
  current_weak_.built = false;
  current_weak_.bare = features::is_bare_view(current_profile_, t.rotation.bare);
  current_.bare_view = current_weak_.bare;
  if (views_ > 0 && (current_weak_.bare || previous_weak_.bare)) {
    auto previous = build_weak(previous_weak_);
    if (!previous) return std::unexpected(previous.error());
    auto current = build_weak(current_weak_);
    if (!current) return std::unexpected(current.error());
    current_.weak_passes = *previous + *current;
    current_.weak_crossings = current_weak_.profile->points;
  }
  return {};
}

Result<std::uint32_t> DataSetBuilder::build_weak(WeakSlot& slot) noexcept {
  if (slot.built) return 0u;
  auto image = make_view(std::span<const std::uint8_t>(slot.pixels), slot.width, slot.height);
  if (!image) return std::unexpected(image.error());
  auto weak = features::build_weak_profile(*image, params_.edges, params_.turn.rotation.bare,
                                           stereo_, rig_, params_.turn.rotation.profile,
                                           weak_points_, weak_contours_, *slot.profile);
  if (!weak) return std::unexpected(weak.error());
  slot.built = true;
  // View 0's profile, built for the first step, also serves the step back to it.
  if (slot.view == 0 && &slot != &first_weak_ && !first_weak_.built) {
    *first_weak_.profile = *slot.profile;
    first_weak_.built = true;
  }
  return 1u;
}

features::TurnViewFeatures DataSetBuilder::turn_features(const Bounded<features::ImageEdge>& edges,
                                                         const features::ViewProfile& profile,
                                                         const WeakSlot& weak) noexcept {
  return {edges.items(), &profile, weak.built ? weak.profile : nullptr};
}

void DataSetBuilder::measure_rotation(double heading_deg) noexcept {
  if (views_ == 0) {
    copy_edges(current_image_edges_, first_image_edges_);
    first_profile_ = current_profile_;
    const auto pixels = static_cast<std::ptrdiff_t>(current_weak_.width) * current_weak_.height;
    std::copy_n(current_weak_.pixels.begin(), pixels, first_weak_.pixels.begin());
    first_weak_.width = current_weak_.width;
    first_weak_.height = current_weak_.height;
    first_weak_.view = 0;
    first_weak_.bare = current_weak_.bare;
    first_weak_.built = false;  // built once a step needs it (build_weak keeps it here too)
    current_.heading_deg = 0.0;
  } else {
    current_.rotation = features::measure_view_rotation_or_odometry(
        turn_features(previous_image_edges_, previous_profile_, previous_weak_),
        turn_features(current_image_edges_, current_profile_, current_weak_), rig_,
        std::remainder(heading_deg - previous_reported_deg_, 360.0), params_.turn.rotation,
        interval_scratch_);
    (void)view_rotations_.push(current_.rotation);
    current_.heading_deg = view_headings_[views_ - 1] + current_.rotation.rotation_deg;
  }
  previous_reported_deg_ = heading_deg;
  copy_edges(current_image_edges_, previous_image_edges_);
  previous_profile_ = current_profile_;
  std::swap(previous_weak_, current_weak_);
}

Result<ViewReport> DataSetBuilder::add(double heading_deg) noexcept {
  if (!begun_ || placed_ || !std::isfinite(heading_deg)) {
    return std::unexpected(Error::invalid_argument);
  }
  if (view_headings_.full()) return std::unexpected(Error::capacity_exceeded);
  current_.uncertain_edges = drop_uncertain(params_.max_position_uncertainty_ft, view_edges_);
  current_.heading_deg = heading_deg;
  if (params_.turn.measure) measure_rotation(heading_deg);
  // In the view's own frame until finish() places the views.
  auto added = features::add_view_to_data_set(view_edges_.items(), 0.0,
                                              static_cast<std::uint16_t>(views_), data_set_edges_);
  if (!added) return std::unexpected(added.error());
  current_.vertical_edges = *added;
  (void)view_headings_.push(current_.heading_deg);
  ++views_;
  return current_;
}

void DataSetBuilder::close_loop() noexcept {
  const TurnParams& t = params_.turn;
  // The step from the last view (the previous slots) back to the first.
  if (previous_weak_.bare || first_weak_.bare) {
    // A failed weak pass leaves that view without a weak profile: the step falls back.
    (void)build_weak(previous_weak_);
    (void)build_weak(first_weak_);
  }
  (void)view_rotations_.push(features::measure_closing_rotation(
      view_rotations_.items(),
      turn_features(previous_image_edges_, previous_profile_, previous_weak_),
      turn_features(first_image_edges_, first_profile_, first_weak_), rig_, t.rotation, t.closure,
      interval_scratch_));
  auto closed = features::close_turn_loop(view_rotations_.items(), t.closure);
  if (!closed) {
    // No weight for an unmeasured step (the views do not make one turn): nothing changes.
    closure_ = {};
    closure_.steps = static_cast<std::uint32_t>(view_rotations_.size());
    closure_.consistent = false;
    return;
  }
  closure_ = *closed;
  for (std::size_t k = 1; k < view_headings_.size(); ++k) {
    view_headings_[k] = view_headings_[k - 1] + view_rotations_[k - 1].rotation_deg;
  }
}

Result<features::FloorGridStats> DataSetBuilder::finish() noexcept {
  if (!begun_) return std::unexpected(Error::invalid_argument);
  if (!placed_) {
    if (params_.turn.measure && params_.turn.close_loop && views_ >= 2) close_loop();
    for (features::VerticalEdge& e : data_set_edges_) {
      e = features::rotate_edge(e, view_headings_[e.view]);
    }
    placed_ = true;
  }
  return build_data_set(data_set_edges_.items(), params_.grid, params_.point_position, grid_cells_,
                        data_set_);
}

}  // namespace marvel::core::pipeline
