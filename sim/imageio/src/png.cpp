// PNG decoding and encoding through libpng, with libpng errors caught by setjmp/longjmp.
#include "codec.hpp"

#include <png.h>

#include <csetjmp>
#include <cstring>

// libpng reports errors by calling an error function that must not return; ours records the
// message and longjmps back into the guarded_* function that called setjmp. The rules that keep
// this defined: each guarded_* function holds no object with a non-trivial destructor and,
// after a longjmp, reads no local it changed after setjmp; the callbacks (read_bytes,
// write_bytes) hold none either when they call png_error; all C++ containers are created and
// resized outside the guarded functions. Warnings are dropped silently (never printed).

namespace marvel::imageio::detail {
namespace {

constexpr std::size_t kSignatureBytes = 8;

/// State shared with libpng's callbacks. Plain data only (see above).
struct PngContext {
  char message[256] = {};      ///< libpng's last error message, NUL-terminated.
  bool truncated = false;      ///< The read callback ran out of bytes.
  bool out_of_memory = false;  ///< The write callback could not grow its buffer.
  // Reading: the whole file in memory.
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::size_t offset = 0;
  // Writing.
  std::vector<std::uint8_t>* out = nullptr;
  // Header facts copied out of libpng (reading).
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int bit_depth = 0;
  int color_type = 0;
  int interlace = 0;
  int channels = 0;
  std::size_t row_bytes = 0;
  int palette_size = 0;
  Rgb8 palette[256] = {};
};

PngContext* context_of_error(png_structp png) {
  return static_cast<PngContext*>(png_get_error_ptr(png));
}

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  PngContext* ctx = context_of_error(png);
  if (ctx != nullptr) {
    std::strncpy(ctx->message, message != nullptr ? message : "unknown libpng error",
                 sizeof(ctx->message) - 1);
    ctx->message[sizeof(ctx->message) - 1] = '\0';
    for (char& c : ctx->message) {  // Never pass control or non-ASCII bytes on.
      if (c != '\0' && (c < 0x20 || c > 0x7e)) c = '?';
    }
  }
  png_longjmp(png, 1);
}

void on_warning(png_structp /*png*/, png_const_charp /*message*/) {}

void read_bytes(png_structp png, png_bytep out, std::size_t length) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (length > ctx->size - ctx->offset) {
    ctx->truncated = true;
    png_error(png, "file ends inside a PNG chunk");
  }
  std::memcpy(out, ctx->data + ctx->offset, length);
  ctx->offset += length;
}

void write_bytes(png_structp png, png_bytep data, std::size_t length) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  bool grown = true;
  try {
    ctx->out->insert(ctx->out->end(), data, data + length);
  } catch (...) {
    grown = false;
  }
  if (!grown) {
    ctx->out_of_memory = true;
    png_error(png, "out of memory growing the output buffer");
  }
}

void flush_bytes(png_structp /*png*/) {}

/// Owns a libpng read struct and its info struct.
class PngReader {
 public:
  explicit PngReader(PngContext* ctx)
      : png_(png_create_read_struct(PNG_LIBPNG_VER_STRING, ctx, on_error, on_warning)),
        info_(png_ != nullptr ? png_create_info_struct(png_) : nullptr) {}
  ~PngReader() { png_destroy_read_struct(&png_, &info_, nullptr); }
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;

  [[nodiscard]] bool ok() const noexcept { return png_ != nullptr && info_ != nullptr; }
  [[nodiscard]] png_structp png() const noexcept { return png_; }
  [[nodiscard]] png_infop info() const noexcept { return info_; }

 private:
  png_structp png_;
  png_infop info_;
};

/// Owns a libpng write struct and its info struct.
class PngWriter {
 public:
  explicit PngWriter(PngContext* ctx)
      : png_(png_create_write_struct(PNG_LIBPNG_VER_STRING, ctx, on_error, on_warning)),
        info_(png_ != nullptr ? png_create_info_struct(png_) : nullptr) {}
  ~PngWriter() { png_destroy_write_struct(&png_, &info_); }
  PngWriter(const PngWriter&) = delete;
  PngWriter& operator=(const PngWriter&) = delete;

  [[nodiscard]] bool ok() const noexcept { return png_ != nullptr && info_ != nullptr; }
  [[nodiscard]] png_structp png() const noexcept { return png_; }
  [[nodiscard]] png_infop info() const noexcept { return info_; }

 private:
  png_structp png_;
  png_infop info_;
};

/// Reads the chunks up to the image data and sets the transforms: sub-byte samples unpacked to
/// one byte each (values unchanged), 16-bit kept big-endian, palette kept as indices, Adam7
/// de-interlaced. False on a libpng error.
bool guarded_read_header(png_structp png, png_infop info, PngContext* ctx) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_set_sig_bytes(png, static_cast<int>(kSignatureBytes));
  png_read_info(png, info);
  ctx->width = png_get_image_width(png, info);
  ctx->height = png_get_image_height(png, info);
  ctx->bit_depth = png_get_bit_depth(png, info);
  ctx->color_type = png_get_color_type(png, info);
  ctx->interlace = png_get_interlace_type(png, info);
  if (ctx->color_type == PNG_COLOR_TYPE_PALETTE) {
    png_colorp palette = nullptr;
    int entries = 0;
    if (png_get_PLTE(png, info, &palette, &entries) != 0 && palette != nullptr) {
      ctx->palette_size = entries < 0 ? 0 : (entries > 256 ? 256 : entries);
      for (int i = 0; i < ctx->palette_size; ++i) {
        ctx->palette[i] = Rgb8{palette[i].red, palette[i].green, palette[i].blue};
      }
    }
  }
  if (ctx->bit_depth < 8) png_set_packing(png);
  if (ctx->interlace != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  ctx->channels = png_get_channels(png, info);
  ctx->row_bytes = png_get_rowbytes(png, info);
  return true;
}

/// Decodes all rows into `rows` (row pointers into a buffer of height * row_bytes) and reads the
/// chunks after the image up to IEND. False on a libpng error.
bool guarded_read_pixels(png_structp png, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

/// Writes a whole PNG from `rows` (each `width * channels * bit_depth / 8` bytes). False on a
/// libpng error.
bool guarded_write(png_structp png, png_infop info, png_uint_32 width, png_uint_32 height,
                   int bit_depth, int color_type, const png_const_bytep* rows) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (png_uint_32 y = 0; y < height; ++y) png_write_row(png, rows[y]);
  png_write_end(png, info);
  return true;
}

std::uint32_t read_be32(std::span<const std::uint8_t> bytes, std::size_t at) {
  return (std::uint32_t{bytes[at]} << 24) | (std::uint32_t{bytes[at + 1]} << 16) |
         (std::uint32_t{bytes[at + 2]} << 8) | std::uint32_t{bytes[at + 3]};
}

/// Checks the IHDR sizes before libpng sees them, so that zero and absurd sizes get their own
/// codes. A file too short for IHDR, or not starting with it, is left to libpng.
IoResult<void> precheck_ihdr(std::span<const std::uint8_t> bytes, const ReadOptions& options,
                             std::string_view name) {
  constexpr std::size_t kIhdrSizes = kSignatureBytes + 8 + 8;  // length, type, width, height
  if (bytes.size() < kIhdrSizes) return {};
  if (std::memcmp(bytes.data() + kSignatureBytes + 4, "IHDR", 4) != 0) return {};
  const std::uint32_t width = read_be32(bytes, kSignatureBytes + 8);
  const std::uint32_t height = read_be32(bytes, kSignatureBytes + 12);
  if (width == 0 || height == 0) {
    return fail(ImageIoErrorCode::bad_header, name,
                "zero size " + std::to_string(width) + "x" + std::to_string(height) + " in IHDR");
  }
  constexpr std::uint32_t kPngMax = 0x7fffffffU;
  if (width > kPngMax || height > kPngMax) {
    return fail(ImageIoErrorCode::bad_header, name,
                "size " + std::to_string(width) + "x" + std::to_string(height) +
                    " in IHDR exceeds the PNG maximum 2^31-1");
  }
  return check_size_limits(width, height, options, name);
}

ColorType color_of(int png_color_type) {
  switch (png_color_type) {
    case PNG_COLOR_TYPE_GRAY_ALPHA: return ColorType::grey_alpha;
    case PNG_COLOR_TYPE_RGB: return ColorType::rgb;
    case PNG_COLOR_TYPE_RGB_ALPHA: return ColorType::rgba;
    case PNG_COLOR_TYPE_PALETTE: return ColorType::palette;
    default: return ColorType::grey;
  }
}

/// The error after a guarded read returned false.
std::unexpected<ImageIoError> libpng_failure(const PngContext& ctx, std::string_view name) {
  if (ctx.truncated) {
    return fail(ImageIoErrorCode::truncated, name,
                "file ends inside a PNG chunk, after " + std::to_string(ctx.size) + " bytes");
  }
  return fail(ImageIoErrorCode::corrupt, name, std::string("libpng: ") + ctx.message);
}

}  // namespace

IoResult<Raster> decode_png(std::span<const std::uint8_t> bytes, std::string_view name,
                            const ReadOptions& options, DecodeDepth depth,
                            const DecodeTarget* target) {
  if (bytes.size() < kSignatureBytes || png_sig_cmp(bytes.data(), 0, kSignatureBytes) != 0) {
    return fail(
        ImageIoErrorCode::bad_magic, name,
        "expected the PNG signature, found " +
            quoted(bytes.first(bytes.size() < kSignatureBytes ? bytes.size() : kSignatureBytes)));
  }
  if (auto ok = precheck_ihdr(bytes, options, name); !ok) return std::unexpected(ok.error());

  PngContext ctx;
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  ctx.offset = kSignatureBytes;
  PngReader reader(&ctx);
  if (!reader.ok()) return fail(ImageIoErrorCode::too_large, name, "libpng: out of memory");
  png_set_read_fn(reader.png(), &ctx, read_bytes);
  // A second guard: libpng itself rejects sizes beyond the limits.
  png_set_user_limits(reader.png(),
                      static_cast<png_uint_32>(options.max_width > 0 ? options.max_width : 1),
                      static_cast<png_uint_32>(options.max_height > 0 ? options.max_height : 1));
  if (!guarded_read_header(reader.png(), reader.info(), &ctx)) return libpng_failure(ctx, name);
  if (auto ok = check_size_limits(ctx.width, ctx.height, options, name); !ok) {
    return std::unexpected(ok.error());
  }

  Raster raster;
  raster.info.format = FileFormat::png;
  raster.info.width = static_cast<int>(ctx.width);
  raster.info.height = static_cast<int>(ctx.height);
  raster.info.color = color_of(ctx.color_type);
  raster.info.channels = ctx.channels;
  raster.info.bit_depth = ctx.bit_depth;
  raster.info.max_value = (std::uint32_t{1} << ctx.bit_depth) - 1;
  raster.info.interlaced = ctx.interlace != PNG_INTERLACE_NONE;
  raster.samples_per_pixel = ctx.channels;
  raster.bytes_per_sample = ctx.bit_depth == 16 ? 2 : 1;
  raster.full_scale = raster.info.max_value;
  raster.sample_limit = raster.info.max_value;
  if (raster.info.color == ColorType::palette) {
    raster.indexed = true;
    raster.palette_size = ctx.palette_size;
    raster.info.palette_size = ctx.palette_size;
    std::copy(ctx.palette, ctx.palette + ctx.palette_size, raster.palette.begin());
    raster.full_scale = 255;
    raster.sample_limit =
        static_cast<std::uint32_t>(ctx.palette_size > 0 ? ctx.palette_size - 1 : 0);
  }
  const std::size_t expected_row = static_cast<std::size_t>(ctx.width) *
                                   static_cast<std::size_t>(ctx.channels) *
                                   static_cast<std::size_t>(raster.bytes_per_sample);
  if (ctx.channels < 1 || ctx.channels > 4 || ctx.row_bytes != expected_row) {
    return fail(ImageIoErrorCode::corrupt, name,
                "unexpected decoded row layout (" + std::to_string(ctx.channels) + " channels, " +
                    std::to_string(ctx.row_bytes) + " bytes per row)");
  }
  if (depth == DecodeDepth::header) return raster;

  std::vector<png_bytep> own_rows;
  std::vector<png_bytep>& rows =
      target != nullptr && target->rows != nullptr ? *target->rows : own_rows;
  if (target != nullptr) {
    if (auto ok = check_target_size(*target, raster.info.width, raster.info.height, name); !ok) {
      return std::unexpected(ok.error());
    }
  }
  rows.resize(ctx.height);  // within a reused vector's capacity: no allocation
  // 8-bit grey needs no conversion in either sample mode: libpng writes the caller's rows.
  if (target != nullptr && !raster.indexed && ctx.channels == 1 && raster.bytes_per_sample == 1 &&
      raster.full_scale == 255) {
    for (png_uint_32 y = 0; y < ctx.height; ++y) {
      rows[y] = target->image.row(static_cast<int>(y)).data();
    }
    if (!guarded_read_pixels(reader.png(), rows.data())) return libpng_failure(ctx, name);
    raster.direct = true;
    return raster;
  }
  const bool reuse = target != nullptr && target->storage != nullptr;
  if (reuse) raster.storage = std::move(*target->storage);  // keeps its capacity
  raster.storage.assign(expected_row * ctx.height, 0);
  for (png_uint_32 y = 0; y < ctx.height; ++y) rows[y] = raster.storage.data() + y * expected_row;
  if (!guarded_read_pixels(reader.png(), rows.data())) {
    if (reuse) *target->storage = std::move(raster.storage);
    return libpng_failure(ctx, name);
  }
  return raster;
}

IoResult<std::vector<std::uint8_t>> encode_png_packed(std::string_view name, int width, int height,
                                                      int channels, int bit_depth,
                                                      std::span<const std::uint8_t> packed) {
  const std::size_t row_bytes = static_cast<std::size_t>(width) *
                                static_cast<std::size_t>(channels) *
                                static_cast<std::size_t>(bit_depth / 8);
  std::vector<png_const_bytep> rows(static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = packed.data() + y * row_bytes;
  std::vector<std::uint8_t> out;
  out.reserve(packed.size() / 2 + 1024);
  PngContext ctx;
  ctx.out = &out;
  PngWriter writer(&ctx);
  if (!writer.ok()) return fail(ImageIoErrorCode::too_large, name, "libpng: out of memory");
  png_set_write_fn(writer.png(), &ctx, write_bytes, flush_bytes);
  const int color_type = channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY;
  if (!guarded_write(writer.png(), writer.info(), static_cast<png_uint_32>(width),
                     static_cast<png_uint_32>(height), bit_depth, color_type, rows.data())) {
    if (ctx.out_of_memory) return fail(ImageIoErrorCode::too_large, name, ctx.message);
    return fail(ImageIoErrorCode::corrupt, name, std::string("libpng: ") + ctx.message);
  }
  return out;
}

}  // namespace marvel::imageio::detail
