// Tests of the core image views and fixed image buffers.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <vector>

#include "marvel/core/image.hpp"

using namespace marvel::core;

TEST_CASE("make_view checks sizes, strides and buffer length") {
  std::vector<std::uint8_t> px(10 * 5);
  REQUIRE(make_view(std::span(px), 10, 5).has_value());
  REQUIRE(make_view(std::span(px), 8, 5, 10).has_value());
  REQUIRE(make_view(std::span(px), 11, 5).error() == Error::capacity_exceeded);
  REQUIRE(make_view(std::span(px), 10, 6).error() == Error::capacity_exceeded);
  REQUIRE(make_view(std::span(px), -1, 5).error() == Error::invalid_argument);
  REQUIRE(make_view(std::span(px), 10, 5, 9).error() == Error::invalid_argument);
  // The last row may be short of a full stride.
  std::vector<std::uint8_t> tight(2 * 10 + 8);
  REQUIRE(make_view(std::span(tight), 8, 3, 10).has_value());
  REQUIRE(make_view(std::span(tight), 9, 3, 10).error() == Error::capacity_exceeded);
  const auto empty = make_view(std::span(px), 0, 0);
  REQUIRE(empty.has_value());
  REQUIRE(empty->empty());
}

TEST_CASE("views address pixels by (x, y) with the stride, for every pixel type") {
  std::array<float, 4 * 3> f{};
  auto view = make_view(std::span(f), 3, 3, 4).value();
  view(2, 1) = 7.5f;
  REQUIRE(f[1 * 4 + 2] == 7.5f);
  REQUIRE(view.row(1).size() == 3);
  REQUIRE(view.row(1)[2] == 7.5f);
  ConstImageF32 read_only = view;
  REQUIRE(read_only(2, 1) == 7.5f);

  std::array<std::int16_t, 6> s{};
  auto sv = make_view(std::span(s), 3, 2).value();
  sv(0, 1) = -300;
  REQUIRE(s[3] == -300);
}

TEST_CASE("sub-images are clipped to their parent") {
  std::array<std::uint8_t, 8 * 6> px{};
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i);
  const ImageU8 img = make_view(std::span(px), 8, 6).value();
  const ImageU8 sub = img.sub(2, 1, 3, 2);
  REQUIRE(sub.width() == 3);
  REQUIRE(sub.height() == 2);
  REQUIRE(sub(0, 0) == img(2, 1));
  REQUIRE(sub(2, 1) == img(4, 2));
  const ImageU8 clipped = img.sub(6, 4, 10, 10);
  REQUIRE(clipped.size() == ImageSize{2, 2});
  REQUIRE(img.sub(-5, -5, 3, 3).size() == ImageSize{0, 0});
  REQUIRE(img.sub(20, 20, 3, 3).empty());
}

TEST_CASE("ImageBuffer hands out views up to its capacity only") {
  static ImageBuffer<std::uint8_t, 288, 227> buffer;
  REQUIRE(buffer.view(288, 227).has_value());
  REQUIRE(buffer.view(144, 113).has_value());
  REQUIRE(buffer.view(289, 227).error() == Error::capacity_exceeded);
  REQUIRE(buffer.view(288, 228).error() == Error::capacity_exceeded);
  REQUIRE(buffer.pixels().size() == 288u * 227u);
}
