// Tests of marvel_imageio on the real Middlebury v2 PNGs shipped in the shared data folder.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/imageio/read.hpp"

namespace fs = std::filesystem;
using namespace marvel::imageio;

namespace {

const fs::path kMiddlebury = fs::path(MARVEL_SHARED_DATA_DIR) / "stereo" / "middlebury-v2";

/// The scenes as SOURCES.md documents them: size, ground-truth scale, disparity range 0..max.
struct Scene {
  std::string_view name;
  int width;
  int height;
  int scale;
  int max_disparity;
};
constexpr std::array<Scene, 3> kScenes = {
    {{"tsukuba", 384, 288, 16, 15}, {"venus", 434, 383, 8, 19}, {"teddy", 450, 375, 4, 58}}};
const std::set<std::string> kSceneFiles = {"imL.png",    "imR.png", "groundtruth.png",
                                           "nonocc.png", "all.png", "disc.png"};

fs::path scene_file(const Scene& scene, std::string_view file) {
  return kMiddlebury / std::string(scene.name) / std::string(file);
}

Image8 load(const fs::path& path, SampleMode mode = SampleMode::scaled) {
  auto image = read_image_u8(path, ReadOptions{.samples = mode});
  if (!image) FAIL(image.error().describe());
  return std::move(*image);
}

std::set<int> distinct_values(const Image8& image) {
  std::array<bool, 256> seen{};
  for (const auto v : image.pixels()) seen[v] = true;
  std::set<int> values;
  for (int v = 0; v < 256; ++v) {
    if (seen[static_cast<std::size_t>(v)]) values.insert(v);
  }
  return values;
}

}  // namespace

TEST_CASE("Middlebury v2: the shipped scenes and their files are present", "[imageio][data]") {
  INFO("data folder: " << kMiddlebury.string());
  REQUIRE(fs::is_directory(kMiddlebury));  // The data always ships: missing data is a failure.
  std::set<std::string> found;
  for (const auto& entry : fs::directory_iterator(kMiddlebury)) {
    if (entry.is_directory()) found.insert(entry.path().filename().string());
  }
  for (const auto& scene : kScenes) {
    INFO("scene " << scene.name);
    REQUIRE(found.count(std::string(scene.name)) == 1);
    std::set<std::string> files;
    for (const auto& entry : fs::directory_iterator(kMiddlebury / std::string(scene.name))) {
      if (entry.path().extension() == ".png") files.insert(entry.path().filename().string());
    }
    CHECK(std::includes(files.begin(), files.end(), kSceneFiles.begin(), kSceneFiles.end()));
    // The scale the table above uses is the one the scene's info.txt states on its first line.
    std::ifstream info(scene_file(scene, "info.txt"));
    int scale = 0;
    REQUIRE(info >> scale);
    CHECK(scale == scene.scale);
  }
}

TEST_CASE("Middlebury v2: every PNG loads at the scene's size, the same in both modes",
          "[imageio][data]") {
  REQUIRE(fs::is_directory(kMiddlebury));
  int loaded = 0;
  for (const auto& scene : kScenes) {
    for (const auto& entry : fs::directory_iterator(kMiddlebury / std::string(scene.name))) {
      if (entry.path().extension() != ".png") continue;
      INFO(entry.path().string());
      const auto info = read_image_info(entry.path());
      REQUIRE(info);
      CHECK(info->format == FileFormat::png);
      CHECK(info->width == scene.width);
      CHECK(info->height == scene.height);
      const Image8 scaled = load(entry.path(), SampleMode::scaled);
      CHECK(scaled.width() == scene.width);
      CHECK(scaled.height() == scene.height);
      // None of these files is 16-bit or low-depth greyscale, so raw values equal scaled ones.
      CHECK(load(entry.path(), SampleMode::raw) == scaled);
      const auto rgb = read_image_rgb8(entry.path());
      REQUIRE(rgb);
      CHECK(rgb->size() == scaled.size());
      ++loaded;
    }
  }
  CHECK(loaded >= static_cast<int>(kScenes.size() * kSceneFiles.size()));
}

TEST_CASE("Middlebury v2: ground truth disparities lie in the documented range",
          "[imageio][data]") {
  for (const auto& scene : kScenes) {
    INFO("scene " << scene.name);
    const Image8 truth = load(scene_file(scene, "groundtruth.png"), SampleMode::raw);
    REQUIRE(truth.size() == (marvel::core::ImageSize{scene.width, scene.height}));
    int zero = 0;
    int positive = 0;
    int max_disparity = 0;
    for (const auto v : truth.pixels()) {
      const int disparity = v / scene.scale;  // Whole pixels.
      max_disparity = std::max(max_disparity, disparity);
      if (v == 0) ++zero;
      if (disparity > 0) ++positive;
    }
    CHECK(max_disparity <= scene.max_disparity);
    // The map spans its range: a palette index or unscaled value would stay far below it.
    CHECK(2 * max_disparity >= scene.max_disparity);
    CHECK(positive > truth.width() * truth.height() / 2);
    // A disparity map, not a mask or palette indices: many levels.
    CHECK(distinct_values(truth).size() > 4);
    if (scene.name == "tsukuba") CHECK(zero > 0);  // Tsukuba marks its unknown border with 0.
    // Unknown (0) pixels are never evaluated.
    const Image8 all = load(scene_file(scene, "all.png"));
    REQUIRE(all.size() == truth.size());
    for (std::size_t i = 0; i < all.pixels().size(); ++i) {
      if (truth.pixels()[i] == 0 && all.pixels()[i] != 0) {
        FAIL("pixel " << i << " has unknown disparity but is evaluated");
      }
    }
  }
}

TEST_CASE("Middlebury v2: masks hold 0 and 255 and nest", "[imageio][data]") {
  for (const auto& scene : kScenes) {
    INFO("scene " << scene.name);
    const Image8 nonocc = load(scene_file(scene, "nonocc.png"));
    const Image8 all = load(scene_file(scene, "all.png"));
    const Image8 disc = load(scene_file(scene, "disc.png"));
    CHECK(distinct_values(nonocc) == std::set<int>{0, 255});
    CHECK(distinct_values(all) == std::set<int>{0, 255});
    // disc.png: 255 near discontinuities, 128 elsewhere in the non-occluded region, 0 outside.
    const auto disc_values = distinct_values(disc);
    CHECK(disc_values.count(0) == 1);
    CHECK(disc_values.count(255) == 1);
    const std::set<int> disc_allowed = {0, 128, 255};
    CHECK(std::includes(disc_allowed.begin(), disc_allowed.end(), disc_values.begin(),
                        disc_values.end()));
    REQUIRE(all.size() == nonocc.size());
    REQUIRE(disc.size() == nonocc.size());
    int violations = 0;
    for (std::size_t i = 0; i < nonocc.pixels().size(); ++i) {
      if (nonocc.pixels()[i] == 255 && all.pixels()[i] != 255) ++violations;
      if ((disc.pixels()[i] != 0) != (nonocc.pixels()[i] == 255)) ++violations;
    }
    CHECK(violations == 0);
  }
}

TEST_CASE("Middlebury v2: left and right images convert to grey by luma", "[imageio][data]") {
  for (const auto& scene : kScenes) {
    INFO("scene " << scene.name);
    const Image8 left = load(scene_file(scene, "imL.png"));
    const Image8 right = load(scene_file(scene, "imR.png"));
    for (const Image8* image : {&left, &right}) {
      const auto [lo, hi] = std::minmax_element(image->pixels().begin(), image->pixels().end());
      CHECK(int{*hi} - int{*lo} > 64);
    }
    CHECK(left != right);
    const auto colour = read_image_rgb8(scene_file(scene, "imL.png"));
    REQUIRE(colour);
    REQUIRE(colour->size() == left.size());
    int mismatches = 0;
    for (std::size_t i = 0; i < left.pixels().size(); ++i) {
      const Rgb8 c = colour->pixels()[i];
      // Luma 0.299 R + 0.587 G + 0.114 B, rounded half up.
      const int weighted = 299 * c.r + 587 * c.g + 114 * c.b;
      if ((2 * weighted + 1000) / 2000 != left.pixels()[i]) ++mismatches;
    }
    CHECK(mismatches == 0);
  }
}

TEST_CASE("Middlebury v2: decode_image_u8_into matches decode_image_u8 bit for bit",
          "[imageio][data]") {
  REQUIRE(fs::is_directory(kMiddlebury));
  DecodeScratch scratch;
  int checked = 0;
  for (const auto& scene : kScenes) {
    for (const auto& file : kSceneFiles) {
      const fs::path path = scene_file(scene, file);
      INFO(path.string());
      std::ifstream in(path, std::ios::binary);
      const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                            std::istreambuf_iterator<char>()};
      REQUIRE(!bytes.empty());
      for (const auto mode : {SampleMode::scaled, SampleMode::raw}) {
        const auto expected = decode_image_u8(bytes, path.string(), {.samples = mode});
        REQUIRE(expected);
        // A padded buffer: the decoder must honour the stride.
        const int stride = scene.width + 3;
        std::vector<std::uint8_t> buffer(static_cast<std::size_t>(stride * scene.height), 0x5A);
        const marvel::core::ImageU8 view(buffer.data(), scene.width, scene.height, stride);
        const auto ok =
            decode_image_u8_into(bytes, path.string(), view, {.samples = mode}, scratch);
        if (!ok) FAIL(ok.error().describe());
        CHECK(Image8::copy_of(marvel::core::ConstImageU8(view)) == *expected);
        CHECK(buffer[static_cast<std::size_t>(stride - 1)] == 0x5A);
        Image8 from_file(scene.width, scene.height);
        REQUIRE(read_image_u8_into(path, from_file.view(), {.samples = mode}, scratch));
        CHECK(from_file == *expected);
      }
      ++checked;
    }
  }
  CHECK(checked == static_cast<int>(kScenes.size() * kSceneFiles.size()));
}
