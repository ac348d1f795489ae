// Test support: builds PNG files byte by byte (stored deflate blocks) and edits their chunks.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "marvel/imageio/image.hpp"

namespace marvel::test {

/// CRC-32 as PNG uses it (ISO 3309, polynomial 0xedb88320, reflected).
inline std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xffffffffU;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320U & (0U - (crc & 1U)));
  }
  return crc ^ 0xffffffffU;
}

inline void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24));
  out.push_back(static_cast<std::uint8_t>(v >> 16));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

inline std::uint32_t get_be32(std::span<const std::uint8_t> bytes, std::size_t at) {
  return (std::uint32_t{bytes[at]} << 24) | (std::uint32_t{bytes[at + 1]} << 16) |
         (std::uint32_t{bytes[at + 2]} << 8) | std::uint32_t{bytes[at + 3]};
}

/// A zlib stream holding `data` in uncompressed (stored) deflate blocks.
inline std::vector<std::uint8_t> zlib_stored(std::span<const std::uint8_t> data) {
  std::vector<std::uint8_t> out = {0x78, 0x01};
  std::size_t at = 0;
  do {
    const std::size_t n = data.size() - at < 65535 ? data.size() - at : 65535;
    const bool last = at + n == data.size();
    out.push_back(last ? 1 : 0);
    out.push_back(static_cast<std::uint8_t>(n & 0xff));
    out.push_back(static_cast<std::uint8_t>(n >> 8));
    out.push_back(static_cast<std::uint8_t>(~n & 0xff));
    out.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xff));
    out.insert(out.end(), data.begin() + static_cast<std::ptrdiff_t>(at),
               data.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  } while (at < data.size());
  std::uint32_t a = 1;
  std::uint32_t b = 0;
  for (const std::uint8_t c : data) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put_be32(out, (b << 16) | a);
  return out;
}

/// Appends one chunk (length, type, data, CRC over type and data).
inline void put_chunk(std::vector<std::uint8_t>& out, std::string_view type,
                      std::span<const std::uint8_t> data) {
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = out.size();
  out.insert(out.end(), type.begin(), type.end());
  out.insert(out.end(), data.begin(), data.end());
  put_be32(out, crc32(std::span<const std::uint8_t>(out).subspan(type_at)));
}

/// A PNG image to build: samples are unpacked values, width * height * channels of them, each
/// below 2^bit_depth (palette images: indices, which need not be below the palette size).
struct PngSpec {
  std::uint32_t width = 1;
  std::uint32_t height = 1;
  int bit_depth = 8;
  int color_type = 0;  ///< 0 grey, 2 RGB, 3 palette, 4 grey+alpha, 6 RGBA.
  bool interlaced = false;
  std::vector<imageio::Rgb8> palette{};
  std::vector<std::uint8_t> trns{};  ///< Written as a tRNS chunk when not empty.
  std::vector<std::uint16_t> samples{};
};

inline int channels_of(int color_type) {
  switch (color_type) {
    case 2: return 3;
    case 4: return 2;
    case 6: return 4;
    default: return 1;
  }
}

/// The filtered (filter type 0) scanlines of the pixels (x0 + i*dx, y0 + j*dy).
inline void put_scanlines(std::vector<std::uint8_t>& out, const PngSpec& spec, std::uint32_t x0,
                          std::uint32_t y0, std::uint32_t dx, std::uint32_t dy) {
  const auto channels = static_cast<std::uint32_t>(channels_of(spec.color_type));
  const auto depth = static_cast<std::uint32_t>(spec.bit_depth);
  for (std::uint32_t y = y0; y < spec.height; y += dy) {
    out.push_back(0);
    std::uint32_t acc = 0;
    std::uint32_t bits = 0;
    for (std::uint32_t x = x0; x < spec.width; x += dx) {
      for (std::uint32_t c = 0; c < channels; ++c) {
        const std::uint16_t v = spec.samples[(y * spec.width + x) * channels + c];
        if (depth == 16) {
          out.push_back(static_cast<std::uint8_t>(v >> 8));
          out.push_back(static_cast<std::uint8_t>(v & 0xff));
        } else {
          acc = (acc << depth) | v;  // Most significant bits first; any depth below 8.
          bits += depth;
          while (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<std::uint8_t>(acc >> bits));
            acc &= (1U << bits) - 1U;
          }
        }
      }
    }
    if (bits > 0) out.push_back(static_cast<std::uint8_t>(acc << (8 - bits)));
  }
}

/// The PNG file for `spec`, with every chunk valid.
inline std::vector<std::uint8_t> build_png(const PngSpec& spec) {
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, spec.width);
  put_be32(ihdr, spec.height);
  ihdr.push_back(static_cast<std::uint8_t>(spec.bit_depth));
  ihdr.push_back(static_cast<std::uint8_t>(spec.color_type));
  ihdr.insert(ihdr.end(), {0, 0, static_cast<std::uint8_t>(spec.interlaced ? 1 : 0)});
  put_chunk(out, "IHDR", ihdr);
  if (!spec.palette.empty()) {
    std::vector<std::uint8_t> plte;
    for (const auto& e : spec.palette) plte.insert(plte.end(), {e.r, e.g, e.b});
    put_chunk(out, "PLTE", plte);
  }
  if (!spec.trns.empty()) put_chunk(out, "tRNS", spec.trns);
  std::vector<std::uint8_t> raw;
  if (!spec.interlaced) {
    put_scanlines(raw, spec, 0, 0, 1, 1);
  } else {
    // Adam7 passes: start x, start y, step x, step y. Empty passes have no scanlines.
    constexpr std::array<std::array<std::uint32_t, 4>, 7> kPasses = {{{0, 0, 8, 8},
                                                                      {4, 0, 8, 8},
                                                                      {0, 4, 4, 8},
                                                                      {2, 0, 4, 4},
                                                                      {0, 2, 2, 4},
                                                                      {1, 0, 2, 2},
                                                                      {0, 1, 1, 2}}};
    for (const auto& p : kPasses) {
      if (p[0] < spec.width && p[1] < spec.height) put_scanlines(raw, spec, p[0], p[1], p[2], p[3]);
    }
  }
  put_chunk(out, "IDAT", zlib_stored(raw));
  put_chunk(out, "IEND", {});
  return out;
}

/// Offset of the length field of the first chunk of `type`, if any.
inline std::optional<std::size_t> find_chunk(std::span<const std::uint8_t> png,
                                             std::string_view type) {
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t length = get_be32(png, at);
    if (std::string_view(reinterpret_cast<const char*>(png.data() + at + 4), 4) == type) {
      return at;
    }
    at += 12 + static_cast<std::size_t>(length);
  }
  return std::nullopt;
}

/// Recomputes the CRC of the chunk whose length field is at `at`.
inline void fix_crc(std::vector<std::uint8_t>& png, std::size_t at) {
  const std::uint32_t length = get_be32(png, at);
  const std::uint32_t crc = crc32(
      std::span<const std::uint8_t>(png).subspan(at + 4, 4 + static_cast<std::size_t>(length)));
  const std::size_t crc_at = at + 8 + length;
  png[crc_at] = static_cast<std::uint8_t>(crc >> 24);
  png[crc_at + 1] = static_cast<std::uint8_t>(crc >> 16);
  png[crc_at + 2] = static_cast<std::uint8_t>(crc >> 8);
  png[crc_at + 3] = static_cast<std::uint8_t>(crc);
}

}  // namespace marvel::test
