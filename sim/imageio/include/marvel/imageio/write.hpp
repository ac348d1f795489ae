// Writing images as PGM (P5/P2, 8 or 16-bit) and PNG (8-bit grey, 16-bit grey, 8-bit RGB).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "marvel/core/image.hpp"
#include "marvel/imageio/error.hpp"
#include "marvel/imageio/image.hpp"

namespace marvel::imageio {

/// Which PGM variant to write.
enum class PgmEncoding : std::uint8_t {
  binary,  ///< "P5": 1 byte per sample if maxval <= 255, else 2 bytes big-endian.
  ascii,   ///< "P2": decimal samples, lines of at most 70 characters.
};

struct PgmWriteOptions {
  PgmEncoding encoding = PgmEncoding::binary;
  /// The maxval to declare, 1..65535; 0 means 255 for 8-bit images and 65535 for 16-bit ones.
  /// A sample above it fails with invalid_argument.
  std::uint32_t maxval = 0;
};

/// The image as a PGM file, in memory. Errors: invalid_argument for an empty image, a maxval
/// above 65535 or a sample above maxval.
[[nodiscard]] IoResult<std::vector<std::uint8_t>> encode_pgm(
    core::ImageView<const std::uint8_t> image, const PgmWriteOptions& options = {});
[[nodiscard]] IoResult<std::vector<std::uint8_t>> encode_pgm(
    core::ImageView<const std::uint16_t> image, const PgmWriteOptions& options = {});

/// The image as a non-interlaced PNG file, in memory: 8-bit grey, 16-bit grey or 8-bit RGB
/// (colour type 0 or 2, no gamma or colour-profile chunks). Errors: invalid_argument for an empty
/// image, corrupt if libpng fails (its message is kept).
[[nodiscard]] IoResult<std::vector<std::uint8_t>> encode_png(
    core::ImageView<const std::uint8_t> image);
[[nodiscard]] IoResult<std::vector<std::uint8_t>> encode_png(
    core::ImageView<const std::uint16_t> image);
[[nodiscard]] IoResult<std::vector<std::uint8_t>> encode_png(core::ImageView<const Rgb8> image);

/// Encodes as above and writes the file at `path`, replacing it. Errors: those of encoding, and
/// write_failed if the file cannot be created, written or closed (a partial file is removed).
[[nodiscard]] IoResult<void> write_pgm(const std::filesystem::path& path,
                                       core::ImageView<const std::uint8_t> image,
                                       const PgmWriteOptions& options = {});
[[nodiscard]] IoResult<void> write_pgm(const std::filesystem::path& path,
                                       core::ImageView<const std::uint16_t> image,
                                       const PgmWriteOptions& options = {});
[[nodiscard]] IoResult<void> write_png(const std::filesystem::path& path,
                                       core::ImageView<const std::uint8_t> image);
[[nodiscard]] IoResult<void> write_png(const std::filesystem::path& path,
                                       core::ImageView<const std::uint16_t> image);
[[nodiscard]] IoResult<void> write_png(const std::filesystem::path& path,
                                       core::ImageView<const Rgb8> image);

}  // namespace marvel::imageio
