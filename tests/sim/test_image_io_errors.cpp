// Tests of marvel_imageio on broken input: a generated table of bad files, fuzzed bytes, bad
// writes.
#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "marvel/imageio/read.hpp"
#include "marvel/imageio/write.hpp"
#include "png_builder.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace marvel::imageio;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes text_bytes(std::string_view text) { return {text.begin(), text.end()}; }

Bytes concat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// A valid 8-bit grey PNG of 16 x 8 pixels written by the library itself.
Bytes good_png() {
  Image8 image(16, 8);
  for (std::size_t i = 0; i < image.pixels().size(); ++i) {
    image.pixels()[i] = static_cast<std::uint8_t>(i * 7);
  }
  auto png = encode_png(image.view());
  REQUIRE(png);
  return *png;
}

std::size_t idat_at(const Bytes& png) {
  const auto at = marvel::test::find_chunk(png, "IDAT");
  REQUIRE(at);
  return *at;
}

/// A PNG with a width x height IHDR (valid CRC) and a tiny image-data chunk.
Bytes png_with_size(std::uint32_t width, std::uint32_t height) {
  marvel::test::PngSpec spec{.width = 1, .height = 1};
  spec.samples = {0};
  Bytes png = marvel::test::build_png(spec);
  Bytes size;
  marvel::test::put_be32(size, width);
  marvel::test::put_be32(size, height);
  std::copy(size.begin(), size.end(), png.begin() + 16);
  marvel::test::fix_crc(png, 8);
  return png;
}

struct BrokenFile {
  std::string name;
  Bytes bytes;
  ImageIoErrorCode code;
  std::string message_part;  ///< Must appear in the message (empty: no check).
  bool header_error;         ///< read_image_info fails with the same code, too.
};

std::vector<BrokenFile> broken_files() {
  using C = ImageIoErrorCode;
  std::vector<BrokenFile> files;
  const auto add = [&](std::string name, Bytes bytes, C code, std::string part, bool header) {
    files.push_back({std::move(name), std::move(bytes), code, std::move(part), header});
  };
  // PGM.
  add("wrong_magic.pgm", text_bytes("P9\n4 4\n255\n0123456789abcdef"), C::bad_magic, "'P9", true);
  add("text.pgm", text_bytes("hello, world\n"), C::bad_magic, "'hello, ", true);
  add("ppm.pgm", text_bytes("P6\n1 1\n255\nabc"), C::unsupported, "P6", true);
  add("magic_only.pgm", text_bytes("P5"), C::truncated, "width", true);
  add("truncated_header.pgm", text_bytes("P5\n64 64\n"), C::truncated, "maxval", true);
  add("no_raster_separator.pgm", text_bytes("P5\n64 64\n255"), C::truncated, "maxval", true);
  add("truncated_data.pgm", concat(text_bytes("P5\n256 256\n255\n"), Bytes(1000, 7)), C::truncated,
      "expected 65536 pixel bytes after the header, file has 1000", false);
  add("truncated_data16.pgm", concat(text_bytes("P5\n4 4\n65535\n"), Bytes(31, 7)), C::truncated,
      "expected 32 pixel bytes", false);
  add("truncated_ascii.pgm", text_bytes("P2\n4 4\n255\n1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"),
      C::truncated, "expected 16 samples, file has 15", false);
  add("huge_width.pgm", text_bytes("P5\n100000 10\n255\n"), C::too_large, "width 100000", true);
  add("huge_height.pgm", text_bytes("P5\n10 100000\n255\n"), C::too_large, "height 100000", true);
  add("huge_pixels.pgm", text_bytes("P5\n16384 16384\n255\n"), C::too_large, "pixels", true);
  add("absurd_width.pgm", text_bytes("P2\n99999999999999999999999 1\n255\n"), C::too_large,
      "'99999999999999999999999'", true);
  add("maxval0.pgm", text_bytes("P5\n2 2\n0\n\0\0\0\0"), C::bad_header, "maxval 0", true);
  add("maxval70000.pgm", text_bytes("P5\n2 2\n70000\n12345678"), C::bad_header, "maxval 70000",
      true);
  add("non_numeric.pgm", text_bytes("P5\nabc 4\n255\n"), C::bad_header, "width 'abc'", true);
  add("negative.pgm", text_bytes("P5\n4 -4\n255\n"), C::bad_header, "negative height '-4'", true);
  add("zero_width.pgm", text_bytes("P5\n0 4\n255\n"), C::bad_header, "zero size 0x4", true);
  add("garbage_header.pgm", Bytes{'P', '5', ' ', 0xff, 0x00, 0x81, ' ', '1', ' ', '2'},
      C::bad_header, "\\xff\\x00\\x81", true);
  add("ascii_garbage_sample.pgm", text_bytes("P2 2 1 255 17 x1"), C::corrupt,
      "'x1' at pixel (1, 0)", false);
  add("ascii_sample_over_maxval.pgm", text_bytes("P2 2 1 100 17 101"), C::corrupt,
      "sample 101 at pixel (1, 0) exceeds maxval 100", false);
  add("empty.pgm", {}, C::truncated, "empty", true);
  add("one_byte.pgm", text_bytes("P"), C::truncated, "signature", true);

  // PNG.
  const Bytes png = good_png();
  const std::size_t idat = idat_at(png);
  const std::uint32_t idat_length = marvel::test::get_be32(png, idat);
  {
    Bytes b = png;
    b[idat + 8 + idat_length] ^= 0x01;  // First CRC byte of IDAT.
    add("bad_crc.png", b, C::corrupt, "CRC", false);
  }
  {
    Bytes b = png;
    b[8 + 8 + 13] ^= 0x80;  // CRC of IHDR.
    add("bad_ihdr_crc.png", b, C::corrupt, "CRC", true);
  }
  add("truncated_idat.png",
      Bytes(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(idat + 8 + idat_length / 2)),
      C::truncated, "PNG chunk", false);
  add("truncated_ihdr.png", Bytes(png.begin(), png.begin() + 20), C::truncated, "PNG chunk", true);
  add("signature_only.png", Bytes(png.begin(), png.begin() + 8), C::truncated, "PNG chunk", true);
  add("partial_signature.png", Bytes(png.begin(), png.begin() + 5), C::truncated, "signature",
      true);
  add("no_iend.png", Bytes(png.begin(), png.end() - 12), C::truncated, "PNG chunk", false);
  {
    Bytes b = png;
    b[idat + 8 + 2] = 0xff;  // First deflate block header: BTYPE 3 is invalid.
    marvel::test::fix_crc(b, idat);
    add("bad_zlib.png", b, C::corrupt, "libpng", false);
  }
  {
    Bytes b = png;
    b[7] = 0;  // The signature's last byte.
    add("bad_signature.png", b, C::bad_magic, "signature", true);
  }
  add("huge.png", png_with_size(100000, 100000), C::too_large, "width 100000", true);
  add("zero_width.png", png_with_size(0, 5), C::bad_header, "zero size 0x5", true);
  add("over_2_31.png", png_with_size(0x80000000U, 1), C::bad_header, "2^31", true);
  {
    marvel::test::PngSpec spec{.width = 3, .height = 1, .bit_depth = 2, .color_type = 3};
    spec.palette = {{0, 0, 0}, {255, 255, 255}};
    spec.samples = {0, 1, 3};
    add("palette_index.png", marvel::test::build_png(spec), C::corrupt,
        "palette index 3 at pixel (2, 0) is beyond the palette of 2 entries", false);
  }
  {
    marvel::test::PngSpec spec{.width = 3, .height = 1, .bit_depth = 8, .color_type = 3};
    spec.samples = {0, 1, 2};  // No PLTE chunk.
    add("palette_missing.png", marvel::test::build_png(spec), C::corrupt, "libpng", true);
  }
  {
    marvel::test::PngSpec spec{.width = 3, .height = 1, .bit_depth = 3};  // No such depth.
    spec.samples = {0, 1, 2};
    add("bit_depth3.png", marvel::test::build_png(spec), C::corrupt, "libpng", true);
  }
  return files;
}

void check_error(const ImageIoError& error, const fs::path& path, ImageIoErrorCode code,
                 const std::string& part) {
  INFO(error.describe());
  CHECK(to_string(error.code) == to_string(code));
  CHECK(error.path == path.string());
  CHECK(error.describe().find(path.filename().string()) != std::string::npos);
  CHECK(error.describe().find(std::string(to_string(code))) != std::string::npos);
  if (!part.empty()) CHECK(error.message.find(part) != std::string::npos);
}

}  // namespace

TEST_CASE("errors: every broken file gives its own error code, naming the file", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-broken");
  REQUIRE(!dir.path().empty());
  for (const auto& file : broken_files()) {
    INFO("file " << file.name);
    const fs::path path = dir / file.name;
    REQUIRE(marvel::test::write_bytes(path, file.bytes));
    const auto u8 = read_image_u8(path);
    REQUIRE(!u8);
    check_error(u8.error(), path, file.code, file.message_part);
    const auto u16 = read_image_u16(path);
    REQUIRE(!u16);
    CHECK(u16.error().code == file.code);
    const auto info = read_image_info(path);
    CHECK(info.has_value() == !file.header_error);
    if (!info) check_error(info.error(), path, file.code, file.message_part);
  }
}

TEST_CASE("errors: missing files and directories fail to open", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-open");
  REQUIRE(!dir.path().empty());
  const fs::path missing = dir / "does_not_exist.png";
  const auto result = read_image_u8(missing);
  REQUIRE(!result);
  check_error(result.error(), missing, ImageIoErrorCode::open_failed, "no such file");

  const fs::path folder = dir / "a_folder.pgm";
  REQUIRE(fs::create_directory(folder));
  const auto from_dir = read_image_u8(folder);
  REQUIRE(!from_dir);
  check_error(from_dir.error(), folder, ImageIoErrorCode::open_failed, "directory");
  const auto info = read_image_info(folder);
  REQUIRE(!info);
  CHECK(info.error().code == ImageIoErrorCode::open_failed);
}

TEST_CASE("errors: limits are configurable", "[imageio]") {
  const Bytes pgm = concat(text_bytes("P5\n11 3\n255\n"), Bytes(33, 1));
  CHECK(decode_image_u8(pgm, "ok.pgm"));
  const auto narrow = decode_image_u8(pgm, "narrow.pgm", {.max_width = 10});
  REQUIRE(!narrow);
  CHECK(narrow.error().code == ImageIoErrorCode::too_large);
  const auto few = decode_image_u8(pgm, "few.pgm", {.max_pixels = 32});
  REQUIRE(!few);
  CHECK(few.error().code == ImageIoErrorCode::too_large);
  CHECK(decode_image_u8(pgm, "exact.pgm", {.max_width = 11, .max_height = 3, .max_pixels = 33}));

  marvel::test::TempDir dir("marvel-imageio-limits");
  REQUIRE(!dir.path().empty());
  REQUIRE(marvel::test::write_bytes(dir / "file.pgm", pgm));
  const auto big = read_image_u8(dir / "file.pgm", {.max_file_bytes = 20});
  REQUIRE(!big);
  check_error(big.error(), dir / "file.pgm", ImageIoErrorCode::too_large, "20 bytes");
}

TEST_CASE("errors: every truncation of a PNG or P5 file is reported as truncated", "[imageio]") {
  const Bytes png = good_png();
  for (std::size_t n = 0; n < png.size(); ++n) {
    const auto result = decode_image_u8(std::span(png).first(n), "cut.png");
    INFO("cut at " << n << " of " << png.size());
    REQUIRE(!result);
    CHECK(result.error().code == ImageIoErrorCode::truncated);
  }
  Image16 image(5, 3, 40000);
  const auto p5 = encode_pgm(image.view());
  REQUIRE(p5);
  for (std::size_t n = 0; n < p5->size(); ++n) {
    const auto result = decode_image_u16(std::span(*p5).first(n), "cut.pgm");
    INFO("cut at " << n << " of " << p5->size());
    REQUIRE(!result);
    CHECK(result.error().code == ImageIoErrorCode::truncated);
  }
  CHECK(decode_image_u16(*p5, "whole.pgm"));
}

TEST_CASE("errors: flipped bits and random bytes never crash or read out of bounds", "[imageio]") {
  // Run under the sanitizer preset this also proves there is no out-of-bounds access.
  std::vector<Bytes> seeds = {good_png()};
  {
    marvel::test::PngSpec spec{
        .width = 7, .height = 5, .bit_depth = 4, .color_type = 3, .interlaced = true};
    spec.palette = {{0, 0, 0}, {9, 9, 9}, {200, 10, 10}, {255, 255, 255}};
    for (int i = 0; i < 35; ++i) spec.samples.push_back(static_cast<std::uint16_t>(i % 4));
    seeds.push_back(marvel::test::build_png(spec));
  }
  {
    marvel::test::PngSpec spec{.width = 4, .height = 3, .bit_depth = 16, .color_type = 6};
    for (int i = 0; i < 48; ++i) spec.samples.push_back(static_cast<std::uint16_t>(i * 1361));
    seeds.push_back(marvel::test::build_png(spec));
  }
  seeds.push_back(text_bytes("P2\n3 2\n# c\n65535\n0 1 2\n65535 4 5\n"));
  seeds.push_back(concat(text_bytes("P5\n3 2\n300\n"), Bytes(12, 1)));

  std::size_t decoded = 0;
  std::size_t failed = 0;
  const auto probe = [&](const Bytes& bytes) {
    const auto u8 = decode_image_u8(bytes, "fuzz.bin");
    const auto u16 = decode_image_u16(bytes, "fuzz.bin", {.samples = SampleMode::raw});
    const auto rgb = decode_image_rgb8(bytes, "fuzz.bin");
    const auto info = decode_image_info(bytes, "fuzz.bin");
    if (u8) {
      ++decoded;
      CHECK(!u8->empty());
      CHECK(info);
    } else {
      ++failed;
      CHECK(u8.error().path == "fuzz.bin");
      CHECK(!u8.error().message.empty());
    }
    CHECK(u8.has_value() == rgb.has_value());
    (void)u16;
  };
  for (const auto& seed : seeds) {
    probe(seed);
    for (std::size_t i = 0; i < seed.size(); ++i) {
      for (const std::uint8_t mask : {std::uint8_t{0x01}, std::uint8_t{0x80}, std::uint8_t{0xff}}) {
        Bytes b = seed;
        b[i] ^= mask;
        probe(b);
      }
    }
  }
  std::mt19937 rng(20240601);  // Fixed seed: the same bytes on every run.
  const std::vector<Bytes> prefixes = {
      {}, text_bytes("P5\n"), text_bytes("P2\n"), Bytes(seeds[0].begin(), seeds[0].begin() + 33)};
  for (int round = 0; round < 2000; ++round) {
    Bytes b = prefixes[static_cast<std::size_t>(round) % prefixes.size()];
    const std::size_t extra = rng() % 200;
    for (std::size_t i = 0; i < extra; ++i) {
      // Digits and spaces often, so that PGM headers get parsed deep.
      const auto r = rng();
      b.push_back(r % 4 == 0 ? static_cast<std::uint8_t>('0' + r % 10)
                             : (r % 4 == 1 ? static_cast<std::uint8_t>(' ')
                                           : static_cast<std::uint8_t>(r >> 8)));
    }
    probe(b);
  }
  CHECK(decoded > 0);
  CHECK(failed > 0);
}

TEST_CASE("errors: writers report unwritable paths and unstorable images", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-write");
  REQUIRE(!dir.path().empty());
  const Image8 image(4, 4, 100);
  const Image16 image16(4, 4, 1000);
  const fs::path no_dir = dir / "no_such_dir" / "out.png";
  const auto png = write_png(no_dir, image.view());
  REQUIRE(!png);
  check_error(png.error(), no_dir, ImageIoErrorCode::write_failed, "cannot open for writing");
  const auto pgm = write_pgm(dir / "no_such_dir" / "out.pgm", image16.view());
  REQUIRE(!pgm);
  CHECK(pgm.error().code == ImageIoErrorCode::write_failed);
  const auto onto_dir = write_png(dir.path(), image16.view());
  REQUIRE(!onto_dir);
  CHECK(onto_dir.error().code == ImageIoErrorCode::write_failed);

  const fs::path empty_path = dir / "empty.png";
  const auto empty = write_png(empty_path, Image8().view());
  REQUIRE(!empty);
  check_error(empty.error(), empty_path, ImageIoErrorCode::invalid_argument, "empty");
  CHECK(!fs::exists(empty_path));

  const fs::path over_path = dir / "over.pgm";
  const auto over = write_pgm(over_path, image16.view(), {.maxval = 999});
  REQUIRE(!over);
  check_error(over.error(), over_path, ImageIoErrorCode::invalid_argument, "exceeds maxval 999");
  const auto bad_maxval = encode_pgm(image.view(), {.maxval = 70000});
  REQUIRE(!bad_maxval);
  CHECK(bad_maxval.error().code == ImageIoErrorCode::invalid_argument);
  CHECK(bad_maxval.error().describe().starts_with("<memory>: invalid_argument: "));
}
