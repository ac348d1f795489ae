// Tests of the disparity-space stereo matcher on synthetic pairs with known disparities.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/stereo/matcher.hpp"
#include "stereo_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;
using marvel::test::stereo::render_layers;
using marvel::test::stereo::Surface;
using marvel::test::stereo::SyntheticPair;
using marvel::test::stereo::TestImage;

namespace {

using Workspace = StereoWorkspace<profiles::thesis_288x227>;
Workspace& workspace() {
  static Workspace ws;
  return ws;
}
std::vector<MatchedEdgel>& edgel_storage() {
  static std::vector<MatchedEdgel> v(profiles::thesis_288x227.max_matches);
  return v;
}

MatchParams params_for(float dmin, float dmax) {
  MatchParams m;
  m.min_disparity_px = dmin;
  m.max_disparity_px = dmax;
  return m;
}

struct Score {
  std::size_t matched = 0;
  std::size_t with_truth = 0;  ///< Measured (non-interpolated) edgels with a truth value.
  std::size_t within_1px = 0;
  std::size_t interpolated = 0;  ///< Horizontal-extension edgels (3.4.1) with a truth value.
  std::size_t interpolated_within_1px = 0;
  static double ratio(std::size_t a, std::size_t b) {
    return b == 0 ? 1.0 : static_cast<double>(a) / static_cast<double>(b);
  }
  [[nodiscard]] double fraction() const {
    return with_truth == 0 ? 0.0 : ratio(within_1px, with_truth);
  }
  [[nodiscard]] double interpolated_fraction() const {
    return ratio(interpolated_within_1px, interpolated);
  }
};

/// Compares every matched edgel (measured and interpolated ones counted apart) with the truth at
/// its left pixel (the truth is taken at the nearest pixel and its neighbours, so points on the
/// boundary of two surfaces count as right if they match either side). `offset` is added to the
/// truth.
Score score(const Bounded<MatchedEdgel>& out, const SyntheticPair& pair, double offset = 0.0) {
  Score s;
  for (const MatchedEdgel& e : out) {
    ++s.matched;
    const int x = static_cast<int>(std::lround(e.x_left_px));
    const int y = e.y_px;
    bool any_truth = false;
    bool good = false;
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx;
      if (xx < 0 || xx >= pair.left.width) continue;
      const double t = pair.truth_at(xx, y);
      if (std::isnan(t)) continue;
      any_truth = true;
      if (std::fabs(e.disparity_px - (t + offset)) <= 1.0) good = true;
    }
    if (!any_truth) continue;
    if (e.interpolated) {
      ++s.interpolated;
      if (good) ++s.interpolated_within_1px;
      continue;
    }
    ++s.with_truth;
    if (good) ++s.within_1px;
  }
  return s;
}

}  // namespace

TEST_CASE("default match parameters are valid") {
  REQUIRE(StereoMatcher::validate(EdgeParams{}, MatchParams{}).has_value());
  MatchParams m;
  m.min_disparity_px = 0;
  m.max_disparity_px = 300;  // more columns than a plane holds (kMaxDisparities)
  REQUIRE(StereoMatcher::validate(EdgeParams{}, m).error() == Error::invalid_argument);
  m = MatchParams{};
  m.vertical_tolerance_px = -1;
  REQUIRE(StereoMatcher::validate(EdgeParams{}, m).error() == Error::invalid_argument);
  for (float r : {-0.1f, 1.5f, std::numeric_limits<float>::quiet_NaN()}) {
    m = MatchParams{};
    m.min_contrast_ratio = r;
    REQUIRE(StereoMatcher::validate(EdgeParams{}, m).error() == Error::invalid_argument);
  }
}

TEST_CASE("a textured fronto-parallel plane recovers its disparity") {
  for (double d : {3.0, 7.0, 12.5}) {
    const SyntheticPair pair = render_layers(288, 227, {Surface{-100, 400, d, 0.0, 11}});
    Bounded<MatchedEdgel> out(edgel_storage());
    const StereoMatcher matcher(EdgeParams{}, params_for(0, 24));
    auto st = matcher.run(pair.left.view(), pair.right.view(), workspace(), out);
    REQUIRE(st.has_value());
    const Score s = score(out, pair);
    CAPTURE(d, s.matched, s.with_truth, s.within_1px, st->scale[2].left_edges.zero_crossings);
    REQUIRE(s.with_truth > 2000u);
    REQUIRE(s.fraction() >= 0.97);
    REQUIRE(s.interpolated_fraction() >= 0.90);
    // Sub-pixel: the mean error is small.
    double sum = 0.0;
    std::size_t n = 0;
    for (const MatchedEdgel& e : out) {
      if (e.interpolated) continue;
      sum += std::fabs(e.disparity_px - d);
      ++n;
    }
    REQUIRE(sum / static_cast<double>(n) < 0.4);
  }
}

TEST_CASE("a slanted plane recovers its varying disparity") {
  // d = 4 + 0.04 x: from 4 to 15.5 px across the image.
  const SyntheticPair pair = render_layers(288, 227, {Surface{-100, 400, 4.0, 0.04, 21}});
  Bounded<MatchedEdgel> out(edgel_storage());
  const StereoMatcher matcher(EdgeParams{}, params_for(0, 24));
  auto st = matcher.run(pair.left.view(), pair.right.view(), workspace(), out);
  REQUIRE(st.has_value());
  const Score s = score(out, pair);
  CAPTURE(s.matched, s.with_truth, s.within_1px);
  REQUIRE(s.with_truth > 2000u);
  REQUIRE(s.fraction() >= 0.97);
  REQUIRE(s.interpolated_fraction() >= 0.90);
}

TEST_CASE("two surfaces at different depths are both recovered") {
  const SyntheticPair pair =
      render_layers(288, 227, {Surface{-100, 400, 3.0, 0.0, 31}, Surface{100, 190, 14.0, 0.0, 32}});
  Bounded<MatchedEdgel> out(edgel_storage());
  const StereoMatcher matcher(EdgeParams{}, params_for(0, 24));
  auto st = matcher.run(pair.left.view(), pair.right.view(), workspace(), out);
  REQUIRE(st.has_value());
  const Score s = score(out, pair);
  std::size_t near = 0, far = 0;
  for (const MatchedEdgel& e : out) {
    if (std::fabs(e.disparity_px - 14.0) <= 1.0) ++near;
    if (std::fabs(e.disparity_px - 3.0) <= 1.0) ++far;
  }
  CAPTURE(s.matched, s.with_truth, s.within_1px, near, far);
  // Achieved 99.9% of measured edgels within 1 px (96.8% before step 8 took the nearest
  // coarser match and the final figural recheck; the mismatches were at the occlusion
  // boundaries).
  REQUIRE(s.fraction() >= 0.99);
  REQUIRE(s.interpolated_fraction() >= 0.90);
  REQUIRE(near > 500u);
  REQUIRE(far > 1000u);
}

TEST_CASE("vertical and horizontal centre offsets enter the search and the disparity") {
  // Right image one row lower; the reported disparity includes cx_right - cx_left.
  const SyntheticPair pair =
      render_layers(288, 227, {Surface{-100, 400, 9.0, 0.0, 41}}, 4.0, /*right_row_shift=*/1);
  MatchParams m = params_for(-8, 16);
  m.vertical_offset_px = 1.165f;  // rounds to 1 row
  m.centre_offset_x_px = -5.5f;
  m.vertical_tolerance_px = 0;
  Bounded<MatchedEdgel> out(edgel_storage());
  auto st =
      StereoMatcher(EdgeParams{}, m).run(pair.left.view(), pair.right.view(), workspace(), out);
  REQUIRE(st.has_value());
  const Score s = score(out, pair, -5.5);
  CAPTURE(s.matched, s.with_truth, s.within_1px);
  REQUIRE(s.with_truth > 2000u);
  REQUIRE(s.fraction() >= 0.97);
  REQUIRE(s.interpolated_fraction() >= 0.90);
  // Without the vertical offset and with epsilon 0 most matches are lost or wrong.
  m.vertical_offset_px = 0.0f;
  Bounded<MatchedEdgel> out2(edgel_storage());
  auto st2 =
      StereoMatcher(EdgeParams{}, m).run(pair.left.view(), pair.right.view(), workspace(), out2);
  REQUIRE(st2.has_value());
  const Score s2 = score(out2, pair, -5.5);
  REQUIRE(s2.within_1px < s.within_1px);
}

TEST_CASE("matched edgels of one contour are consecutive, marks agree with the counters") {
  const SyntheticPair pair = render_layers(288, 227, {Surface{-100, 400, 6.0, 0.0, 51}});
  Bounded<MatchedEdgel> out(edgel_storage());
  auto& ws = workspace();
  auto st = StereoMatcher(EdgeParams{}, params_for(0, 24))
                .run(pair.left.view(), pair.right.view(), ws, out);
  REQUIRE(st.has_value());
  REQUIRE(st->matched == out.size());
  std::vector<bool> seen(ws.left_contours(2).size(), false);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i > 0 && out[i].contour != out[i - 1].contour) {
      REQUIRE_FALSE(seen[out[i].contour]);
    }
    seen[out[i].contour] = true;
    REQUIRE(out[i].scale == 2u);
  }
  for (std::uint32_t s = 0; s < st->scales; ++s) {
    const ScaleMatchStats& ss = st->scale[s];
    CAPTURE(s);
    // (Unambiguous counts need not shrink: removing a match can leave another one unique.)
    REQUIRE(ss.after_matching > 0u);
    REQUIRE(ss.after_consistency >= ss.after_subsumption);
    REQUIRE(ss.output <= ws.left_points(s).size());
    // Marks agree with the counters and with the disparities kept per point.
    const auto marks = ws.stage_marks(s);
    const auto disp = ws.point_disparities(s);
    std::uint32_t out_count = 0;
    for (std::size_t i = 0; i < marks.size(); ++i) {
      if (marks[i] & stage_mark::output) {
        ++out_count;
        REQUIRE(disp[i] != kNoDisparity);
      } else {
        REQUIRE(disp[i] == kNoDisparity);
      }
    }
    REQUIRE(out_count == ss.output);
  }
  REQUIRE(st->scale[2].output == out.size());
}

TEST_CASE("the matcher is deterministic") {
  const SyntheticPair pair =
      render_layers(288, 227, {Surface{-100, 400, 5.0, 0.01, 61}, Surface{60, 140, 15.0, 0.0, 62}});
  std::vector<MatchedEdgel> a(4096 * 4), b(4096 * 4);
  Bounded<MatchedEdgel> out_a(a), out_b(b);
  const StereoMatcher matcher(EdgeParams{}, params_for(0, 24));
  REQUIRE(matcher.run(pair.left.view(), pair.right.view(), workspace(), out_a).has_value());
  REQUIRE(matcher.run(pair.left.view(), pair.right.view(), workspace(), out_b).has_value());
  REQUIRE(out_a.size() == out_b.size());
  REQUIRE(out_a.size() > 0u);
  REQUIRE(std::memcmp(a.data(), b.data(), out_a.size() * sizeof(MatchedEdgel)) == 0);
}

TEST_CASE("blank, saturated, mismatched and oversized inputs") {
  const StereoMatcher matcher(EdgeParams{}, params_for(0, 24));
  for (std::uint8_t v : {std::uint8_t{0}, std::uint8_t{255}}) {
    TestImage img(288, 227, v);
    Bounded<MatchedEdgel> out(edgel_storage());
    auto st = matcher.run(img.view(), img.view(), workspace(), out);
    REQUIRE(st.has_value());
    REQUIRE(out.empty());
    REQUIRE(st->scale[0].left_edges.zero_crossings == 0u);
    REQUIRE(st->matched == 0u);
  }
  TestImage a(288, 227, 0), b(280, 227, 0);
  Bounded<MatchedEdgel> out(edgel_storage());
  REQUIRE(matcher.run(a.view(), b.view(), workspace(), out).error() == Error::size_mismatch);
  TestImage big(300, 227, 0);
  REQUIRE(matcher.run(big.view(), big.view(), workspace(), out).error() ==
          Error::capacity_exceeded);
  TestImage empty(0, 0);
  auto st = matcher.run(empty.view(), empty.view(), workspace(), out);
  REQUIRE(st.has_value());
  REQUIRE(out.empty());
}

TEST_CASE("output overflow is counted") {
  const SyntheticPair pair = render_layers(288, 227, {Surface{-100, 400, 6.0, 0.0, 71}});
  std::vector<MatchedEdgel> few(100);
  Bounded<MatchedEdgel> out(few);
  auto st = StereoMatcher(EdgeParams{}, params_for(0, 24))
                .run(pair.left.view(), pair.right.view(), workspace(), out);
  REQUIRE(st.has_value());
  REQUIRE(out.size() == 100u);
  REQUIRE(st->output_dropped > 0u);
  REQUIRE(out.dropped() == st->output_dropped);
}

TEST_CASE("a full matcher run allocates nothing") {
  const SyntheticPair pair = render_layers(
      288, 227, {Surface{-100, 400, 4.0, 0.02, 81}, Surface{120, 200, 13.0, 0.0, 82}});
  auto& ws = workspace();
  auto& storage = edgel_storage();
  const StereoMatcher matcher(EdgeParams{}, params_for(0, 24));
  bool ok = false;
  std::size_t n = 0;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    Bounded<MatchedEdgel> out(storage);
    auto st = matcher.run(pair.left.view(), pair.right.view(), ws, out);
    ok = st.has_value();
    n = out.size();
  });
  REQUIRE(ok);
  REQUIRE(n > 0u);
}

namespace {

/// Matches `pair` over 0..24 px with `m` (its range is overwritten) and scores it.
struct Run {
  MatchStats stats;
  Score score;
  std::size_t between = 0;  ///< Measured edgels with a disparity between the two layers' (±1).
};
Run run_with(const SyntheticPair& pair, MatchParams m, double near_d = 14.0, double far_d = 3.0) {
  m.min_disparity_px = 0;
  m.max_disparity_px = 24;
  Bounded<MatchedEdgel> out(edgel_storage());
  auto st =
      StereoMatcher(EdgeParams{}, m).run(pair.left.view(), pair.right.view(), workspace(), out);
  REQUIRE(st.has_value());
  Run r{*st, score(out, pair), 0};
  for (const MatchedEdgel& e : out) {
    if (!e.interpolated && e.disparity_px > far_d + 1.0 && e.disparity_px < near_d - 1.0) {
      ++r.between;
    }
  }
  return r;
}

SyntheticPair two_layers() {
  return render_layers(288, 227,
                       {Surface{-100, 400, 3.0, 0.0, 31}, Surface{100, 190, 14.0, 0.0, 32}});
}

}  // namespace

TEST_CASE("step 8 against the nearest coarser match rejects matches between two layers") {
  const SyntheticPair pair = two_layers();
  MatchParams range;
  range.coarse_nearest_consistency = false;
  const Run a = run_with(pair, range);
  const Run b = run_with(pair, MatchParams{});
  std::printf(
      "step 8 range: %zu measured, %.2f%% within 1 px, %zu between layers; nearest: %zu, "
      "%.2f%%, %zu\n",
      a.score.with_truth, 100.0 * a.score.fraction(), a.between, b.score.with_truth,
      100.0 * b.score.fraction(), b.between);
  CAPTURE(a.between, b.between, a.score.fraction(), b.score.fraction());
  REQUIRE(b.stats.scale[2].coarse_rejected > a.stats.scale[2].coarse_rejected);
  REQUIRE(b.between < a.between);
  REQUIRE(b.score.fraction() >= a.score.fraction());
}

TEST_CASE("the final figural recheck unmatches short runs and unanchored interpolations") {
  const SyntheticPair pair = two_layers();
  MatchParams off;
  off.final_figural_recheck = false;
  const Run a = run_with(pair, off);
  const Run b = run_with(pair, MatchParams{});
  std::printf(
      "recheck off: %zu + %zu interpolated, %.2f%% / %.2f%% within 1 px; on: %zu + %zu, "
      "%.2f%% / %.2f%% (%u unmatched)\n",
      a.score.with_truth, a.score.interpolated, 100.0 * a.score.fraction(),
      100.0 * a.score.interpolated_fraction(), b.score.with_truth, b.score.interpolated,
      100.0 * b.score.fraction(), 100.0 * b.score.interpolated_fraction(),
      b.stats.scale[2].removed_recheck);
  REQUIRE(a.stats.scale[2].removed_recheck == 0u);
  REQUIRE(b.stats.scale[2].removed_recheck > 0u);
  REQUIRE(b.score.matched < a.score.matched);
  REQUIRE(b.score.fraction() >= a.score.fraction());
  REQUIRE(b.score.interpolated_fraction() >= a.score.interpolated_fraction());
}

TEST_CASE("disparity updating along the contour averages out the crossings' noise") {
  const SyntheticPair pair = render_layers(288, 227, {Surface{-100, 400, 7.3, 0.0, 91}});
  const auto mean_error = [&](std::uint32_t points) {
    MatchParams m = params_for(0, 24);
    m.disparity_smoothing_points = points;
    Bounded<MatchedEdgel> out(edgel_storage());
    REQUIRE(StereoMatcher(EdgeParams{}, m)
                .run(pair.left.view(), pair.right.view(), workspace(), out)
                .has_value());
    double sum = 0.0;
    std::size_t n = 0;
    for (const MatchedEdgel& e : out) {
      if (e.interpolated) continue;
      sum += std::fabs(e.disparity_px - 7.3);
      ++n;
    }
    REQUIRE(n > 2000u);
    return sum / static_cast<double>(n);
  };
  const double raw = mean_error(0);
  const double smoothed = mean_error(3);
  std::printf("mean |error| of measured edgels: %.3f px per crossing, %.3f px updated\n", raw,
              smoothed);
  REQUIRE(smoothed < raw);
  MatchParams bad = params_for(0, 24);
  bad.disparity_smoothing_points = 65;
  REQUIRE(StereoMatcher::validate(EdgeParams{}, bad).error() == Error::invalid_argument);
}

TEST_CASE("uniqueness counts claims by left features, not by points of one contour") {
  // Oblique step edges, about 35 deg from the rows, 9 px disparity: neighbouring points of a
  // contour share rows, and their matches can round to one right column without being two
  // features. A second edge 9 px to the right makes a true second claimant for a wrong match.
  TestImage left(288, 227, 60), right(288, 227, 60);
  const double step = 1.0 / std::tan(35.0 * 3.14159265358979 / 180.0);  // x per row
  const auto coverage = [](int x, double e) { return std::clamp(x + 0.5 - e, 0.0, 1.0); };
  for (int y = 0; y < 227; ++y) {
    const double e = 40.0 + step * (y % 113);
    for (int x = 0; x < 288; ++x) {
      left.at(x, y) = marvel::test::stereo::to_u8(60.0 + 120.0 * coverage(x, e));
      right.at(x, y) = marvel::test::stereo::to_u8(60.0 + 120.0 * coverage(x, e - 9.0));
    }
  }
  Bounded<MatchedEdgel> out(edgel_storage());
  auto st = StereoMatcher(EdgeParams{}, params_for(0, 24))
                .run(left.view(), right.view(), workspace(), out);
  REQUIRE(st.has_value());
  std::size_t good = 0;
  for (const MatchedEdgel& e : out) {
    if (std::fabs(e.disparity_px - 9.0) <= 0.5) ++good;
  }
  const ScaleMatchStats& fine = st->scale[2];
  std::printf("oblique edge: %zu matched (%zu within 0.5 px), %u not unique, %u points\n",
              out.size(), good, fine.not_unique, fine.left_edges.points);
  CAPTURE(out.size(), good, fine.not_unique, fine.left_edges.points);
  REQUIRE(fine.not_unique == 0u);
  REQUIRE(good >= out.size() * 9 / 10);
  REQUIRE(out.size() >= fine.left_edges.points / 2);
}

TEST_CASE("contrast compatibility rejects matches whose two steps differ") {
  // A textured plane at 7 px; in the right image the texture of columns 120..199 is flattened
  // to a tenth of its contrast around its mean: the crossings there still exist in both
  // images, with steps in a ratio of about 1:10.
  const SyntheticPair pair = render_layers(288, 227, {Surface{-100, 400, 7.0, 0.0, 11}});
  TestImage flat = pair.right;
  for (int y = 0; y < flat.height; ++y) {
    for (int x = 120; x < 200; ++x) {
      flat.at(x, y) = marvel::test::stereo::to_u8(128.0 + 0.1 * (flat.at(x, y) - 128.0));
    }
  }
  const auto run = [&](const TestImage& right, float ratio, std::size_t& in_band) {
    MatchParams m = params_for(0, 24);
    m.min_contrast_ratio = ratio;
    Bounded<MatchedEdgel> out(edgel_storage());
    auto st = StereoMatcher(EdgeParams{}, m).run(pair.left.view(), right.view(), workspace(), out);
    REQUIRE(st.has_value());
    in_band = 0;
    for (const MatchedEdgel& e : out) {
      const double xr = e.x_left_px - e.disparity_px;
      if (!e.interpolated && xr >= 125.0 && xr < 195.0) ++in_band;
    }
    return std::make_pair(out.size(), st->scale[2].contrast_rejected);
  };
  std::size_t band_plain = 0;
  std::size_t band_off = 0;
  std::size_t band_on = 0;
  const auto plain = run(pair.right, MatchParams{}.min_contrast_ratio, band_plain);
  const auto off = run(flat, 0.0f, band_off);
  const auto on = run(flat, MatchParams{}.min_contrast_ratio, band_on);
  std::printf(
      "contrast: plain pair %zu matched, %u rejected; flattened band %zu / %zu matched "
      "in it without / with the check, %u rejected\n",
      plain.first, plain.second, band_off, band_on, on.second);
  CAPTURE(plain.first, plain.second, band_off, band_on, off.second, on.second);
  // The same texture in both images: (almost) nothing is rejected.
  REQUIRE(plain.second * 100 <= plain.first);
  REQUIRE(off.second == 0u);
  // The flattened band's matches pair a strong and a weak step: most are rejected.
  REQUIRE(band_off > 300u);
  REQUIRE(band_on * 5 < band_off);
  REQUIRE(on.second > 0u);
}

TEST_CASE("step 8 rejects output matches without a coarser match around them") {
  // Stripes of 1-2 px (random widths) of +-3 grey levels on a flat field, at 6 px: only the
  // finest channel's filter responds to them, so none of its matches has coarser support.
  TestImage left(288, 227, 128);
  TestImage right(288, 227, 128);
  std::vector<int> level(288, 128);
  std::uint32_t state = 12345u;
  bool up = true;
  for (int x = 40; x < 250; up = !up) {
    state = state * 1664525u + 1013904223u;
    const int width = 1 + static_cast<int>((state >> 16) % 2u);
    for (int k = 0; k < width && x < 250; ++k, ++x) {
      level[static_cast<std::size_t>(x)] = up ? 131 : 125;
    }
  }
  for (int y = 20; y < 210; ++y) {
    for (int x = 0; x < 288; ++x) {
      left.at(x, y) = static_cast<std::uint8_t>(level[static_cast<std::size_t>(x)]);
      if (x + 6 < 288) {
        right.at(x, y) = static_cast<std::uint8_t>(level[static_cast<std::size_t>(x + 6)]);
      }
    }
  }
  const auto run = [&](bool require, bool coarse_to_fine, std::size_t& right_d) {
    MatchParams m = params_for(0, 24);
    m.require_coarse_support = require;
    m.coarse_to_fine = coarse_to_fine;
    Bounded<MatchedEdgel> out(edgel_storage());
    auto st = StereoMatcher(EdgeParams{}, m).run(left.view(), right.view(), workspace(), out);
    REQUIRE(st.has_value());
    right_d = 0;
    for (const MatchedEdgel& e : out) right_d += std::fabs(e.disparity_px - 6.0f) <= 1.0f ? 1 : 0;
    return *st;
  };
  std::size_t right_off = 0;
  std::size_t right_on = 0;
  std::size_t right_alone = 0;
  const MatchStats off = run(false, true, right_off);
  const MatchStats on = run(true, true, right_on);
  const MatchStats alone = run(true, false, right_alone);
  std::printf(
      "fine stripes: coarser channels output %u, %u; finest %u matched without the rule (%zu "
      "within 1 px), %u with it (%u unsupported); %u without coarse-to-fine\n",
      off.scale[0].output, off.scale[1].output, off.matched, right_off, on.matched,
      on.scale[2].coarse_unsupported, alone.matched);
  CAPTURE(off.scale[0].output, off.scale[1].output, off.matched, on.matched,
          on.scale[2].coarse_unsupported, alone.matched);
  REQUIRE(off.scale[0].output + off.scale[1].output == 0u);
  REQUIRE(off.matched > 500u);
  REQUIRE(right_off * 100 >= off.matched * 99);  // the finest channel alone matches them right
  REQUIRE(off.scale[2].coarse_unsupported == 0u);
  // The rule's price: texture only the finest filter sees gives no output.
  REQUIRE(on.matched == 0u);
  REQUIRE(on.scale[2].coarse_unsupported > 0u);
  // Without coarse-to-fine there is no coarser channel to require.
  REQUIRE(alone.scale[2].coarse_unsupported == 0u);
  REQUIRE(alone.matched > 0u);

  // Where the coarser channels see the scene, the rule removes nothing there (two layers).
  const SyntheticPair pair = two_layers();
  MatchParams plain;
  plain.require_coarse_support = false;
  const Run a = run_with(pair, plain);
  const Run b = run_with(pair, MatchParams{});
  REQUIRE(b.stats.matched <= a.stats.matched);
  REQUIRE(b.between <= a.between);
  REQUIRE(b.score.fraction() >= a.score.fraction());
}
