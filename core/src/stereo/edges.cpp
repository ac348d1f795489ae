// Laplacian-of-Gaussian filtering, zero-crossing marking and contour linking (thesis 3.1, 3.3).
#include "marvel/core/stereo/edges.hpp"

#include <algorithm>
#include <cmath>

namespace marvel::core::stereo {
namespace {

constexpr int kTaps = kMaxKernelRadius + 1;

/// One-sided taps of the two 1-D kernels of del^2 G = G''(x)G(y) + G(x)G''(y) (symmetric,
/// index 0 = centre), and the response slope a unit step produces (for contrast thresholds).
struct LogKernels {
  std::array<float, kTaps> smooth{};
  std::array<float, kTaps> second{};
  int radius = 0;
  float unit_step_slope = 1.0f;
};

LogKernels make_kernels(float width_px) noexcept {
  LogKernels k;
  const double sigma = static_cast<double>(width_px) / (2.0 * std::sqrt(2.0));
  k.radius = std::clamp(static_cast<int>(std::ceil(3.0 * sigma)), 1, kMaxKernelRadius);
  std::array<double, kTaps> g{};
  std::array<double, kTaps> g2{};
  double sum = 0.0;
  for (int i = 0; i <= k.radius; ++i) {
    g[static_cast<std::size_t>(i)] = std::exp(-0.5 * i * i / (sigma * sigma));
    sum += (i == 0 ? 1.0 : 2.0) * g[static_cast<std::size_t>(i)];
  }
  double sum2 = 0.0;
  for (int i = 0; i <= k.radius; ++i) {
    const auto u = static_cast<std::size_t>(i);
    g[u] /= sum;
    g2[u] = (i * i / (sigma * sigma * sigma * sigma) - 1.0 / (sigma * sigma)) * g[u];
    sum2 += (i == 0 ? 1.0 : 2.0) * g2[u];
  }
  // Zero DC gain for the second-derivative kernel (flat regions respond with ~0): remove the
  // truncation residue in proportion to the Gaussian, so the tails still vanish.
  for (int i = 0; i <= k.radius; ++i) {
    const auto u = static_cast<std::size_t>(i);
    g2[u] -= sum2 * g[u];
    k.smooth[u] = static_cast<float>(g[u]);
    k.second[u] = static_cast<float>(g2[u]);
  }
  // Response to a unit vertical step H(x): r(x) = sum_{j >= -x} g2[|j|]; its steepest central
  // difference is the slope of a one-grey-level step.
  auto step_response = [&](int x) {
    double r = 0.0;
    for (int j = -k.radius; j <= k.radius; ++j) {
      if (j >= -x) r += g2[static_cast<std::size_t>(j < 0 ? -j : j)];
    }
    return r;
  };
  double best = 0.0;
  for (int x = -k.radius - 1; x <= k.radius + 1; ++x) {
    best = std::max(best, std::fabs(step_response(x + 1) - step_response(x - 1)) * 0.5);
  }
  k.unit_step_slope = best > 0.0 ? static_cast<float>(best) : 1.0f;
  return k;
}

/// Horizontal passes: smooth_x = G * I and second_x = G'' * I along each row.
void horizontal_pass(ConstImageU8 image, const LogKernels& k, const EdgeScratch& s) noexcept {
  const int w = image.width();
  const int r = k.radius;
  float* pad = s.row.data();
  for (int y = 0; y < image.height(); ++y) {
    const std::uint8_t* src = image.row(y).data();
    for (int x = 0; x < r; ++x) pad[x] = static_cast<float>(src[0]);
    for (int x = 0; x < w; ++x) pad[r + x] = static_cast<float>(src[x]);
    for (int x = 0; x < r; ++x) pad[r + w + x] = static_cast<float>(src[w - 1]);
    float* __restrict a = s.smooth_x.row(y).data();
    float* __restrict b = s.second_x.row(y).data();
    const float* __restrict c = pad + r;
    const float g0 = k.smooth[0];
    const float h0 = k.second[0];
    for (int x = 0; x < w; ++x) {
      a[x] = g0 * c[x];
      b[x] = h0 * c[x];
    }
    for (int t = 1; t <= r; ++t) {
      const float gt = k.smooth[static_cast<std::size_t>(t)];
      const float ht = k.second[static_cast<std::size_t>(t)];
      const float* __restrict lo = c - t;
      const float* __restrict hi = c + t;
      for (int x = 0; x < w; ++x) {
        const float p = lo[x] + hi[x];
        a[x] += gt * p;
        b[x] += ht * p;
      }
    }
  }
}

/// Vertical passes: response = G''_y * smooth_x + G_y * second_x.
void vertical_pass(int width, int height, const LogKernels& k, const EdgeScratch& s) noexcept {
  const int r = k.radius;
  for (int y = 0; y < height; ++y) {
    float* __restrict out = s.response.row(y).data();
    const float* __restrict a0 = s.smooth_x.row(y).data();
    const float* __restrict b0 = s.second_x.row(y).data();
    const float g0 = k.smooth[0];
    const float h0 = k.second[0];
    for (int x = 0; x < width; ++x) out[x] = h0 * a0[x] + g0 * b0[x];
    for (int t = 1; t <= r; ++t) {
      const int ym = std::max(y - t, 0);
      const int yp = std::min(y + t, height - 1);
      const float* __restrict am = s.smooth_x.row(ym).data();
      const float* __restrict ap = s.smooth_x.row(yp).data();
      const float* __restrict bm = s.second_x.row(ym).data();
      const float* __restrict bp = s.second_x.row(yp).data();
      const float gt = k.smooth[static_cast<std::size_t>(t)];
      const float ht = k.second[static_cast<std::size_t>(t)];
      for (int x = 0; x < width; ++x) out[x] += ht * (am[x] + ap[x]) + gt * (bm[x] + bp[x]);
    }
  }
}

constexpr std::uint8_t kPending = 0xFF;

/// Marks, for every sign change between 4-neighbours, the pixel nearer the crossing (smaller
/// |response|; ties to the left/upper one) as pending. Responses within +-dead_zone count as
/// zero (so the vanishing tails of an isolated edge and float noise in flat regions give no
/// crossing); a zero pixel between opposite signs is itself the crossing.
void mark_candidates(ConstImageF32 resp, ImageU8 codes, float dead_zone) noexcept {
  const int w = resp.width();
  const int h = resp.height();
  const auto cls = [dead_zone](float v) { return v > dead_zone ? 1 : (v < -dead_zone ? -1 : 0); };
  for (int y = 0; y < h; ++y) {
    std::uint8_t* c = codes.row(y).data();
    for (int x = 0; x < w; ++x) c[x] = 0;
  }
  for (int y = 0; y < h; ++y) {
    const float* r0 = resp.row(y).data();
    const float* ru = y > 0 ? resp.row(y - 1).data() : nullptr;
    const float* r1 = y + 1 < h ? resp.row(y + 1).data() : nullptr;
    std::uint8_t* c0 = codes.row(y).data();
    std::uint8_t* c1 = y + 1 < h ? codes.row(y + 1).data() : nullptr;
    for (int x = 0; x + 1 < w; ++x) {
      if (cls(r0[x]) * cls(r0[x + 1]) < 0) {
        if (std::fabs(r0[x]) <= std::fabs(r0[x + 1])) {
          c0[x] = kPending;
        } else {
          c0[x + 1] = kPending;
        }
      }
    }
    if (r1 != nullptr) {
      for (int x = 0; x < w; ++x) {
        if (cls(r0[x]) * cls(r1[x]) < 0) {
          if (std::fabs(r0[x]) <= std::fabs(r1[x])) {
            c0[x] = kPending;
          } else {
            c1[x] = kPending;
          }
        }
      }
    }
    for (int x = 0; x < w; ++x) {
      if (cls(r0[x]) != 0) continue;
      const bool across_row = x > 0 && x + 1 < w && cls(r0[x - 1]) * cls(r0[x + 1]) < 0;
      const bool across_column = ru != nullptr && r1 != nullptr && cls(ru[x]) * cls(r1[x]) < 0;
      if (across_row || across_column) c0[x] = kPending;
    }
  }
}

/// Offset from pixel x of the nearest row crossing next to it, in [-0.5, 0.5] (0 if none).
float row_crossing_offset(const float* r, int x, int w) noexcept {
  float best = 2.0f;
  if (x + 1 < w && (r[x] >= 0.0f) != (r[x + 1] >= 0.0f)) {
    const float d = r[x] - r[x + 1];
    if (d != 0.0f) best = r[x] / d;
  }
  if (x > 0 && (r[x - 1] >= 0.0f) != (r[x] >= 0.0f)) {
    const float d = r[x - 1] - r[x];
    if (d != 0.0f) {
      const float off = r[x - 1] / d - 1.0f;
      if (std::fabs(off) < std::fabs(best)) best = off;
    }
  }
  if (best > 1.5f) return 0.0f;
  return std::clamp(best, -0.5f, 0.5f);
}

/// Classifies pending pixels: contrast threshold, sign by the row slope, horizontal by angle.
void classify(ConstImageF32 resp, const EdgeParams& p, const LogKernels& k, const EdgeMaps& maps,
              EdgeStats& st) noexcept {
  const int w = resp.width();
  const int h = resp.height();
  const float min_slope = p.min_contrast * k.unit_step_slope;
  const float min_slope_sq = min_slope * min_slope;
  const auto tan_h = static_cast<float>(
      std::tan(static_cast<double>(p.horizontal_angle_deg) * 3.14159265358979 / 180.0));
  for (int y = 0; y < h; ++y) {
    const float* r = resp.row(y).data();
    const float* ru = resp.row(y > 0 ? y - 1 : 0).data();
    const float* rd = resp.row(y + 1 < h ? y + 1 : h - 1).data();
    std::uint8_t* c = maps.codes.row(y).data();
    float* sub = maps.subpixel_dx.row(y).data();
    for (int x = 0; x < w; ++x) {
      sub[x] = 0.0f;
      if (c[x] != kPending) continue;
      const float gx = 0.5f * (r[x + 1 < w ? x + 1 : w - 1] - r[x > 0 ? x - 1 : 0]);
      const float gy = 0.5f * (rd[x] - ru[x]);
      const float mag_sq = gx * gx + gy * gy;
      if (!(mag_sq >= min_slope_sq) || mag_sq == 0.0f) {
        c[x] = 0;
        ++st.rejected_weak;
        continue;
      }
      ++st.zero_crossings;
      if (std::fabs(gx) < tan_h * std::fabs(gy)) {
        c[x] = code_of(EdgeSign::horizontal);
        ++st.horizontal;
      } else if (gx < 0.0f) {
        // Response falling from + to - along the row: dark-to-bright (see EdgeSign).
        c[x] = code_of(EdgeSign::positive);
        ++st.positive;
        if (p.subpixel) sub[x] = row_crossing_offset(r, x, w);
      } else {
        c[x] = code_of(EdgeSign::negative);
        ++st.negative;
        if (p.subpixel) sub[x] = row_crossing_offset(r, x, w);
      }
    }
  }
}

struct Step {
  int dx;
  int dy;
};
// 4-neighbours first so chains follow thin lines, then diagonals; fixed order (deterministic).
constexpr std::array<Step, 8> kNeighbours{
    {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};

/// Links the marked pixels into 8-connected contours ordered by arc length.
void link_contours(const EdgeMaps& maps, ImageU8 visited, std::uint32_t scale,
                   Bounded<EdgePoint>& points, Bounded<EdgeContour>& contours,
                   EdgeStats& st) noexcept {
  const int w = maps.codes.width();
  const int h = maps.codes.height();
  for (int y = 0; y < h; ++y) {
    std::uint8_t* v = visited.row(y).data();
    for (int x = 0; x < w; ++x) v[x] = 0;
  }
  auto marked = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && maps.codes(x, y) != 0 && visited(x, y) == 0;
  };
  auto make_point = [&](int x, int y, std::uint32_t id) {
    EdgePoint e;
    e.x_px = static_cast<float>(x) + maps.subpixel_dx(x, y);
    e.y_px = static_cast<std::int16_t>(y);
    e.sign = static_cast<EdgeSign>(maps.codes(x, y) - 1);
    e.scale = static_cast<std::uint8_t>(scale);
    e.contour = id;
    e.x_pixel = static_cast<std::int16_t>(x);
    return e;
  };
  for (int y0 = 0; y0 < h; ++y0) {
    for (int x0 = 0; x0 < w; ++x0) {
      if (!marked(x0, y0)) continue;
      const auto id = static_cast<std::uint32_t>(contours.size());
      const std::size_t start = points.size();
      visited(x0, y0) = 1;
      if (contours.full() || !points.push(make_point(x0, y0, id))) {
        // No room: the pixel is consumed and counted; its neighbours are counted as they come.
        if (contours.full()) {
          ++st.contours_dropped;
          points.count_dropped(1);
        }
        ++st.points_dropped;
        continue;
      }
      std::uint32_t count = 1;
      // Two walks from the seed: the first (reversed afterwards) and the second direction.
      for (int pass = 0; pass < 2; ++pass) {
        int cx = x0;
        int cy = y0;
        while (count < kMaxContourLength) {
          bool moved = false;
          for (const Step& s : kNeighbours) {
            const int nx = cx + s.dx;
            const int ny = cy + s.dy;
            if (!marked(nx, ny)) continue;
            visited(nx, ny) = 1;
            if (!points.push(make_point(nx, ny, id))) {
              ++st.points_dropped;
              break;
            }
            ++count;
            cx = nx;
            cy = ny;
            moved = true;
            break;
          }
          if (!moved) break;
        }
        if (pass == 0) std::reverse(points.begin() + start, points.begin() + start + count);
      }
      contours.push(
          EdgeContour{static_cast<std::uint32_t>(start), count, static_cast<std::uint8_t>(scale)});
      ++st.contours;
      st.points += count;
    }
  }
}

bool covers(ImageSize need, int w, int h) noexcept { return w >= need.width && h >= need.height; }

}  // namespace

Result<void> EdgeDetector::validate(const EdgeParams& p) noexcept {
  if (p.scale_count < 1 || p.scale_count > kMaxEdgeScales) {
    return std::unexpected(Error::invalid_argument);
  }
  const float max_w = 2.0f * std::sqrt(2.0f) * static_cast<float>(kMaxKernelRadius) / 3.0f;
  for (std::uint32_t i = 0; i < p.scale_count; ++i) {
    const float w = p.filter_width_px[i];
    if (!(w > 0.0f) || w > max_w) return std::unexpected(Error::invalid_argument);
    if (i > 0 && !(w < p.filter_width_px[i - 1])) return std::unexpected(Error::invalid_argument);
  }
  if (!(p.min_contrast >= 0.0f) || !(p.horizontal_angle_deg >= 0.0f) ||
      !(p.horizontal_angle_deg < 90.0f)) {
    return std::unexpected(Error::invalid_argument);
  }
  return {};
}

Result<EdgeStats> EdgeDetector::run(ConstImageU8 image, std::uint32_t scale,
                                    const EdgeScratch& scratch, const EdgeMaps& maps,
                                    Bounded<EdgePoint>* points,
                                    Bounded<EdgeContour>* contours) const noexcept {
  if (auto ok = validate(params_); !ok) return std::unexpected(ok.error());
  if (scale >= params_.scale_count) return std::unexpected(Error::invalid_argument);
  EdgeStats st;
  if (image.empty()) return st;
  const ImageSize sz = image.size();
  const int w = sz.width;
  const int h = sz.height;
  if (!covers(sz, scratch.smooth_x.width(), scratch.smooth_x.height()) ||
      !covers(sz, scratch.second_x.width(), scratch.second_x.height()) ||
      !covers(sz, scratch.response.width(), scratch.response.height()) ||
      !covers(sz, scratch.visited.width(), scratch.visited.height()) ||
      !covers(sz, maps.codes.width(), maps.codes.height()) ||
      !covers(sz, maps.subpixel_dx.width(), maps.subpixel_dx.height()) ||
      scratch.row.size() < static_cast<std::size_t>(std::max(w, h) + 2 * kMaxKernelRadius)) {
    return std::unexpected(Error::capacity_exceeded);
  }
  const LogKernels k = make_kernels(params_.filter_width_px[scale]);
  const EdgeScratch s{scratch.smooth_x.sub(0, 0, w, h), scratch.second_x.sub(0, 0, w, h),
                      scratch.response.sub(0, 0, w, h), scratch.visited.sub(0, 0, w, h),
                      scratch.row};
  const EdgeMaps m{maps.codes.sub(0, 0, w, h), maps.subpixel_dx.sub(0, 0, w, h)};
  horizontal_pass(image, k, s);
  vertical_pass(w, h, k, s);
  // Dead zone: the response of a 0.05 grey-level step, far above float noise.
  mark_candidates(s.response, m.codes, 0.05f * k.unit_step_slope);
  classify(s.response, params_, k, m, st);
  if (points != nullptr && contours != nullptr) {
    link_contours(m, s.visited, scale, *points, *contours, st);
  }
  return st;
}

}  // namespace marvel::core::stereo
