// The disparity-space stereo matcher: channels coarse to fine, planes per left contour (Ch. 3).
#include "marvel/core/stereo/matcher.hpp"

#include <cmath>

namespace marvel::core::stereo {
namespace {

/// The disparity columns of the plane in raw pixel shifts x_left - x_right (integers).
struct DisparityColumns {
  int raw_min = 0;
  int count = 0;
};

DisparityColumns columns_of(const MatchParams& m) noexcept {
  DisparityColumns c;
  c.raw_min = static_cast<int>(std::floor(m.min_disparity_px - m.centre_offset_x_px));
  const int raw_max = static_cast<int>(std::ceil(m.max_disparity_px - m.centre_offset_x_px));
  c.count = raw_max - c.raw_min + 1;
  return c;
}

/// Coarse-channel summary around pixel (x, y): the 3x3 cells around its cell.
struct CoarseSupport {
  bool any = false;
  float min_disparity = 0.0f;
  float max_disparity = 0.0f;
  float mean = 0.0f;
};

struct CoarseGrid {
  std::span<CoarseCell> cells;
  int columns = 0;
  int rows = 0;

  void clear() noexcept {
    for (CoarseCell& c : cells.first(static_cast<std::size_t>(columns * rows))) c = CoarseCell{};
  }
  void add(int x, int y, float d) noexcept {
    CoarseCell& c =
        cells[static_cast<std::size_t>((y / kCoarseCellPx) * columns + x / kCoarseCellPx)];
    if (c.count == 0) {
      c.min_disparity = d;
      c.max_disparity = d;
    } else {
      c.min_disparity = std::min(c.min_disparity, d);
      c.max_disparity = std::max(c.max_disparity, d);
    }
    c.sum_disparity += d;
    ++c.count;
  }
  [[nodiscard]] CoarseSupport around(int x, int y) const noexcept {
    CoarseSupport s;
    const int cx = x / kCoarseCellPx;
    const int cy = y / kCoarseCellPx;
    float sum = 0.0f;
    std::uint32_t n = 0;
    for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, rows - 1); ++gy) {
      for (int gx = std::max(cx - 1, 0); gx <= std::min(cx + 1, columns - 1); ++gx) {
        const CoarseCell& c = cells[static_cast<std::size_t>(gy * columns + gx)];
        if (c.count == 0) continue;
        if (!s.any) {
          s.min_disparity = c.min_disparity;
          s.max_disparity = c.max_disparity;
          s.any = true;
        } else {
          s.min_disparity = std::min(s.min_disparity, c.min_disparity);
          s.max_disparity = std::max(s.max_disparity, c.max_disparity);
        }
        sum += c.sum_disparity;
        n += c.count;
      }
    }
    if (n > 0) s.mean = sum / static_cast<float>(n);
    return s;
  }
};

void add_plane_stats(PlaneStats& a, const PlaneStats& b) noexcept {
  a.cells += b.cells;
  a.tracks += b.tracks;
  a.extensions += b.extensions;
  a.removed_figural += b.removed_figural;
  a.removed_gradient += b.removed_gradient;
  a.removed_recheck += b.removed_recheck;
  a.removed_subsumed += b.removed_subsumed;
  a.resolved_consistent += b.resolved_consistent;
  a.left_ambiguous += b.left_ambiguous;
  a.tracks_dropped += b.tracks_dropped;
  a.cells_dropped += b.cells_dropped;
  a.candidates_dropped += b.candidates_dropped;
}

/// Everything one channel's contour loop needs.
struct ChannelContext {
  const MatchParams* match = nullptr;
  PlaneParams plane;
  DisparityColumns cols;
  int dy = 0;
  int width = 0;
  int height = 0;
  ConstImageU8 right_codes;
  ConstImageF32 right_subpixel;
  bool use_coarse = false;
  float coarse_tolerance = 0.0f;
  bool is_output = false;
  std::uint32_t scale = 0;
};

/// Fills the disparity-space plane of one contour (3.3): cell (i, k) is set when the right
/// image has a crossing of the same contrast sign at column x_i - (raw_min + k) on a row within
/// +-epsilon of y_i + dy (kPlaneOnEpipolar for the row y_i + dy itself). Horizontal points get
/// empty rows.
void build_plane(const ChannelContext& cx, std::span<const EdgePoint> pts,
                 const StereoWorkspaceView& ws) noexcept {
  const int d_count = cx.cols.count;
  const int eps = cx.match->vertical_tolerance_px;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::uint8_t* cell = ws.plane.data() + i * static_cast<std::size_t>(d_count);
    for (int k = 0; k < d_count; ++k) cell[k] = 0;
    const EdgePoint& p = pts[i];
    ws.horizontal[i] = p.sign == EdgeSign::horizontal ? 1 : 0;
    if (ws.horizontal[i] != 0) continue;
    const std::uint8_t code = code_of(p.sign);
    const int base = p.x_pixel - cx.cols.raw_min;  // right column of k = 0
    const int k_lo = std::max(0, base - (cx.width - 1));
    const int k_hi = std::min(d_count - 1, base);
    for (int e = -eps; e <= eps; ++e) {
      const int yr = p.y_px + cx.dy + e;
      if (yr < 0 || yr >= cx.height) continue;
      const std::uint8_t* rrow = cx.right_codes.row(yr).data() + base;
      // 2 on the epipolar row itself, 1 on the +-epsilon rows (thinning prefers the former).
      const std::uint8_t bit = e == 0 ? kPlaneOnEpipolar : kPlaneNearEpipolar;
      for (int k = k_lo; k <= k_hi; ++k) {
        cell[k] |= static_cast<std::uint8_t>(rrow[-k] == code ? bit : 0u);
      }
    }
  }
}

/// Reported disparity (MatchedEdgel convention) of point p at plane column `column`.
float output_disparity(const ChannelContext& cx, const EdgePoint& p, float column,
                       bool interpolated) noexcept {
  const float raw = static_cast<float>(cx.cols.raw_min) + column;
  if (interpolated || p.sign == EdgeSign::horizontal) {
    return raw + (p.x_px - static_cast<float>(p.x_pixel)) + cx.match->centre_offset_x_px;
  }
  const int xr = p.x_pixel - static_cast<int>(std::lround(static_cast<double>(raw)));
  float x_right = static_cast<float>(xr);
  const std::uint8_t code = code_of(p.sign);
  const int eps = cx.match->vertical_tolerance_px;
  // The right crossing that produced the cell: nearest row first (0, -1, +1, ...).
  for (int a = 0; a <= 2 * eps; ++a) {
    const int e = (a % 2 == 0) ? a / 2 : -(a + 1) / 2;
    const int yr = p.y_px + cx.dy + e;
    if (yr < 0 || yr >= cx.height || xr < 0 || xr >= cx.width) continue;
    if (cx.right_codes(xr, yr) == code) {
      x_right += cx.right_subpixel(xr, yr);
      break;
    }
  }
  return (p.x_px - x_right) + cx.match->centre_offset_x_px;
}

}  // namespace

Result<void> StereoMatcher::validate(const EdgeParams& edges, const MatchParams& m) noexcept {
  if (auto ok = EdgeDetector::validate(edges); !ok) return ok;
  if (!std::isfinite(m.min_disparity_px) || !std::isfinite(m.max_disparity_px) ||
      !std::isfinite(m.centre_offset_x_px) || !std::isfinite(m.vertical_offset_px) ||
      m.min_disparity_px > m.max_disparity_px || m.vertical_tolerance_px < 0 ||
      m.vertical_tolerance_px > 8 || std::fabs(m.vertical_offset_px) > 1000.0f ||
      std::fabs(m.centre_offset_x_px) > 10000.0f || std::fabs(m.min_disparity_px) > 10000.0f ||
      std::fabs(m.max_disparity_px) > 10000.0f || !(m.figural_continuity_fraction >= 0.0f) ||
      m.figural_continuity_fraction > 100.0f || !(m.coarse_consistency_fraction >= 0.0f)) {
    return std::unexpected(Error::invalid_argument);
  }
  const DisparityColumns c = columns_of(m);
  if (c.count < 1 || c.count > static_cast<int>(kMaxDisparities)) {
    return std::unexpected(Error::invalid_argument);
  }
  return {};
}

Result<MatchStats> StereoMatcher::run(ConstImageU8 left, ConstImageU8 right,
                                      const StereoWorkspaceView& ws,
                                      Bounded<MatchedEdgel>& out) const noexcept {
  if (left.size() != right.size()) return std::unexpected(Error::size_mismatch);
  if (auto ok = validate(edges_, match_); !ok) return std::unexpected(ok.error());
  if (edges_.scale_count > ws.scales || ws.plane_scratch == nullptr ||
      ws.point_counts.size() < edges_.scale_count ||
      ws.contour_counts.size() < edges_.scale_count ||
      ws.plane.size() < static_cast<std::size_t>(kMaxContourLength) * kMaxDisparities ||
      ws.horizontal.size() < kMaxContourLength || ws.rows.size() < kMaxContourLength) {
    return std::unexpected(Error::capacity_exceeded);
  }
  const int width = left.width();
  const int height = left.height();
  if (width > ws.edge.response.width() || height > ws.edge.response.height() ||
      width > ws.left_maps.codes.width() || height > ws.left_maps.codes.height() ||
      width > ws.right_maps.codes.width() || height > ws.right_maps.codes.height()) {
    return std::unexpected(Error::capacity_exceeded);
  }
  const int grid_columns = (width + kCoarseCellPx - 1) / kCoarseCellPx;
  const int grid_rows = (height + kCoarseCellPx - 1) / kCoarseCellPx;
  if (ws.coarse_a.size() < static_cast<std::size_t>(grid_columns * grid_rows) ||
      ws.coarse_b.size() < static_cast<std::size_t>(grid_columns * grid_rows)) {
    return std::unexpected(Error::capacity_exceeded);
  }
  MatchStats st;
  st.scales = edges_.scale_count;
  for (std::uint32_t s = 0; s < edges_.scale_count; ++s) {
    ws.point_counts[s] = 0;
    ws.contour_counts[s] = 0;
  }
  if (left.empty()) return st;

  const EdgeDetector detector(edges_);
  CoarseGrid coarse{ws.coarse_a, grid_columns, grid_rows};
  CoarseGrid finer{ws.coarse_b, grid_columns, grid_rows};
  coarse.clear();
  ChannelContext cx;
  cx.match = &match_;
  cx.cols = columns_of(match_);
  cx.dy = static_cast<int>(std::lround(static_cast<double>(match_.vertical_offset_px)));
  cx.width = width;
  cx.height = height;
  cx.right_codes = ws.right_maps.codes;
  cx.right_subpixel = ws.right_maps.subpixel_dx;
  const auto d_count = static_cast<std::uint32_t>(cx.cols.count);

  for (std::uint32_t s = 0; s < edges_.scale_count; ++s) {
    ScaleMatchStats& ss = st.scale[s];
    Bounded<EdgePoint> points(ws.points[s]);
    Bounded<EdgeContour> contours(ws.contours[s]);
    // Steps 1-2: convolutions and zero crossings of both images at this channel.
    auto le = detector.run(left, s, ws.edge, ws.left_maps, &points, &contours);
    if (!le) return std::unexpected(le.error());
    auto re = detector.run(right, s, ws.edge, ws.right_maps, nullptr, nullptr);
    if (!re) return std::unexpected(re.error());
    ss.left_edges = *le;
    ss.right_edges = *re;
    ws.point_counts[s] = static_cast<std::uint32_t>(points.size());
    ws.contour_counts[s] = static_cast<std::uint32_t>(contours.size());
    std::span<std::uint8_t> marks = ws.marks[s];
    std::span<float> disparities = ws.disparities[s];
    for (std::size_t i = 0; i < points.size(); ++i) {
      marks[i] = 0;
      disparities[i] = kNoDisparity;
    }

    const float w = edges_.filter_width_px[s];
    cx.plane = match_.plane;
    cx.plane.figural_continuity_length =
        std::max(match_.plane.figural_continuity_length,
                 static_cast<std::uint32_t>(std::ceil(match_.figural_continuity_fraction * w)));
    ss.figural_continuity_length = cx.plane.figural_continuity_length;
    cx.use_coarse = match_.coarse_to_fine && s > 0;
    cx.coarse_tolerance =
        s > 0 ? match_.coarse_consistency_fraction * edges_.filter_width_px[s - 1] : 0.0f;
    cx.is_output = s + 1 == edges_.scale_count;
    cx.scale = s;
    finer.clear();

    // Steps 3-5: every left contour's disparity-space plane over the whole disparity range.
    for (std::size_t k = 0; k < contours.size(); ++k) {
      const EdgeContour& contour = contours[k];
      const std::span<const EdgePoint> pts =
          std::span<const EdgePoint>(points.items()).subspan(contour.first, contour.count);
      build_plane(cx, pts, ws);
      const DisparityPlane plane{ws.plane.first(pts.size() * d_count),
                                 static_cast<std::uint32_t>(pts.size()), d_count,
                                 ws.horizontal.first(pts.size())};
      auto ps = process_disparity_plane(plane, cx.plane, *ws.plane_scratch, ws.rows);
      if (!ps) return std::unexpected(ps.error());
      add_plane_stats(ss.plane, *ps);

      for (std::size_t i = 0; i < pts.size(); ++i) {
        const PlaneRow& row = ws.rows[i];
        const EdgePoint& p = pts[i];
        const std::size_t index = contour.first + i;
        std::uint8_t mark = row.marks;
        bool matched = row.state == RowState::matched;
        float d = 0.0f;
        bool interpolated = row.interpolated;
        if (matched) d = output_disparity(cx, p, row.disparity, row.interpolated);
        CoarseSupport support;
        if (cx.use_coarse) support = coarse.around(p.x_pixel, p.y_px);
        // Step 6: the coarser channel's matches around the point choose among its candidates.
        if (row.state == RowState::ambiguous && cx.use_coarse && support.any) {
          float best = 0.0f;
          bool found = false;
          for (std::uint32_t c = 0; c < row.candidate_count; ++c) {
            const float dc = output_disparity(cx, p, row.candidates[c], false);
            const float dist = std::fabs(dc - support.mean);
            if (dist <= cx.coarse_tolerance && (!found || dist < best)) {
              best = dist;
              d = dc;
              found = true;
            }
          }
          if (found) {
            matched = true;
            interpolated = false;
            ++ss.coarse_resolved;
          }
        }
        // Step 8: reject matches no coarser match around them supports.
        if (matched && cx.use_coarse && support.any &&
            (d < support.min_disparity - cx.coarse_tolerance ||
             d > support.max_disparity + cx.coarse_tolerance)) {
          matched = false;
          ++ss.coarse_rejected;
        }
        if (mark & stage_mark::matched) ++ss.after_matching;
        if (mark & stage_mark::extension) ++ss.after_extension;
        if (mark & stage_mark::figural) ++ss.after_figural;
        if (mark & stage_mark::gradient) ++ss.after_gradient;
        if (mark & stage_mark::subsumption) ++ss.after_subsumption;
        if (mark & stage_mark::consistent) ++ss.after_consistency;
        if (matched) {
          mark |= stage_mark::output;
          ++ss.output;
          disparities[index] = d;
          finer.add(p.x_pixel, p.y_px, d);
          if (cx.is_output) {
            MatchedEdgel e;
            e.x_left_px = p.x_px;
            e.y_px = p.y_px;
            e.disparity_px = d;
            e.contour = static_cast<std::uint32_t>(k);
            e.sign = p.sign;
            e.scale = static_cast<std::uint8_t>(s);
            e.interpolated = interpolated;
            if (out.push(e)) {
              ++st.matched;
            } else {
              ++st.output_dropped;
            }
          }
        }
        marks[index] = mark;
      }
    }
    // The channel just matched becomes the coarser channel of the next.
    const CoarseGrid done = finer;
    finer = coarse;
    coarse = done;
  }
  return st;
}

}  // namespace marvel::core::stereo
