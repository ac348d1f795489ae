// The disparity-space stereo matcher: channels coarse to fine, planes per left contour (Ch. 3).
#include "marvel/core/stereo/matcher.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "disparity_thinning.hpp"  // NOLINT(bugprone-suspicious-include)

namespace marvel::core::stereo {
namespace {

/// std::lround of a float (halves away from zero), inline: exact, since a float plus 0.5 is
/// exact in double.
constexpr long round_to_long(float v) noexcept {
  const double x = static_cast<double>(v);
  return x >= 0.0 ? static_cast<long>(x + 0.5) : -static_cast<long>(0.5 - x);
}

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

/// One channel's matches summarised by kCoarseCellPx cells (written by the channel, read by the
/// next finer one).
struct CoarseGrid {
  std::span<CoarseCell> cells;
  int columns = 0;
  int rows = 0;

  void clear() noexcept {
    for (CoarseCell& c : cells.first(static_cast<std::size_t>(columns * rows))) c = CoarseCell{};
  }
  [[nodiscard]] std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>((y / kCoarseCellPx) * columns + x / kCoarseCellPx);
  }
  /// Adds a match; it joins the first cluster it lies within `merge_px` of, else starts one,
  /// else (all kCoarseClusters in use) widens the nearest cluster to include it.
  void add(int x, int y, float d, float merge_px) noexcept {
    CoarseCell& c = cells[index(x, y)];
    if (c.count == 0) {
      c.min_disparity = d;
      c.max_disparity = d;
    } else {
      c.min_disparity = std::min(c.min_disparity, d);
      c.max_disparity = std::max(c.max_disparity, d);
    }
    c.sum_disparity += d;
    ++c.count;
    std::uint32_t nearest = 0;
    float nearest_gap = std::numeric_limits<float>::max();
    for (std::uint32_t k = 0; k < c.clusters; ++k) {
      const float gap = d < c.cluster_min[k]   ? c.cluster_min[k] - d
                        : d > c.cluster_max[k] ? d - c.cluster_max[k]
                                               : 0.0f;
      if (gap < nearest_gap) {
        nearest_gap = gap;
        nearest = k;
      }
    }
    if (c.clusters < kCoarseClusters && nearest_gap > merge_px) {
      c.cluster_min[c.clusters] = d;
      c.cluster_max[c.clusters] = d;
      ++c.clusters;
      return;
    }
    c.cluster_min[nearest] = std::min(c.cluster_min[nearest], d);
    c.cluster_max[nearest] = std::max(c.cluster_max[nearest], d);
  }
  /// True when a match of the 3x3 cells around pixel (x, y) lies within `tol` of d.
  [[nodiscard]] bool near(int x, int y, float d, float tol) const noexcept {
    const int cx = x / kCoarseCellPx;
    const int cy = y / kCoarseCellPx;
    const auto in_cell = [&](int gx, int gy) {
      const CoarseCell& c = cells[static_cast<std::size_t>(gy * columns + gx)];
      for (std::uint32_t k = 0; k < c.clusters; ++k) {
        if (d >= c.cluster_min[k] - tol && d <= c.cluster_max[k] + tol) return true;
      }
      return false;
    };
    // The point's own cell first (where a supporting match most often lies), then the others.
    if (in_cell(cx, cy)) return true;
    for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, rows - 1); ++gy) {
      for (int gx = std::max(cx - 1, 0); gx <= std::min(cx + 1, columns - 1); ++gx) {
        if ((gx != cx || gy != cy) && in_cell(gx, gy)) return true;
      }
    }
    return false;
  }
  /// `out` cell (cx, cy) = the summary of the 3x3 cells around (cx, cy) (same grid size).
  void summarise_around(std::span<CoarseSummary> out) const noexcept {
    // Without branches on the cells' emptiness (unpredictable): an empty cell adds its +0 sum
    // and zero count, which change no sum (a sum from +0 is never -0), and the infinities,
    // which change no minimum or maximum; so the results are those of visiting only the
    // non-empty cells in the same order.
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int cy = 0; cy < rows; ++cy) {
      for (int cx = 0; cx < columns; ++cx) {
        float lo = kInf;
        float hi = -kInf;
        float sum = 0.0f;
        std::uint32_t count = 0;
        for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, rows - 1); ++gy) {
          for (int gx = std::max(cx - 1, 0); gx <= std::min(cx + 1, columns - 1); ++gx) {
            const CoarseCell& c = cells[static_cast<std::size_t>(gy * columns + gx)];
            const bool any = c.count != 0;
            lo = std::min(lo, any ? c.min_disparity : kInf);
            hi = std::max(hi, any ? c.max_disparity : -kInf);
            sum += c.sum_disparity;
            count += c.count;
          }
        }
        CoarseSummary s;
        if (count != 0) {
          s.min_disparity = lo;
          s.max_disparity = hi;
        }
        s.sum_disparity = sum;
        s.count = count;
        out[static_cast<std::size_t>(cy * columns + cx)] = s;
      }
    }
  }
};

/// The 3x3-cell summaries of the coarser channel (CoarseGrid::summarise_around).
struct SupportGrid {
  std::span<const CoarseSummary> cells;
  int columns = 0;

  /// The support around pixel (x, y).
  [[nodiscard]] CoarseSupport at(int x, int y) const noexcept {
    const CoarseSummary& c =
        cells[static_cast<std::size_t>((y / kCoarseCellPx) * columns + x / kCoarseCellPx)];
    CoarseSupport s;
    if (c.count == 0) return s;
    s.any = true;
    s.min_disparity = c.min_disparity;
    s.max_disparity = c.max_disparity;
    s.mean = c.sum_disparity / static_cast<float>(c.count);
    return s;
  }
};

void add_plane_stats(PlaneStats& a, const PlaneStats& b) noexcept {
  a.candidates += b.candidates;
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
  int eps = 0;                      ///< epsilon, rows.
  const EdgeMaps* right = nullptr;  ///< The right image's maps of the channel (sub-pixel x).
  /// Row offsets of the band in order of preference: 0, -1, +1, -2, +2, ...
  std::array<int, 2 * kMaxVerticalTolerance + 1> order{};
  int jump = 0;  ///< c in whole columns (thinning, 3.3.1).
  bool use_coarse = false;
  float coarse_tolerance = 0.0f;
  bool is_output = false;
  std::uint32_t scale = 0;
  float contrast_half_width = 1.0f;  ///< sigma of the channel's filter, pixels.
};

constexpr std::size_t sign_index(EdgeSign s) noexcept { return s == EdgeSign::positive ? 0 : 1; }

/// 64-bit words of one row of a crossing bit map of `width` pixels.
constexpr int row_words(int width) noexcept { return (width + 63) / 64; }

/// Marks the right image's positive and negative crossings of each row in the bit maps RP and
/// RN of 3.3: bit x of words [(2y + sign) * row_words(width), ...) of ws.right_bits.
void mark_right_crossings(const EdgeMaps& maps, int width, int height, int eps,
                          const StereoWorkspaceView& ws) noexcept {
  const int words = row_words(width);
  const std::uint8_t positive = code_of(EdgeSign::positive);
  const std::uint8_t negative = code_of(EdgeSign::negative);
  constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
  constexpr std::uint64_t kOnes = 0x0101010101010101ull;
  // Bit 7 of each byte -> 8 packed bits (byte k -> bit k): exact, the partial products do not
  // overlap.
  constexpr std::uint64_t kGather = 0x0102040810204080ull;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* codes = maps.codes.row(y).data();
    std::uint64_t* pos = ws.right_bits.data() + static_cast<std::size_t>(2 * y * words);
    std::uint64_t* neg = pos + words;
    for (int w = 0; w < words; ++w) {
      pos[w] = 0;
      neg[w] = 0;
    }
    int x = 0;
#if defined(__SSE2__)
    // 16 pixels at a time: byte compares, then one bit per byte.
    const __m128i want_pos = _mm_set1_epi8(static_cast<char>(positive));
    const __m128i want_neg = _mm_set1_epi8(static_cast<char>(negative));
    for (; x + 16 <= width; x += 16) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(codes + x));
      const auto p16 = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, want_pos)));
      const auto n16 = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, want_neg)));
      // x % 64 is a multiple of 16, so the 16 bits stay in one word.
      pos[x / 64] |= static_cast<std::uint64_t>(p16) << (x % 64);
      neg[x / 64] |= static_cast<std::uint64_t>(n16) << (x % 64);
    }
#endif
    // 8 pixels at a time: the bytes equal to a code as bit 7 of each byte (exact, no carries).
    for (; x + 8 <= width; x += 8) {
      std::uint64_t word = 0;
      std::memcpy(&word, codes + x, sizeof word);
      const auto bits_of = [&](std::uint8_t want) {
        const std::uint64_t v = word ^ (kOnes * want);
        const std::uint64_t hits = ~(((v & kLow7) + kLow7) | v | kLow7);
        return ((hits >> 7) * kGather) >> 56;
      };
      pos[x / 64] |= bits_of(positive) << (x % 64);
      neg[x / 64] |= bits_of(negative) << (x % 64);
    }
    for (; x < width; ++x) {
      if (codes[x] == positive) pos[x / 64] |= std::uint64_t{1} << (x % 64);
      if (codes[x] == negative) neg[x / 64] |= std::uint64_t{1} << (x % 64);
    }
  }
  // The band's off-epipolar rows of every right row r, both signs (StereoWorkspaceView).
  const std::size_t row_stride = 2 * static_cast<std::size_t>(words);
  for (int r = -kMaxVerticalTolerance; r < height + kMaxVerticalTolerance; ++r) {
    std::uint64_t* near =
        ws.near_bits.data() + static_cast<std::size_t>(r + kMaxVerticalTolerance) * row_stride;
    for (std::size_t w = 0; w < row_stride; ++w) near[w] = 0;
    for (int yr = std::max(r - eps, 0); yr <= std::min(r + eps, height - 1); ++yr) {
      if (yr == r) continue;
      const std::uint64_t* src = ws.right_bits.data() + static_cast<std::size_t>(yr) * row_stride;
      for (std::size_t w = 0; w < row_stride; ++w) near[w] |= src[w];
    }
  }
}

/// The plane of one contour as built: its cells before thinning (the candidates) and those that
/// did not fit kMaxPlaneEntries.
struct BuiltPlane {
  std::uint32_t candidates = 0;
  std::uint32_t dropped = 0;
};

/// Fills the sparse disparity-space plane of one contour (3.3), thinned (3.3.1): row i lists,
/// columns ascending, the right crossings of point i's contrast sign at x_i - (raw_min + k) for
/// the columns k of the range, on the rows within +-epsilon of y_i + dy (kPlaneOnEpipolar for row
/// y_i + dy itself): the band of right row y_i + dy; each row is thinned as soon as it is listed
/// (detail::thin_row, against the previous row's kept cells), so only the kept cells are
/// stored and given their precise values. A cell's precise value comes from the nearest row of
/// the band with the crossing (y + dy, then -1, +1, -2, ...). Horizontal points get empty rows.
/// With `window` (finer channels), the columns of a point are limited to those its coarser
/// channel's matches allow (see MatchParams::coarse_search_window). Candidates beyond
/// kMaxPlaneEntries (= the plane's capacity before thinning) are dropped, as a plane thinned
/// after building would drop them.
BuiltPlane build_plane(const ChannelContext& cx, std::span<const EdgePoint> pts,
                       const SupportGrid* window, const StereoWorkspaceView& ws) noexcept {
  const auto cap = static_cast<std::uint32_t>(ws.plane_cells.size());
  const float raw_min = static_cast<float>(cx.cols.raw_min);
  // Output disparity d of column k is about raw_min + k + centre offset.
  const float column_of_d = -raw_min - cx.match->centre_offset_x_px;
  const int words = row_words(cx.width);
  const std::size_t row_stride = 2 * static_cast<std::size_t>(words);
  PlaneEntry* cells = ws.plane_cells.data();
  // One row's candidates before thinning; left uninitialised (every entry read is written
  // first), since value-initialising 2 KiB per contour cost more than listing its candidates.
  union Listed {
    Listed() noexcept {}  // NOLINT(modernize-use-equals-default): must not initialise `at`
    PlaneEntry at[kMaxDisparities];
  } listed;
  BuiltPlane built;
  std::uint32_t n = 0;           // kept cells
  std::uint32_t prev_begin = 0;  // the previous row's kept cells: [prev_begin, n)
  ws.plane_offsets[0] = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const EdgePoint& p = pts[i];
    const bool horizontal = p.sign == EdgeSign::horizontal;
    ws.horizontal[i] = horizontal ? 1 : 0;
    const std::uint32_t row_begin = n;
    const auto end_row = [&] {
      ws.plane_offsets[i + 1] = n;
      prev_begin = row_begin;
    };
    const int r = p.y_px + cx.dy;
    // No row of the band r - epsilon .. r + epsilon in the image: an empty row.
    if (horizontal || r + cx.eps < 0 || r - cx.eps >= cx.height) {
      end_row();
      continue;
    }
    const std::size_t sign_words = sign_index(p.sign) * static_cast<std::size_t>(words);
    const bool on_row = r >= 0 && r < cx.height;  // the epipolar row itself is in the image
    const std::uint64_t* on_bits =
        on_row ? ws.right_bits.data() + static_cast<std::size_t>(r) * row_stride + sign_words
               : nullptr;
    const std::uint64_t* near_bits =
        ws.near_bits.data() + static_cast<std::size_t>(r + kMaxVerticalTolerance) * row_stride +
        sign_words;
    const int base = p.x_pixel - cx.cols.raw_min;  // right column of k = 0
    int k_lo = 0;
    int k_hi = cx.cols.count - 1;
    if (window != nullptr) {
      const CoarseSupport sup = window->at(p.x_pixel, p.y_px);
      if (sup.any) {
        k_lo = std::max(k_lo, static_cast<int>(std::floor(sup.min_disparity - cx.coarse_tolerance +
                                                          column_of_d)) -
                                  1);
        k_hi = std::min(
            k_hi,
            static_cast<int>(std::ceil(sup.max_disparity + cx.coarse_tolerance + column_of_d)) + 1);
      }
    }
    const int x_lo = std::max(0, base - k_hi);
    const int x_hi = std::min(cx.width - 1, base - k_lo);
    // Right x descending = column ascending.
    if (x_lo > x_hi) {
      end_row();
      continue;
    }
    const int w_hi = x_hi / 64;  // x_lo >= 0: plain divisions and remainders
    const int w_lo = x_lo / 64;
    const std::uint64_t mask_hi =
        x_hi % 64 == 63 ? ~std::uint64_t{0} : (std::uint64_t{2} << (x_hi % 64)) - 1;
    const std::uint64_t mask_lo = ~std::uint64_t{0} << (x_lo % 64);
    // The row's words (w_lo + j), the candidates masked to the column range.
    constexpr int kRangeWords = static_cast<int>(kMaxDisparities) / 64 + 2;
    const int nw = w_hi - w_lo + 1;
    std::array<std::uint64_t, kRangeWords> any_w;  // words [0, nw) written below
    std::array<std::uint64_t, kRangeWords> on_w;
    std::array<std::uint64_t, kRangeWords> near_w;
    for (int j = 0; j < nw; ++j) {
      const int w = w_lo + j;
      const auto uj = static_cast<std::size_t>(j);
      on_w[uj] = on_row ? on_bits[w] : 0;
      near_w[uj] = near_bits[w];
      any_w[uj] = on_w[uj] | near_w[uj];
    }
    any_w[static_cast<std::size_t>(nw - 1)] &= mask_hi;
    any_w[0] &= mask_lo;
    static_assert(kPlaneOnEpipolar == 2 && kPlaneNearEpipolar == 1);
    const auto entry = [&](int j, int bit) {
      const auto uj = static_cast<std::size_t>(j);
      const auto flags =
          static_cast<std::uint8_t>((((on_w[uj] >> bit) & 1u) << 1) | ((near_w[uj] >> bit) & 1u));
      return PlaneEntry{0.0f, static_cast<std::uint16_t>(base - ((w_lo + j) * 64 + bit)), flags};
    };
    std::uint32_t count = 0;
    const std::uint32_t room = cap - built.candidates;
    if (room >= kMaxDisparities) {
      // Thinning run by run straight from the bits (a row has at most kMaxDisparities
      // candidates, so none is dropped): a run with one eligible cell (one cell, or one on the
      // epipolar row) keeps it, as thin_row does whatever the previous row; any other run is
      // listed and thinned alone, which gives thin_row's result for it (its search of the
      // previous row's kept cells does not depend on the runs before).
      int j = nw - 1;
      std::uint64_t cur = any_w[static_cast<std::size_t>(j)];
      while (true) {
        while (cur == 0 && j > 0) cur = any_w[static_cast<std::size_t>(--j)];
        if (cur == 0) break;
        const int top = 63 - std::countl_zero(cur);
        const std::uint64_t at_or_below =
            top == 63 ? ~std::uint64_t{0} : (std::uint64_t{2} << top) - 1;
        const std::uint64_t clear = ~cur & at_or_below;
        const int bottom = clear != 0 ? 64 - std::countl_zero(clear) : 0;
        const bool crosses =
            bottom == 0 && j > 0 && (any_w[static_cast<std::size_t>(j - 1)] >> 63) != 0;
        if (!crosses) {
          const std::uint64_t run = at_or_below & (~std::uint64_t{0} << bottom);
          const auto len = static_cast<std::uint32_t>(top - bottom + 1);
          count += len;
          const std::uint64_t on_run = on_w[static_cast<std::size_t>(j)] & run;
          cur &= ~run;
          if (len == 1) {
            cells[n++] = entry(j, top);
            continue;
          }
          if (on_run != 0 && (on_run & (on_run - 1)) == 0) {
            cells[n++] = entry(j, std::countr_zero(on_run));
            continue;
          }
          std::uint32_t k = 0;
          for (int bit = top; bit >= bottom; --bit) listed.at[k++] = entry(j, bit);
          n += detail::thin_row(listed.at, k, cells + prev_begin, row_begin - prev_begin, cx.jump,
                                cells + n);
          continue;
        }
        // A run across words: listed from bit `top` of word j down through the set bits below.
        std::uint32_t k = 0;
        int bit = top;
        while (true) {
          listed.at[k++] = entry(j, bit);
          cur &= ~(std::uint64_t{1} << bit);
          if (bit > 0) {
            --bit;
          } else {
            if (j == 0) break;
            --j;
            cur = any_w[static_cast<std::size_t>(j)];
            bit = 63;
          }
          if (((cur >> bit) & 1u) == 0) break;
        }
        count += k;
        n += detail::thin_row(listed.at, k, cells + prev_begin, row_begin - prev_begin, cx.jump,
                              cells + n);
      }
      built.candidates += count;
    } else {
      for (int j = nw - 1; j >= 0; --j) {
        std::uint64_t any = any_w[static_cast<std::size_t>(j)];
        while (any != 0) {
          const int bit = 63 - std::countl_zero(any);
          any &= ~(std::uint64_t{1} << bit);
          listed.at[count++] = entry(j, bit);
        }
      }
      // The candidates that fit the plane's capacity before thinning.
      built.dropped += count > room ? count - room : 0;
      count = std::min(count, room);
      built.candidates += count;
      n += detail::thin_row(listed.at, count, cells + prev_begin, row_begin - prev_begin, cx.jump,
                            cells + n);
    }
    // The precise values of the kept cells: the sub-pixel x of the first row of the band with
    // the crossing, in the order r + 0, -1, +1, -2, +2, ... (a near-only cell: some row other
    // than r has it).
    for (std::uint32_t q = row_begin; q < n; ++q) {
      PlaneEntry& e = cells[q];
      const int x = base - e.column;
      int yr = r;
      if ((e.flags & kPlaneOnEpipolar) == 0) {
        const auto w = static_cast<std::size_t>(x / 64);
        const int bit = x % 64;
        for (int a = 1; a <= 2 * cx.eps; ++a) {
          yr = r + cx.order[static_cast<std::size_t>(a)];
          if (yr < 0 || yr >= cx.height) continue;
          const std::uint64_t* row_bits =
              ws.right_bits.data() + static_cast<std::size_t>(yr) * row_stride + sign_words;
          if ((row_bits[w] >> bit) & 1u) break;
        }
      }
      const float xs = static_cast<float>(x) + cx.right->subpixel_dx(x, yr);
      e.value = (p.x_px - xs) - raw_min;
    }
    end_row();
  }
  return built;
}

/// Disparity marker, during a channel's final steps, of a match rejected by step 8 or by the
/// uniqueness check (kNoDisparity afterwards).
constexpr float kRejectedDisparity = -2.0e30f;

/// Figural continuity rechecked on a contour's matches that lost points to step 8 or the
/// uniqueness check, as 5-2.c rechecks it after removing segments: a run of consecutive matched
/// points (successive disparities within c) next to a rejected point keeps its points only
/// with at least f measured (non-horizontal) points, and its horizontal points at the ends,
/// whose interpolation (5-2.a) lost the measured match on one side, are unmatched. Rejected
/// points stay marked kRejectedDisparity. Returns the points unmatched.
std::uint32_t recheck_figural(std::span<const EdgePoint> pts, std::span<float> d,
                              const PlaneParams& prm) noexcept {
  std::uint32_t removed = 0;
  const auto matched = [&](std::size_t i) {
    return d[i] != kNoDisparity && d[i] != kRejectedDisparity;
  };
  const auto unmatch = [&](std::size_t i) {
    d[i] = kNoDisparity;
    ++removed;
  };
  const std::size_t n = pts.size();
  std::size_t i = 0;
  while (i < n) {
    if (!matched(i)) {
      ++i;
      continue;
    }
    const std::size_t a = i;
    std::uint32_t measured = 0;
    for (; i < n && matched(i) && (i == a || std::fabs(d[i] - d[i - 1]) <= prm.contour_jump_px);
         ++i) {
      if (pts[i].sign != EdgeSign::horizontal) ++measured;
    }
    const std::size_t b = i;  // the run [a, b)
    const bool lost =
        (a > 0 && d[a - 1] == kRejectedDisparity) || (b < n && d[b] == kRejectedDisparity);
    if (!lost) continue;
    if (measured < prm.figural_continuity_length) {
      for (std::size_t q = a; q < b; ++q) unmatch(q);
      continue;
    }
    for (std::size_t q = a; q < b && pts[q].sign == EdgeSign::horizontal; ++q) unmatch(q);
    for (std::size_t q = b; q > a && pts[q - 1].sign == EdgeSign::horizontal; --q) unmatch(q - 1);
  }
  return removed;
}

/// Disparity updating along the matched contour: each measured (non-horizontal) match takes
/// the mean of the measured matches of its contour within `radius` points of it whose
/// disparities lie within `gate_px` of its own (on a straight piece of the disparity-space
/// contour, 5-2.c, the mean of a centred window is the line's value at the point; the mean
/// averages out the positional noise of single crossings). Horizontal points keep their
/// interpolated values. `scratch` holds at least pts.size() + 2 * radius values.
void smooth_along_contour(std::span<const EdgePoint> pts, std::span<float> d, int radius,
                          float gate_px, std::span<float> scratch) noexcept {
  const auto n = static_cast<int>(pts.size());
  // The measured disparities, NaN elsewhere and for `radius` points beyond each end (no gate
  // admits a NaN): the window loop below has no branches and a fixed length. Adding 0 to the
  // sums leaves them unchanged (they are never -0), so they are the same as summing only the
  // admitted values of the window clipped to the contour, in the same order. The window reads
  // only `measured`, so the results go straight to d.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  float* measured = scratch.data() + radius;
  for (int q = -radius; q < 0; ++q) measured[q] = nan;
  for (int q = n; q < n + radius; ++q) measured[q] = nan;
  for (int q = 0; q < n; ++q) {
    const auto uq = static_cast<std::size_t>(q);
    measured[q] = d[uq] != kNoDisparity && pts[uq].sign != EdgeSign::horizontal ? d[uq] : nan;
  }
  int q = 0;
#if defined(__SSE2__)
  // Four points at a time, each lane summing its own window in the same order as below.
  const __m128 gate = _mm_set1_ps(gate_px);
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
  const __m128 one = _mm_set1_ps(1.0f);
  for (; q + 4 <= n; q += 4) {
    const __m128 dq = _mm_loadu_ps(measured + q);
    const int measured_lanes = _mm_movemask_ps(_mm_cmpord_ps(dq, dq));
    if (measured_lanes == 0) continue;
    __m128 sum = _mm_setzero_ps();
    __m128 count = _mm_setzero_ps();
    for (int r = q - radius; r <= q + radius; ++r) {
      const __m128 v = _mm_loadu_ps(measured + r);
      const __m128 ok = _mm_cmple_ps(_mm_and_ps(_mm_sub_ps(v, dq), abs_mask), gate);
      sum = _mm_add_ps(sum, _mm_and_ps(ok, v));
      count = _mm_add_ps(count, _mm_and_ps(ok, one));
    }
    alignas(16) float mean[4];
    _mm_store_ps(mean, _mm_div_ps(sum, count));
    for (int k = 0; k < 4; ++k) {
      if ((measured_lanes >> k) & 1) d[static_cast<std::size_t>(q + k)] = mean[k];
    }
  }
#endif
  for (; q < n; ++q) {
    const float dq = measured[q];
    if (std::isnan(dq)) continue;
    float sum = 0.0f;
    float count = 0.0f;
    for (int r = q - radius; r <= q + radius; ++r) {
      const float v = measured[r];
      const bool ok = std::fabs(v - dq) <= gate_px;
      sum += ok ? v : 0.0f;
      count += ok ? 1.0f : 0.0f;
    }
    d[static_cast<std::size_t>(q)] = sum / count;
  }
}

/// Intensity step across the crossing at sub-pixel column x of row y: |I(x + h) - I(x - h)|,
/// the image read with linear interpolation along the row (columns clamped to the image).
float step_contrast(ConstImageU8 img, int y, float x, float h) noexcept {
  const std::span<const std::uint8_t> row = img.row(y);
  const int last = img.width() - 1;
  const auto at = [&](float xs) {
    const float c = std::clamp(xs, 0.0f, static_cast<float>(last));
    const int i = std::min(static_cast<int>(c), std::max(last - 1, 0));
    const float f = c - static_cast<float>(i);
    const float a = row[static_cast<std::size_t>(i)];
    const float b = row[static_cast<std::size_t>(std::min(i + 1, last))];
    return a + f * (b - a);
  };
  return std::fabs(at(x + h) - at(x - h));
}

/// Reported disparity (MatchedEdgel convention) of a precise plane value.
float output_disparity(const ChannelContext& cx, float value) noexcept {
  return static_cast<float>(cx.cols.raw_min) + value + cx.match->centre_offset_x_px;
}

}  // namespace

Result<void> StereoMatcher::validate(const EdgeParams& edges, const MatchParams& m) noexcept {
  if (auto ok = EdgeDetector::validate(edges); !ok) return ok;
  if (!std::isfinite(m.min_disparity_px) || !std::isfinite(m.max_disparity_px) ||
      !std::isfinite(m.centre_offset_x_px) || !std::isfinite(m.vertical_offset_px) ||
      m.min_disparity_px > m.max_disparity_px || m.vertical_tolerance_px < 0 ||
      m.vertical_tolerance_px > kMaxVerticalTolerance ||
      std::fabs(m.vertical_offset_px) > 1000.0f || std::fabs(m.centre_offset_x_px) > 10000.0f ||
      std::fabs(m.min_disparity_px) > 10000.0f || std::fabs(m.max_disparity_px) > 10000.0f ||
      !(m.figural_continuity_fraction >= 0.0f) || m.figural_continuity_fraction > 100.0f ||
      !(m.coarse_consistency_fraction >= 0.0f) ||
      m.disparity_smoothing_points > kMaxSmoothingPoints || !(m.min_contrast_ratio >= 0.0f) ||
      m.min_contrast_ratio > 1.0f) {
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
      ws.plane_offsets.size() < static_cast<std::size_t>(kMaxContourLength) + 1 ||
      ws.plane_cells.empty() || ws.horizontal.size() < kMaxContourLength ||
      ws.rows.size() < kMaxContourLength) {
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
      ws.coarse_b.size() < static_cast<std::size_t>(grid_columns * grid_rows) ||
      ws.coarse_around.size() < static_cast<std::size_t>(grid_columns * grid_rows) ||
      ws.right_bits.size() < 2 * static_cast<std::size_t>(height * row_words(width)) ||
      ws.near_bits.size() <
          2 * static_cast<std::size_t>((height + 2 * kMaxVerticalTolerance) * row_words(width))) {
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
  // The right image resampled by the fraction of the vertical centre offset the whole-row
  // comparison y + round(dy) leaves out.
  const EdgeDetector right_detector(right_image_edge_params(edges_, match_.vertical_offset_px));
  CoarseGrid coarse{ws.coarse_a, grid_columns, grid_rows};
  CoarseGrid finer{ws.coarse_b, grid_columns, grid_rows};
  const SupportGrid around{ws.coarse_around, grid_columns};
  coarse.clear();
  ChannelContext cx;
  cx.match = &match_;
  cx.cols = columns_of(match_);
  cx.dy = static_cast<int>(std::lround(static_cast<double>(match_.vertical_offset_px)));
  cx.width = width;
  cx.height = height;
  cx.eps = match_.vertical_tolerance_px;
  for (int a = 0; a <= 2 * kMaxVerticalTolerance; ++a) {
    cx.order[static_cast<std::size_t>(a)] = (a % 2 == 0) ? a / 2 : -(a + 1) / 2;
  }
  cx.right = &ws.right_maps;
  const auto d_count = static_cast<std::uint32_t>(cx.cols.count);

  for (std::uint32_t s = 0; s < edges_.scale_count; ++s) {
    ScaleMatchStats& ss = st.scale[s];
    Bounded<EdgePoint> points(ws.points[s]);
    Bounded<EdgeContour> contours(ws.contours[s]);
    // Steps 1-2: convolutions and zero crossings of both images at this channel.
    auto le = detector.run(left, s, ws.edge, ws.left_maps, &points, &contours);
    if (!le) return std::unexpected(le.error());
    auto re = right_detector.run(right, s, ws.edge, ws.right_maps, nullptr, nullptr);
    if (!re) return std::unexpected(re.error());
    ss.left_edges = *le;
    ss.right_edges = *re;
    mark_right_crossings(ws.right_maps, width, height, cx.eps, ws);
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
    // As the plane stage rounds c (an invalid c leaves 0 here; the plane stage refuses it).
    const float c_px = cx.plane.contour_jump_px;
    cx.jump = c_px >= 0.0f && c_px <= static_cast<float>(kMaxDisparities)
                  ? static_cast<int>(std::ceil(c_px))
                  : 0;
    cx.use_coarse = match_.coarse_to_fine && s > 0;
    cx.coarse_tolerance =
        s > 0 ? match_.coarse_consistency_fraction * edges_.filter_width_px[s - 1] : 0.0f;
    cx.is_output = s + 1 == edges_.scale_count;
    cx.contrast_half_width = w / (2.0f * std::numbers::sqrt2_v<float>);
    // Clusters of this channel's matches are kept at the next channel's step-8 tolerance.
    const float next_tolerance = match_.coarse_consistency_fraction * w;
    cx.scale = s;
    // Only a next channel that checks against this one reads its grid.
    const bool feeds_next = match_.coarse_to_fine && s + 1 < edges_.scale_count;
    if (feeds_next) finer.clear();
    if (cx.use_coarse) coarse.summarise_around(ws.coarse_around);
    const SupportGrid* window = cx.use_coarse && match_.coarse_search_window ? &around : nullptr;

    // Uniqueness: a right crossing claimed by several left points of the channel (on its
    // epipolar row) is a match of none of them.
    const std::span<const EdgePoint> all = points.items();
    const auto right_column = [&](const EdgePoint& p, float d) {
      return static_cast<int>(round_to_long(p.x_px - (d - match_.centre_offset_x_px)));
    };
    const auto claimable = [&](const EdgePoint& p, int xr) {
      const int yr = p.y_px + cx.dy;
      return p.sign != EdgeSign::horizontal && xr >= 0 && xr < width && yr >= 0 && yr < height;
    };
    // claims: 0 none, 1 one feature, 2 several; owner: the first claimant's point index. The
    // edge stage is done with both planes; each match claims its crossing as it is made (points
    // in index order, as contours are consecutive runs of them).
    const ImageU8 claims = ws.edge.visited;
    const ImageF32 owner = ws.edge.response;  // free until the next channel's edge stage
    const auto matched_at = [&](std::size_t i) {
      return disparities[i] != kNoDisparity && disparities[i] != kRejectedDisparity;
    };
    // Points of one left contour at most kSameFeaturePoints apart along it are one feature
    // (a contour stepping sideways puts neighbouring points on one row).
    constexpr std::size_t kSameFeaturePoints = 2;
    const auto same_feature = [&](std::size_t i, std::size_t j) {
      return all[i].contour == all[j].contour && (i > j ? i - j : j - i) <= kSameFeaturePoints;
    };
    if (match_.unique_right_matches) {
      for (int y = 0; y < height; ++y) {
        std::uint8_t* row = claims.row(y).data();
        for (int x = 0; x < width; ++x) row[x] = 0;
      }
    }
    const auto claim = [&](std::size_t i, float d) {
      const int xr = right_column(all[i], d);
      if (!claimable(all[i], xr)) return;
      const int yr = all[i].y_px + cx.dy;
      std::uint8_t& c = claims(xr, yr);
      if (c == 0) {
        c = 1;
        owner(xr, yr) = static_cast<float>(i);
      } else if (c == 1 && !same_feature(i, static_cast<std::size_t>(owner(xr, yr)))) {
        c = 2;
      }
    };

    // Steps 3-5: every left contour's disparity-space plane over the whole disparity range.
    std::array<std::uint32_t, 256> mark_counts{};  // points by stage_mark byte
    for (std::size_t k = 0; k < contours.size(); ++k) {
      const EdgeContour& contour = contours[k];
      const std::span<const EdgePoint> pts =
          std::span<const EdgePoint>(points.items()).subspan(contour.first, contour.count);
      // Early rejection: a contour with fewer than f non-horizontal points cannot give a matched
      // contour that passes figural continuity (5-2.b), so its plane is not built.
      std::uint32_t measurable = 0;
      for (const EdgePoint& p : pts) measurable += p.sign != EdgeSign::horizontal ? 1u : 0u;
      if (measurable < cx.plane.figural_continuity_length) {
        ++ss.skipped_contours;
        continue;
      }
      const BuiltPlane built = build_plane(cx, pts, window, ws);
      ss.plane.cells_dropped += built.dropped;
      const DisparityPlane plane{ws.plane_cells,
                                 ws.plane_offsets.first(pts.size() + 1),
                                 static_cast<std::uint32_t>(pts.size()),
                                 d_count,
                                 ws.horizontal.first(pts.size()),
                                 true,
                                 built.candidates};
      auto ps = process_disparity_plane(plane, cx.plane, *ws.plane_scratch, ws.rows,
                                        PlaneCheck::sizes);  // build_plane: ascending, in range
      if (!ps) return std::unexpected(ps.error());
      add_plane_stats(ss.plane, *ps);

      for (std::size_t i = 0; i < pts.size(); ++i) {
        const PlaneRow& row = ws.rows[i];
        const EdgePoint& p = pts[i];
        const std::size_t index = contour.first + i;
        std::uint8_t mark = row.marks;
        bool matched = row.state == RowState::matched;
        float d = 0.0f;
        if (matched) d = output_disparity(cx, row.value);
        CoarseSupport support;
        // Only steps 6 and 8 read it: not for unmatched points.
        if (cx.use_coarse && row.state != RowState::unmatched) {
          support = around.at(p.x_pixel, p.y_px);
        }
        // Step 6: the coarser channel's matches around the point choose among its candidates.
        if (row.state == RowState::ambiguous && cx.use_coarse && support.any) {
          float best = 0.0f;
          bool found = false;
          for (std::uint32_t c = 0; c < row.candidate_count; ++c) {
            const float dc = output_disparity(cx, row.candidates[c]);
            const float dist = std::fabs(dc - support.mean);
            if (dist <= cx.coarse_tolerance && (!found || dist < best)) {
              best = dist;
              d = dc;
              found = true;
            }
          }
          if (found) {
            matched = true;
            ++ss.coarse_resolved;
          }
        }
        // Step 8: reject matches no coarser match around them supports.
        bool rejected = false;
        if (matched && cx.use_coarse && support.any &&
            (match_.coarse_nearest_consistency
                 ? !coarse.near(p.x_pixel, p.y_px, d, cx.coarse_tolerance)
                 : (d < support.min_disparity - cx.coarse_tolerance ||
                    d > support.max_disparity + cx.coarse_tolerance))) {
          matched = false;
          rejected = true;
          ++ss.coarse_rejected;
        }
        // Step 8 on the output channel: a match with no coarser match around it has nothing to
        // be consistent with (MatchParams::require_coarse_support).
        if (matched && cx.is_output && cx.use_coarse && !support.any &&
            match_.require_coarse_support) {
          matched = false;
          rejected = true;
          ++ss.coarse_unsupported;
        }
        // Contrast compatibility (the output channel): the crossings of one edge seen by both
        // cameras have about the same intensity step; a match whose steps differ by more than
        // min_contrast_ratio pairs two different edges.
        if (matched && !rejected && cx.is_output && match_.min_contrast_ratio > 0.0f &&
            p.sign != EdgeSign::horizontal) {
          const int yr = p.y_px + cx.dy;
          if (yr >= 0 && yr < height) {
            const float cl = step_contrast(left, p.y_px, p.x_px, cx.contrast_half_width);
            const float cr = step_contrast(right, yr, p.x_px - (d - match_.centre_offset_x_px),
                                           cx.contrast_half_width);
            if (std::min(cl, cr) + 1.0f < match_.min_contrast_ratio * (std::max(cl, cr) + 1.0f)) {
              matched = false;
              rejected = true;
              ++ss.contrast_rejected;
            }
          }
        }
        ++mark_counts[mark];
        if (matched) {
          disparities[index] = d;
          if (match_.unique_right_matches) claim(index, d);
        }
        if (rejected && match_.final_figural_recheck) disparities[index] = kRejectedDisparity;
        marks[index] = mark;
      }
    }
    // The points with exactly one match after each stage (Figs. 3-11..3-16).
    for (std::size_t m = 0; m < mark_counts.size(); ++m) {
      const std::uint32_t c = mark_counts[m];
      ss.after_matching += (m & stage_mark::matched) != 0 ? c : 0u;
      ss.after_extension += (m & stage_mark::extension) != 0 ? c : 0u;
      ss.after_figural += (m & stage_mark::figural) != 0 ? c : 0u;
      ss.after_gradient += (m & stage_mark::gradient) != 0 ? c : 0u;
      ss.after_subsumption += (m & stage_mark::subsumption) != 0 ? c : 0u;
      ss.after_consistency += (m & stage_mark::consistent) != 0 ? c : 0u;
    }
    // Per contour (contours are consecutive runs of the points, in point order; points of no
    // contour have no match): the uniqueness check of its matches, the final figural recheck,
    // disparity updating along it, then its output.
    for (const EdgeContour& contour : contours) {
      const std::span<const EdgePoint> cp = all.subspan(contour.first, contour.count);
      const std::span<float> cd = disparities.subspan(contour.first, contour.count);
      // A contour without a match or a rejected match (most of them: those whose plane was
      // not built, and planes that matched nothing) has nothing to check, update or output.
      bool any = false;
      for (const float v : cd) any |= v != kNoDisparity;
      if (!any) continue;
      if (match_.unique_right_matches) {
        for (std::size_t q = 0; q < cp.size(); ++q) {
          if (!matched_at(contour.first + q)) continue;
          const int xr = right_column(cp[q], cd[q]);
          if (claimable(cp[q], xr) && claims(xr, cp[q].y_px + cx.dy) > 1) {
            cd[q] = match_.final_figural_recheck ? kRejectedDisparity : kNoDisparity;
            ++ss.not_unique;
          }
        }
      }
      if (match_.final_figural_recheck) ss.removed_recheck += recheck_figural(cp, cd, cx.plane);
      for (float& v : cd) {
        if (v == kRejectedDisparity) v = kNoDisparity;
      }
      if (match_.disparity_smoothing_points > 0) {
        smooth_along_contour(cp, cd, static_cast<int>(match_.disparity_smoothing_points),
                             match_.plane.consistent_disparity_tolerance_px,
                             ws.plane_scratch->smoothing);
      }
      for (std::size_t q = 0; q < cp.size(); ++q) {
        const float d = cd[q];
        if (d == kNoDisparity) continue;
        const EdgePoint& p = cp[q];
        marks[contour.first + q] |= stage_mark::output;
        ++ss.output;
        if (feeds_next) finer.add(p.x_pixel, p.y_px, d, next_tolerance);
        if (cx.is_output) {
          MatchedEdgel e;
          e.x_left_px = p.x_px;
          e.y_px = p.y_px;
          e.disparity_px = d;
          e.contour = p.contour;
          e.sign = p.sign;
          e.scale = static_cast<std::uint8_t>(s);
          e.interpolated = p.sign == EdgeSign::horizontal;  // 3.4.1: disparity from extension
          if (out.push(e)) {
            ++st.matched;
          } else {
            ++st.output_dropped;
          }
        }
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
