// Disparity-space plane processing of one left contour (thesis 3.3.1, 3.4, 3.5).
#include "marvel/core/stereo/disparity_space.hpp"

#include <algorithm>
#include <cmath>

#include "disparity_thinning.hpp"  // NOLINT(bugprone-suspicious-include)

namespace marvel::core::stereo {
namespace {

/// std::lround of a float (halves away from zero), inline: exact, since a float plus 0.5 is
/// exact in double.
constexpr long round_to_long(float v) noexcept {
  const double x = static_cast<double>(v);
  return x >= 0.0 ? static_cast<long>(x + 0.5) : -static_cast<long>(0.5 - x);
}

/// Flag bit of a cell already taken by a track while following (5-1).
constexpr std::uint8_t kClaimed = 0x80;

/// Thinning (3.3.1), in place, row by row (detail::thin_row): afterwards row i holds only its
/// kept cells (rows are compacted).
void thin(const DisparityPlane& p, int jump) noexcept {
  PlaneEntry* cells = p.cells.data();
  std::uint32_t read = p.offsets[0];
  std::uint32_t write = read;
  std::uint32_t prev_begin = write;
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    const std::uint32_t rb = read;
    const std::uint32_t re = p.offsets[i + 1];
    read = re;
    const std::uint32_t wb = write;
    p.offsets[i] = wb;
    if (p.horizontal[i] == 0) {
      write += detail::thin_row(cells + rb, re - rb, cells + prev_begin, wb - prev_begin, jump,
                                cells + wb);
    }
    prev_begin = wb;
  }
  p.offsets[p.rows] = write;
}

/// The thinning stage marks and count of a thinned plane (Fig. 3-11).
void mark_thinned(const DisparityPlane& p, std::span<PlaneRow> rows, PlaneStats& st) noexcept {
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    const std::uint32_t kept = p.offsets[i + 1] - p.offsets[i];
    st.cells += kept;
    rows[i].marks |= detail::thinned_row_marks(kept);
  }
}

/// Contour following (5-1): scans rows for unclaimed cells and traces each, taking in the next
/// row the unclaimed cell within [delta - c, delta + c] nearest delta (lower one on ties).
void follow(const DisparityPlane& p, int jump, PlaneScratch& s, PlaneStats& st) noexcept {
  PlaneEntry* cells = p.cells.data();
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    for (std::uint32_t c0 = p.offsets[i]; c0 < p.offsets[i + 1]; ++c0) {
      if (cells[c0].flags & kClaimed) continue;
      const bool store = !s.tracks.full();
      if (!store) ++st.tracks_dropped;
      PlaneTrack t;
      t.first_row = i;
      t.cell_offset = static_cast<std::uint32_t>(s.track_cells.size());
      bool storing = store;
      std::uint32_t cur = c0;
      for (std::uint32_t r = i; r < p.rows;) {
        PlaneEntry& e = cells[cur];
        e.flags |= kClaimed;
        if (storing) {
          if (s.track_cells.push(PlaneCell{static_cast<float>(e.column), e.value, false, false})) {
            ++t.count;
          } else {
            ++st.cells_dropped;
            storing = false;
          }
        }
        ++r;
        if (r >= p.rows) break;
        const int col = e.column;
        std::uint32_t found = 0;
        int found_dist = jump + 1;
        for (std::uint32_t q = p.offsets[r]; q < p.offsets[r + 1]; ++q) {
          const int c = cells[q].column;
          if (c < col - jump) continue;
          if (c > col + jump) break;
          if (cells[q].flags & kClaimed) continue;
          const int dist = c < col ? col - c : c - col;
          if (dist < found_dist) {
            found_dist = dist;
            found = q;
          }
        }
        if (found_dist > jump) break;
        cur = found;
      }
      if (store && t.count > 0) {
        t.matched_count = t.count;
        s.tracks.push(t);
        ++st.tracks;
      }
    }
  }
}

/// Horizontal segment extension (5-2.a): a track ending just before a horizontal section is
/// linked to the track starting right after it when the disparity change over the j points
/// crossed is at most j*h (nearest such track; lower index on ties).
void extend(const DisparityPlane& p, float h, PlaneScratch& s, PlaneStats& st) noexcept {
  std::span<PlaneTrack> tracks = s.tracks.items();
  for (PlaneTrack& t : tracks) {
    const std::uint32_t end = t.first_row + t.count - 1;
    std::uint32_t r = end + 1;
    if (r >= p.rows || p.horizontal[r] == 0) continue;
    while (r < p.rows && p.horizontal[r] != 0) ++r;
    if (r >= p.rows) continue;
    const float j = static_cast<float>(r - end);
    const float d_end = s.track_cells[t.cell_offset + t.count - 1].disparity;
    std::int32_t best = -1;
    float best_diff = 0.0f;
    // Tracks are found in row order, so those starting at row r are one run of the list.
    const auto first =
        std::lower_bound(tracks.begin(), tracks.end(), r,
                         [](const PlaneTrack& a, std::uint32_t row) { return a.first_row < row; });
    for (auto it = first; it != tracks.end() && it->first_row == r; ++it) {
      const PlaneTrack& cand = *it;
      if (cand.has_previous) continue;
      const float diff = std::fabs(s.track_cells[cand.cell_offset].disparity - d_end);
      if (diff <= j * h && (best < 0 || diff < best_diff)) {
        best = static_cast<std::int32_t>(it - tracks.begin());
        best_diff = diff;
      }
    }
    if (best >= 0) {
      t.next = best;
      tracks[static_cast<std::size_t>(best)].has_previous = true;
      ++st.extensions;
    }
  }
}

/// Concatenates linked tracks into chains, interpolating disparity linearly over the
/// horizontal points between them.
/// Returns the chains' cells: chain_cells, or track_cells themselves when no track is linked
/// (every chain is then one track with its own cells, which are not copied; the chain list
/// has room for every track and the chain cells for every track cell, so nothing is dropped
/// either way).
PlaneCell* flatten(PlaneScratch& s, PlaneStats& st) noexcept {
  std::span<const PlaneTrack> tracks = s.tracks.items();
  bool linked = false;
  for (const PlaneTrack& t : tracks) linked = linked || t.next >= 0;
  static_assert(decltype(s.chains)::kCapacity >= decltype(s.tracks)::kCapacity &&
                decltype(s.chain_cells)::kCapacity >= decltype(s.track_cells)::kCapacity);
  if (!linked) {
    for (const PlaneTrack& head : tracks) {
      PlaneTrack c;
      c.first_row = head.first_row;
      c.cell_offset = head.cell_offset;
      c.count = head.count;
      c.matched_count = head.count;
      if (c.count > 0) s.chains.push(c);
    }
    return s.track_cells.begin();
  }
  for (const PlaneTrack& head : tracks) {
    if (head.has_previous) continue;
    if (s.chains.full()) {
      ++st.tracks_dropped;
      continue;
    }
    PlaneTrack c;
    c.first_row = head.first_row;
    c.cell_offset = static_cast<std::uint32_t>(s.chain_cells.size());
    const PlaneTrack* cur = &head;
    bool ok = true;
    // Each link moves to a later track, so at most tracks.size() steps.
    for (std::size_t step = 0; step < tracks.size() && ok; ++step) {
      for (std::uint32_t q = 0; q < cur->count && ok; ++q) {
        ok = s.chain_cells.push(s.track_cells[cur->cell_offset + q]);
        if (ok) {
          ++c.count;
          ++c.matched_count;
        }
      }
      if (!ok || cur->next < 0) break;
      const PlaneTrack& nxt = tracks[static_cast<std::size_t>(cur->next)];
      const std::uint32_t end = cur->first_row + cur->count - 1;
      const PlaneCell& c0 = s.track_cells[cur->cell_offset + cur->count - 1];
      const PlaneCell& c1 = s.track_cells[nxt.cell_offset];
      const auto span_rows = static_cast<float>(nxt.first_row - end);
      for (std::uint32_t r = end + 1; r < nxt.first_row && ok; ++r) {
        const float t = static_cast<float>(r - end) / span_rows;
        ok = s.chain_cells.push(PlaneCell{c0.disparity + (c1.disparity - c0.disparity) * t,
                                          c0.disparity + (c1.disparity - c0.disparity) * t, true,
                                          false});
        if (ok) ++c.count;
      }
      cur = &nxt;
    }
    if (!ok) ++st.cells_dropped;
    if (c.count > 0) s.chains.push(c);
  }
  return s.chain_cells.begin();
}

/// The stage marks of 5-2.a, 5-2.b and 5-2.c (Figs. 3-12..3-14), in one pass over the rows:
/// extension on the rows covered by exactly one chain (all chains: 5-2.b has not run), figural
/// on those covered by exactly one chain that passed 5-2.b, gradient on those covered by exactly
/// one piece (after 5-2.c and its recheck; 5-3.a has not run). No cell of these lists is
/// removed (chains: 5-2.c removes cells of their copies only as pieces; pieces: runs of kept
/// cells), so a track covers all its rows: each coverage is the prefix sum of +1 at each
/// track's first row and -1 after its last.
void mark_unique(std::span<const PlaneTrack> chains, std::span<const PlaneTrack> pieces,
                 std::uint32_t n_rows, PlaneScratch& s, std::span<PlaneRow> rows) noexcept {
  std::array<std::int32_t, 3>* delta = s.coverage_delta.data();
  for (std::uint32_t i = 0; i <= n_rows; ++i) delta[i] = {};
  for (const PlaneTrack& t : chains) {
    const std::int32_t kept = t.removed ? 0 : 1;
    delta[t.first_row][0] += 1;
    delta[t.first_row + t.count][0] -= 1;
    delta[t.first_row][1] += kept;
    delta[t.first_row + t.count][1] -= kept;
  }
  for (const PlaneTrack& t : pieces) {
    ++delta[t.first_row][2];
    --delta[t.first_row + t.count][2];
  }
  std::int32_t extension = 0;
  std::int32_t figural = 0;
  std::int32_t gradient = 0;
  for (std::uint32_t i = 0; i < n_rows; ++i) {
    extension += delta[i][0];
    figural += delta[i][1];
    gradient += delta[i][2];
    rows[i].marks |= static_cast<std::uint8_t>((extension == 1 ? stage_mark::extension : 0) |
                                               (figural == 1 ? stage_mark::figural : 0) |
                                               (gradient == 1 ? stage_mark::gradient : 0));
  }
}

/// Largest distance of points (a, b) exclusive of a chain from the chord a-b; sets `at`.
float max_deviation(const PlaneCell* c, std::uint32_t a, std::uint32_t b,
                    std::uint32_t& at) noexcept {
  const float dx = static_cast<float>(b - a);
  const float dy = c[b].disparity - c[a].disparity;
  const float norm = std::sqrt(dx * dx + dy * dy);
  const float d0 = c[a].disparity;
  const auto raw_at = [&](std::uint32_t q) {
    return std::fabs(dy * static_cast<float>(q - a) - dx * (c[q].disparity - d0));
  };
  // The largest numerator first (no branch per point), then the first point whose quotient
  // equals the largest quotient: dividing by norm > 0 keeps the order of the numerators, so
  // this is the point (and the value) of taking every quotient in turn and keeping the first
  // largest. A numerator at least 1e-4 below the largest cannot round to the same quotient.
  float best_raw = 0.0f;
  for (std::uint32_t q = a + 1; q < b; ++q) {
    const float raw = raw_at(q);
    best_raw = raw > best_raw ? raw : best_raw;
  }
  at = a;
  const float best = best_raw / norm;
  if (!(best > 0.0f)) return 0.0f;
  const float near_best = best_raw * 0.9999f;
  for (std::uint32_t q = a + 1; q < b; ++q) {
    const float raw = raw_at(q);
    if (raw >= near_best && raw / norm == best) {
      at = q;
      break;
    }
  }
  return best;
}

/// Disparity gradient (5-2.c): split-and-merge straight-line approximation [Pavlidis 1982]
/// of the chain in (arc length, disparity) with the line tolerance; cells of segments steeper
/// than g are removed (endpoints shared with an accepted segment stay).
void disparity_gradient(PlaneTrack& chain, PlaneCell* c, const PlaneParams& prm, PlaneScratch& s,
                        PlaneStats& st) noexcept {
  const std::uint32_t n = chain.count;
  if (n < 2) return;
  std::uint32_t* is_break = s.breakpoints.data();
  for (std::uint32_t q = 0; q < n; ++q) is_break[q] = 0;
  is_break[0] = 1;
  is_break[n - 1] = 1;
  // Split: explicit stack of segments packed as (a << 16) | b; at most one push per new break.
  std::uint32_t top = 0;
  s.segment_stack[top++] = (0u << 16) | (n - 1);
  while (top > 0) {
    const std::uint32_t seg = s.segment_stack[--top];
    const std::uint32_t a = seg >> 16;
    const std::uint32_t b = seg & 0xFFFFu;
    if (b <= a + 1) continue;
    std::uint32_t at = a;
    if (max_deviation(c, a, b, at) <= prm.line_tolerance_px) continue;
    is_break[at] = 1;
    if (top + 2 <= s.segment_stack.size()) {
      s.segment_stack[top++] = (a << 16) | at;
      s.segment_stack[top++] = (at << 16) | b;
    }
  }
  // Merge: drop a breakpoint when the joined segment still fits; repeat while anything merges.
  for (int pass = 0; pass < 8; ++pass) {
    bool merged = false;
    std::uint32_t prev = 0;
    for (std::uint32_t q = 1; q + 1 < n; ++q) {
      if (is_break[q] == 0) continue;
      std::uint32_t next = q + 1;
      while (next < n - 1 && is_break[next] == 0) ++next;
      std::uint32_t at = 0;
      if (max_deviation(c, prev, next, at) <= prm.line_tolerance_px) {
        is_break[q] = 0;
        merged = true;
      } else {
        prev = q;
      }
    }
    if (!merged) break;
  }
  // Remove steep segments, then restore endpoints of accepted ones.
  bool any = false;
  for (int phase = 0; phase < 2; ++phase) {
    std::uint32_t a = 0;
    for (std::uint32_t b = 1; b < n; ++b) {
      if (is_break[b] == 0) continue;
      const float slope = std::fabs(c[b].disparity - c[a].disparity) / static_cast<float>(b - a);
      const bool steep = slope > prm.disparity_gradient_limit;
      if (phase == 0 && steep) {
        for (std::uint32_t q = a; q <= b; ++q) c[q].removed = true;
        ++st.removed_gradient;
        any = true;
      } else if (phase == 1 && !steep) {
        c[a].removed = false;
        c[b].removed = false;
      }
      a = b;
    }
  }
  (void)any;
}

/// Splits the surviving chains into pieces (maximal runs of kept cells) and rechecks figural
/// continuity on pieces of chains that lost cells.
void make_pieces(PlaneScratch& s, const PlaneCell* chain_cells, const PlaneParams& prm,
                 PlaneStats& st) noexcept {
  for (const PlaneTrack& chain : s.chains.items()) {
    if (chain.removed) continue;
    const PlaneCell* c = chain_cells + chain.cell_offset;
    std::uint32_t q = 0;
    while (q < chain.count) {
      if (c[q].removed) {
        ++q;
        continue;
      }
      const std::uint32_t a = q;
      std::uint32_t matched = 0;
      while (q < chain.count && !c[q].removed) {
        if (!c[q].interpolated) ++matched;
        ++q;
      }
      if (matched < prm.figural_continuity_length) {
        ++st.removed_recheck;
        continue;
      }
      PlaneTrack piece;
      piece.first_row = chain.first_row + a;
      piece.count = q - a;
      piece.cell_offset = chain.cell_offset + a;
      piece.matched_count = matched;
      if (!s.pieces.push(piece)) ++st.tracks_dropped;
    }
  }
}

/// Contour subsumption (5-3.a): match B (length n+1 from j) is subsumed by A (m+1 from i),
/// m > n, when i < j and i+m > j+n, or when A falls short of one end by at most xi < m - n
/// (a zero shortfall counts, so equal starts or ends qualify).
void subsume(PlaneScratch& s, const PlaneParams& prm, PlaneStats& st) noexcept {
  std::span<PlaneTrack> pieces = s.pieces.items();
  const auto xi = static_cast<std::int64_t>(prm.subsumption_relaxation);
  for (PlaneTrack& b : pieces) {
    const auto j = static_cast<std::int64_t>(b.first_row);
    const auto n = static_cast<std::int64_t>(b.count) - 1;
    for (const PlaneTrack& a : pieces) {
      const auto m = static_cast<std::int64_t>(a.count) - 1;
      if (&a == &b || m <= n) continue;
      const auto i = static_cast<std::int64_t>(a.first_row);
      const bool strict = i < j && i + m > j + n;
      const std::int64_t short_start = i > j ? i - j : 0;
      const std::int64_t short_end = (j + n) > (i + m) ? (j + n) - (i + m) : 0;
      const bool relaxed = (m - n) > xi && short_start <= xi && short_end <= xi;
      if (strict || relaxed) {
        b.has_previous = true;  // Scratch flag: subsumed (applied after all comparisons).
        break;
      }
    }
  }
  for (PlaneTrack& b : pieces) {
    if (b.has_previous) {
      b.removed = true;
      ++st.removed_subsumed;
    }
  }
}

/// Consistent disparities (5-3.b) and the per-row results. Work is proportional to the cells
/// of the surviving pieces (plus the nonzero histogram bins per ambiguous cell).
void consistent(const DisparityPlane& p, PlaneScratch& s, const PlaneCell* chain_cells,
                const PlaneParams& prm, std::span<PlaneRow> rows, PlaneStats& st) noexcept {
  std::span<const PlaneTrack> pieces = s.pieces.items();
  const PlaneCell* cells = chain_cells;
  for (std::uint32_t k = 0; k < p.disparities; ++k) s.histogram[k] = 0;
  for (std::uint32_t i = 0; i < p.rows; ++i) s.coverage[i] = 0;
  for (const PlaneTrack& t : pieces) {
    if (t.removed) continue;
    for (std::uint32_t q = 0; q < t.count; ++q) {
      const std::uint32_t r = t.first_row + q;
      if (s.coverage[r] == 0) {
        const PlaneCell& c = cells[t.cell_offset + q];
        rows[r].disparity = c.disparity;
        rows[r].value = c.value;
        rows[r].interpolated = c.interpolated;
      }
      ++s.coverage[r];
    }
  }
  const auto bin_of = [&](float d) {
    const long b = round_to_long(d);
    return static_cast<std::uint32_t>(std::clamp(b, 0L, static_cast<long>(p.disparities) - 1));
  };
  bool any_ambiguous = false;
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    if (s.coverage[i] == 1) {
      rows[i].state = RowState::matched;
      rows[i].marks |= stage_mark::subsumption | stage_mark::consistent;
      ++s.histogram[bin_of(rows[i].disparity)];
    } else if (s.coverage[i] >= 2) {
      any_ambiguous = true;
      rows[i].candidate_count = 0;
      s.best_count[i] = 0;
      s.near_distance[i] = -1.0f;  // none yet
    }
  }
  if (!any_ambiguous) return;
  std::uint32_t n_bins = 0;
  for (std::uint32_t k = 0; k < p.disparities; ++k) {
    if (s.histogram[k] != 0) s.histogram_bins[n_bins++] = static_cast<std::uint16_t>(k);
  }
  // Each candidate, in piece order: N_delta (the most unambiguous points at its disparity wins,
  // the first on ties) and its distance to the nearest unambiguous disparity (the nearest wins,
  // the first on ties).
  for (const PlaneTrack& t : pieces) {
    if (t.removed) continue;
    for (std::uint32_t q = 0; q < t.count; ++q) {
      const std::uint32_t i = t.first_row + q;
      if (s.coverage[i] < 2) continue;
      PlaneRow& row = rows[i];
      const PlaneCell& cell = cells[t.cell_offset + q];
      const float d = cell.disparity;
      if (row.candidate_count < kMaxRowCandidates) {
        row.candidates[row.candidate_count++] = cell.value;
      } else {
        ++st.candidates_dropped;
      }
      const int count = s.histogram[bin_of(d)];
      if (count > s.best_count[i]) {
        s.best_count[i] = count;
        s.best_cell[i] = cell;
      }
      if (n_bins == 0) continue;
      const std::uint16_t* bins = s.histogram_bins.data();
      const std::uint16_t* hi =
          std::lower_bound(bins, bins + n_bins, d,
                           [](std::uint16_t b, float v) { return static_cast<float>(b) < v; });
      float dist = -1.0f;
      if (hi != bins + n_bins) dist = static_cast<float>(*hi) - d;
      if (hi != bins) {
        const float lo_dist = d - static_cast<float>(*(hi - 1));
        if (dist < 0.0f || lo_dist < dist) dist = lo_dist;
      }
      if (s.near_distance[i] < 0.0f || dist < s.near_distance[i]) {
        s.near_distance[i] = dist;
        s.near_cell[i] = cell;
      }
    }
  }
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    if (s.coverage[i] < 2) continue;
    PlaneRow& row = rows[i];
    const PlaneCell* pick = nullptr;
    if (s.best_count[i] > 0) {
      pick = &s.best_cell[i];
    } else if (s.near_distance[i] >= 0.0f &&
               s.near_distance[i] <= prm.consistent_disparity_tolerance_px) {
      pick = &s.near_cell[i];
    }
    if (pick == nullptr) {
      row.state = RowState::ambiguous;
      ++st.left_ambiguous;
      continue;
    }
    row.state = RowState::matched;
    row.disparity = pick->disparity;
    row.value = pick->value;
    row.interpolated = pick->interpolated;
    row.marks |= stage_mark::consistent;
    ++st.resolved_consistent;
  }
}

}  // namespace

Result<PlaneStats> process_disparity_plane(const DisparityPlane& plane, const PlaneParams& prm,
                                           PlaneScratch& s, std::span<PlaneRow> rows,
                                           PlaneCheck check) noexcept {
  if (plane.rows > kMaxContourLength || plane.disparities > kMaxDisparities ||
      plane.disparities == 0 || plane.offsets.size() < static_cast<std::size_t>(plane.rows) + 1 ||
      plane.horizontal.size() < plane.rows || rows.size() < plane.rows ||
      plane.offsets[plane.rows] > plane.cells.size()) {
    return std::unexpected(Error::invalid_argument);
  }
  for (std::uint32_t i = 0; check == PlaneCheck::all && i < plane.rows; ++i) {
    const std::uint32_t a = plane.offsets[i];
    const std::uint32_t b = plane.offsets[i + 1];
    if (a > b) return std::unexpected(Error::invalid_argument);
    for (std::uint32_t q = a; q < b; ++q) {
      if (plane.cells[q].column >= plane.disparities ||
          (q > a && plane.cells[q].column <= plane.cells[q - 1].column)) {
        return std::unexpected(Error::invalid_argument);
      }
    }
  }
  if (!(prm.contour_jump_px >= 0.0f) || !(prm.horizontal_extension_px >= 0.0f) ||
      !(prm.disparity_gradient_limit >= 0.0f) || !(prm.line_tolerance_px >= 0.0f) ||
      !(prm.consistent_disparity_tolerance_px >= 0.0f) ||
      prm.contour_jump_px > static_cast<float>(kMaxDisparities)) {
    return std::unexpected(Error::invalid_argument);
  }
  PlaneStats st;
  st.candidates = plane.thinned ? plane.candidates : plane.offsets[plane.rows] - plane.offsets[0];
  for (std::uint32_t i = 0; i < plane.rows; ++i) rows[i] = PlaneRow{};
  s.tracks.reset();
  s.chains.reset();
  s.pieces.reset();
  s.track_cells.reset();
  s.chain_cells.reset();
  if (plane.rows == 0) return st;
  const int jump = static_cast<int>(std::ceil(prm.contour_jump_px));

  if (!plane.thinned) thin(plane, jump);  // 4 + thinning (3.3.1)
  mark_thinned(plane, rows, st);
  follow(plane, jump, s, st);                         // 5-1
  extend(plane, prm.horizontal_extension_px, s, st);  // 5-2.a
  PlaneCell* const chain_cells = flatten(s, st);
  for (PlaneTrack& c : s.chains.items()) {  // 5-2.b
    if (c.matched_count < prm.figural_continuity_length) {
      c.removed = true;
      ++st.removed_figural;
    }
  }
  for (PlaneTrack& c : s.chains.items()) {  // 5-2.c
    if (!c.removed) {
      disparity_gradient(c, chain_cells + c.cell_offset, prm, s, st);
    }
  }
  make_pieces(s, chain_cells, prm, st);                                  // 5-2.c recheck
  mark_unique(s.chains.items(), s.pieces.items(), plane.rows, s, rows);  // Figs. 3-12..3-14
  subsume(s, prm, st);                                                   // 5-3.a
  consistent(plane, s, chain_cells, prm, rows, st);                      // 5-3.b
  return st;
}

}  // namespace marvel::core::stereo
