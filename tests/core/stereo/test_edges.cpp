// Tests of the multi-scale LoG zero-crossing stage and contour linking (thesis 3.1, 3.3).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "marvel/core/stereo/edges.hpp"
#include "stereo_test_support.hpp"

using namespace marvel::core;
using namespace marvel::core::stereo;
using marvel::test::stereo::TestImage;

namespace {

/// Owned scratch and maps for one image size.
struct EdgeBuffers {
  int w;
  int h;
  std::vector<float> a, b, r, sub;
  std::vector<std::uint8_t> visited, codes;
  std::vector<float> row;
  std::vector<EdgePoint> point_storage;
  std::vector<EdgeContour> contour_storage;
  EdgeBuffers(int width, int height)
      : w(width),
        h(height),
        a(n()),
        b(n()),
        r(n()),
        sub(n()),
        visited(n()),
        codes(n()),
        row(static_cast<std::size_t>(std::max(w, h) + 2 * kMaxKernelRadius)),
        point_storage(n()),
        contour_storage(n()) {}
  [[nodiscard]] std::size_t n() const { return static_cast<std::size_t>(w) * h; }
  EdgeScratch scratch() {
    return {ImageF32(a.data(), w, h, w), ImageF32(b.data(), w, h, w), ImageF32(r.data(), w, h, w),
            ImageU8(visited.data(), w, h, w), std::span<float>(row)};
  }
  EdgeMaps maps() { return {ImageU8(codes.data(), w, h, w), ImageF32(sub.data(), w, h, w)}; }
  [[nodiscard]] std::uint8_t code(int x, int y) const {
    return codes[static_cast<std::size_t>(y) * w + x];
  }
};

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
