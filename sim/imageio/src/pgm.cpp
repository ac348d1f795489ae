// PGM decoding: Netpbm P2 (ASCII) and P5 (binary) headers and samples, maxval 1..65535.
#include "codec.hpp"

#include <optional>

namespace marvel::imageio::detail {
namespace {

/// Values at or above this are reported by their digits only; far above every limit.
constexpr std::uint64_t kSaturated = std::uint64_t{1} << 40;

bool is_space(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

bool is_digit(std::uint8_t c) { return c >= '0' && c <= '9'; }

/// A run of non-space, non-comment bytes of the file.
struct Token {
  std::span<const std::uint8_t> text;
  std::size_t offset = 0;  ///< Of the first byte in the file.
};

/// Reads whitespace-separated tokens of a Netpbm file; '#' starts a comment up to the end of the
/// line wherever whitespace may stand.
class TokenReader {
 public:
  explicit TokenReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}

  /// The next token, or nothing at the end of the file.
  std::optional<Token> next() {
    skip_space_and_comments();
    if (pos_ >= bytes_.size()) return std::nullopt;
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !is_space(bytes_[pos_]) && bytes_[pos_] != '#') ++pos_;
    return Token{bytes_.subspan(start, pos_ - start), start};
  }

  /// Consumes the single whitespace byte that ends a P5 header (a comment running up to it is
  /// skipped first). False if the file ends before it.
  bool end_binary_header() {
    if (pos_ < bytes_.size() && bytes_[pos_] == '#') skip_comment();
    if (pos_ >= bytes_.size()) return false;
    ++pos_;  // The token ended at whitespace or '#', so this byte is whitespace.
    return true;
  }

  [[nodiscard]] std::size_t position() const noexcept { return pos_; }

 private:
  void skip_comment() {
    while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
  }
  void skip_space_and_comments() {
    while (pos_ < bytes_.size()) {
      if (bytes_[pos_] == '#') {
        skip_comment();
      } else if (is_space(bytes_[pos_])) {
        ++pos_;
      } else {
        break;
      }
    }
  }

  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

/// The value of an all-digit token, saturated at kSaturated; nothing if it has another byte.
std::optional<std::uint64_t> parse_number(std::span<const std::uint8_t> text) {
  if (text.empty()) return std::nullopt;
  std::uint64_t value = 0;
  for (const std::uint8_t c : text) {
    if (!is_digit(c)) return std::nullopt;
    value = value * 10 + static_cast<std::uint64_t>(c - '0');
    if (value >= kSaturated) value = kSaturated;
  }
  return value;
}

/// The decimal text of a parsed header field, as written when it saturated.
std::string number_text(std::uint64_t value, const Token& token) {
  return value >= kSaturated ? quoted(token.text, 24) : std::to_string(value);
}

/// Reads one numeric header field called `what`.
IoResult<std::pair<std::uint64_t, Token>> header_field(TokenReader& reader, std::string_view what,
                                                       std::string_view name) {
  const auto token = reader.next();
  if (!token) {
    return fail(ImageIoErrorCode::truncated, name, "header ends before the " + std::string(what));
  }
  const auto value = parse_number(token->text);
  if (!value) {
    const bool negative = token->text[0] == '-';
    return fail(ImageIoErrorCode::bad_header, name,
                std::string(negative ? "negative " : "non-numeric ") + std::string(what) + " " +
                    quoted(token->text) + " at byte " + std::to_string(token->offset));
  }
  return std::pair{*value, *token};
}

/// Reads the P2 samples that follow the header into big-endian storage.
IoResult<void> read_ascii_samples(TokenReader& reader, Raster& raster, std::string_view name) {
  const auto width = static_cast<std::size_t>(raster.info.width);
  const std::size_t count = width * static_cast<std::size_t>(raster.info.height);
  const std::uint32_t maxval = raster.info.max_value;
  const std::size_t bps = static_cast<std::size_t>(raster.bytes_per_sample);
  raster.storage.assign(count * bps, 0);
  for (std::size_t i = 0; i < count; ++i) {
    const auto token = reader.next();
    if (!token) {
      return fail(ImageIoErrorCode::truncated, name,
                  "expected " + std::to_string(count) + " samples, file has " + std::to_string(i));
    }
    const auto value = parse_number(token->text);
    // Built only for an error message: the samples themselves allocate nothing.
    const auto where = [&] {
      return " at pixel (" + std::to_string(i % width) + ", " + std::to_string(i / width) + ")";
    };
    if (!value) {
      return fail(ImageIoErrorCode::corrupt, name,
                  "non-numeric sample " + quoted(token->text) + where());
    }
    if (*value > maxval) {
      return fail(ImageIoErrorCode::corrupt, name,
                  "sample " + number_text(*value, *token) + where() + " exceeds maxval " +
                      std::to_string(maxval));
    }
    if (bps == 2) {
      raster.storage[2 * i] = static_cast<std::uint8_t>(*value >> 8);
      raster.storage[2 * i + 1] = static_cast<std::uint8_t>(*value & 0xff);
    } else {
      raster.storage[i] = static_cast<std::uint8_t>(*value);
    }
  }
  return {};
}

}  // namespace

IoResult<Raster> decode_pgm(std::span<const std::uint8_t> bytes, std::string_view name,
                            const ReadOptions& options, DecodeDepth depth,
                            const DecodeTarget* target) {
  TokenReader reader(bytes);
  const auto magic = reader.next();
  const bool ascii =
      magic && magic->text.size() == 2 && magic->text[0] == 'P' && magic->text[1] == '2';
  const bool binary =
      magic && magic->text.size() == 2 && magic->text[0] == 'P' && magic->text[1] == '5';
  if (!ascii && !binary) {
    return fail(ImageIoErrorCode::bad_magic, name,
                "expected the PGM magic 'P2' or 'P5', found " +
                    quoted(magic ? magic->text : bytes.first(0)));
  }
  const auto width = header_field(reader, "width", name);
  if (!width) return std::unexpected(width.error());
  const auto height = header_field(reader, "height", name);
  if (!height) return std::unexpected(height.error());
  const auto maxval = header_field(reader, "maxval", name);
  if (!maxval) return std::unexpected(maxval.error());

  if (width->first == 0 || height->first == 0) {
    return fail(ImageIoErrorCode::bad_header, name,
                "zero size " + number_text(width->first, width->second) + "x" +
                    number_text(height->first, height->second));
  }
  if (maxval->first == 0 || maxval->first > 65535) {
    return fail(ImageIoErrorCode::bad_header, name,
                "maxval " + number_text(maxval->first, maxval->second) + " is outside 1..65535");
  }
  if (width->first >= kSaturated || height->first >= kSaturated) {
    // Beyond every limit: report the digits as written rather than the saturated value.
    const bool wide = width->first >= kSaturated;
    return fail(ImageIoErrorCode::too_large, name,
                std::string(wide ? "width " : "height ") +
                    quoted((wide ? *width : *height).second.text, 24) + " exceeds the limit " +
                    std::to_string(wide ? options.max_width : options.max_height));
  }
  if (auto ok = check_size_limits(width->first, height->first, options, name); !ok) {
    return std::unexpected(ok.error());
  }

  Raster raster;
  raster.info.format = ascii ? FileFormat::pgm_ascii : FileFormat::pgm_binary;
  raster.info.width = static_cast<int>(width->first);
  raster.info.height = static_cast<int>(height->first);
  raster.info.color = ColorType::grey;
  raster.info.channels = 1;
  raster.info.max_value = static_cast<std::uint32_t>(maxval->first);
  raster.info.bit_depth = raster.info.max_value > 255 ? 16 : 8;
  raster.samples_per_pixel = 1;
  raster.bytes_per_sample = raster.info.max_value > 255 ? 2 : 1;
  raster.full_scale = raster.info.max_value;
  raster.sample_limit = raster.info.max_value;

  if (binary && !reader.end_binary_header()) {
    return fail(ImageIoErrorCode::truncated, name,
                "header ends after the maxval, before the whitespace that starts the pixel data");
  }
  if (depth == DecodeDepth::header) return raster;
  if (target != nullptr) {
    if (auto ok = check_target_size(*target, raster.info.width, raster.info.height, name); !ok) {
      return std::unexpected(ok.error());
    }
  }

  const std::size_t count = raster.info.width * static_cast<std::size_t>(raster.info.height);
  const std::size_t available = bytes.size() - reader.position();
  if (binary) {
    const std::size_t needed = count * static_cast<std::size_t>(raster.bytes_per_sample);
    if (available < needed) {
      return fail(ImageIoErrorCode::truncated, name,
                  "expected " + std::to_string(needed) +
                      " pixel bytes after the header, file has " + std::to_string(available));
    }
    raster.borrowed = bytes.subspan(reader.position(), needed);
    return raster;
  }
  // Every P2 sample takes at least one digit and one separator, the last no separator: a file
  // too short for that is truncated, found before the samples are allocated.
  if (available < 2 * count - 1) {
    return fail(ImageIoErrorCode::truncated, name,
                "expected " + std::to_string(count) + " samples, but only " +
                    std::to_string(available) + " bytes follow the header");
  }
  const bool reuse = target != nullptr && target->storage != nullptr;
  if (reuse) raster.storage = std::move(*target->storage);  // assign() below keeps its capacity
  if (auto ok = read_ascii_samples(reader, raster, name); !ok) {
    if (reuse) *target->storage = std::move(raster.storage);
    return std::unexpected(ok.error());
  }
  return raster;
}

}  // namespace marvel::imageio::detail
