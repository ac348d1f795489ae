// Tests of marvel_imageio: round trips through every writer, and decoding of every PNG layout.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "marvel/imageio/draw.hpp"
#include "marvel/imageio/read.hpp"
#include "marvel/imageio/write.hpp"
#include "png_builder.hpp"
#include "temp_dir.hpp"

using namespace marvel::imageio;
using marvel::test::PngSpec;

namespace {

/// Deterministic pseudo-random samples below `limit` (a 32-bit LCG, so the test is repeatable).
class Pattern {
 public:
  explicit Pattern(std::uint32_t seed) : state_(seed) {}
  std::uint32_t next(std::uint32_t limit) {
    state_ = state_ * 1664525U + 1013904223U;
    return (state_ >> 8) % limit;
  }

 private:
  std::uint32_t state_;
};

template <class T>
Image<T> pattern_image(int width, int height, std::uint32_t limit, std::uint32_t seed) {
  Image<T> image(width, height);
  Pattern pattern(seed);
  for (auto& v : image.pixels()) v = static_cast<T>(pattern.next(limit));
  // The extremes are always present.
  image.pixels().front() = 0;
  image.pixels().back() = static_cast<T>(limit - 1);
  return image;
}

ImageRgb8 pattern_rgb(int width, int height, std::uint32_t seed) {
  ImageRgb8 image(width, height);
  Pattern pattern(seed);
  for (auto& v : image.pixels()) {
    v = Rgb8{static_cast<std::uint8_t>(pattern.next(256)),
             static_cast<std::uint8_t>(pattern.next(256)),
             static_cast<std::uint8_t>(pattern.next(256))};
  }
  return image;
}

/// round(num / den) with halves rounded up, for non-negative values.
std::uint64_t round_div(std::uint64_t num, std::uint64_t den) {
  return (2 * num + den) / (2 * den);
}

template <class T>
T value(const IoResult<T>& result) {
  if (!result) FAIL(result.error().describe());
  return *result;
}

}  // namespace

TEST_CASE("image: owning image hands out packed views", "[imageio]") {
  Image8 image(5, 3, 7);
  CHECK(image.width() == 5);
  CHECK(image.height() == 3);
  CHECK(image.pixels().size() == 15);
  image(4, 2) = 9;
  const auto view = image.view();
  CHECK(view.stride() == 5);
  CHECK(view(4, 2) == 9);
  CHECK(view(0, 0) == 7);
  const auto sub = Image8::copy_of(view.sub(1, 1, 4, 2));
  CHECK(sub.size() == (marvel::core::ImageSize{4, 2}));
  CHECK(sub(3, 1) == 9);
  CHECK(Image8(-3, 4).empty());
  CHECK(Image8(-3, 4).width() == 0);
}

TEST_CASE("round trip: PGM P5 and P2, 8 and 16-bit, are bit exact", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-roundtrip");
  REQUIRE(!dir.path().empty());
  const Image8 grey8 = pattern_image<std::uint8_t>(37, 23, 256, 1);
  const Image16 grey16 = pattern_image<std::uint16_t>(31, 19, 65536, 2);
  for (const auto encoding : {PgmEncoding::binary, PgmEncoding::ascii}) {
    const bool ascii = encoding == PgmEncoding::ascii;
    INFO((ascii ? "P2" : "P5"));
    const auto path8 = dir / (ascii ? "grey8_p2.pgm" : "grey8_p5.pgm");
    REQUIRE(write_pgm(path8, grey8.view(), {.encoding = encoding}));
    const auto info8 = value(read_image_info(path8));
    CHECK(info8.format == (ascii ? FileFormat::pgm_ascii : FileFormat::pgm_binary));
    CHECK(info8.max_value == 255);
    CHECK(info8.bit_depth == 8);
    CHECK(value(read_image_u8(path8)) == grey8);
    CHECK(value(read_image_u8(path8, {.samples = SampleMode::raw})) == grey8);

    const auto path16 = dir / (ascii ? "grey16_p2.pgm" : "grey16_p5.pgm");
    REQUIRE(write_pgm(path16, grey16.view(), {.encoding = encoding}));
    const auto info16 = value(read_image_info(path16));
    CHECK(info16.max_value == 65535);
    CHECK(info16.bit_depth == 16);
    CHECK(value(read_image_u16(path16)) == grey16);
    CHECK(value(read_image_u16(path16, {.samples = SampleMode::raw})) == grey16);
  }
  // P5 is exactly header + samples.
  const auto bytes = marvel::test::read_bytes(dir / "grey16_p5.pgm");
  CHECK(bytes.size() == std::string("P5\n31 19\n65535\n").size() + 31 * 19 * 2);
}

TEST_CASE("round trip: PNG 8-bit grey, 16-bit grey and RGB are bit exact", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-roundtrip");
  REQUIRE(!dir.path().empty());
  const Image8 grey8 = pattern_image<std::uint8_t>(41, 17, 256, 3);
  const Image16 grey16 = pattern_image<std::uint16_t>(29, 13, 65536, 4);
  const ImageRgb8 rgb = pattern_rgb(23, 11, 5);

  REQUIRE(write_png(dir / "grey8.png", grey8.view()));
  REQUIRE(write_png(dir / "grey16.png", grey16.view()));
  REQUIRE(write_png(dir / "rgb.png", rgb.view()));

  const auto info8 = value(read_image_info(dir / "grey8.png"));
  CHECK(info8.format == FileFormat::png);
  CHECK(info8.color == ColorType::grey);
  CHECK(info8.bit_depth == 8);
  CHECK(value(read_image_u8(dir / "grey8.png")) == grey8);

  const auto info16 = value(read_image_info(dir / "grey16.png"));
  CHECK(info16.bit_depth == 16);
  CHECK(value(read_image_u16(dir / "grey16.png")) == grey16);
  CHECK(value(read_image_u16(dir / "grey16.png", {.samples = SampleMode::raw})) == grey16);

  const auto info_rgb = value(read_image_info(dir / "rgb.png"));
  CHECK(info_rgb.color == ColorType::rgb);
  CHECK(info_rgb.channels == 3);
  CHECK(value(read_image_rgb8(dir / "rgb.png")) == rgb);
}

TEST_CASE("round trip: views with a stride write their own pixels only", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-stride");
  REQUIRE(!dir.path().empty());
  const Image16 big = pattern_image<std::uint16_t>(20, 10, 65536, 6);
  const auto sub = big.view().sub(3, 2, 11, 5);
  REQUIRE(sub.stride() == 20);
  REQUIRE(write_png(dir / "sub.png", sub));
  REQUIRE(write_pgm(dir / "sub.pgm", sub));
  CHECK(value(read_image_u16(dir / "sub.png")) == Image16::copy_of(sub));
  CHECK(value(read_image_u16(dir / "sub.pgm")) == Image16::copy_of(sub));
}

TEST_CASE("read: the format comes from the magic bytes, not the file name", "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-magic");
  REQUIRE(!dir.path().empty());
  const Image8 image = pattern_image<std::uint8_t>(9, 7, 256, 7);
  const auto png = value(encode_png(image.view()));
  const auto pgm = value(encode_pgm(image.view()));
  REQUIRE(marvel::test::write_bytes(dir / "really_png.pgm", png));
  REQUIRE(marvel::test::write_bytes(dir / "really_pgm.png", pgm));
  REQUIRE(marvel::test::write_bytes(dir / "no_extension", png));
  CHECK(value(read_image_info(dir / "really_png.pgm")).format == FileFormat::png);
  CHECK(value(read_image_info(dir / "really_pgm.png")).format == FileFormat::pgm_binary);
  CHECK(value(read_image_u8(dir / "really_png.pgm")) == image);
  CHECK(value(read_image_u8(dir / "really_pgm.png")) == image);
  CHECK(value(read_image_u8(dir / "no_extension")) == image);
}

TEST_CASE("PGM: comments anywhere in the header, CR LF, any maxval", "[imageio]") {
  const auto decode = [](std::string_view text, const ReadOptions& options = {}) {
    const std::vector<std::uint8_t> bytes(text.begin(), text.end());
    return decode_image_u16(bytes, "test.pgm", options);
  };
  SECTION("comments between and right after every field") {
    const std::string text = std::string("P5#magic\n# line\n3#w\n  2 # h\r\n#x\n255#end\n") +
                             std::string("\x01\x02\x03\x04\x05\xff", 6);
    const auto image = value(decode(text, {.samples = SampleMode::raw}));
    REQUIRE(image.size() == (marvel::core::ImageSize{3, 2}));
    CHECK(image(0, 0) == 1);
    CHECK(image(2, 1) == 255);
  }
  SECTION("P2 with maxval 15: scaled to full range, or raw") {
    const std::string text = "P2\r\n# comment\r\n4 1\r\n15\r\n0 1 #inline\n 14 15\r\n";
    const auto raw = value(decode(text, {.samples = SampleMode::raw}));
    CHECK(std::vector<std::uint16_t>(raw.pixels().begin(), raw.pixels().end()) ==
          std::vector<std::uint16_t>{0, 1, 14, 15});
    const auto scaled = value(decode(text));
    CHECK(std::vector<std::uint16_t>(scaled.pixels().begin(), scaled.pixels().end()) ==
          std::vector<std::uint16_t>{0, 4369, 61166, 65535});
    const std::vector<std::uint8_t> bytes(text.begin(), text.end());
    const auto as8 = value(decode_image_u8(bytes, "test.pgm"));
    CHECK(std::vector<std::uint8_t>(as8.pixels().begin(), as8.pixels().end()) ==
          std::vector<std::uint8_t>{0, 17, 238, 255});
  }
  SECTION("P5 with maxval 1000 is 16-bit big-endian") {
    Image16 image = pattern_image<std::uint16_t>(13, 5, 1001, 8);
    const auto bytes = value(encode_pgm(image.view(), {.maxval = 1000}));
    REQUIRE(bytes.size() == std::string("P5\n13 5\n1000\n").size() + 13 * 5 * 2);
    CHECK(value(decode_image_u16(bytes, "m.pgm", {.samples = SampleMode::raw})) == image);
    const auto scaled = value(decode_image_u16(bytes, "m.pgm"));
    const auto scaled8 = value(decode_image_u8(bytes, "m.pgm"));
    for (std::size_t i = 0; i < image.pixels().size(); ++i) {
      const std::uint64_t v = image.pixels()[i];
      CHECK(scaled.pixels()[i] == round_div(v * 65535, 1000));
      CHECK(scaled8.pixels()[i] == round_div(v * 255, 1000));
    }
    const auto raw8 = decode_image_u8(bytes, "m.pgm", {.samples = SampleMode::raw});
    REQUIRE(!raw8);
    CHECK(raw8.error().code == ImageIoErrorCode::unsupported);
  }
  SECTION("P5 with maxval 100 holding 200 is corrupt") {
    const auto result = decode(std::string("P5 2 1 100\n\x10\xc8", 13));
    REQUIRE(!result);
    CHECK(result.error().code == ImageIoErrorCode::corrupt);
    CHECK(result.error().message.find("(1, 0)") != std::string::npos);
  }
}

TEST_CASE("PNG: greyscale of every bit depth, scaled and raw", "[imageio]") {
  for (const int depth : {1, 2, 4, 8, 16}) {
    for (const bool interlaced : {false, true}) {
      INFO("bit depth " << depth << (interlaced ? " interlaced" : ""));
      const std::uint32_t max = (1U << depth) - 1;
      PngSpec spec{.width = 19, .height = 11, .bit_depth = depth, .interlaced = interlaced};
      Pattern pattern(static_cast<std::uint32_t>(depth));
      for (std::uint32_t i = 0; i < spec.width * spec.height; ++i) {
        spec.samples.push_back(static_cast<std::uint16_t>(i == 0 ? max : pattern.next(max + 1)));
      }
      const auto png = marvel::test::build_png(spec);
      const auto info = value(decode_image_info(png, "grey.png"));
      CHECK(info.bit_depth == depth);
      CHECK(info.max_value == max);
      CHECK(info.interlaced == interlaced);
      const auto u8 = value(decode_image_u8(png, "grey.png"));
      const auto u16 = value(decode_image_u16(png, "grey.png"));
      const auto raw16 = value(decode_image_u16(png, "grey.png", {.samples = SampleMode::raw}));
      const auto raw8 = decode_image_u8(png, "grey.png", {.samples = SampleMode::raw});
      CHECK(raw8.has_value() == (depth <= 8));
      REQUIRE(u8.width() == 19);
      REQUIRE(u8.height() == 11);
      for (std::uint32_t i = 0; i < spec.samples.size(); ++i) {
        const std::uint64_t v = spec.samples[i];
        INFO("pixel " << i << " sample " << v);
        CHECK(u8.pixels()[i] == round_div(v * 255, max));
        CHECK(u16.pixels()[i] == round_div(v * 65535, max));
        CHECK(raw16.pixels()[i] == v);
        if (raw8) CHECK(raw8->pixels()[i] == v);
      }
    }
  }
}

TEST_CASE("PNG: palette images give their entries' grey levels, never the indices", "[imageio]") {
  for (const int depth : {1, 2, 4, 8}) {
    for (const bool interlaced : {false, true}) {
      INFO("bit depth " << depth << (interlaced ? " interlaced" : ""));
      const std::uint32_t entries = depth == 8 ? 200 : (1U << depth);
      PngSpec spec{
          .width = 13, .height = 9, .bit_depth = depth, .color_type = 3, .interlaced = interlaced};
      Pattern pattern(100 + static_cast<std::uint32_t>(depth));
      for (std::uint32_t e = 0; e < entries; ++e) {
        // Mostly grey entries, every third one coloured.
        const auto g = static_cast<std::uint8_t>(255 - (e * 37) % 256);
        spec.palette.push_back(e % 3 == 2 ? Rgb8{static_cast<std::uint8_t>(pattern.next(256)),
                                                 static_cast<std::uint8_t>(pattern.next(256)),
                                                 static_cast<std::uint8_t>(pattern.next(256))}
                                          : Rgb8{g, g, g});
      }
      spec.trns = {0, 128};  // Transparency is ignored.
      for (std::uint32_t i = 0; i < spec.width * spec.height; ++i) {
        spec.samples.push_back(static_cast<std::uint16_t>(pattern.next(entries)));
      }
      const auto png = marvel::test::build_png(spec);
      const auto info = value(decode_image_info(png, "palette.png"));
      CHECK(info.color == ColorType::palette);
      CHECK(info.palette_size == static_cast<int>(entries));
      const auto scaled = value(decode_image_u8(png, "palette.png"));
      const auto raw = value(decode_image_u8(png, "palette.png", {.samples = SampleMode::raw}));
      const auto u16 = value(decode_image_u16(png, "palette.png"));
      const auto raw16 = value(decode_image_u16(png, "palette.png", {.samples = SampleMode::raw}));
      const auto rgb = value(decode_image_rgb8(png, "palette.png"));
      for (std::uint32_t i = 0; i < spec.samples.size(); ++i) {
        const Rgb8 e = spec.palette[spec.samples[i]];
        // The entry is treated as an 8-bit RGB pixel.
        const std::uint64_t weighted = 299ULL * e.r + 587ULL * e.g + 114ULL * e.b;
        const std::uint64_t luma = round_div(weighted, 1000);
        INFO("pixel " << i << " index " << spec.samples[i]);
        CHECK(scaled.pixels()[i] == luma);
        CHECK(raw.pixels()[i] == luma);
        CHECK(u16.pixels()[i] == round_div(weighted * 65535, 1000ULL * 255));
        if (e.r == e.g && e.g == e.b) CHECK(u16.pixels()[i] == e.g * 257U);
        CHECK(raw16.pixels()[i] == luma);
        CHECK(rgb.pixels()[i] == e);
      }
    }
  }
}

TEST_CASE("PNG: colour and alpha layouts convert by luma, alpha ignored", "[imageio]") {
  struct Layout {
    int color_type;
    int depth;
  };
  for (const Layout layout :
       {Layout{2, 8}, Layout{2, 16}, Layout{6, 8}, Layout{6, 16}, Layout{4, 8}, Layout{4, 16}}) {
    for (const bool interlaced : {false, true}) {
      INFO("colour type " << layout.color_type << " depth " << layout.depth
                          << (interlaced ? " interlaced" : ""));
      const std::uint32_t max = (1U << layout.depth) - 1;
      PngSpec spec{.width = 17,
                   .height = 10,
                   .bit_depth = layout.depth,
                   .color_type = layout.color_type,
                   .interlaced = interlaced};
      const auto channels =
          static_cast<std::uint32_t>(marvel::test::channels_of(layout.color_type));
      Pattern pattern(static_cast<std::uint32_t>(layout.color_type * 100 + layout.depth));
      for (std::uint32_t i = 0; i < spec.width * spec.height * channels; ++i) {
        spec.samples.push_back(static_cast<std::uint16_t>(pattern.next(max + 1)));
      }
      const auto png = marvel::test::build_png(spec);
      const auto u8 = value(decode_image_u8(png, "colour.png"));
      const auto u16 = value(decode_image_u16(png, "colour.png"));
      const auto rgb = value(decode_image_rgb8(png, "colour.png"));
      for (std::uint32_t p = 0; p < spec.width * spec.height; ++p) {
        const std::uint16_t* s = &spec.samples[p * channels];
        const bool grey = channels <= 2;
        const std::uint64_t weighted =
            grey ? 1000ULL * s[0] : 299ULL * s[0] + 587ULL * s[1] + 114ULL * s[2];
        INFO("pixel " << p);
        CHECK(u8.pixels()[p] == round_div(weighted * 255, 1000ULL * max));
        CHECK(u16.pixels()[p] == round_div(weighted * 65535, 1000ULL * max));
        const auto c8 = [&](std::uint16_t v) { return round_div(std::uint64_t{v} * 255, max); };
        CHECK(rgb.pixels()[p].r == c8(s[0]));
        CHECK(rgb.pixels()[p].g == c8(grey ? s[0] : s[1]));
        CHECK(rgb.pixels()[p].b == c8(grey ? s[0] : s[2]));
      }
    }
  }
}

namespace {

/// A buffer wider than the image (stride `stride`) filled with `fill`, and the image's view.
struct StridedBuffer {
  StridedBuffer(int width, int height, int stride, std::uint8_t fill)
      : pixels(static_cast<std::size_t>(stride) * static_cast<std::size_t>(height), fill),
        view(pixels.data(), width, height, stride) {}
  std::vector<std::uint8_t> pixels;
  marvel::core::ImageU8 view;

  /// The image part as a packed owning image.
  [[nodiscard]] Image8 image() const { return Image8::copy_of(marvel::core::ConstImageU8(view)); }
};

/// Decodes `bytes` with decode_image_u8_into into a strided buffer and checks it equals
/// decode_image_u8 bit for bit and that the padding is untouched.
void check_into_matches(const std::vector<std::uint8_t>& bytes, const std::string& name,
                        DecodeScratch& scratch, const ReadOptions& options = {}) {
  INFO(name);
  const auto expected = decode_image_u8(bytes, name, options);
  REQUIRE(expected);
  StridedBuffer buffer(expected->width(), expected->height(), expected->width() + 5, 0xA5);
  const auto ok = decode_image_u8_into(bytes, name, buffer.view, options, scratch);
  if (!ok) FAIL(ok.error().describe());
  CHECK(buffer.image() == *expected);
  for (int y = 0; y < buffer.view.height(); ++y) {
    for (int x = buffer.view.width(); x < buffer.view.width() + 5; ++x) {
      REQUIRE(buffer.pixels[static_cast<std::size_t>(y * (buffer.view.width() + 5) + x)] == 0xA5);
    }
  }
}

}  // namespace

TEST_CASE("decode into: generated PGMs of every kind match decode_image_u8", "[imageio]") {
  DecodeScratch scratch;
  for (const auto encoding : {PgmEncoding::binary, PgmEncoding::ascii}) {
    const bool ascii = encoding == PgmEncoding::ascii;
    const Image8 grey8 = pattern_image<std::uint8_t>(37, 23, 256, ascii ? 11 : 12);
    const auto p8 = value(encode_pgm(grey8.view(), {.encoding = encoding}));
    check_into_matches(p8, ascii ? "grey8_p2.pgm" : "grey8_p5.pgm", scratch);
    // An 8-bit file round-trips into the buffer exactly.
    Image8 out(37, 23);
    REQUIRE(decode_image_u8_into(p8, "p8", out.view(), {}, scratch));
    CHECK(out == grey8);
    // Other maxvals are rescaled (or kept raw) exactly as decode_image_u8 does.
    const Image8 grey100 = pattern_image<std::uint8_t>(17, 9, 101, 13);
    const auto p100 = value(encode_pgm(grey100.view(), {.encoding = encoding, .maxval = 100}));
    check_into_matches(p100, "maxval100.pgm", scratch);
    check_into_matches(p100, "maxval100.pgm", scratch, {.samples = SampleMode::raw});
    const Image16 grey16 = pattern_image<std::uint16_t>(15, 7, 65536, 14);
    const auto p16 = value(encode_pgm(grey16.view(), {.encoding = encoding}));
    check_into_matches(p16, "grey16.pgm", scratch);
  }
}

TEST_CASE("decode into: PNG layouts match decode_image_u8, including direct 8-bit grey",
          "[imageio]") {
  DecodeScratch scratch;
  const Image8 grey8 = pattern_image<std::uint8_t>(41, 17, 256, 21);
  check_into_matches(value(encode_png(grey8.view())), "grey8.png", scratch);
  const Image16 grey16 = pattern_image<std::uint16_t>(29, 13, 65536, 22);
  check_into_matches(value(encode_png(grey16.view())), "grey16.png", scratch);
  check_into_matches(value(encode_png(pattern_rgb(23, 11, 23).view())), "rgb.png", scratch);
  for (const int depth : {1, 4, 8}) {
    for (const bool interlaced : {false, true}) {
      PngSpec spec{.width = 19, .height = 11, .bit_depth = depth, .interlaced = interlaced};
      Pattern pattern(static_cast<std::uint32_t>(30 + depth));
      for (std::uint32_t i = 0; i < spec.width * spec.height; ++i) {
        spec.samples.push_back(static_cast<std::uint16_t>(pattern.next(1U << depth)));
      }
      const auto png = marvel::test::build_png(spec);
      check_into_matches(png, "grey" + std::to_string(depth) + (interlaced ? "i" : "") + ".png",
                         scratch);
      check_into_matches(png, "raw.png", scratch, {.samples = SampleMode::raw});
    }
  }
  PngSpec palette{.width = 13, .height = 9, .bit_depth = 8, .color_type = 3};
  for (int i = 0; i < 50; ++i) {
    const auto v = static_cast<std::uint8_t>(5 * i);
    palette.palette.push_back(Rgb8{v, static_cast<std::uint8_t>(255 - v), 7});
  }
  Pattern pattern(40);
  for (std::uint32_t i = 0; i < palette.width * palette.height; ++i) {
    palette.samples.push_back(static_cast<std::uint16_t>(pattern.next(50)));
  }
  check_into_matches(marvel::test::build_png(palette), "palette.png", scratch);
}

TEST_CASE("decode into: a size other than the caller's is size_mismatch naming both sizes",
          "[imageio]") {
  const Image8 grey = pattern_image<std::uint8_t>(20, 10, 256, 50);
  const auto png = value(encode_png(grey.view()));
  const auto pgm = value(encode_pgm(grey.view()));
  const auto p2 = value(encode_pgm(grey.view(), {.encoding = PgmEncoding::ascii}));
  for (const auto* bytes : {&png, &pgm, &p2}) {
    for (const auto size : {marvel::core::ImageSize{20, 11}, marvel::core::ImageSize{19, 10},
                            marvel::core::ImageSize{0, 0}}) {
      Image8 out(size.width, size.height, 7);
      const auto result = decode_image_u8_into(*bytes, "frame.img", out.view());
      REQUIRE_FALSE(result);
      CHECK(result.error().code == ImageIoErrorCode::size_mismatch);
      CHECK(result.error().path == "frame.img");
      const std::string text = result.error().describe();
      INFO(text);
      CHECK(text.find("20x10") != std::string::npos);
      CHECK(text.find(std::to_string(size.width) + "x" + std::to_string(size.height)) !=
            std::string::npos);
      // Nothing was written before the size was known to be wrong.
      for (const auto v : out.pixels()) REQUIRE(v == 7);
    }
  }
  // Other errors are those of decode_image_u8.
  Image8 out(20, 10);
  const std::vector<std::uint8_t> cut(png.begin(), png.begin() + 40);
  const auto truncated = decode_image_u8_into(cut, "cut.png", out.view());
  REQUIRE_FALSE(truncated);
  CHECK(truncated.error().code == decode_image_u8(cut, "cut.png").error().code);
}

TEST_CASE("read into: a file is read into the scratch and decoded, errors name the file",
          "[imageio]") {
  marvel::test::TempDir dir("marvel-imageio-into");
  REQUIRE(!dir.path().empty());
  const Image8 grey = pattern_image<std::uint8_t>(33, 21, 256, 60);
  REQUIRE(write_png(dir / "a.png", grey.view()));
  REQUIRE(write_pgm(dir / "a.pgm", grey.view()));
  DecodeScratch scratch;
  scratch.reserve(8192, 21);
  for (const char* name : {"a.png", "a.pgm", "a.png"}) {
    Image8 out(33, 21);
    const auto ok = read_image_u8_into(dir / name, out.view(), {}, scratch);
    if (!ok) FAIL(ok.error().describe());
    CHECK(out == grey);
  }
  Image8 out(33, 21);
  const auto missing = read_image_u8_into(dir / "none.png", out.view(), {}, scratch);
  REQUIRE_FALSE(missing);
  CHECK(missing.error().code == ImageIoErrorCode::open_failed);
  CHECK(missing.error().path == (dir / "none.png").string());
  Image8 small(32, 21);
  const auto wrong = read_image_u8_into(dir / "a.pgm", small.view(), {}, scratch);
  REQUIRE_FALSE(wrong);
  CHECK(wrong.error().code == ImageIoErrorCode::size_mismatch);
}

TEST_CASE("draw_text draws the 3x5 glyphs clipped to the picture") {
  using marvel::imageio::ImageRgb8;
  using marvel::imageio::Rgb8;
  ImageRgb8 img(8, 6, Rgb8{0, 0, 0});
  marvel::imageio::draw_text(img, 0, 0, "1-", 1, Rgb8{255, 255, 255});
  // "1" is rows 010, 110, 010, 010, 111; "-" starts 4 columns on with its bar on row 2.
  const char* expected[6] = {".#......", "##......", ".#..###.",
                             ".#......", "###.....", "........"};
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 8; ++x) {
      INFO("pixel " << x << "," << y);
      CHECK((img(x, y).r == 255) == (expected[y][x] == '#'));
    }
  }
  CHECK(marvel::imageio::text_width("1-", 1) == 7);
  CHECK(marvel::imageio::text_width("", 3) == 0);
  marvel::imageio::draw_text(img, 6, 4, "8", 3, Rgb8{1, 2, 3});  // clipped, must not overrun
  CHECK(img(7, 5).r == 1);
}
