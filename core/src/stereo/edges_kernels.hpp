// The edge stage's filter and classification kernels. Private to edges.cpp, which includes
// this file once per instruction set (inside a namespace of its own), so no include guard.
// Every pixel is computed by the same IEEE operations in every instance (no fused multiply-add
// is enabled), so all instances give the same bytes.

/// kLanes floats / 32-bit lanes (GCC vector extension: one AVX2 register, or two SSE2 or NEON
/// registers). A multiple of 8 (the bit planes are written a byte at a time).
constexpr int kLanes = 8;
using FV = float __attribute__((vector_size(4 * kLanes)));
using IV = std::int32_t __attribute__((vector_size(4 * kLanes)));
/// The filter loops' vectors: kFilterLanes floats (16 with AVX-512, whose registers the filter
/// passes fill; the classification keeps kLanes).
#if defined(MARVEL_EDGES_AVX512)
constexpr int kFilterLanes = 16;
#else
constexpr int kFilterLanes = kLanes;
#endif
using FilterV = float __attribute__((vector_size(4 * kFilterLanes)));

template <class V = FV>
[[gnu::always_inline]] inline V load_fv(const float* p) noexcept {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// symmetric_fir's vectors from x on, kBlock at a time (their sums stay in registers across
/// all taps); returns the first pixel not done.
template <int kBlock>
int symmetric_fir_blocks(float* __restrict out, const float* __restrict c, const float* const* lo,
                         const float* const* hi, const GaussKernel& k, int x, int n) noexcept {
  constexpr int kStep = kBlock * kFilterLanes;
  for (; x + kStep <= n; x += kStep) {
    std::array<FilterV, kBlock> a;
    for (int b = 0; b < kBlock; ++b) a[b] = k.taps[0] * load_fv<FilterV>(c + x + b * kFilterLanes);
    for (int t = 1; t <= k.radius; ++t) {
      const float gt = k.taps[static_cast<std::size_t>(t)];
      const float* l = lo[t] + x;
      const float* hh = hi[t] + x;
      for (int b = 0; b < kBlock; ++b) {
        a[b] = a[b] + gt * (load_fv<FilterV>(l + b * kFilterLanes) +
                            load_fv<FilterV>(hh + b * kFilterLanes));
      }
    }
    std::memcpy(out + x, a.data(), sizeof a);
  }
  return x;
}

/// out[x] = taps[0] * c[x] + sum_t taps[t] * (lo[t][x] + hi[t][x]), t = 1..radius, summed in
/// that order (the same bytes whatever the vector width). The filter loop of the row pass:
/// blocks of four vectors, then two, then one, then single pixels.
void symmetric_fir(float* __restrict out, const float* __restrict c, const float* const* lo,
                   const float* const* hi, const GaussKernel& k, int n) noexcept {
  int x = symmetric_fir_blocks<4>(out, c, lo, hi, k, 0, n);
  x = symmetric_fir_blocks<2>(out, c, lo, hi, k, x, n);
  x = symmetric_fir_blocks<1>(out, c, lo, hi, k, x, n);
  for (; x < n; ++x) {
    float a = k.taps[0] * c[x];
    for (int t = 1; t <= k.radius; ++t) {
      a = a + k.taps[static_cast<std::size_t>(t)] * (lo[t][x] + hi[t][x]);
    }
    out[x] = a;
  }
}

#if defined(MARVEL_EDGES_AVX512)
/// The row pass of kFilterLanes rows at once (AVX-512F instance): lane i of a vector is row
/// y0 + i, so the filter runs along x as the column pass runs along y (two outputs share each
/// tap's loads, all loads aligned), between two block transposes. Every pixel gets
/// symmetric_fir's operations in its order (the same bytes).
constexpr int kRowBlock = kFilterLanes;
using FilterIV = std::int32_t __attribute__((vector_size(4 * kFilterLanes)));
static_assert(kRowBlock == 16);

/// Transposes 16 vectors in place (r[i][j] becomes r[j][i]): four levels of block swaps, level
/// h exchanging bit h of the row index with bit h of the lane index.
[[gnu::always_inline]] inline void transpose16(std::array<FilterV, kRowBlock>& r) noexcept {
  const auto level = [&r](int h, FilterIV lo, FilterIV hi) {
    for (int i = 0; i < kRowBlock; ++i) {
      if ((i & h) != 0) continue;
      const FilterV a = r[static_cast<std::size_t>(i)];
      const FilterV b = r[static_cast<std::size_t>(i + h)];
      r[static_cast<std::size_t>(i)] = __builtin_shuffle(a, b, lo);
      r[static_cast<std::size_t>(i + h)] = __builtin_shuffle(a, b, hi);
    }
  };
  level(8, FilterIV{0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23},
        FilterIV{8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31});
  level(4, FilterIV{0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27},
        FilterIV{4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31});
  level(2, FilterIV{0, 1, 16, 17, 4, 5, 20, 21, 8, 9, 24, 25, 12, 13, 28, 29},
        FilterIV{2, 3, 18, 19, 6, 7, 22, 23, 10, 11, 26, 27, 14, 15, 30, 31});
  level(1, FilterIV{0, 16, 2, 18, 4, 20, 6, 22, 8, 24, 10, 26, 12, 28, 14, 30},
        FilterIV{1, 17, 3, 19, 5, 21, 7, 23, 9, 25, 11, 27, 13, 29, 15, 31});
}

/// Flat float memory of a plane (rows at their stride, the last row's width): its first
/// 64-byte aligned float and the floats from there.
struct FlatPlane {
  float* data;
  std::size_t size;
};
inline FlatPlane flat_plane(const ImageF32& p) noexcept {
  if (p.width() <= 0 || p.height() <= 0) return {nullptr, 0};
  float* base = p.row(0).data();
  const std::size_t total =
      static_cast<std::size_t>(p.height() - 1) * static_cast<std::size_t>(p.stride()) +
      static_cast<std::size_t>(p.width());
  const auto at = reinterpret_cast<std::uintptr_t>(base);
  const std::size_t skip = ((64u - (at % 64u)) % 64u) / sizeof(float);
  if (at % sizeof(float) != 0 || skip >= total) return {nullptr, 0};
  return {base + skip, total - skip};
}

/// Rows y0 .. y0 + 15 of the row pass. `rows` holds 16 padded rows of `pitch` floats (the
/// input of row y0 + i at rows + i * pitch + r, its borders replicated r pixels each side);
/// `t` (pitch * 16 floats) their transpose: t[(x + r) * 16 + i]. Both 64-byte aligned, pitch a
/// multiple of 16.
void smooth_row_block(const float* __restrict rows, float* __restrict t, int pitch,
                      const GaussKernel& k, int w, int y0, const EdgeScratch& s) noexcept {
  constexpr std::size_t kV = kRowBlock;
  std::array<FilterV, kRowBlock> v;
  for (int xb = 0; xb < pitch; xb += kRowBlock) {
    for (std::size_t i = 0; i < kV; ++i) {
      v[i] = load_fv<FilterV>(rows + i * static_cast<std::size_t>(pitch) +
                              static_cast<std::size_t>(xb));
    }
    transpose16(v);
    std::memcpy(t + static_cast<std::size_t>(xb) * kV, v.data(), sizeof v);
  }
  const int r = k.radius;
  const float* c = t + static_cast<std::size_t>(r) * kV;  // c + x * 16: pixel x of the rows
  const auto at = [&](int x) { return load_fv<FilterV>(c + static_cast<std::ptrdiff_t>(x) * 16); };
  for (int xb = 0; xb < w; xb += kRowBlock) {
    const int n = std::min(kRowBlock, w - xb);
    int j = 0;
    for (; j + 2 <= n; j += 2) {  // pixels x, x + 1: the column pass's two-row sharing
      const int x = xb + j;
      FilterV pl = at(x), ph = at(x + 1);
      FilterV a = k.taps[0] * pl, b = k.taps[0] * ph;
      for (int tp = 1; tp <= r; ++tp) {
        const float gt = k.taps[static_cast<std::size_t>(tp)];
        const FilterV l = at(x - tp), hv = at(x + 1 + tp);
        a = a + gt * (l + ph);
        b = b + gt * (pl + hv);
        pl = l;
        ph = hv;
      }
      v[static_cast<std::size_t>(j)] = a;
      v[static_cast<std::size_t>(j + 1)] = b;
    }
    if (j < n) {  // a last single pixel
      const int x = xb + j;
      FilterV a = k.taps[0] * at(x);
      for (int tp = 1; tp <= r; ++tp) {
        a = a + k.taps[static_cast<std::size_t>(tp)] * (at(x - tp) + at(x + tp));
      }
      v[static_cast<std::size_t>(j)] = a;
      ++j;
    }
    for (; j < kRowBlock; ++j) v[static_cast<std::size_t>(j)] = FilterV{};
    transpose16(v);
    for (std::size_t i = 0; i < kV; ++i) {
      float* out = s.smooth_x.row(y0 + static_cast<int>(i)).data() + xb;
      if (n == kRowBlock) {
        std::memcpy(out, &v[i], sizeof v[i]);  // one vector store (a sized copy is a loop)
      } else {
        for (int q = 0; q < n; ++q) out[q] = v[i][q];
      }
    }
  }
}
#endif

/// smooth_x = G * I along the rows (I resampled vertically by `shift` rows), borders
/// replicated; uses s.row as the padded row.
void smooth_rows(ConstImageU8 image, const GaussKernel& k, float shift,
                 const EdgeScratch& s) noexcept {
  const int w = image.width();
  const int h = image.height();
  const int r = k.radius;
  float* pad = s.row.data();
  float* __restrict c = pad + r;
  std::array<const float*, kTaps> lo{};
  std::array<const float*, kTaps> hi{};
  for (int t = 1; t <= r; ++t) {
    lo[static_cast<std::size_t>(t)] = c - t;
    hi[static_cast<std::size_t>(t)] = c + t;
  }
  const float frac = std::fabs(shift);
  const int step = shift < 0.0f ? -1 : 1;
  // Row y of the input (resampled), padded: pixel x at out[x], borders replicated from
  // out[-r] to out[w + r - 1].
  const auto padded_row = [&](int y, float* __restrict out) {
    const std::uint8_t* __restrict src = image.row(y).data();
    if (frac > 0.0f) {
      const std::uint8_t* __restrict nb = image.row(std::clamp(y + step, 0, h - 1)).data();
      for (int x = 0; x < w; ++x) {
        const auto a = static_cast<float>(src[x]);
        out[x] = a + frac * (static_cast<float>(nb[x]) - a);
      }
    } else {
      for (int x = 0; x < w; ++x) out[x] = static_cast<float>(src[x]);
    }
    for (int x = 0; x < r; ++x) {
      out[x - r] = out[0];
      out[w + x] = out[w - 1];
    }
  };
  int y = 0;
#if defined(MARVEL_EDGES_AVX512)
  // Blocks of 16 rows for the wider kernels (for r = 6 the transposes cost about what the
  // shared loads save), in the planes the column pass and the Laplacian fill later.
  if (r >= 8) {
    const int pitch = (w + 2 * r + kRowBlock - 1) / kRowBlock * kRowBlock;
    const FlatPlane rows = flat_plane(s.second_x);
    const FlatPlane t = flat_plane(s.response);
    const auto need = static_cast<std::size_t>(pitch) * kRowBlock;
    if (rows.size >= need && t.size >= need) {
      for (; y + kRowBlock <= h; y += kRowBlock) {
        for (int i = 0; i < kRowBlock; ++i) {
          float* row = rows.data + static_cast<std::size_t>(i) * static_cast<std::size_t>(pitch);
          padded_row(y + i, row + r);
          for (int x = w + 2 * r; x < pitch; ++x) row[x] = row[w + 2 * r - 1];
        }
        smooth_row_block(rows.data, t.data, pitch, k, w, y, s);
      }
    }
  }
#endif
  for (; y < h; ++y) {
    padded_row(y, c);
    symmetric_fir(s.smooth_x.row(y).data(), c, lo.data(), hi.data(), k, w);
  }
}

/// symmetric_fir_two_rows' vectors from x on, kBlock at a time; returns the first pixel not
/// done.
template <int kBlock>
int symmetric_fir_two_rows_blocks(float* __restrict out0, float* __restrict out1,
                                  const float* const* lo, const float* const* hi,
                                  const GaussKernel& k, int x, int n) noexcept {
  constexpr int kStep = kBlock * kFilterLanes;
  for (; x + kStep <= n; x += kStep) {
    std::array<FilterV, kBlock> pl, ph, a, b;  // previous lo / hi rows, the two sums
    for (int j = 0; j < kBlock; ++j) {
      pl[j] = load_fv<FilterV>(lo[0] + x + j * kFilterLanes);
      ph[j] = load_fv<FilterV>(hi[0] + x + j * kFilterLanes);
      a[j] = k.taps[0] * pl[j];
      b[j] = k.taps[0] * ph[j];
    }
    for (int t = 1; t <= k.radius; ++t) {
      const float gt = k.taps[static_cast<std::size_t>(t)];
      for (int j = 0; j < kBlock; ++j) {
        const FilterV l = load_fv<FilterV>(lo[t] + x + j * kFilterLanes);
        const FilterV hv = load_fv<FilterV>(hi[t] + x + j * kFilterLanes);
        a[j] = a[j] + gt * (l + ph[j]);
        b[j] = b[j] + gt * (pl[j] + hv);
        pl[j] = l;
        ph[j] = hv;
      }
    }
    std::memcpy(out0 + x, a.data(), sizeof a);
    std::memcpy(out1 + x, b.data(), sizeof b);
  }
  return x;
}

/// Two output rows of the column pass at once, sharing their loads: with lo[t] the input row
/// y - t and hi[t] the row y + 1 + t (t = 0..radius, clamped to the image), row y is
/// taps[0] * lo[0] + sum_t taps[t] * (lo[t] + hi[t - 1]) and row y + 1 is
/// taps[0] * hi[0] + sum_t taps[t] * (lo[t - 1] + hi[t]): each input row is loaded once per
/// tap for both sums, each sum formed in symmetric_fir's order (the same bytes). Blocks of three
/// vectors (six sums in flight; AVX-512 only, which has the registers), then two, then one,
/// then single pixels.
void symmetric_fir_two_rows(float* __restrict out0, float* __restrict out1, const float* const* lo,
                            const float* const* hi, const GaussKernel& k, int n) noexcept {
#if defined(MARVEL_EDGES_AVX512)
  int x = symmetric_fir_two_rows_blocks<3>(out0, out1, lo, hi, k, 0, n);  // 32 registers
  x = symmetric_fir_two_rows_blocks<2>(out0, out1, lo, hi, k, x, n);
#else
  int x = symmetric_fir_two_rows_blocks<2>(out0, out1, lo, hi, k, 0, n);
#endif
  x = symmetric_fir_two_rows_blocks<1>(out0, out1, lo, hi, k, x, n);
  for (; x < n; ++x) {
    float pl = lo[0][x], ph = hi[0][x];
    float a = k.taps[0] * pl, b = k.taps[0] * ph;
    for (int t = 1; t <= k.radius; ++t) {
      const float gt = k.taps[static_cast<std::size_t>(t)];
      const float l = lo[t][x], hv = hi[t][x];
      a = a + gt * (l + ph);
      b = b + gt * (pl + hv);
      pl = l;
      ph = hv;
    }
    out0[x] = a;
    out1[x] = b;
  }
}

/// second_x rows y and y + 1 (the last row alone when y + 1 is past it) = G * smooth_x along
/// the columns (borders replicated).
void smooth_column_rows(const EdgeScratch& s, const GaussKernel& k, int y, int w, int h) noexcept {
  std::array<const float*, kTaps> lo{};
  std::array<const float*, kTaps> hi{};
  if (y + 1 < h) {
    for (int t = 0; t <= k.radius; ++t) {
      lo[static_cast<std::size_t>(t)] = s.smooth_x.row(std::max(y - t, 0)).data();
      hi[static_cast<std::size_t>(t)] = s.smooth_x.row(std::min(y + 1 + t, h - 1)).data();
    }
    symmetric_fir_two_rows(s.second_x.row(y).data(), s.second_x.row(y + 1).data(), lo.data(),
                           hi.data(), k, w);
    return;
  }
  for (int t = 1; t <= k.radius; ++t) {
    lo[static_cast<std::size_t>(t)] = s.smooth_x.row(std::max(y - t, 0)).data();
    hi[static_cast<std::size_t>(t)] = s.smooth_x.row(std::min(y + t, h - 1)).data();
  }
  symmetric_fir(s.second_x.row(y).data(), s.smooth_x.row(y).data(), lo.data(), hi.data(), k, w);
}

/// response row y = the Laplacian of second_x by fourth-order second differences along x and
/// y, (16 (s[-1] + s[1]) - (s[-2] + s[2]) - 30 s[0]) / 12 each (borders replicated). The
/// 3-point second difference would differ from del^2 G by 5.4% (rms) at w = 4; this one by 1.6%.
void laplacian_row(const EdgeScratch& s, int y, int w, int h) noexcept {
  constexpr float kTwelfth = 1.0f / 12.0f;
  const float* __restrict m = s.second_x.row(y).data();
  const float* __restrict u1 = s.second_x.row(std::max(y - 1, 0)).data();
  const float* __restrict u2 = s.second_x.row(std::max(y - 2, 0)).data();
  const float* __restrict d1 = s.second_x.row(std::min(y + 1, h - 1)).data();
  const float* __restrict d2 = s.second_x.row(std::min(y + 2, h - 1)).data();
  float* __restrict out = s.response.row(y).data();
  const auto at = [&](int x, int l2, int l1, int r1, int r2) {
    const float c = 30.0f * m[x];
    const float lx = (16.0f * (m[l1] + m[r1]) - (m[l2] + m[r2])) - c;
    const float ly = (16.0f * (u1[x] + d1[x]) - (u2[x] + d2[x])) - c;
    return (lx + ly) * kTwelfth;
  };
  const auto border = [&](int x) {
    return at(x, std::max(x - 2, 0), std::max(x - 1, 0), std::min(x + 1, w - 1),
              std::min(x + 2, w - 1));
  };
  int x = 0;
  for (; x < std::min(2, w); ++x) out[x] = border(x);
  for (; x + 2 < w; ++x) out[x] = at(x, x - 2, x - 1, x + 1, x + 2);
  for (; x < w; ++x) out[x] = border(x);
}

/// Lane-wise helpers shared by the scalar (border) and vector (interior) classification, so
/// both compute every pixel with the same IEEE operations (the same bytes out).
[[gnu::always_inline]] inline float abs_of(float v) noexcept { return std::fabs(v); }
[[gnu::always_inline]] inline FV abs_of(FV v) noexcept {
  IV bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits &= 0x7fffffff;
  FV out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
/// Mask of a scalar (0/1) or a vector (0/-1) comparison, combined with & and |.
template <class V>
using MaskOf = std::conditional_t<std::is_same_v<V, float>, int, IV>;
[[gnu::always_inline]] inline int select(int m, int a, int b) noexcept { return m ? a : b; }
[[gnu::always_inline]] inline float select(int m, float a, float b) noexcept { return m ? a : b; }
[[gnu::always_inline]] inline IV select(IV m, IV a, IV b) noexcept { return m ? a : b; }
[[gnu::always_inline]] inline FV select(IV m, FV a, FV b) noexcept { return m ? a : b; }

/// Bit i = lane i of a vector mask (lanes 0 or -1).
[[gnu::always_inline]] inline unsigned lane_bits(IV m) noexcept {
#if defined(MARVEL_EDGES_AVX2)
  FV f;
  std::memcpy(&f, &m, sizeof f);
  return static_cast<unsigned>(__builtin_ia32_movmskps256(f));
#else
  unsigned bits = 0;
  for (int i = 0; i < kLanes; ++i) bits |= (static_cast<unsigned>(m[i]) & 1u) << i;
  return bits;
#endif
}

/// Lane i all ones where bit i of `bits` is set.
[[gnu::always_inline]] inline IV lanes_of(unsigned bits) noexcept {
  IV lane_bit;
  for (int i = 0; i < kLanes; ++i) lane_bit[i] = 1 << i;
  return IV((IV{} + static_cast<std::int32_t>(bits)) & lane_bit) != 0;
}

/// Bit planes of one response row (bit x of the plane = pixel x, x in [0, width); bits at and
/// past the width are clear), words of 64 pixels with a clear word before and after each plane.
struct RowBits {
  BitWord* big;       ///< |v| > dead zone (a sign class of the crossing rules).
  BitWord* nonneg;    ///< v >= 0.
  BitWord* le_right;  ///< |v(x)| <= |v(x + 1)|.
  BitWord* le_down;   ///< |v(x, y)| <= |v(x, y + 1)| (written when row y + 1 is known).
};

/// The kLanes bits of pixels x.. (x a multiple of 8) into a plane (bit planes are
/// byte-addressed, little-endian words).
[[gnu::always_inline]] inline void put_lanes(BitWord* plane, int x, unsigned bits) noexcept {
  for (int i = 0; i < kLanes / 8; ++i) {
    reinterpret_cast<unsigned char*>(plane)[x / 8 + i] = static_cast<unsigned char>(bits >> 8 * i);
  }
}

/// Set bits among the kLanes low bits of `bits` (a table lookup per byte).
[[gnu::always_inline]] inline std::uint32_t lane_count(unsigned bits) noexcept {
  std::uint32_t n = 0;
  for (int i = 0; i < kLanes / 8; ++i) n += kByteBitCount[(bits >> 8 * i) & 0xffu];
  return n;
}

/// Byte i of dst = bit i of `bits` + 2 * bit i of `bits2`, for i < kLanes (eight bytes per
/// table lookup).
[[gnu::always_inline]] inline void spread_lanes(std::uint8_t* dst, unsigned bits,
                                                unsigned bits2) noexcept {
  for (int i = 0; i < kLanes / 8; ++i) {
    const std::uint64_t v =
        kSpreadBits[(bits >> 8 * i) & 0xffu] | kSpreadBits[(bits2 >> 8 * i) & 0xffu] << 1;
    std::memcpy(dst + 8 * i, &v, sizeof v);
  }
}

/// big, nonneg and le_right of row `m` into `b`, and le_down of the row above (`up`, pixels
/// of row `u`) when `up` is given. Lanes of 8 pixels, then the tail pixel by pixel.
void row_bits(const float* __restrict m, const float* __restrict u, int w, float dead_zone,
              const RowBits& b, BitWord* up_le_down, int words) noexcept {
  for (int i = 0; i < words; ++i) {
    b.big[i] = 0;
    b.nonneg[i] = 0;
    b.le_right[i] = 0;
    if (up_le_down != nullptr) up_le_down[i] = 0;
  }
  IV next_lane;  // lane i + 1, the last lane itself (a vector ending the row has no right pixel)
  for (int i = 0; i < kLanes; ++i) next_lane[i] = std::min(i + 1, kLanes - 1);
  int x = 0;
  for (; x + kLanes <= w; x += kLanes) {
    const FV c = load_fv(m + x);
    const FV ac = abs_of(c);
    put_lanes(b.big, x, lane_bits(IV(ac > dead_zone)));
    put_lanes(b.nonneg, x, lane_bits(IV(c >= 0.0f)));
    const bool inner = x + kLanes < w;
    const FV r = inner ? load_fv(m + x + 1) : __builtin_shuffle(c, next_lane);
    const unsigned last = inner ? 0u : 1u << (kLanes - 1);
    put_lanes(b.le_right, x, lane_bits(IV(ac <= abs_of(r))) & ~last);
    if (up_le_down != nullptr) {
      put_lanes(up_le_down, x, lane_bits(IV(abs_of(load_fv(u + x)) <= ac)));
    }
  }
  for (; x < w; ++x) {
    const float c = m[x];
    const float ac = abs_of(c);
    const auto bit = [&](BitWord* plane, bool on) {
      plane[x / 64] |= static_cast<std::uint64_t>(on ? 1 : 0) << (x % 64);
    };
    bit(b.big, ac > dead_zone);
    bit(b.nonneg, c >= 0.0f);
    if (x + 1 < w) bit(b.le_right, ac <= abs_of(m[x + 1]));
    if (up_le_down != nullptr) bit(up_le_down, abs_of(u[x]) <= ac);
  }
}

/// Candidates of row y from the bit planes of rows y - 1, y, y + 1 (`up` / `down` all clear
/// where the row does not exist): a pixel is a candidate when a sign change (beyond the dead
/// zone) to a 4-neighbour lies nearer to it (smaller |response|; ties to the left/upper pixel),
/// or when it is zero (within the dead zone) between opposite signs.
void row_candidates(const RowBits& up, const RowBits& mid, const RowBits& down, int words,
                    BitWord* cand) noexcept {
  const auto left_of = [](const BitWord* p, int i) -> std::uint64_t {
    return p[i] << 1 | p[i - 1] >> 63;
  };
  const auto right_of = [](const BitWord* p, int i) -> std::uint64_t {
    return p[i] >> 1 | p[i + 1] << 63;
  };
  for (int i = 0; i < words; ++i) {
    const std::uint64_t bc = mid.big[i], nc = mid.nonneg[i];
    const std::uint64_t bl = left_of(mid.big, i), nl = left_of(mid.nonneg, i);
    const std::uint64_t br = right_of(mid.big, i), nr = right_of(mid.nonneg, i);
    const std::uint64_t bu = up.big[i], nu = up.nonneg[i];
    const std::uint64_t bd = down.big[i], nd = down.nonneg[i];
    const std::uint64_t right = bc & br & (nc ^ nr) & mid.le_right[i];
    const std::uint64_t left = bl & bc & (nl ^ nc) & ~left_of(mid.le_right, i);
    const std::uint64_t below = bc & bd & (nc ^ nd) & mid.le_down[i];
    const std::uint64_t above = bu & bc & (nu ^ nc) & ~up.le_down[i];
    const std::uint64_t zero = ~bc & ((bl & br & (nl ^ nr)) | (bu & bd & (nu ^ nd)));
    cand[i] = right | left | below | above | zero;
  }
}

/// a / (a - b) where the response changes sign from a to b, else a: the linear zero between
/// two neighbours, as the fraction of the step from a.
template <class V>
[[gnu::always_inline]] inline V pair_ratio(V a, V b) noexcept {
  using M = MaskOf<V>;
  const V diff = a - b;
  const M change = (M(a >= 0.0f) ^ M(b >= 0.0f)) & M(diff != 0.0f);
  return a / select(change, diff, V{} + 1.0f);
}

/// The slope tests of pixels (response c, 4-neighbours l, r, u, d; a neighbour missing at the
/// image border has the value c): candidates are non-trivial when the response slope (central
/// differences) reaches min_slope, horizontal within the angle, else signed by the row slope.
template <class V>
struct SlopeTests {
  MaskOf<V> strong;      ///< Slope at least min_slope.
  MaskOf<V> horizontal;  ///< Within horizontal_angle_deg of the rows.
  MaskOf<V> falling;     ///< Row slope below zero: a positive (dark to bright) crossing.
};

template <class V>
[[gnu::always_inline]] inline SlopeTests<V> slope_tests(V l, V r, V u, V d,
                                                        const Thresholds& t) noexcept {
  using M = MaskOf<V>;
  const V gx = 0.5f * (r - l);
  const V gy = 0.5f * (d - u);
  const V mag_sq = gx * gx + gy * gy;
  return {M(mag_sq >= t.min_slope_sq) & M(mag_sq != 0.0f), M(abs_of(gx) < t.tan_h * abs_of(gy)),
          M(gx < 0.0f)};
}

/// Sub-pixel x offset of the nearest row crossing next to the pixel (linear in the response),
/// clamped to +-0.5 px, where `row_edge` and a crossing lies within 1.5 px; else 0. `q_left`
/// and `q_right` are pair_ratio(l, c) and pair_ratio(c, r) (a row computes each once, for the
/// pair it shares between two pixels).
template <class V>
[[gnu::always_inline]] inline V row_offset(V l, V c, V r, V q_left, V q_right,
                                           MaskOf<V> row_edge) noexcept {
  using M = MaskOf<V>;
  const V dr = c - r;
  const V dl = l - c;
  const V one = V{} + 1.0f;
  const M right_change = (M(c >= 0.0f) ^ M(r >= 0.0f)) & M(dr != 0.0f);
  const M left_change = (M(l >= 0.0f) ^ M(c >= 0.0f)) & M(dl != 0.0f);
  const V off_l = q_left - 1.0f;
  V best = select(right_change, q_right, one * 2.0f);
  best = select(left_change & M(abs_of(off_l) < abs_of(best)), off_l, best);
  const V clamped = select(M(best < -0.5f), one * -0.5f, select(M(best > 0.5f), one * 0.5f, best));
  return select(row_edge & M(best <= 1.5f), clamped, one * 0.0f);
}

/// Code bits of up to 8 pixels (bit i = pixel i) from their candidate bits and slope tests.
struct CodeBits {
  unsigned positive, negative, horizontal, weak;
};

[[gnu::always_inline]] inline CodeBits code_bits(unsigned cand, unsigned strong,
                                                 unsigned horizontal, unsigned falling) noexcept {
  const unsigned marked = cand & strong;
  return {marked & ~horizontal & falling, marked & ~horizontal & ~falling, marked & horizontal,
          cand & ~strong};
}

/// Codes, sub-pixel offsets, linking marks (`pending`: 1 where a code is set) and counts of
/// row y (response rows y-1, y, y+1; candidate bits `cand`).
void classify_row(ConstImageF32 resp, int y, const Thresholds& t, const BitWord* cand,
                  std::uint8_t* __restrict codes, float* __restrict sub,
                  std::uint8_t* __restrict pending, CodeCounts& n) noexcept {
  const int w = resp.width();
  const int h = resp.height();
  const float* __restrict m = resp.row(y).data();
  const float* __restrict u = resp.row(y > 0 ? y - 1 : y).data();
  const float* __restrict d = resp.row(y + 1 < h ? y + 1 : y).data();
  const auto cand_bits = [&](int x) {  // kLanes bits from pixel x on
    std::uint32_t four = 0;
    std::memcpy(&four, reinterpret_cast<const unsigned char*>(cand) + x / 8, sizeof four);
    return static_cast<unsigned>(four >> (x % 8)) & ((1u << kLanes) - 1u);
  };
  // Counts of the row's codes; a weak candidate is a candidate without a code.
  std::uint32_t pos = 0, neg = 0, hor = 0;
  const auto scalar = [&](int x) {
    const float l = m[x > 0 ? x - 1 : x];
    const float c = m[x];
    const float r = m[x + 1 < w ? x + 1 : x];
    const SlopeTests<float> st = slope_tests<float>(l, r, u[x], d[x], t);
    const CodeBits b = code_bits(
        static_cast<unsigned>((cand[x / 64] >> (x % 64)) & 1u), static_cast<unsigned>(st.strong),
        static_cast<unsigned>(st.horizontal), static_cast<unsigned>(st.falling));
    codes[x] = static_cast<std::uint8_t>(b.positive | b.negative << 1 | b.horizontal * 3u);
    pending[x] = static_cast<std::uint8_t>(b.positive | b.negative | b.horizontal);
    const int row_edge = t.subpixel && (b.positive | b.negative) != 0 ? 1 : 0;
    sub[x] = row_offset<float>(l, c, r, pair_ratio<float>(l, c), pair_ratio<float>(c, r), row_edge);
    pos += b.positive;
    neg += b.negative;
    hor += b.horizontal;
  };
  scalar(0);
  int x = 1;
  // Every vector is computed in full, without branches on its candidates (about half the
  // vectors of a real image hold one, at no predictable place). q_prev lane kLanes - 1: the
  // ratio of the pair (x - 1, x) for the next vector.
  IV after_prev;
  for (int i = 0; i < kLanes; ++i) after_prev[i] = kLanes - 1 + i;
  FV q_prev{};
  if (x + kLanes < w) q_prev[kLanes - 1] = pair_ratio<float>(m[0], m[1]);
  for (; x + kLanes < w; x += kLanes) {
    const unsigned bits = cand_bits(x);
    const FV l = load_fv(m + x - 1);
    const FV c = load_fv(m + x);
    const FV r = load_fv(m + x + 1);
    const SlopeTests<FV> st = slope_tests<FV>(l, r, load_fv(u + x), load_fv(d + x), t);
    const CodeBits b =
        code_bits(bits, lane_bits(st.strong), lane_bits(st.horizontal), lane_bits(st.falling));
    spread_lanes(codes + x, b.positive | b.horizontal, b.negative | b.horizontal);
    spread_lanes(pending + x, b.positive | b.negative | b.horizontal, 0u);
    pos += lane_count(b.positive);
    neg += lane_count(b.negative);
    hor += lane_count(b.horizontal);
    const unsigned row_edges = t.subpixel ? b.positive | b.negative : 0u;
    const FV q_right = pair_ratio<FV>(c, r);
    const FV q_left = __builtin_shuffle(q_prev, q_right, after_prev);
    q_prev = q_right;
    const FV dx = row_offset<FV>(l, c, r, q_left, q_right, lanes_of(row_edges));
    std::memcpy(sub + x, &dx, sizeof dx);
  }
  for (; x < w; ++x) scalar(x);
  std::uint32_t candidates = 0;
  for (int i = 0; i < bit_plane_words(w); ++i) candidates += bit_count(cand[i]);
  n.positive += pos;
  n.negative += neg;
  n.horizontal += hor;
  n.weak += candidates - (pos + neg + hor);
}

/// The whole per-pixel part of a run, one row at a time after the row pass: column pass of
/// row y, Laplacian of row y - 2, bit planes of that row, codes of the row above it (the rows a
/// step needs were written just before it, so they are still in cache). s.row holds the row
/// pass's padded row, then the bit planes (see bit_plane_bytes).
void filter_and_classify(ConstImageU8 image, const GaussKernel& k, float shift,
                         const EdgeScratch& s, const Thresholds& t, const EdgeMaps& mp,
                         CodeCounts& n) noexcept {
  const int w = image.width();
  const int h = image.height();
  smooth_rows(image, k, shift, s);
  // Planes: [clear word][words]... for 3 rows x 4 planes, an all-clear row, candidates.
  const int words = bit_plane_words(w);
  BitWord* base = bit_plane_base(s.row);
  const auto plane = [&](int index) { return base + 1 + index * (words + 1); };
  std::array<RowBits, 3> ring{};
  for (int i = 0; i < 3; ++i) {
    ring[static_cast<std::size_t>(i)] =
        RowBits{plane(4 * i), plane(4 * i + 1), plane(4 * i + 2), plane(4 * i + 3)};
  }
  BitWord* clear = plane(12);
  BitWord* cand = plane(13);
  for (int i = 0; i < bit_plane_total_words(w); ++i) base[i] = 0;
  const RowBits none{clear, clear, clear, clear};
  const auto bits_of = [&](int y) -> const RowBits& {
    return (y < 0 || y >= h) ? none : ring[static_cast<std::size_t>(y % 3)];
  };
  const auto classify = [&](int y) {
    row_candidates(bits_of(y - 1), bits_of(y), bits_of(y + 1), words, cand);
    classify_row(s.response, y, t, cand, mp.codes.row(y).data(), mp.subpixel_dx.row(y).data(),
                 s.visited.row(y).data(), n);
  };
  for (int y = 0; y < h + 2; ++y) {
    if (y < h && y % 2 == 0) smooth_column_rows(s, k, y, w, h);
    const int yl = y - 2;  // rows up to yl + 2 (or the last) are smoothed
    if (yl < 0) continue;
    laplacian_row(s, yl, w, h);
    const RowBits& b = ring[static_cast<std::size_t>(yl % 3)];
    BitWord* up_le_down = yl > 0 ? ring[static_cast<std::size_t>((yl - 1) % 3)].le_down : nullptr;
    row_bits(s.response.row(yl).data(), yl > 0 ? s.response.row(yl - 1).data() : nullptr, w,
             t.dead_zone, b, up_le_down, words);
    if (yl > 0) classify(yl - 1);
  }
  if (h > 0) classify(h - 1);
}
