// Tests of one disparity-space plane: following, validity checks, disambiguation (3.3.1-3.5).
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "marvel/core/stereo/disparity_space.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;

namespace {

/// A hand-drawn plane: rows x columns cells (drawn densely, handed over in the sparse form),
/// horizontal rows, and the processing buffers.
struct TestPlane {
  std::uint32_t rows;
  std::uint32_t cols;
  std::vector<std::uint8_t> cells;
  std::vector<std::uint8_t> horizontal;
  std::vector<PlaneRow> out;
  std::unique_ptr<PlaneScratch> scratch = std::make_unique<PlaneScratch>();
  TestPlane(std::uint32_t r, std::uint32_t c)
      : rows(r), cols(c), cells(static_cast<std::size_t>(r) * c), horizontal(r), out(r) {}
  void set(std::uint32_t i, int k) {
    if (k >= 0 && k < static_cast<int>(cols)) cells[i * cols + static_cast<std::uint32_t>(k)] = 1;
  }
  /// A line from (i0, d0) to (i1, d1) inclusive, rounded to cells.
  void line(std::uint32_t i0, std::uint32_t i1, double d0, double d1) {
    for (std::uint32_t i = i0; i <= i1; ++i) {
      const double t = i1 == i0 ? 0.0 : static_cast<double>(i - i0) / (i1 - i0);
      set(i, static_cast<int>(std::lround(d0 + (d1 - d0) * t)));
    }
  }
  std::vector<PlaneEntry> entries;
  std::vector<std::uint32_t> offsets;
  PlaneStats run(const PlaneParams& p = {}, PlaneCheck check = PlaneCheck::all) {
    entries.clear();
    offsets.assign(1, 0);
    for (std::uint32_t i = 0; i < rows; ++i) {
      for (std::uint32_t k = 0; k < cols; ++k) {
        const std::uint8_t f = cells[i * cols + k];
        if (f != 0)
          entries.push_back(PlaneEntry{static_cast<float>(k), static_cast<std::uint16_t>(k), f});
      }
      offsets.push_back(static_cast<std::uint32_t>(entries.size()));
    }
    const DisparityPlane plane{entries, offsets, rows, cols, horizontal};
    auto st = process_disparity_plane(plane, p, *scratch, out, check);
    REQUIRE(st.has_value());
    return *st;
  }
  [[nodiscard]] bool matched_at(std::uint32_t i, double d) const {
    return out[i].state == RowState::matched && std::fabs(out[i].disparity - d) < 1e-3;
  }
};

}  // namespace

TEST_CASE("a constant-disparity line is followed and kept") {
  TestPlane p(30, 20);
  p.line(0, 29, 7, 7);
  const PlaneStats st = p.run();
  REQUIRE(st.tracks == 1u);
  for (std::uint32_t i = 0; i < 30; ++i) {
    REQUIRE(p.matched_at(i, 7));
    REQUIRE((p.out[i].marks & stage_mark::matched) != 0);
    REQUIRE((p.out[i].marks & stage_mark::consistent) != 0);
  }
}

TEST_CASE("thinning keeps one cell per row, preferring the least disparity variation") {
  TestPlane p(20, 20);
  // A three-wide band (the +-epsilon widening) around disparity 9.
  for (std::uint32_t i = 0; i < 20; ++i) {
    p.set(i, 8);
    p.set(i, 9);
    p.set(i, 10);
  }
  p.run();
  for (std::uint32_t i = 0; i < 20; ++i) REQUIRE(p.matched_at(i, 9));
  // A band whose left edge wanders stays on one disparity after the first row.
  TestPlane q(20, 20);
  for (std::uint32_t i = 0; i < 20; ++i) {
    q.set(i, 5 + static_cast<int>(i % 2));
    q.set(i, 6 + static_cast<int>(i % 2));
    q.set(i, 7);
  }
  q.run();
  for (std::uint32_t i = 1; i < 20; ++i) {
    REQUIRE(q.out[i].disparity == q.out[0].disparity);
  }
}

TEST_CASE("contour following breaks at disparity jumps larger than c") {
  TestPlane p(40, 40);
  p.line(0, 19, 5, 5);
  p.line(20, 39, 9, 9);  // jump of 4 > c = 2
  PlaneParams prm;
  prm.contour_jump_px = 2.0f;
  const PlaneStats st = p.run(prm);
  REQUIRE(st.tracks == 2u);
  TestPlane q(40, 40);
  q.line(0, 19, 5, 5);
  q.line(20, 39, 7, 7);  // jump of 2 = c: one track
  REQUIRE(q.run(prm).tracks == 1u);
}

TEST_CASE("figural continuity removes matched contours shorter than f") {
  TestPlane p(40, 30);
  p.line(0, 3, 4, 4);      // 4 points: too short
  p.line(10, 39, 12, 12);  // long
  PlaneParams prm;
  prm.figural_continuity_length = 6;
  const PlaneStats st = p.run(prm);
  REQUIRE(st.removed_figural == 1u);
  for (std::uint32_t i = 0; i < 4; ++i) {
    REQUIRE(p.out[i].state == RowState::unmatched);
    REQUIRE((p.out[i].marks & stage_mark::extension) != 0);
    REQUIRE((p.out[i].marks & stage_mark::figural) == 0);
  }
  for (std::uint32_t i = 10; i < 40; ++i) REQUIRE(p.matched_at(i, 12));
  // With f = 4 the short one survives.
  TestPlane q(40, 30);
  q.line(0, 3, 4, 4);
  prm.figural_continuity_length = 4;
  q.run(prm);
  REQUIRE(q.matched_at(0, 4));
}

TEST_CASE("horizontal segment extension bridges horizontal sections within j*h") {
  PlaneParams prm;
  prm.figural_continuity_length = 6;
  prm.horizontal_extension_px = 2.0f;
  prm.disparity_gradient_limit = 1.0f;  // the 1 px per point slope below passes 5-2.c
  TestPlane p(30, 40);
  p.line(0, 9, 10, 10);
  for (std::uint32_t i = 10; i < 15; ++i) p.horizontal[i] = 1;
  p.line(15, 29, 16, 16);  // 6 px over j = 6 points: within 6*h
  const PlaneStats st = p.run(prm);
  REQUIRE(st.extensions == 1u);
  for (std::uint32_t i = 10; i < 15; ++i) {
    REQUIRE(p.out[i].state == RowState::matched);
    REQUIRE(p.out[i].interpolated);
    REQUIRE(p.out[i].disparity == Approx(10.0 + (i - 9) * 1.0).margin(1e-4));
  }
  // Horizontal points are not counted by figural continuity: 2 + 3 matched points fail f = 6
  // even though the extended chain is 11 long.
  TestPlane q(11, 40);
  q.line(0, 1, 10, 10);
  for (std::uint32_t i = 2; i < 8; ++i) q.horizontal[i] = 1;
  q.line(8, 10, 10, 10);
  const PlaneStats sq = q.run(prm);
  REQUIRE(sq.extensions == 1u);
  REQUIRE(sq.removed_figural == 1u);
  for (std::uint32_t i = 0; i < 11; ++i) REQUIRE(q.out[i].state == RowState::unmatched);
  // Too large a change across the section: no extension, horizontal points stay unmatched.
  TestPlane r(30, 60);
  r.line(0, 9, 10, 10);
  for (std::uint32_t i = 10; i < 15; ++i) r.horizontal[i] = 1;
  r.line(15, 29, 30, 30);  // 20 px over 6 points > 12
  const PlaneStats sr = r.run(prm);
  REQUIRE(sr.extensions == 0u);
  for (std::uint32_t i = 10; i < 15; ++i) REQUIRE(r.out[i].state == RowState::unmatched);
  REQUIRE(r.matched_at(0, 10));
  REQUIRE(r.matched_at(29, 30));
}

TEST_CASE("the disparity gradient limit removes steep segments and rechecks continuity") {
  PlaneParams prm;
  prm.figural_continuity_length = 6;
  prm.disparity_gradient_limit = 1.0f;
  prm.contour_jump_px = 2.0f;
  // Flat 20, steep (2 px per point) 20, flat 20: one track (jumps of 2 = c).
  TestPlane p(60, 100);
  p.line(0, 19, 10, 10);
  p.line(20, 39, 12, 50);
  p.line(40, 59, 50, 50);
  const PlaneStats st = p.run(prm);
  REQUIRE(st.tracks == 1u);
  REQUIRE(st.removed_gradient >= 1u);
  for (std::uint32_t i = 0; i < 19; ++i) REQUIRE(p.matched_at(i, 10));
  for (std::uint32_t i = 41; i < 60; ++i) REQUIRE(p.matched_at(i, 50));
  for (std::uint32_t i = 22; i < 38; ++i) {
    REQUIRE(p.out[i].state == RowState::unmatched);
    REQUIRE((p.out[i].marks & stage_mark::figural) != 0);
    REQUIRE((p.out[i].marks & stage_mark::gradient) == 0);
  }
  // A gentle slope (0.5 px per point) is kept whole.
  TestPlane q(40, 60);
  q.line(0, 39, 10, 30);
  REQUIRE(q.run(prm).removed_gradient == 0u);
  for (std::uint32_t i = 0; i < 40; ++i) REQUIRE(q.out[i].state == RowState::matched);
  // Short flat ends left after removing a steep middle fail the figural recheck.
  TestPlane r(30, 100);
  r.line(0, 3, 10, 10);
  r.line(4, 25, 12, 54);
  r.line(26, 29, 54, 54);
  const PlaneStats sr = r.run(prm);
  REQUIRE(sr.removed_recheck >= 2u);
  for (std::uint32_t i = 0; i < 30; ++i) REQUIRE(r.out[i].state == RowState::unmatched);
}

TEST_CASE("contour subsumption removes matches covered by a longer one") {
  PlaneParams prm;
  prm.figural_continuity_length = 6;
  prm.subsumption_relaxation = 3;
  // Strict: long 0..39 at 5 covers short 10..19 at 20.
  TestPlane p(40, 40);
  p.line(0, 39, 5, 5);
  p.line(10, 19, 20, 20);
  const PlaneStats st = p.run(prm);
  REQUIRE(st.removed_subsumed == 1u);
  for (std::uint32_t i = 0; i < 40; ++i) REQUIRE(p.matched_at(i, 5));
  for (std::uint32_t i = 10; i < 20; ++i) {
    REQUIRE((p.out[i].marks & stage_mark::gradient) == 0);  // ambiguous before 5-3.a
    REQUIRE((p.out[i].marks & stage_mark::subsumption) != 0);
  }
  // Relaxed: the long one starts 2 (<= xi) after the short one, and is much longer.
  TestPlane q(40, 40);
  q.line(2, 39, 5, 5);
  q.line(0, 9, 20, 20);
  REQUIRE(q.run(prm).removed_subsumed == 1u);
  for (std::uint32_t i = 2; i < 40; ++i) REQUIRE(q.matched_at(i, 5));
  REQUIRE(q.out[0].state == RowState::unmatched);
  // Shortfall 5 > xi: no subsumption.
  TestPlane r(40, 40);
  r.line(5, 39, 5, 5);
  r.line(0, 9, 20, 20);
  REQUIRE(r.run(prm).removed_subsumed == 0u);
}

TEST_CASE("consistent disparities resolve the remaining ambiguous points") {
  PlaneParams prm;
  prm.figural_continuity_length = 6;
  // A: 0..19 at 5 (10 unambiguous points), B: 10..27 at 20 (8 unambiguous): rows 10..19 are
  // ambiguous, neither subsumes the other, N_5 = 10 > N_20 = 8 picks 5.
  TestPlane p(28, 40);
  p.line(0, 19, 5, 5);
  p.line(10, 27, 20, 20);
  const PlaneStats st = p.run(prm);
  REQUIRE(st.removed_subsumed == 0u);
  REQUIRE(st.resolved_consistent == 10u);
  for (std::uint32_t i = 10; i < 20; ++i) {
    REQUIRE((p.out[i].marks & stage_mark::subsumption) == 0);
    REQUIRE(p.matched_at(i, 5));
  }
  for (std::uint32_t i = 20; i < 28; ++i) REQUIRE(p.matched_at(i, 20));
  // Two equal full-length matches with no unambiguous support stay ambiguous for step 6.
  TestPlane q(20, 40);
  q.line(0, 19, 5, 5);
  q.line(0, 19, 25, 25);
  const PlaneStats sq = q.run(prm);
  REQUIRE(sq.left_ambiguous == 20u);
  for (std::uint32_t i = 0; i < 20; ++i) {
    REQUIRE(q.out[i].state == RowState::ambiguous);
    REQUIRE(q.out[i].candidate_count == 2u);
  }
}

TEST_CASE("plane processing refuses planes beyond its capacity or out of order") {
  std::vector<PlaneEntry> cells(10);
  std::vector<std::uint32_t> offsets(11, 0);
  std::vector<std::uint8_t> horiz(10);
  std::vector<PlaneRow> rows(10);
  auto scratch = std::make_unique<PlaneScratch>();
  const DisparityPlane too_wide{cells, offsets, 1, kMaxDisparities + 1, horiz};
  REQUIRE(process_disparity_plane(too_wide, {}, *scratch, rows).error() == Error::invalid_argument);
  // Offsets naming more cells than there are.
  offsets[5] = 11;
  const DisparityPlane short_cells{cells, offsets, 5, 4, horiz};
  REQUIRE(process_disparity_plane(short_cells, {}, *scratch, rows).error() ==
          Error::invalid_argument);
  // A column outside the plane, and columns not ascending within a row.
  offsets.assign(11, 0);
  offsets[1] = 2;
  offsets[2] = 2;
  cells[0].column = 1;
  cells[1].column = 7;
  const DisparityPlane out_of_range{cells, offsets, 2, 4, horiz};
  REQUIRE(process_disparity_plane(out_of_range, {}, *scratch, rows).error() ==
          Error::invalid_argument);
  cells[1].column = 1;
  const DisparityPlane unordered{cells, offsets, 2, 4, horiz};
  REQUIRE(process_disparity_plane(unordered, {}, *scratch, rows).error() ==
          Error::invalid_argument);
  cells[1].column = 2;
  const DisparityPlane fine{cells, offsets, 2, 4, horiz};
  REQUIRE(process_disparity_plane(fine, {}, *scratch, rows).has_value());
}

TEST_CASE("checking only the sizes gives the full check's results on a valid plane") {
  TestPlane p(60, 40);
  p.line(0, 29, 7, 9);
  p.line(10, 50, 20, 24);
  p.line(35, 59, 12, 30);  // steep: the gradient check removes pieces of it
  p.horizontal[31] = 1;
  p.horizontal[32] = 1;
  for (std::uint32_t k = 0; k < 40; ++k) p.cells[31 * 40 + k] = p.cells[32 * 40 + k] = 0;
  const PlaneStats full = p.run();
  const std::vector<PlaneRow> expected = p.out;
  const PlaneStats sizes = p.run({}, PlaneCheck::sizes);
  REQUIRE(full.tracks > 1u);
  CHECK(sizes.candidates == full.candidates);
  CHECK(sizes.cells == full.cells);
  CHECK(sizes.tracks == full.tracks);
  CHECK(sizes.removed_gradient == full.removed_gradient);
  CHECK(sizes.removed_subsumed == full.removed_subsumed);
  CHECK(sizes.left_ambiguous == full.left_ambiguous);
  std::uint32_t matched = 0;
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    const PlaneRow& a = expected[i];
    const PlaneRow& b = p.out[i];
    REQUIRE(a.state == b.state);
    REQUIRE(a.marks == b.marks);
    REQUIRE(a.disparity == b.disparity);
    REQUIRE(a.value == b.value);
    REQUIRE(a.candidate_count == b.candidate_count);
    matched += a.state == RowState::matched ? 1u : 0u;
  }
  REQUIRE(matched > 20u);
  // The sizes are still checked.
  std::vector<PlaneEntry> cells(4);
  std::vector<std::uint32_t> offsets(3, 0);
  std::vector<std::uint8_t> horiz(2);
  std::vector<PlaneRow> rows(2);
  const DisparityPlane too_wide{cells, offsets, 2, kMaxDisparities + 1, horiz};
  REQUIRE(process_disparity_plane(too_wide, {}, *p.scratch, rows, PlaneCheck::sizes).error() ==
          Error::invalid_argument);
  offsets[2] = 5;
  const DisparityPlane short_cells{cells, offsets, 2, 4, horiz};
  REQUIRE(process_disparity_plane(short_cells, {}, *p.scratch, rows, PlaneCheck::sizes).error() ==
          Error::invalid_argument);
}

TEST_CASE("a plane thinned by its caller gives the results of thinning it in the stage") {
  TestPlane p(60, 40);
  p.line(0, 29, 7, 9);
  p.line(0, 29, 8, 10);  // adjacent to the first line: runs of two cells that thinning narrows
  p.line(10, 50, 20, 24);
  p.line(35, 59, 12, 30);
  for (std::uint32_t i = 40; i < 50; ++i) p.set(i, 25);  // runs of two with the second line
  p.horizontal[31] = 1;
  p.horizontal[32] = 1;
  for (std::uint32_t k = 0; k < 40; ++k) p.cells[31 * 40 + k] = p.cells[32 * 40 + k] = 0;
  const PlaneStats full = p.run();
  const std::vector<PlaneRow> expected = p.out;
  REQUIRE(full.cells < full.candidates);  // thinning removed cells
  // The stage thinned p.entries in place: hand the thinned rows over as such.
  std::vector<PlaneEntry> thinned(p.entries.begin(), p.entries.begin() + p.offsets[p.rows]);
  for (PlaneEntry& e : thinned) e.flags &= kPlaneOnEpipolar | kPlaneNearEpipolar;  // as built
  const DisparityPlane plane{thinned,      p.offsets, p.rows,         p.cols,
                             p.horizontal, true,      full.candidates};
  auto st = process_disparity_plane(plane, {}, *p.scratch, p.out);
  REQUIRE(st.has_value());
  CHECK(st->candidates == full.candidates);
  CHECK(st->cells == full.cells);
  CHECK(st->tracks == full.tracks);
  CHECK(st->extensions == full.extensions);
  CHECK(st->removed_gradient == full.removed_gradient);
  CHECK(st->removed_subsumed == full.removed_subsumed);
  CHECK(st->left_ambiguous == full.left_ambiguous);
  for (std::uint32_t i = 0; i < p.rows; ++i) {
    REQUIRE(expected[i].state == p.out[i].state);
    REQUIRE(expected[i].marks == p.out[i].marks);
    REQUIRE(expected[i].disparity == p.out[i].disparity);
    REQUIRE(expected[i].value == p.out[i].value);
  }
}
