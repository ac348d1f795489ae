// HAL conformance suite for hal::StereoCamera, run against every camera implementation.
#pragma once

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "marvel/hal/stereo_camera.hpp"

namespace marvel::conformance {

/// `make` returns std::unique_ptr<hal::StereoCamera> ready to start() and able to deliver at
/// least `min_pairs` pairs.
template <class Factory>
void stereo_camera_suite(Factory make, int min_pairs = 3) {
  constexpr std::uint64_t kTimeout = 2'000'000'000;  // 2 s
  SECTION("camera: capture before start is not_ready") {
    auto camera = make();
    const core::ImageSize size = camera->image_size();
    std::vector<std::uint8_t> l(size.pixels()), r(size.pixels());
    const auto got = camera->capture({l.data(), size.width, size.height, size.width},
                                     {r.data(), size.width, size.height, size.width}, kTimeout);
    REQUIRE_FALSE(got.has_value());
    REQUIRE(got.error() == hal::Error::not_ready);
  }
  SECTION("camera: buffers of the wrong size are refused") {
    auto camera = make();
    REQUIRE(camera->start().has_value());
    const core::ImageSize size = camera->image_size();
    std::vector<std::uint8_t> l(size.pixels()), r(size.pixels());
    const auto got = camera->capture({l.data(), size.width - 1, size.height, size.width},
                                     {r.data(), size.width, size.height, size.width}, kTimeout);
    REQUIRE_FALSE(got.has_value());
    REQUIRE(got.error() == hal::Error::invalid_argument);
    REQUIRE(camera->stop().has_value());
  }
  SECTION("camera: pairs arrive with rising sequence numbers and ordered timestamps") {
    auto camera = make();
    const core::ImageSize size = camera->image_size();
    REQUIRE(size.width > 0);
    REQUIRE(size.height > 0);
    REQUIRE(camera->start().has_value());
    std::vector<std::uint8_t> l(size.pixels()), r(size.pixels());
    std::uint64_t last_ts = 0;
    std::uint32_t last_seq = 0;
    for (int i = 0; i < min_pairs; ++i) {
      const auto got = camera->capture({l.data(), size.width, size.height, size.width},
                                       {r.data(), size.width, size.height, size.width}, kTimeout);
      REQUIRE(got.has_value());
      if (i > 0) {
        REQUIRE(got->sequence > last_seq);
        REQUIRE(got->left_timestamp_ns >= last_ts);
      }
      last_seq = got->sequence;
      last_ts = got->left_timestamp_ns;
    }
    REQUIRE(camera->counters().pairs >= static_cast<std::uint64_t>(min_pairs));
    REQUIRE(camera->stop().has_value());
    REQUIRE(camera->stop().has_value());  // idempotent
  }
}

}  // namespace marvel::conformance
