// Internal interface between the image I/O front end (read.cpp, write.cpp) and the codecs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <new>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "marvel/imageio/error.hpp"
#include "marvel/imageio/image.hpp"
#include "marvel/imageio/read.hpp"

namespace marvel::imageio::detail {

/// Decoded samples of one image, before conversion to the caller's pixel type.
struct Raster {
  ImageInfo info;
  int samples_per_pixel = 1;       ///< In samples(): 1 grey or palette index, 2 GA, 3 RGB, 4 RGBA.
  int bytes_per_sample = 1;        ///< 1, or 2 (big-endian).
  std::uint32_t full_scale = 255;  ///< Sample value of full intensity (grey/RGB images).
  std::uint32_t sample_limit = 255;  ///< Largest valid sample; larger ones are corrupt.
  bool indexed = false;              ///< Samples are indices into `palette`.
  int palette_size = 0;              ///< Valid entries of `palette`; indices must be below it.
  std::array<Rgb8, 256> palette{};
  std::vector<std::uint8_t> storage;       ///< Decoded samples, when they had to be decoded.
  std::span<const std::uint8_t> borrowed;  ///< Samples lying in the caller's file buffer.
  /// The pixels were decoded straight into DecodeTarget::image (8-bit grey PNG): nothing is
  /// left to convert, and samples() is empty.
  bool direct = false;

  /// height rows of width * samples_per_pixel samples, packed; empty after a header-only decode.
  [[nodiscard]] std::span<const std::uint8_t> samples() const noexcept {
    return storage.empty() ? borrowed : std::span<const std::uint8_t>(storage);
  }
};

/// How far a decoder goes.
enum class DecodeDepth : std::uint8_t { header, pixels };

/// Caller memory for a decode into an existing image (decode_image_u8_into).
struct DecodeTarget {
  /// The caller's image. Its size must equal the file's: the decoders check it right after the
  /// header, before any pixel work (size_mismatch). An 8-bit grey PNG is decoded into it
  /// directly (Raster::direct); everything else is left to the conversion.
  core::ImageView<std::uint8_t> image;
  /// Moved into Raster::storage before samples are decoded there (P2, PNG layouts other than
  /// 8-bit grey), so its capacity is reused; the caller moves it back afterwards.
  std::vector<std::uint8_t>* storage = nullptr;
  /// libpng's row pointers (resized to the image height; reused capacity).
  std::vector<std::uint8_t*>* rows = nullptr;
};

/// size_mismatch naming both sizes unless `width` x `height` equals the target image's size.
[[nodiscard]] IoResult<void> check_target_size(const DecodeTarget& target, int width, int height,
                                               std::string_view name);

/// Decoders of a whole file in memory; `name` labels errors. With DecodeDepth::pixels the
/// raster's samples are filled (and may borrow from `bytes`, which must outlive the raster).
/// Both check the ReadOptions size limits before allocating anything for the pixels. With a
/// `target` (pixels depth only) they also check its size and use its memory (see DecodeTarget).
[[nodiscard]] IoResult<Raster> decode_pgm(std::span<const std::uint8_t> bytes,
                                          std::string_view name, const ReadOptions& options,
                                          DecodeDepth depth, const DecodeTarget* target = nullptr);
[[nodiscard]] IoResult<Raster> decode_png(std::span<const std::uint8_t> bytes,
                                          std::string_view name, const ReadOptions& options,
                                          DecodeDepth depth, const DecodeTarget* target = nullptr);

/// A PNG file of width x height pixels (both >= 1) of `channels` (1 grey or 3 RGB) samples of
/// `bit_depth` (8 or 16) bits; `packed` holds the rows in PNG byte order (16-bit big-endian).
[[nodiscard]] IoResult<std::vector<std::uint8_t>> encode_png_packed(
    std::string_view name, int width, int height, int channels, int bit_depth,
    std::span<const std::uint8_t> packed);

/// The whole regular file at `path`. Errors: open_failed, too_large beyond `max_bytes`.
[[nodiscard]] IoResult<std::vector<std::uint8_t>> read_file_bytes(const std::filesystem::path& path,
                                                                  std::uint64_t max_bytes);
/// The same into `bytes` (resized to the file's size; its capacity is reused, so a buffer that
/// already holds the largest file is not reallocated).
[[nodiscard]] IoResult<void> read_file_bytes_into(const std::filesystem::path& path,
                                                  std::uint64_t max_bytes,
                                                  std::vector<std::uint8_t>& bytes);
/// Creates or replaces the file at `path` with `bytes`. Error: write_failed (partial file removed).
[[nodiscard]] IoResult<void> write_file_bytes(const std::filesystem::path& path,
                                              std::span<const std::uint8_t> bytes);

/// The error value for `code` concerning `name`.
[[nodiscard]] inline std::unexpected<ImageIoError> fail(ImageIoErrorCode code,
                                                        std::string_view name,
                                                        std::string message) {
  return std::unexpected(ImageIoError{code, std::string(name), std::move(message)});
}

/// Runs `body`, turning an allocation failure into too_large; nothing else in the library
/// throws, so the public functions never let an exception out.
template <class F>
auto guard_memory(std::string_view name, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail(ImageIoErrorCode::too_large, name, "out of memory");
  }
}

/// `bytes` quoted for a message: at most `max_chars` bytes, printable ASCII kept, everything
/// else as \xNN, "..." appended when cut: "'abc'", "'\x89PNG\r\n'".
[[nodiscard]] std::string quoted(std::span<const std::uint8_t> bytes, std::size_t max_chars = 16);

/// Checks a header's size against the limits: too_large naming the exceeded limit, or nothing.
/// `width` and `height` are >= 1 (zero sizes are bad_header before this check).
[[nodiscard]] IoResult<void> check_size_limits(std::uint64_t width, std::uint64_t height,
                                               const ReadOptions& options, std::string_view name);

}  // namespace marvel::imageio::detail
