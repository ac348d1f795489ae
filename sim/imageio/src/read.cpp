// Image reading front end: format detection by magic bytes and the one sample conversion.
#include "marvel/imageio/read.hpp"

#include <array>
#include <cstring>
#include <type_traits>

#include "codec.hpp"

namespace marvel::imageio {
namespace {

using detail::fail;
using detail::guard_memory;

constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

/// What the first bytes of a file say it is.
enum class Detected : std::uint8_t { png, pgm, truncated, other_netpbm, unknown };

Detected detect(std::span<const std::uint8_t> bytes) {
  if (bytes.size() >= kPngSignature.size() &&
      std::memcmp(bytes.data(), kPngSignature.data(), kPngSignature.size()) == 0) {
    return Detected::png;
  }
  if (bytes.size() >= 2 && bytes[0] == 'P') {
    if (bytes[1] == '2' || bytes[1] == '5') return Detected::pgm;
    if (bytes[1] >= '1' && bytes[1] <= '7') return Detected::other_netpbm;
  }
  // A proper prefix of a signature: the file was cut before its format could be known.
  const std::size_t n = bytes.size();
  if (n == 0) return Detected::truncated;
  if (n < kPngSignature.size() && std::memcmp(bytes.data(), kPngSignature.data(), n) == 0) {
    return Detected::truncated;
  }
  if (n == 1 && bytes[0] == 'P') return Detected::truncated;
  return Detected::unknown;
}

/// The raster of a file in memory, decoded as far as `depth` (into `target` if given).
IoResult<detail::Raster> decode_raster(std::span<const std::uint8_t> bytes, std::string_view name,
                                       const ReadOptions& options, detail::DecodeDepth depth,
                                       const detail::DecodeTarget* target = nullptr) {
  switch (detect(bytes)) {
    case Detected::png: return detail::decode_png(bytes, name, options, depth, target);
    case Detected::pgm: return detail::decode_pgm(bytes, name, options, depth, target);
    case Detected::truncated:
      if (bytes.empty()) return fail(ImageIoErrorCode::truncated, name, "file is empty");
      return fail(ImageIoErrorCode::truncated, name,
                  "file ends after " + std::to_string(bytes.size()) +
                      " bytes, inside its format signature " + detail::quoted(bytes));
    case Detected::other_netpbm:
      return fail(ImageIoErrorCode::unsupported, name,
                  "Netpbm format " + detail::quoted(bytes.first(2)) +
                      " is not supported (only PGM P2 and P5)");
    case Detected::unknown: break;
  }
  return fail(ImageIoErrorCode::bad_magic, name,
              "unrecognised signature " +
                  detail::quoted(bytes.first(bytes.size() < 8 ? bytes.size() : 8)) +
                  "; expected PNG or PGM (P2, P5)");
}

/// Per output pixel type: its full-scale value and whether it keeps colour.
template <class P>
struct PixelKind;
template <>
struct PixelKind<std::uint8_t> {
  static constexpr std::uint32_t kFullScale = 255;
  static constexpr bool kColour = false;
};
template <>
struct PixelKind<std::uint16_t> {
  static constexpr std::uint32_t kFullScale = 65535;
  static constexpr bool kColour = false;
};
template <>
struct PixelKind<Rgb8> {
  static constexpr std::uint32_t kFullScale = 255;
  static constexpr bool kColour = true;
};

/// Maps sample values of full scale `range` to 0..`target`, rounded to nearest; identity when
/// target == range. Luma uses weights 299, 587, 114 per mille, rounded once.
struct Scaler {
  std::uint64_t range;
  std::uint64_t target;

  [[nodiscard]] std::uint32_t grey(std::uint32_t v) const noexcept {
    return static_cast<std::uint32_t>((v * target + range / 2) / range);
  }
  [[nodiscard]] std::uint32_t luma(std::uint32_t r, std::uint32_t g,
                                   std::uint32_t b) const noexcept {
    const std::uint64_t weighted = 299ULL * r + 587ULL * g + 114ULL * b;
    const std::uint64_t den = 1000 * range;
    return static_cast<std::uint32_t>((weighted * target + den / 2) / den);
  }
};

/// The one conversion from decoded samples to the caller's pixel type (see SampleMode).
/// `out` has the raster's size (any stride).
template <class P>
IoResult<void> convert_into(const detail::Raster& raster, SampleMode mode, std::string_view name,
                            core::ImageView<P> out) {
  constexpr std::uint32_t kTarget = PixelKind<P>::kFullScale;
  if (mode == SampleMode::raw && !raster.indexed && raster.full_scale > kTarget) {
    return fail(ImageIoErrorCode::unsupported, name,
                "raw samples of full scale " + std::to_string(raster.full_scale) +
                    " do not fit pixels of full scale " + std::to_string(kTarget) +
                    "; read 16-bit or use SampleMode::scaled");
  }
  const std::uint64_t range = raster.indexed ? 255 : raster.full_scale;
  const Scaler scale{range, mode == SampleMode::raw ? range : kTarget};
  const int width = raster.info.width;
  const int height = raster.info.height;
  const auto spp = static_cast<std::size_t>(raster.samples_per_pixel);
  const bool wide = raster.bytes_per_sample == 2;
  const std::span<const std::uint8_t> src = raster.samples();
  const std::size_t needed = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                             spp * static_cast<std::size_t>(raster.bytes_per_sample);
  if (src.size() < needed || spp < 1 || spp > 4 || (raster.indexed && raster.palette_size < 1)) {
    return fail(ImageIoErrorCode::corrupt, name, "decoded samples do not cover the image");
  }

  if (out.width() != width || out.height() != height) {
    return fail(ImageIoErrorCode::size_mismatch, name, "conversion target has the wrong size");
  }
  // 8-bit grey at full scale 255 converts to 8-bit grey unchanged in both modes: copy rows.
  if constexpr (std::is_same_v<P, std::uint8_t>) {
    if (spp == 1 && !wide && !raster.indexed && raster.full_scale == 255) {
      const auto row_bytes = static_cast<std::size_t>(width);
      for (int y = 0; y < height; ++y) {
        std::memcpy(out.row(y).data(), src.data() + static_cast<std::size_t>(y) * row_bytes,
                    row_bytes);
      }
      return {};
    }
  }
  std::size_t at = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::array<std::uint32_t, 4> s{};
      for (std::size_t c = 0; c < spp; ++c) {
        s[c] = wide ? (std::uint32_t{src[at]} << 8) | src[at + 1] : std::uint32_t{src[at]};
        at += wide ? 2 : 1;
        if (s[c] > raster.sample_limit) {
          const std::string where =
              " at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
          if (raster.indexed) {
            return fail(ImageIoErrorCode::corrupt, name,
                        "palette index " + std::to_string(s[c]) + where +
                            " is beyond the palette of " + std::to_string(raster.palette_size) +
                            " entries");
          }
          return fail(ImageIoErrorCode::corrupt, name,
                      "sample " + std::to_string(s[c]) + where + " exceeds the maximum " +
                          std::to_string(raster.sample_limit));
        }
      }
      bool grey = spp <= 2;
      if (raster.indexed) {
        const Rgb8 entry = raster.palette[s[0]];
        s = {entry.r, entry.g, entry.b, 0};
        grey = false;
      }
      if constexpr (PixelKind<P>::kColour) {
        const auto channel = [&](std::uint32_t v) {
          return static_cast<std::uint8_t>(scale.grey(v));
        };
        out(x, y) = grey ? Rgb8{channel(s[0]), channel(s[0]), channel(s[0])}
                         : Rgb8{channel(s[0]), channel(s[1]), channel(s[2])};
      } else {
        out(x, y) = static_cast<P>(grey ? scale.grey(s[0]) : scale.luma(s[0], s[1], s[2]));
      }
    }
  }
  return {};
}

/// The conversion into a new owning image.
template <class P>
IoResult<Image<P>> convert(const detail::Raster& raster, SampleMode mode, std::string_view name) {
  Image<P> image(raster.info.width, raster.info.height);
  if (auto ok = convert_into<P>(raster, mode, name, image.view()); !ok) {
    return std::unexpected(ok.error());
  }
  return image;
}

template <class P>
IoResult<Image<P>> decode_as(std::span<const std::uint8_t> bytes, std::string_view name,
                             const ReadOptions& options) {
  return guard_memory(name, [&]() -> IoResult<Image<P>> {
    const auto raster = decode_raster(bytes, name, options, detail::DecodeDepth::pixels);
    if (!raster) return std::unexpected(raster.error());
    return convert<P>(*raster, options.samples, name);
  });
}

template <class P>
IoResult<Image<P>> read_as(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string name = path.string();
  return guard_memory(name, [&]() -> IoResult<Image<P>> {
    const auto bytes = detail::read_file_bytes(path, options.max_file_bytes);
    if (!bytes) return std::unexpected(bytes.error());
    return decode_as<P>(*bytes, name, options);
  });
}

}  // namespace

std::string_view to_string(FileFormat format) noexcept {
  switch (format) {
    case FileFormat::pgm_ascii: return "pgm_ascii";
    case FileFormat::pgm_binary: return "pgm_binary";
    case FileFormat::png: return "png";
  }
  return "unknown";
}

std::string_view to_string(ColorType color) noexcept {
  switch (color) {
    case ColorType::grey: return "grey";
    case ColorType::grey_alpha: return "grey_alpha";
    case ColorType::rgb: return "rgb";
    case ColorType::rgba: return "rgba";
    case ColorType::palette: return "palette";
  }
  return "unknown";
}

IoResult<ImageInfo> decode_image_info(std::span<const std::uint8_t> bytes, std::string_view name,
                                      const ReadOptions& options) {
  return guard_memory(name, [&]() -> IoResult<ImageInfo> {
    const auto raster = decode_raster(bytes, name, options, detail::DecodeDepth::header);
    if (!raster) return std::unexpected(raster.error());
    return raster->info;
  });
}

IoResult<ImageInfo> read_image_info(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string name = path.string();
  return guard_memory(name, [&]() -> IoResult<ImageInfo> {
    const auto bytes = detail::read_file_bytes(path, options.max_file_bytes);
    if (!bytes) return std::unexpected(bytes.error());
    return decode_image_info(*bytes, name, options);
  });
}

IoResult<Image8> decode_image_u8(std::span<const std::uint8_t> bytes, std::string_view name,
                                 const ReadOptions& options) {
  return decode_as<std::uint8_t>(bytes, name, options);
}
IoResult<Image16> decode_image_u16(std::span<const std::uint8_t> bytes, std::string_view name,
                                   const ReadOptions& options) {
  return decode_as<std::uint16_t>(bytes, name, options);
}
IoResult<ImageRgb8> decode_image_rgb8(std::span<const std::uint8_t> bytes, std::string_view name,
                                      const ReadOptions& options) {
  return decode_as<Rgb8>(bytes, name, options);
}

IoResult<Image8> read_image_u8(const std::filesystem::path& path, const ReadOptions& options) {
  return read_as<std::uint8_t>(path, options);
}
IoResult<Image16> read_image_u16(const std::filesystem::path& path, const ReadOptions& options) {
  return read_as<std::uint16_t>(path, options);
}
IoResult<ImageRgb8> read_image_rgb8(const std::filesystem::path& path, const ReadOptions& options) {
  return read_as<Rgb8>(path, options);
}

IoResult<void> decode_image_u8_into(std::span<const std::uint8_t> bytes, std::string_view name,
                                    core::ImageU8 out, const ReadOptions& options,
                                    DecodeScratch& scratch) {
  return guard_memory(name, [&]() -> IoResult<void> {
    const detail::DecodeTarget target{
        .image = out, .storage = &scratch.samples, .rows = &scratch.rows};
    auto raster = decode_raster(bytes, name, options, detail::DecodeDepth::pixels, &target);
    if (!raster) return std::unexpected(raster.error());
    if (raster->direct) return {};
    auto converted = convert_into<std::uint8_t>(*raster, options.samples, name, out);
    // Hand the sample buffer back for the next call (it was moved into the raster, if used).
    if (raster->storage.capacity() > scratch.samples.capacity()) {
      scratch.samples = std::move(raster->storage);
    }
    return converted;
  });
}

IoResult<void> decode_image_u8_into(std::span<const std::uint8_t> bytes, std::string_view name,
                                    core::ImageU8 out, const ReadOptions& options) {
  return guard_memory(name, [&]() -> IoResult<void> {
    DecodeScratch scratch;
    return decode_image_u8_into(bytes, name, out, options, scratch);
  });
}

IoResult<void> read_image_u8_into(const std::filesystem::path& path, core::ImageU8 out,
                                  const ReadOptions& options, DecodeScratch& scratch) {
  const std::string name = path.string();
  return guard_memory(name, [&]() -> IoResult<void> {
    if (auto ok = detail::read_file_bytes_into(path, options.max_file_bytes, scratch.file_bytes);
        !ok) {
      return std::unexpected(ok.error());
    }
    return decode_image_u8_into(scratch.file_bytes, name, out, options, scratch);
  });
}

}  // namespace marvel::imageio
