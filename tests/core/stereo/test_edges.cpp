// Tests of the multi-scale LoG zero-crossing stage and contour linking (thesis 3.1, 3.3), and
// of the fast path against the straightforward reference in edges_reference.hpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "edges_reference.hpp"
#include "marvel/core/stereo/edges.hpp"
#include "middlebury_support.hpp"
#include "stereo_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;
using marvel::test::stereo::EdgeBuffers;
using marvel::test::stereo::TestImage;
namespace ref = marvel::test::stereo::reference;

namespace {

TestImage step_image(int w, int h, double edge_x, std::uint8_t lo, std::uint8_t hi) {
  TestImage img(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // Box-filtered ideal step at edge_x.
      const double f = std::clamp(x + 0.5 - edge_x, 0.0, 1.0);
      img.at(x, y) = static_cast<std::uint8_t>(std::lround(lo + (hi - lo) * f));
    }
  }
  return img;
}

}  // namespace

TEST_CASE("default edge parameters are valid and coarse to fine") {
  const EdgeParams p;
  REQUIRE(EdgeDetector::validate(p).has_value());
  REQUIRE(p.scale_count >= 3);
  for (std::uint32_t i = 1; i < p.scale_count; ++i) {
    REQUIRE(p.filter_width_px[i] < p.filter_width_px[i - 1]);
  }
  EdgeParams bad = p;
  bad.filter_width_px[1] = 20.0f;  // not decreasing
  REQUIRE(EdgeDetector::validate(bad).error() == Error::invalid_argument);
  bad = p;
  bad.scale_count = 0;
  REQUIRE(EdgeDetector::validate(bad).error() == Error::invalid_argument);
  bad = p;
  bad.filter_width_px[0] = 100.0f;  // kernel too wide
  REQUIRE(EdgeDetector::validate(bad).error() == Error::invalid_argument);
}

TEST_CASE("a vertical step edge gives zero crossings at its column, signed by contrast") {
  const double edge_x = 40.3;  // crossing at the step position
  EdgeBuffers buf(96, 48);
  const EdgeDetector det{EdgeParams{}};
  for (int polarity = 0; polarity < 2; ++polarity) {
    const TestImage img =
        polarity == 0 ? step_image(96, 48, edge_x, 50, 200) : step_image(96, 48, edge_x, 200, 50);
    for (std::uint32_t scale = 0; scale < 3; ++scale) {
      Bounded<EdgePoint> points(buf.point_storage);
      Bounded<EdgeContour> contours(buf.contour_storage);
      auto st = det.run(img.view(), scale, buf.scratch(), buf.maps(), &points, &contours);
      REQUIRE(st.has_value());
      CAPTURE(polarity, scale);
      // One crossing per row, in a vertical contour, at the step (sub-pixel within 0.2 px).
      REQUIRE(st->zero_crossings == 48u);
      REQUIRE(contours.size() == 1u);
      REQUIRE(contours[0].count == 48u);
      for (const EdgePoint& p : points) {
        REQUIRE(std::fabs(p.x_px - edge_x) < 0.2);
        REQUIRE(p.x_pixel == 40);
        REQUIRE(p.sign == (polarity == 0 ? EdgeSign::positive : EdgeSign::negative));
        REQUIRE(p.scale == scale);
      }
      // The map agrees.
      REQUIRE(buf.code(40, 20) == code_of(polarity == 0 ? EdgeSign::positive : EdgeSign::negative));
      REQUIRE(buf.code(30, 20) == 0);
    }
  }
}

TEST_CASE("a horizontal step edge gives horizontal zero crossings") {
  TestImage img(64, 64, 60);
  for (int y = 32; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) img.at(x, y) = 190;
  }
  EdgeBuffers buf(64, 64);
  Bounded<EdgePoint> points(buf.point_storage);
  Bounded<EdgeContour> contours(buf.contour_storage);
  auto st =
      EdgeDetector{EdgeParams{}}.run(img.view(), 2, buf.scratch(), buf.maps(), &points, &contours);
  REQUIRE(st.has_value());
  REQUIRE(st->zero_crossings == 64u);
  REQUIRE(st->horizontal == 64u);
  for (const EdgePoint& p : points) {
    REQUIRE(p.sign == EdgeSign::horizontal);
    REQUIRE(std::abs(p.y_px - 32) <= 1);
  }
}

TEST_CASE("contours are 8-connected chains ordered by arc length") {
  // A bright disc: its zero crossings form one closed contour.
  TestImage img(80, 80, 40);
  for (int y = 0; y < 80; ++y) {
    for (int x = 0; x < 80; ++x) {
      if ((x - 40) * (x - 40) + (y - 38) * (y - 38) < 20 * 20) img.at(x, y) = 210;
    }
  }
  EdgeBuffers buf(80, 80);
  Bounded<EdgePoint> points(buf.point_storage);
  Bounded<EdgeContour> contours(buf.contour_storage);
  auto st =
      EdgeDetector{EdgeParams{}}.run(img.view(), 2, buf.scratch(), buf.maps(), &points, &contours);
  REQUIRE(st.has_value());
  REQUIRE(contours.size() >= 1u);
  // The longest contour goes round the disc, all three contrast classes occur on it.
  std::size_t longest = 0;
  for (std::size_t k = 0; k < contours.size(); ++k) {
    if (contours[k].count > contours[longest].count) longest = k;
  }
  REQUIRE(contours[longest].count > 100u);
  int pos = 0, neg = 0, hor = 0;
  for (std::uint32_t k = 0; k < contours.size(); ++k) {
    const EdgeContour& c = contours[k];
    for (std::uint32_t i = 0; i < c.count; ++i) {
      const EdgePoint& p = points[c.first + i];
      REQUIRE(p.contour == k);
      if (i > 0) {
        const EdgePoint& q = points[c.first + i - 1];
        REQUIRE(std::abs(p.x_pixel - q.x_pixel) <= 1);
        REQUIRE(std::abs(p.y_px - q.y_px) <= 1);
      }
      pos += p.sign == EdgeSign::positive;
      neg += p.sign == EdgeSign::negative;
      hor += p.sign == EdgeSign::horizontal;
      const double r = std::hypot(p.x_px - 40.0, p.y_px - 38.0);
      REQUIRE(std::fabs(r - 20.0) < 2.0);
    }
  }
  REQUIRE(pos > 10);
  REQUIRE(neg > 10);
  REQUIRE(hor > 10);
  // Left half of a bright disc is dark-to-bright (positive), right half negative.
  for (const EdgePoint& p : points) {
    if (p.sign == EdgeSign::positive) REQUIRE(p.x_px < 40.0f);
    if (p.sign == EdgeSign::negative) REQUIRE(p.x_px > 40.0f);
  }
  REQUIRE(st->points == points.size());
}

TEST_CASE("blank and saturated images have no zero crossings") {
  EdgeBuffers buf(64, 40);
  for (std::uint8_t v : {std::uint8_t{0}, std::uint8_t{255}, std::uint8_t{117}}) {
    TestImage img(64, 40, v);
    for (std::uint32_t s = 0; s < 3; ++s) {
      Bounded<EdgePoint> points(buf.point_storage);
      Bounded<EdgeContour> contours(buf.contour_storage);
      auto st = EdgeDetector{EdgeParams{}}.run(img.view(), s, buf.scratch(), buf.maps(), &points,
                                               &contours);
      REQUIRE(st.has_value());
      REQUIRE(st->zero_crossings == 0u);
      REQUIRE(points.empty());
      REQUIRE(contours.empty());
    }
  }
}

TEST_CASE("weak crossings below the contrast threshold are rejected") {
  const TestImage img = step_image(64, 32, 30.0, 100, 102);  // 2 grey levels
  EdgeBuffers buf(64, 32);
  EdgeParams p;
  p.min_contrast = 4.0f;
  Bounded<EdgePoint> points(buf.point_storage);
  Bounded<EdgeContour> contours(buf.contour_storage);
  auto st = EdgeDetector{p}.run(img.view(), 2, buf.scratch(), buf.maps(), &points, &contours);
  REQUIRE(st.has_value());
  REQUIRE(st->zero_crossings == 0u);
  REQUIRE(st->rejected_weak > 0u);
  p.min_contrast = 1.0f;
  points.reset();
  contours.reset();
  st = EdgeDetector{p}.run(img.view(), 2, buf.scratch(), buf.maps(), &points, &contours);
  REQUIRE(st->zero_crossings == 32u);
}

TEST_CASE("edge stage overflow is counted, small scratch is refused") {
  const TestImage img = step_image(64, 32, 30.0, 20, 220);
  EdgeBuffers buf(64, 32);
  std::vector<EdgePoint> few(10);
  Bounded<EdgePoint> points(few);
  Bounded<EdgeContour> contours(buf.contour_storage);
  auto st =
      EdgeDetector{EdgeParams{}}.run(img.view(), 2, buf.scratch(), buf.maps(), &points, &contours);
  REQUIRE(st.has_value());
  REQUIRE(points.size() == 10u);
  REQUIRE(st->points_dropped == 22u);
  EdgeBuffers small(32, 32);
  st = EdgeDetector{EdgeParams{}}.run(img.view(), 2, small.scratch(), small.maps(), nullptr,
                                      nullptr);
  REQUIRE(st.error() == Error::capacity_exceeded);
  st = EdgeDetector{EdgeParams{}}.run(img.view(), 3, buf.scratch(), buf.maps(), nullptr, nullptr);
  REQUIRE(st.error() == Error::invalid_argument);
}

namespace {

/// One core run with its outputs copied out.
struct CoreRun {
  EdgeStats stats;
  std::vector<float> response;
  std::vector<std::uint8_t> codes;
  std::vector<float> dx;
  std::vector<EdgePoint> points;
  std::vector<EdgeContour> contours;
};

CoreRun core_run(ConstImageU8 img, const EdgeParams& p, std::uint32_t scale, EdgeBuffers& buf) {
  Bounded<EdgePoint> points(buf.point_storage);
  Bounded<EdgeContour> contours(buf.contour_storage);
  auto st = EdgeDetector{p}.run(img, scale, buf.scratch(), buf.maps(), &points, &contours);
  REQUIRE(st.has_value());
  return CoreRun{*st,
                 buf.r,
                 buf.codes,
                 buf.sub,
                 std::vector<EdgePoint>(points.begin(), points.end()),
                 std::vector<EdgeContour>(contours.begin(), contours.end())};
}

bool same_point(const EdgePoint& a, const EdgePoint& b) {
  return a.x_px == b.x_px && a.y_px == b.y_px && a.sign == b.sign && a.scale == b.scale &&
         a.contour == b.contour && a.x_pixel == b.x_pixel;
}

bool same_contours(const std::vector<EdgePoint>& pa, const std::vector<EdgeContour>& ca,
                   const std::vector<EdgePoint>& pb, const std::vector<EdgeContour>& cb) {
  if (pa.size() != pb.size() || ca.size() != cb.size()) return false;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    if (!same_point(pa[i], pb[i])) return false;
  }
  for (std::size_t i = 0; i < ca.size(); ++i) {
    if (ca[i].first != cb[i].first || ca[i].count != cb[i].count || ca[i].scale != cb[i].scale) {
      return false;
    }
  }
  return true;
}

/// Test images: the synthetic thesis-size pair and the left images of the Middlebury scenes
/// (skipped with a warning when the data are missing).
std::vector<TestImage> test_images() {
  std::vector<TestImage> out;
  const auto pair =
      marvel::test::stereo::render_layers(288, 227,
                                          {marvel::test::stereo::Surface{-100, 400, 4.0, 0.02, 7},
                                           marvel::test::stereo::Surface{100, 190, 14.0, 0.0, 8}});
  out.push_back(pair.left);
  out.push_back(pair.right);
  for (const auto& scene : marvel::test::stereo::kMiddleburyScenes) {
    auto mb = marvel::test::stereo::load_middlebury(scene);
    if (!mb) {
      WARN("Middlebury data missing for " << scene.name);
      continue;
    }
    for (const auto* im : {&mb->left, &mb->right}) {
      TestImage t(im->width(), im->height());
      for (int y = 0; y < im->height(); ++y) {
        for (int x = 0; x < im->width(); ++x) t.at(x, y) = (*im)(x, y);
      }
      out.push_back(std::move(t));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("fast path: classification and linking equal the reference rules on its response") {
  // Given the core's response, the reference's rule-by-rule marking, classification and plain
  // linking must give the same bytes: codes, sub-pixel offsets, counts, points and contours.
  for (const TestImage& img : test_images()) {
    EdgeBuffers buf(img.width, img.height);
    for (const float shift : {0.0f, -0.165f}) {
      EdgeParams p;
      p.vertical_shift_px = shift;
      for (std::uint32_t s = 0; s < p.scale_count; ++s) {
        CAPTURE(img.width, img.height, shift, s);
        const CoreRun c = core_run(img.view(), p, s, buf);
        const ref::Plane resp{img.width, img.height, c.response};
        const float slope = static_cast<float>(
            ref::make_kernels(p.filter_width_px[s], ref::Kernel::discrete_laplacian)
                .unit_step_slope);
        const ref::Crossings x = ref::crossings(resp, p, slope);
        REQUIRE(x.codes == c.codes);
        REQUIRE(std::memcmp(x.dx.data(), c.dx.data(), x.dx.size() * sizeof(float)) == 0);
        REQUIRE(x.stats.zero_crossings == c.stats.zero_crossings);
        REQUIRE(x.stats.positive == c.stats.positive);
        REQUIRE(x.stats.negative == c.stats.negative);
        REQUIRE(x.stats.horizontal == c.stats.horizontal);
        REQUIRE(x.stats.rejected_weak == c.stats.rejected_weak);
        REQUIRE(c.stats.zero_crossings > 1000u);
        const ref::Linked l = ref::link(c.codes, c.dx, img.width, img.height, s);
        REQUIRE(same_contours(l.points, l.contours, c.points, c.contours));
        REQUIRE(c.stats.points == c.points.size());
        REQUIRE(c.stats.contours == c.contours.size());
      }
    }
  }
}

TEST_CASE("fast path: small and odd image sizes equal the reference rules at every border") {
  // Widths around the 8-pixel vectors and the 64-pixel words of the classification's bit
  // planes, heights down to one row: random and checkerboard images, each pixel's code,
  // offset, the counts and the contours as the rule-by-rule reference gives them.
  marvel::test::stereo::Rng rng(11);
  const std::pair<int, int> sizes[] = {{1, 1},  {2, 3},   {5, 1},   {9, 9},   {10, 2},
                                       {17, 4}, {63, 20}, {64, 64}, {65, 33}, {129, 7}};
  for (const auto& [w, h] : sizes) {
    for (int pattern = 0; pattern < 2; ++pattern) {
      TestImage img(w, h);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          img.at(x, y) = pattern == 0 ? static_cast<std::uint8_t>(rng.next() % 256)
                                      : static_cast<std::uint8_t>((x / 3 + y / 2) % 2 ? 200 : 30);
        }
      }
      EdgeBuffers buf(w, h);
      for (const float shift : {0.0f, 0.4f}) {
        EdgeParams p;
        p.vertical_shift_px = shift;
        for (std::uint32_t s = 0; s < p.scale_count; ++s) {
          CAPTURE(w, h, pattern, shift, s);
          const CoreRun c = core_run(img.view(), p, s, buf);
          const ref::Plane resp{w, h, c.response};
          const float slope = static_cast<float>(
              ref::make_kernels(p.filter_width_px[s], ref::Kernel::discrete_laplacian)
                  .unit_step_slope);
          const ref::Crossings x = ref::crossings(resp, p, slope);
          REQUIRE(x.codes == c.codes);
          REQUIRE(std::memcmp(x.dx.data(), c.dx.data(), x.dx.size() * sizeof(float)) == 0);
          REQUIRE(x.stats.positive == c.stats.positive);
          REQUIRE(x.stats.negative == c.stats.negative);
          REQUIRE(x.stats.horizontal == c.stats.horizontal);
          REQUIRE(x.stats.rejected_weak == c.stats.rejected_weak);
          const ref::Linked l = ref::link(c.codes, c.dx, w, h, s);
          REQUIRE(same_contours(l.points, l.contours, c.points, c.contours));
        }
      }
    }
  }
}

TEST_CASE(
    "fast path: the response equals the reference Gaussian + Laplacian within float rounding") {
  // Tolerance: |difference| <= 1e-4 of the response of a 255-level step (float sums in another
  // order; measured <= 7.4e-5); the zero-crossing maps then differ only where the response sits
  // on a decision boundary: at most 0.2% of the crossing pixels (measured: <= 0.1%), and the
  // sub-pixel x positions by at most 0.002 px.
  for (const TestImage& img : test_images()) {
    EdgeBuffers buf(img.width, img.height);
    const EdgeParams p;
    for (std::uint32_t s = 0; s < p.scale_count; ++s) {
      CAPTURE(img.width, img.height, s);
      const CoreRun c = core_run(img.view(), p, s, buf);
      const ref::Result r = ref::run(img.view(), p, s, ref::Kernel::discrete_laplacian);
      const double step_255 =
          255.0 *
          ref::make_kernels(p.filter_width_px[s], ref::Kernel::discrete_laplacian).unit_step_slope;
      double worst = 0.0;
      for (std::size_t i = 0; i < c.response.size(); ++i) {
        worst = std::max(worst, std::fabs(static_cast<double>(c.response[i] - r.response.v[i])));
      }
      CAPTURE(worst / step_255);
      REQUIRE(worst <= 1e-4 * step_255);
      std::size_t differ = 0;
      for (std::size_t i = 0; i < c.codes.size(); ++i) differ += c.codes[i] != r.crossings.codes[i];
      CAPTURE(differ, c.stats.zero_crossings);
      REQUIRE(static_cast<double>(differ) <= 2e-3 * c.stats.zero_crossings);
      if (differ == 0) {
        // Same contours of the same pixels; sub-pixel x within 0.002 px but for the few points
        // where the nearer of two row crossings swaps sides (at most 0.05% of the points).
        const std::vector<EdgePoint>& rp = r.linked.points;
        REQUIRE(rp.size() == c.points.size());
        std::size_t moved = 0;
        for (std::size_t i = 0; i < rp.size(); ++i) {
          EdgePoint a = rp[i];
          moved += std::fabs(a.x_px - c.points[i].x_px) > 2e-3f;
          a.x_px = c.points[i].x_px;
          REQUIRE(same_point(a, c.points[i]));
        }
        CAPTURE(moved);
        REQUIRE(static_cast<double>(moved) <= 5e-4 * static_cast<double>(rp.size()));
        REQUIRE(same_contours(rp, r.linked.contours, rp, c.contours));
      }
    }
  }
}

namespace {

/// Share of the crossing pixels of `a` that are crossings of `b` with the same code, and the
/// mean |dx difference| where both have the same row crossing.
struct Agreement {
  double same = 0.0;
  double mean_dx = 0.0;
  std::size_t crossings = 0;
};

Agreement agreement(const std::vector<std::uint8_t>& ca, const std::vector<float>& da,
                    const std::vector<std::uint8_t>& cb, const std::vector<float>& db) {
  std::size_t both = 0, total = 0, rows = 0;
  double dx = 0.0;
  for (std::size_t i = 0; i < ca.size(); ++i) {
    if (ca[i] == 0) continue;
    ++total;
    if (ca[i] != cb[i]) continue;
    ++both;
    if (ca[i] != code_of(EdgeSign::horizontal)) {
      ++rows;
      dx += std::fabs(static_cast<double>(da[i] - db[i]));
    }
  }
  return {static_cast<double>(both) / static_cast<double>(std::max<std::size_t>(total, 1)),
          dx / static_cast<double>(std::max<std::size_t>(rows, 1)), total};
}

}  // namespace

TEST_CASE("fast path against the sampled LoG of the earlier stage: documented differences") {
  // The earlier stage filtered with del^2 G sampled and cut at 3 sigma; the core smooths with
  // G cut at 4 sigma and takes fourth-order second differences. Against a near-exact del^2 G
  // (sampled, cut at 6 sigma) the core is the closer of the two at w = 12 and 8 (rms 0.07% and
  // 0.17% against 2.5% and 1.5%) and a little farther at w = 4 (1.6% against 0.3%). Measured on
  // the synthetic and Middlebury images: the crossing maps of the core and the earlier stage
  // share 82-90% of the crossings at w = 12, 91-96% at w = 8, 96-99% at w = 4; the core's
  // maps agree with the near-exact LoG's at least as well as the earlier stage's do at w = 12
  // and 8, and within 1.5 points at w = 4.
  for (const TestImage& img : test_images()) {
    EdgeBuffers buf(img.width, img.height);
    const EdgeParams p;
    for (std::uint32_t s = 0; s < p.scale_count; ++s) {
      const CoreRun c = core_run(img.view(), p, s, buf);
      const ref::Result old = ref::run(img.view(), p, s, ref::Kernel::sampled_log);
      const ref::Result exact = ref::run(img.view(), p, s, ref::Kernel::sampled_log, 6.0);
      const Agreement core_old = agreement(c.codes, c.dx, old.crossings.codes, old.crossings.dx);
      const Agreement core_exact =
          agreement(c.codes, c.dx, exact.crossings.codes, exact.crossings.dx);
      const Agreement old_exact = agreement(old.crossings.codes, old.crossings.dx,
                                            exact.crossings.codes, exact.crossings.dx);
      std::printf(
          "edges %3dx%-3d w=%2.0f: crossings core %6zu earlier %6zu; same as earlier %5.1f%% "
          "(|dx| %.3f px); same as exact LoG: core %5.1f%% (|dx| %.3f), earlier %5.1f%% (|dx| "
          "%.3f)\n",
          img.width, img.height, static_cast<double>(p.filter_width_px[s]), core_old.crossings,
          old_exact.crossings, 100.0 * core_old.same, core_old.mean_dx, 100.0 * core_exact.same,
          core_exact.mean_dx, 100.0 * old_exact.same, old_exact.mean_dx);
      CAPTURE(img.width, img.height, s, core_old.same, core_exact.same, old_exact.same);
      REQUIRE(core_old.same >= 0.80);
      REQUIRE(core_exact.same >= (s < 2 ? old_exact.same : 0.95));
      REQUIRE(core_exact.mean_dx < 0.02);
    }
  }
}

TEST_CASE("vertical resampling moves a horizontal edge by the fraction") {
  // A blurred horizontal step at row 32.4; the response's zero along a column, interpolated
  // linearly, moves up by the shift (row y of the filtered image is the input at y + shift).
  TestImage img(64, 64);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const double f = std::clamp(y + 0.5 - 32.4, 0.0, 1.0);
      img.at(x, y) = static_cast<std::uint8_t>(std::lround(40.0 + 160.0 * f));
    }
  }
  EdgeBuffers buf(64, 64);
  const auto zero_row = [&](float shift, std::uint32_t scale) {
    EdgeParams p;
    p.vertical_shift_px = shift;
    const CoreRun c = core_run(img.view(), p, scale, buf);
    REQUIRE(c.stats.horizontal == 64u);
    // The steepest sign change along column 30 (flat regions hold float noise of both signs).
    const int x = 30;
    double best = -1.0, at = 0.0;
    for (int y = 20; y < 44; ++y) {
      const float a = c.response[static_cast<std::size_t>(y * 64 + x)];
      const float b = c.response[static_cast<std::size_t>((y + 1) * 64 + x)];
      if ((a >= 0.0f) != (b >= 0.0f) && std::fabs(a - b) > best) {
        best = std::fabs(a - b);
        at = y + static_cast<double>(a / (a - b));
      }
    }
    REQUIRE(best > 0.0);
    return at;
  };
  for (std::uint32_t s = 0; s < 3; ++s) {
    const double y0 = zero_row(0.0f, s);
    for (const float shift : {-0.165f, 0.25f, -0.5f, 0.8f}) {
      CAPTURE(s, shift, y0);
      // Linear interpolation of the samples, then linear interpolation of the zero: within
      // 0.05 px of the exact move.
      REQUIRE(std::fabs(zero_row(shift, s) - (y0 - static_cast<double>(shift))) < 0.05);
    }
  }
}

TEST_CASE("right image parameters take the fractional part of the rig's vertical offset") {
  const EdgeParams left;
  REQUIRE(left.vertical_shift_px == 0.0f);
  REQUIRE(std::fabs(right_image_edge_params(left, -1.165f).vertical_shift_px + 0.165f) < 1e-6f);
  REQUIRE(std::fabs(right_image_edge_params(left, 2.4f).vertical_shift_px - 0.4f) < 1e-6f);
  REQUIRE(right_image_edge_params(left, 3.0f).vertical_shift_px == 0.0f);
  REQUIRE(right_image_edge_params(left, 0.0f).vertical_shift_px == 0.0f);
  REQUIRE(right_image_edge_params(left, -1.165f).min_contrast == left.min_contrast);
  EdgeParams bad;
  bad.vertical_shift_px = 1.0f;
  REQUIRE(EdgeDetector::validate(bad).error() == Error::invalid_argument);
  bad.vertical_shift_px = std::nanf("");
  REQUIRE(EdgeDetector::validate(bad).error() == Error::invalid_argument);
  bad.vertical_shift_px = -0.99f;
  REQUIRE(EdgeDetector::validate(bad).has_value());
}

TEST_CASE("edge stage: no allocations, the same bytes out on every run") {
  const auto pair =
      marvel::test::stereo::render_layers(288, 227,
                                          {marvel::test::stereo::Surface{-100, 400, 4.0, 0.02, 17},
                                           marvel::test::stereo::Surface{100, 190, 14.0, 0.0, 18}});
  EdgeBuffers buf(288, 227);
  EdgeParams p;
  p.vertical_shift_px = -0.165f;
  const EdgeDetector det(p);
  std::vector<CoreRun> runs;
  for (int rep = 0; rep < 2; ++rep) {
    for (std::uint32_t s = 0; s < p.scale_count; ++s) {
      // Dirty planes and outputs: nothing of a previous run may leak into the next.
      std::fill(buf.codes.begin(), buf.codes.end(), std::uint8_t{0xAB});
      std::fill(buf.sub.begin(), buf.sub.end(), 7.0f);
      std::fill(buf.visited.begin(), buf.visited.end(), std::uint8_t{1});
      bool ok = false;
      std::size_t n = 0;
      EdgeStats st;
      Bounded<EdgePoint> points(buf.point_storage);
      Bounded<EdgeContour> contours(buf.contour_storage);
      MARVEL_REQUIRE_NO_ALLOCATIONS({
        auto r = det.run(pair.left.view(), s, buf.scratch(), buf.maps(), &points, &contours);
        ok = r.has_value();
        if (ok) st = *r;
        n = points.size();
      });
      REQUIRE(ok);
      REQUIRE(n > 500u);
      runs.push_back(CoreRun{st, buf.r, buf.codes, buf.sub,
                             std::vector<EdgePoint>(points.begin(), points.end()),
                             std::vector<EdgeContour>(contours.begin(), contours.end())});
    }
  }
  for (std::uint32_t s = 0; s < p.scale_count; ++s) {
    const CoreRun& a = runs[s];
    const CoreRun& b = runs[s + p.scale_count];
    REQUIRE(std::memcmp(a.response.data(), b.response.data(), a.response.size() * 4) == 0);
    REQUIRE(a.codes == b.codes);
    REQUIRE(std::memcmp(a.dx.data(), b.dx.data(), a.dx.size() * 4) == 0);
    REQUIRE(same_contours(a.points, a.contours, b.points, b.contours));
  }
}
