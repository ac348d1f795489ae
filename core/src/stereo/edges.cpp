// Laplacian-of-Gaussian filtering, zero-crossing marking and contour linking (thesis 3.1, 3.3).
#include "marvel/core/stereo/edges.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

// The kernels pass 32-byte vectors between always-inlined helpers of internal linkage; no ABI
// boundary is crossed, so GCC's note on the AVX calling convention does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
// No multiply-add contraction (GCC's default for C++ where the target has FMA, e.g. AArch64):
// every instance computes every pixel with the same IEEE operations.
#pragma GCC optimize("fp-contract=off")

namespace marvel::core::stereo {
namespace {

constexpr int kTaps = kMaxKernelRadius + 1;
/// Gaussian support in sigmas. The Laplacian differentiates the truncation step of the
/// kernel: at 3 sigma it would be 20% of the central second-derivative tap, at 4 sigma 0.6%.
constexpr double kGaussRadiusSigmas = 4.0;

/// One-sided taps of the sampled, normalised 1-D Gaussian (symmetric, index 0 = centre) and
/// the response slope a unit step produces through the whole filter (for contrast thresholds).
struct GaussKernel {
  std::array<float, kTaps> taps{};
  int radius = 0;
  float unit_step_slope = 1.0f;
};

GaussKernel make_kernel(float width_px) noexcept {
  GaussKernel k;
  const double sigma = static_cast<double>(width_px) / (2.0 * std::sqrt(2.0));
  k.radius =
      std::clamp(static_cast<int>(std::ceil(kGaussRadiusSigmas * sigma)), 1, kMaxKernelRadius);
  std::array<double, kTaps + 1> g{};  // g[radius + 1] stays 0
  double sum = 0.0;
  for (int i = 0; i <= k.radius; ++i) {
    g[static_cast<std::size_t>(i)] = std::exp(-0.5 * i * i / (sigma * sigma));
    sum += (i == 0 ? 1.0 : 2.0) * g[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i <= k.radius; ++i) {
    g[static_cast<std::size_t>(i)] /= sum;
    k.taps[static_cast<std::size_t>(i)] = static_cast<float>(g[static_cast<std::size_t>(i)]);
  }
  // Across a vertical step the Laplacian of G * I is the second difference of the row-smoothed
  // step, i.e. the step filtered by h = D2 * g (D2 the fourth-order second difference
  // (-1, 16, -30, 16, -1) / 12; zero DC gain, taps |j| <= radius + 2). Response to a unit step
  // H(x): r(x) = sum_{j >= -x} h[|j|]; its steepest central difference is the slope of a
  // one-grey-level step.
  const auto gi = [&](int i) {
    const int a = std::min(i < 0 ? -i : i, k.radius + 1);
    return g[static_cast<std::size_t>(a)];
  };
  const auto h = [&](int j) {
    return ((16.0 * (gi(j - 1) + gi(j + 1)) - (gi(j - 2) + gi(j + 2))) - 30.0 * gi(j)) / 12.0;
  };
  const int hr = k.radius + 2;
  // h tabulated once (the step responses below sum its values, each in ascending j as before).
  std::array<double, 2 * (kMaxKernelRadius + 2) + 1> h_table{};
  for (int j = -hr; j <= hr; ++j) h_table[static_cast<std::size_t>(j + hr)] = h(j);
  auto step_response = [&](int x) {
    double r = 0.0;
    for (int j = std::max(-hr, -x); j <= hr; ++j) r += h_table[static_cast<std::size_t>(j + hr)];
    return r;
  };
  double best = 0.0;
  for (int x = -hr - 1; x <= hr + 1; ++x) {
    best = std::max(best, std::fabs(step_response(x + 1) - step_response(x - 1)) * 0.5);
  }
  k.unit_step_slope = best > 0.0 ? static_cast<float>(best) : 1.0f;
  return k;
}

/// Thresholds of the crossing classification.
struct Thresholds {
  float dead_zone;     ///< Responses within +-dead_zone count as zero.
  float min_slope_sq;  ///< Squared response slope of a min_contrast step.
  float tan_h;         ///< tan(horizontal_angle_deg).
  bool subpixel;
};

/// Candidate counts of one run, summed per row.
struct CodeCounts {
  std::uint32_t positive = 0, negative = 0, horizontal = 0, weak = 0;
};

/// A 64-pixel word of a bit plane; may alias the float row buffer the planes live in. Bit planes
/// are also written and read bytewise (byte i of a word = pixels 8i..8i+7), and the seed scan of
/// the linking finds the first marked byte of a word from its low end: little-endian words.
using BitWord = std::uint64_t __attribute__((may_alias));
static_assert(std::endian::native == std::endian::little, "the bit planes assume little-endian");

/// Words of one bit plane of a row of `width` pixels.
constexpr int bit_plane_words(int width) noexcept { return (width + 63) / 64; }
/// Words of all bit planes of a run (14 planes, each with a clear word before it, and one
/// after the last): at most 1.75 * width + 240 bytes, which the padded-row buffer always holds
/// (4 * (width + 2 * kMaxKernelRadius) bytes or more).
constexpr int bit_plane_total_words(int width) noexcept {
  return 14 * (bit_plane_words(width) + 1) + 1;
}
/// The bit planes in the padded-row buffer (free once the row pass is done), 8-byte aligned.
BitWord* bit_plane_base(std::span<float> row) noexcept {
  const auto at = reinterpret_cast<std::uintptr_t>(row.data());
  return reinterpret_cast<BitWord*>((at + 7u) & ~static_cast<std::uintptr_t>(7u));
}
static_assert(8 * bit_plane_total_words(1) + 8 <= 4 * (1 + 2 * kMaxKernelRadius));

/// Byte i of kSpreadBits[b] is bit i of b (0 or 1): eight pixels' flags from eight bits.
constexpr std::array<std::uint64_t, 256> kSpreadBits = [] {
  std::array<std::uint64_t, 256> t{};
  for (unsigned b = 0; b < 256; ++b) {
    for (unsigned i = 0; i < 8; ++i) t[b] |= static_cast<std::uint64_t>((b >> i) & 1u) << (8 * i);
  }
  return t;
}();

/// Set bits of each byte value.
constexpr std::array<std::uint8_t, 256> kByteBitCount = [] {
  std::array<std::uint8_t, 256> t{};
  for (unsigned b = 0; b < 256; ++b) {
    for (unsigned i = 0; i < 8; ++i) t[b] = static_cast<std::uint8_t>(t[b] + ((b >> i) & 1u));
  }
  return t;
}();

/// Set bits of a word (written out: the baseline instruction set has no population count, and
/// the compiler's fallback is a library call the core may not make).
constexpr std::uint32_t bit_count(std::uint64_t v) noexcept {
  v = v - ((v >> 1) & 0x5555555555555555u);
  v = (v & 0x3333333333333333u) + ((v >> 2) & 0x3333333333333333u);
  v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0fu;
  return static_cast<std::uint32_t>((v * 0x0101010101010101u) >> 56);
}
static_assert(bit_count(0) == 0 && bit_count(~std::uint64_t{0}) == 64 && bit_count(0x8001) == 2);

// The kernels, once for the baseline instruction set and, on x86-64, once for AVX2 and once for
// AVX2 with AVX-512F filter loops (chosen at run time; no fused multiply-add, so all give the
// same bytes).
namespace baseline {
#include "edges_kernels.hpp"  // NOLINT(bugprone-suspicious-include)
}  // namespace baseline
#if defined(__x86_64__)
#pragma GCC push_options
#pragma GCC target("avx2")
#define MARVEL_EDGES_AVX2 1
namespace avx2 {
#include "edges_kernels.hpp"  // NOLINT(bugprone-suspicious-include)
}  // namespace avx2
#pragma GCC target("avx512f")
#define MARVEL_EDGES_AVX512 1
namespace avx512 {
#include "edges_kernels.hpp"  // NOLINT(bugprone-suspicious-include)
}  // namespace avx512
#undef MARVEL_EDGES_AVX512
#undef MARVEL_EDGES_AVX2
#pragma GCC pop_options

/// CPUID 7.EBX bit `bit` set and the OS saving the register state `xcr0_bits` (XGETBV).
bool cpu_has(unsigned bit, std::uint32_t xcr0_bits) noexcept {
  std::uint32_t a = 0, b = 0, c = 0, d = 0;
  __asm__("cpuid" : "=a"(a), "=b"(b), "=c"(c), "=d"(d) : "a"(0u), "c"(0u));
  if (a < 7u) return false;
  __asm__("cpuid" : "=a"(a), "=b"(b), "=c"(c), "=d"(d) : "a"(1u), "c"(0u));
  const bool osxsave = ((c >> 27) & 1u) != 0u;
  const bool avx = ((c >> 28) & 1u) != 0u;
  if (!osxsave || !avx) return false;
  std::uint32_t lo = 0, hi = 0;
  __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0u));
  if ((lo & xcr0_bits) != xcr0_bits) return false;
  __asm__("cpuid" : "=a"(a), "=b"(b), "=c"(c), "=d"(d) : "a"(7u), "c"(0u));
  return ((b >> bit) & 1u) != 0u;
}
/// AVX2 (bit 5) with the YMM state saved.
bool avx2_usable() noexcept { return cpu_has(5u, 0x6u); }
/// AVX-512F (bit 16) with the opmask and ZMM state saved too.
bool avx512_usable() noexcept { return avx2_usable() && cpu_has(16u, 0xe6u); }
#endif

void filter_and_classify(ConstImageU8 image, const GaussKernel& k, float shift,
                         const EdgeScratch& s, const Thresholds& t, const EdgeMaps& m,
                         CodeCounts& n) noexcept {
#if defined(__x86_64__)
  static const bool use_avx512 = avx512_usable();
  if (use_avx512) {
    avx512::filter_and_classify(image, k, shift, s, t, m, n);
    return;
  }
  static const bool use_avx2 = avx2_usable();
  if (use_avx2) {
    avx2::filter_and_classify(image, k, shift, s, t, m, n);
    return;
  }
#endif
  baseline::filter_and_classify(image, k, shift, s, t, m, n);
}

struct Step {
  int dx;
  int dy;
};
// 4-neighbours first so chains follow thin lines, then diagonals; fixed order (deterministic).
constexpr std::array<Step, 8> kNeighbours{
    {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};

/// Links the marked pixels into 8-connected contours ordered by arc length; `pending` is 1
/// exactly where a code is set and is consumed. Seeds in raster order; from each seed two walks
/// (the first reversed), always to the first unvisited marked neighbour in kNeighbours order.
void link_contours(const EdgeMaps& maps, ImageU8 pending, std::uint32_t scale,
                   Bounded<EdgePoint>& points, Bounded<EdgeContour>& contours,
                   EdgeStats& st) noexcept {
  const int w = maps.codes.width();
  const int h = maps.codes.height();
  if (w <= 0 || h <= 0) return;
  // Plain copies of the planes' pointers and strides: the byte stores into the pending plane
  // may alias anything in memory, values held in locals they cannot.
  std::uint8_t* const pend = pending.row(0).data();
  const std::ptrdiff_t ps = pending.stride();
  const std::uint8_t* const codes = maps.codes.row(0).data();
  const std::ptrdiff_t cs = maps.codes.stride();
  const float* const subs = maps.subpixel_dx.row(0).data();
  const std::ptrdiff_t ss = maps.subpixel_dx.stride();
  const auto sc = static_cast<std::uint8_t>(scale);
  // Bit i: neighbour kNeighbours[i] of (x, y) (at m in the pending plane) is pending (one
  // branch-free load each inside the image, checked one by one on its border).
  const auto free_neighbours = [=](const std::uint8_t* m, int x, int y) -> unsigned {
    if (static_cast<unsigned>(x - 1) < static_cast<unsigned>(w - 2) &&
        static_cast<unsigned>(y - 1) < static_cast<unsigned>(h - 2)) {
      const std::uint8_t* u = m - ps;
      const std::uint8_t* d = m + ps;
      return static_cast<unsigned>(m[1] | d[0] << 1 | m[-1] << 2 | u[0] << 3 | d[1] << 4 |
                                   d[-1] << 5 | u[-1] << 6 | u[1] << 7);
    }
    unsigned bits = 0;
    for (std::size_t i = 0; i < kNeighbours.size(); ++i) {
      const int nx = x + kNeighbours[i].dx;
      const int ny = y + kNeighbours[i].dy;
      if (nx >= 0 && ny >= 0 && nx < w && ny < h && pend[ny * ps + nx] != 0) bits |= 1u << i;
    }
    return bits;
  };
  const auto make_point = [=](int x, int y, std::uint32_t id) {
    EdgePoint e;
    e.x_px = static_cast<float>(x) + subs[y * ss + x];
    e.y_px = static_cast<std::int16_t>(y);
    e.sign = static_cast<EdgeSign>(codes[y * cs + x] - 1);
    e.scale = sc;
    e.contour = id;
    e.x_pixel = static_cast<std::int16_t>(x);
    return e;
  };
  // Walk steps of kNeighbours[i]: the change of x, of y and of the pending-plane offset.
  std::array<int, 8> step_x{}, step_y{};
  std::array<std::ptrdiff_t, 8> step_at{};
  for (std::size_t i = 0; i < kNeighbours.size(); ++i) {
    step_x[i] = kNeighbours[i].dx;
    step_y[i] = kNeighbours[i].dy;
    step_at[i] = kNeighbours[i].dx + kNeighbours[i].dy * ps;
  }
  std::uint32_t kept_points = 0, kept_contours = 0, dropped_points = 0, dropped_contours = 0;
  for (int y0 = 0; y0 < h; ++y0) {
    const std::uint8_t* pending_row = pend + y0 * ps;
    for (int x0 = 0; x0 < w; ++x0) {
      // The next pending pixel from x0 on, eight bytes at a time (the row is re-read after
      // every contour, whose walk may have consumed pixels of it).
      if (x0 + 8 <= w) {
        std::uint64_t word = 0;
        std::memcpy(&word, pending_row + x0, sizeof word);
        if (word == 0) {
          x0 += 7;
          continue;
        }
        x0 += std::countr_zero(word) / 8;
      } else if (pending_row[x0] == 0) {
        continue;
      }
      const auto id = static_cast<std::uint32_t>(contours.size());
      const std::size_t start = points.size();
      pend[y0 * ps + x0] = 0;
      if (contours.full() || !points.push(make_point(x0, y0, id))) {
        // No room: the pixel is consumed and counted; its neighbours are counted as they come.
        if (contours.full()) {
          ++dropped_contours;
          points.count_dropped(1);
        }
        ++dropped_points;
        continue;
      }
      std::uint32_t count = 1;
      for (int pass = 0; pass < 2; ++pass) {
        int cx = x0;
        int cy = y0;
        std::uint8_t* at = pend + y0 * ps + x0;
        while (count < kMaxContourLength) {
          const unsigned free = free_neighbours(at, cx, cy);
          if (free == 0) break;
          const auto i = static_cast<std::size_t>(std::countr_zero(free));
          cx += step_x[i];
          cy += step_y[i];
          at += step_at[i];
          *at = 0;
          if (points.emplace(static_cast<float>(cx) + subs[cy * ss + cx],
                             static_cast<std::int16_t>(cy),
                             static_cast<EdgeSign>(codes[cy * cs + cx] - 1), sc, 0.0f, id,
                             static_cast<std::int16_t>(cx)) == nullptr) {
            ++dropped_points;
            break;
          }
          ++count;
        }
        if (pass == 0) std::reverse(points.begin() + start, points.begin() + start + count);
      }
      contours.push(EdgeContour{static_cast<std::uint32_t>(start), count, sc});
      ++kept_contours;
      kept_points += count;
    }
  }
  st.contours += kept_contours;
  st.points += kept_points;
  st.points_dropped += dropped_points;
  st.contours_dropped += dropped_contours;
}

bool covers(ImageSize need, int w, int h) noexcept { return w >= need.width && h >= need.height; }

}  // namespace

EdgeParams right_image_edge_params(const EdgeParams& left, float vertical_offset_px) noexcept {
  EdgeParams p = left;
  const double dy = static_cast<double>(vertical_offset_px);
  p.vertical_shift_px =
      std::isfinite(dy) ? static_cast<float>(dy - static_cast<double>(std::lround(dy))) : 0.0f;
  return p;
}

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
      !(p.horizontal_angle_deg < 90.0f) || !(std::fabs(p.vertical_shift_px) < 1.0f)) {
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
  const GaussKernel k = make_kernel(params_.filter_width_px[scale]);
  const EdgeScratch s{scratch.smooth_x.sub(0, 0, w, h), scratch.second_x.sub(0, 0, w, h),
                      scratch.response.sub(0, 0, w, h), scratch.visited.sub(0, 0, w, h),
                      scratch.row};
  const EdgeMaps m{maps.codes.sub(0, 0, w, h), maps.subpixel_dx.sub(0, 0, w, h)};
  const float min_slope = params_.min_contrast * k.unit_step_slope;
  const Thresholds t{// Dead zone: the response of a 0.05 grey-level step, far above float noise.
                     0.05f * k.unit_step_slope, min_slope * min_slope,
                     static_cast<float>(std::tan(static_cast<double>(params_.horizontal_angle_deg) *
                                                 3.14159265358979 / 180.0)),
                     params_.subpixel};
  CodeCounts n;
  filter_and_classify(image, k, params_.vertical_shift_px, s, t, m, n);
  st.positive = n.positive;
  st.negative = n.negative;
  st.horizontal = n.horizontal;
  st.zero_crossings = n.positive + n.negative + n.horizontal;
  st.rejected_weak = n.weak;
  if (points != nullptr && contours != nullptr) {
    link_contours(m, s.visited, scale, *points, *contours, st);
  }
  return st;
}

}  // namespace marvel::core::stereo
