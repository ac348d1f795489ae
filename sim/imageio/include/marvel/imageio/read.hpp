// Reading PGM (P2, P5) and PNG images into owning images, with the format chosen by magic bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "marvel/core/image.hpp"
#include "marvel/imageio/error.hpp"
#include "marvel/imageio/image.hpp"

namespace marvel::imageio {

/// The encoding of a file, from its magic bytes.
enum class FileFormat : std::uint8_t {
  pgm_ascii,   ///< Netpbm "P2": decimal samples.
  pgm_binary,  ///< Netpbm "P5": 1 byte per sample if maxval <= 255, else 2 bytes big-endian.
  png,         ///< PNG, any colour type and bit depth, interlaced or not.
};

/// How pixels are stored in a file.
enum class ColorType : std::uint8_t {
  grey,        ///< One grey sample (PGM, PNG colour type 0).
  grey_alpha,  ///< Grey and alpha (PNG colour type 4).
  rgb,         ///< Red, green, blue (PNG colour type 2).
  rgba,        ///< Red, green, blue, alpha (PNG colour type 6).
  palette,     ///< One index into an 8-bit RGB palette (PNG colour type 3).
};

[[nodiscard]] std::string_view to_string(FileFormat format) noexcept;
[[nodiscard]] std::string_view to_string(ColorType color) noexcept;

/// What a file holds, as its header says (read_image_info) or as it was decoded.
struct ImageInfo {
  FileFormat format = FileFormat::png;
  int width = 0;   ///< Pixels, >= 1.
  int height = 0;  ///< Pixels, >= 1.
  ColorType color = ColorType::grey;
  int channels = 1;   ///< Samples per stored pixel: 1 (grey or palette index), 2, 3 or 4.
  int bit_depth = 8;  ///< Bits per stored sample: PNG 1, 2, 4, 8 or 16; PGM 8 or 16 (maxval > 255).
  /// Full-scale sample value: the PGM maxval (1..65535), 2^bit_depth - 1 for PNG. For palette
  /// images it is the largest index the bit depth can hold.
  std::uint32_t max_value = 255;
  int palette_size = 0;     ///< Palette entries (1..256) of a palette image, else 0.
  bool interlaced = false;  ///< PNG Adam7 interlacing.
};

/// What the returned pixel values mean. A palette index always becomes its palette entry (never
/// the index itself), which is then treated as an 8-bit RGB pixel. For grey outputs colour is
/// reduced to its grey level, luma 0.299 R + 0.587 G + 0.114 B, computed exactly and rounded
/// once to the output scale (so exact for grey colours: a grey entry g reads as g, or g * 257 as
/// 16-bit scaled). Alpha and transparency (tRNS) are ignored, not composited; gamma and
/// colour-profile chunks are ignored.
enum class SampleMode : std::uint8_t {
  /// Rescale from the file's full scale (ImageInfo::max_value, or 255 for palette entries) to the
  /// output's (255 for 8-bit, 65535 for 16-bit), rounded to nearest: a 1/2/4-bit grey PNG becomes
  /// 0..255 as with libpng's png_set_expand_gray_1_2_4_to_8, a PGM with maxval 1000 becomes
  /// 0..255, a 16-bit PNG read as 8-bit is rounded (v * 255 + 32767) / 65535.
  scaled,
  /// Keep the stored grey sample values: a 4-bit grey PNG gives 0..15, 8-bit files and palette
  /// entries are unchanged, a PGM with maxval 1000 read as 16-bit gives 0..1000. Use this for
  /// label and disparity maps. Fails with `unsupported` if the file's full scale exceeds the
  /// output type (e.g. a 16-bit file read as 8-bit).
  raw,
};

/// Limits and conversion for reads. Files exceeding a limit fail with `too_large` before any
/// pixel memory is allocated.
struct ReadOptions {
  int max_width = 16384;                           ///< Pixels.
  int max_height = 16384;                          ///< Pixels.
  std::uint64_t max_pixels = 64ULL * 1024 * 1024;  ///< width * height.
  std::uint64_t max_file_bytes = 1ULL << 30;       ///< Size of the whole file, bytes.
  SampleMode samples = SampleMode::scaled;
};

/// The header of the image file at `path` (the file is checked up to its header only; the
/// ReadOptions limits apply). The format is chosen by magic bytes, not by the file name.
[[nodiscard]] IoResult<ImageInfo> read_image_info(const std::filesystem::path& path,
                                                  const ReadOptions& options = {});

/// The image at `path` as 8-bit grey (see SampleMode for the values).
[[nodiscard]] IoResult<Image8> read_image_u8(const std::filesystem::path& path,
                                             const ReadOptions& options = {});
/// The image at `path` as 16-bit grey: 16-bit files as stored (both modes); scaled mode maps
/// narrower files to 0..65535 (8-bit v becomes v * 257).
[[nodiscard]] IoResult<Image16> read_image_u16(const std::filesystem::path& path,
                                               const ReadOptions& options = {});
/// The image at `path` as 8-bit RGB: grey becomes (v, v, v), palette indices their entries.
[[nodiscard]] IoResult<ImageRgb8> read_image_rgb8(const std::filesystem::path& path,
                                                  const ReadOptions& options = {});

/// The same as the read_* functions, for a file already in memory. `name` only labels errors.
[[nodiscard]] IoResult<ImageInfo> decode_image_info(std::span<const std::uint8_t> bytes,
                                                    std::string_view name,
                                                    const ReadOptions& options = {});
[[nodiscard]] IoResult<Image8> decode_image_u8(std::span<const std::uint8_t> bytes,
                                               std::string_view name,
                                               const ReadOptions& options = {});
[[nodiscard]] IoResult<Image16> decode_image_u16(std::span<const std::uint8_t> bytes,
                                                 std::string_view name,
                                                 const ReadOptions& options = {});
[[nodiscard]] IoResult<ImageRgb8> decode_image_rgb8(std::span<const std::uint8_t> bytes,
                                                    std::string_view name,
                                                    const ReadOptions& options = {});

/// Reusable memory of the *_into decoders. Keep one per thread and pass it to every call: after
/// the first calls (or after reserve()), decoding images of the same kind and size allocates
/// nothing of its own. Its contents between calls are meaningless.
struct DecodeScratch {
  std::vector<std::uint8_t> file_bytes;  ///< read_image_u8_into(): the whole file.
  std::vector<std::uint8_t> samples;     ///< Decoded samples that need a conversion.
  std::vector<std::uint8_t*> rows;       ///< PNG row pointers (one per image row).

  /// Capacity for files up to `file_bytes` bytes and images up to `height` rows; `samples`
  /// bytes for layouts that are converted (0 if only 8-bit grey PNG and P5 files are expected).
  void reserve(std::size_t max_file_bytes, int max_height, std::size_t max_samples = 0) {
    file_bytes.reserve(max_file_bytes);
    rows.reserve(max_height > 0 ? static_cast<std::size_t>(max_height) : 0);
    samples.reserve(max_samples);
  }
};

/// Decodes the image file in `bytes` as 8-bit grey (the values of decode_image_u8(), bit for bit)
/// straight into the caller's image `out`, which may have any stride. The file's size must equal
/// out's: otherwise size_mismatch naming both sizes, found after the header and before any pixel
/// is written. Other errors as decode_image_u8(); on any error after the size check the contents
/// of `out` are unspecified (rows may be partly written).
///
/// What allocates: binary PGM (P5) never (the samples are converted from `bytes`, 8-bit ones
/// copied row by row). ASCII PGM (P2) decodes its samples into scratch.samples. An 8-bit grey
/// PNG (any interlacing) is decoded by libpng directly into `out`, with the row pointers in
/// scratch.rows; other PNG layouts (palette, colour, alpha, 1/2/4/16-bit) are decoded into
/// scratch.samples and then converted. The scratch vectors grow only when an image is larger than
/// any before. libpng itself always allocates its read and info structs, zlib state and a row
/// buffer (a few tens of kilobytes) per PNG call; error values allocate their message. The
/// overload without a scratch uses a temporary one (allocating the PNG row pointers).
[[nodiscard]] IoResult<void> decode_image_u8_into(std::span<const std::uint8_t> bytes,
                                                  std::string_view name, core::ImageU8 out,
                                                  const ReadOptions& options,
                                                  DecodeScratch& scratch);
[[nodiscard]] IoResult<void> decode_image_u8_into(std::span<const std::uint8_t> bytes,
                                                  std::string_view name, core::ImageU8 out,
                                                  const ReadOptions& options = {});

/// Reads the file at `path` into scratch.file_bytes (its capacity reused) and decodes it into
/// `out` as decode_image_u8_into(). Errors: those of read_image_u8() and size_mismatch.
[[nodiscard]] IoResult<void> read_image_u8_into(const std::filesystem::path& path,
                                                core::ImageU8 out, const ReadOptions& options,
                                                DecodeScratch& scratch);

}  // namespace marvel::imageio
