// Image writing front end: PGM encoding, packing pixels for PNG, and writing files.
#include "marvel/imageio/write.hpp"

#include <string>
#include <type_traits>

#include "codec.hpp"

namespace marvel::imageio {
namespace {

using detail::fail;
using detail::guard_memory;

constexpr std::string_view kMemoryName = "<memory>";

template <class T>
IoResult<void> check_not_empty(core::ImageView<const T> image, std::string_view name) {
  if (image.width() <= 0 || image.height() <= 0 || image.data() == nullptr) {
    return fail(ImageIoErrorCode::invalid_argument, name,
                "cannot store an empty image (" + std::to_string(image.width()) + "x" +
                    std::to_string(image.height()) + ")");
  }
  return {};
}

/// The one PGM encoder, for 8 and 16-bit images.
template <class T>
IoResult<std::vector<std::uint8_t>> encode_pgm_impl(core::ImageView<const T> image,
                                                    const PgmWriteOptions& options,
                                                    std::string_view name) {
  if (auto ok = check_not_empty(image, name); !ok) return std::unexpected(ok.error());
  const std::uint32_t maxval =
      options.maxval != 0 ? options.maxval : (sizeof(T) == 1 ? 255U : 65535U);
  if (maxval > 65535) {
    return fail(ImageIoErrorCode::invalid_argument, name,
                "maxval " + std::to_string(maxval) + " is outside 1..65535");
  }
  const bool ascii = options.encoding == PgmEncoding::ascii;
  std::string header = std::string(ascii ? "P2" : "P5") + "\n" + std::to_string(image.width()) +
                       " " + std::to_string(image.height()) + "\n" + std::to_string(maxval) + "\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  const bool wide = maxval > 255;
  if (!ascii) {
    out.reserve(out.size() + image.size().pixels() * (wide ? 2 : 1));
  }
  std::string line;
  for (int y = 0; y < image.height(); ++y) {
    const auto row = image.row(y);
    for (int x = 0; x < image.width(); ++x) {
      const std::uint32_t v = row[static_cast<std::size_t>(x)];
      if (v > maxval) {
        return fail(ImageIoErrorCode::invalid_argument, name,
                    "sample " + std::to_string(v) + " at pixel (" + std::to_string(x) + ", " +
                        std::to_string(y) + ") exceeds maxval " + std::to_string(maxval));
      }
      if (ascii) {
        // Lines of at most 70 characters, as the Netpbm specification recommends.
        const std::string text = std::to_string(v);
        if (!line.empty() && line.size() + 1 + text.size() > 70) {
          out.insert(out.end(), line.begin(), line.end());
          out.push_back('\n');
          line.clear();
        }
        if (!line.empty()) line += ' ';
        line += text;
      } else if (wide) {
        out.push_back(static_cast<std::uint8_t>(v >> 8));
        out.push_back(static_cast<std::uint8_t>(v & 0xff));
      } else {
        out.push_back(static_cast<std::uint8_t>(v));
      }
    }
    if (ascii) {
      out.insert(out.end(), line.begin(), line.end());
      out.push_back('\n');
      line.clear();
    }
  }
  return out;
}

/// Per pixel type: PNG channels and bit depth.
template <class T>
struct PngLayout;
template <>
struct PngLayout<std::uint8_t> {
  static constexpr int kChannels = 1;
  static constexpr int kBitDepth = 8;
};
template <>
struct PngLayout<std::uint16_t> {
  static constexpr int kChannels = 1;
  static constexpr int kBitDepth = 16;
};
template <>
struct PngLayout<Rgb8> {
  static constexpr int kChannels = 3;
  static constexpr int kBitDepth = 8;
};

/// The one PNG encoder front: packs rows in PNG byte order and hands them to libpng.
template <class T>
IoResult<std::vector<std::uint8_t>> encode_png_impl(core::ImageView<const T> image,
                                                    std::string_view name) {
  if (auto ok = check_not_empty(image, name); !ok) return std::unexpected(ok.error());
  std::vector<std::uint8_t> packed;
  packed.reserve(image.size().pixels() * sizeof(T));
  for (int y = 0; y < image.height(); ++y) {
    for (const T& pixel : image.row(y)) {
      if constexpr (std::is_same_v<T, Rgb8>) {
        packed.insert(packed.end(), {pixel.r, pixel.g, pixel.b});
      } else if constexpr (sizeof(T) == 2) {
        packed.push_back(static_cast<std::uint8_t>(pixel >> 8));
        packed.push_back(static_cast<std::uint8_t>(pixel & 0xff));
      } else {
        packed.push_back(pixel);
      }
    }
  }
  return detail::encode_png_packed(name, image.width(), image.height(), PngLayout<T>::kChannels,
                                   PngLayout<T>::kBitDepth, packed);
}

/// Encodes with `encode` and writes the result to `path`.
template <class F>
IoResult<void> write_encoded(const std::filesystem::path& path, F&& encode) {
  const std::string name = path.string();
  return guard_memory(name, [&]() -> IoResult<void> {
    auto bytes = encode(std::string_view(name));
    if (!bytes) return std::unexpected(bytes.error());
    return detail::write_file_bytes(path, *bytes);
  });
}

}  // namespace

IoResult<std::vector<std::uint8_t>> encode_pgm(core::ImageView<const std::uint8_t> image,
                                               const PgmWriteOptions& options) {
  return guard_memory(kMemoryName, [&] { return encode_pgm_impl(image, options, kMemoryName); });
}
IoResult<std::vector<std::uint8_t>> encode_pgm(core::ImageView<const std::uint16_t> image,
                                               const PgmWriteOptions& options) {
  return guard_memory(kMemoryName, [&] { return encode_pgm_impl(image, options, kMemoryName); });
}
IoResult<std::vector<std::uint8_t>> encode_png(core::ImageView<const std::uint8_t> image) {
  return guard_memory(kMemoryName, [&] { return encode_png_impl(image, kMemoryName); });
}
IoResult<std::vector<std::uint8_t>> encode_png(core::ImageView<const std::uint16_t> image) {
  return guard_memory(kMemoryName, [&] { return encode_png_impl(image, kMemoryName); });
}
IoResult<std::vector<std::uint8_t>> encode_png(core::ImageView<const Rgb8> image) {
  return guard_memory(kMemoryName, [&] { return encode_png_impl(image, kMemoryName); });
}

IoResult<void> write_pgm(const std::filesystem::path& path,
                         core::ImageView<const std::uint8_t> image,
                         const PgmWriteOptions& options) {
  return write_encoded(
      path, [&](std::string_view name) { return encode_pgm_impl(image, options, name); });
}
IoResult<void> write_pgm(const std::filesystem::path& path,
                         core::ImageView<const std::uint16_t> image,
                         const PgmWriteOptions& options) {
  return write_encoded(
      path, [&](std::string_view name) { return encode_pgm_impl(image, options, name); });
}
IoResult<void> write_png(const std::filesystem::path& path,
                         core::ImageView<const std::uint8_t> image) {
  return write_encoded(path, [&](std::string_view name) { return encode_png_impl(image, name); });
}
IoResult<void> write_png(const std::filesystem::path& path,
                         core::ImageView<const std::uint16_t> image) {
  return write_encoded(path, [&](std::string_view name) { return encode_png_impl(image, name); });
}
IoResult<void> write_png(const std::filesystem::path& path, core::ImageView<const Rgb8> image) {
  return write_encoded(path, [&](std::string_view name) { return encode_png_impl(image, name); });
}

}  // namespace marvel::imageio
