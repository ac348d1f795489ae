// Portable Float Map (grey "Pf") reading and writing for the sequence's float ground truth.
#include "marvel/sim/sequence/pfm.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <string_view>
#include <system_error>
#include <vector>

#include "file_util.hpp"

namespace marvel::sim {
namespace {

constexpr int kMaxPfmSide = 16384;

SequenceError pfm_error(SequenceErrorCode code, const std::filesystem::path& path,
                        std::string message) {
  return SequenceError{.code = code,
                       .file = path.string(),
                       .line = 0,
                       .column = 0,
                       .key = {},
                       .message = std::move(message)};
}

struct Header {
  PfmInfo info;
  bool little_endian = true;
  std::size_t data_offset = 0;
};

/// Parses "Pf" <ws> width <ws> height <ws> scale <one whitespace byte>.
std::optional<Header> parse_header(std::string_view bytes, std::string& why) {
  std::size_t pos = 0;
  const auto skip_ws = [&] {
    while (pos < bytes.size() &&
           (bytes[pos] == ' ' || bytes[pos] == '\n' || bytes[pos] == '\r' || bytes[pos] == '\t')) {
      ++pos;
    }
  };
  const auto token = [&]() -> std::string_view {
    skip_ws();
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != ' ' && bytes[pos] != '\n' && bytes[pos] != '\r' &&
           bytes[pos] != '\t') {
      ++pos;
    }
    return bytes.substr(start, pos - start);
  };
  if (bytes.substr(0, 2) != "Pf") {
    why = "not a grey PFM (expected magic \"Pf\")";
    return std::nullopt;
  }
  pos = 2;
  Header h;
  const std::string_view w = token();
  const std::string_view ht = token();
  const std::string_view scale = token();
  const auto to_int = [](std::string_view s, int& out) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc{} && end == s.data() + s.size();
  };
  if (!to_int(w, h.info.width) || !to_int(ht, h.info.height) || h.info.width < 1 ||
      h.info.height < 1 || h.info.width > kMaxPfmSide || h.info.height > kMaxPfmSide) {
    why = "bad width or height in the PFM header";
    return std::nullopt;
  }
  double scale_value = 0.0;
  const auto [end, ec] = std::from_chars(scale.data(), scale.data() + scale.size(), scale_value);
  if (ec != std::errc{} || end != scale.data() + scale.size() || scale_value == 0.0 ||
      !std::isfinite(scale_value)) {
    why = "bad scale in the PFM header";
    return std::nullopt;
  }
  if (pos >= bytes.size()) {
    why = "PFM header not terminated";
    return std::nullopt;
  }
  h.little_endian = scale_value < 0.0;
  h.data_offset = pos + 1;  // exactly one whitespace byte ends the header
  return h;
}

SequenceResult<std::string> slurp(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return std::unexpected(pfm_error(SequenceErrorCode::missing_file, path, "no such file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected(pfm_error(SequenceErrorCode::missing_file, path, "cannot open"));
  std::string bytes;
  bytes.resize(max_bytes);
  in.read(bytes.data(), static_cast<std::streamsize>(max_bytes));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

}  // namespace

SequenceResult<void> write_pfm(const std::filesystem::path& path, core::ConstImageF32 image,
                               bool durable) {
  if (image.empty()) {
    return std::unexpected(
        pfm_error(SequenceErrorCode::invalid_argument, path, "empty ground-truth image"));
  }
  std::string out =
      "Pf\n" + std::to_string(image.width()) + ' ' + std::to_string(image.height()) + "\n-1.0\n";
  const std::size_t header = out.size();
  out.resize(header + image.size().pixels() * 4);
  std::size_t at = header;
  for (int y = image.height() - 1; y >= 0; --y) {
    for (const float v : image.row(y)) {
      auto bits = std::bit_cast<std::uint32_t>(v);
      if constexpr (std::endian::native == std::endian::big) bits = std::byteswap(bits);
      std::memcpy(out.data() + at, &bits, 4);
      at += 4;
    }
  }
  const std::string failure =
      detail::write_file_synced(path, std::as_bytes(std::span(out)), durable);
  if (!failure.empty()) {
    return std::unexpected(pfm_error(SequenceErrorCode::io_error, path, failure));
  }
  return {};
}

SequenceResult<PfmInfo> read_pfm_info(const std::filesystem::path& path) {
  auto bytes = slurp(path, 256);
  if (!bytes) return std::unexpected(bytes.error());
  std::string why;
  const auto header = parse_header(*bytes, why);
  if (!header) return std::unexpected(pfm_error(SequenceErrorCode::bad_image, path, why));
  return header->info;
}

SequenceResult<FloatImage> read_pfm(const std::filesystem::path& path) {
  constexpr std::size_t kMaxBytes =
      256 + static_cast<std::size_t>(kMaxPfmSide) * static_cast<std::size_t>(kMaxPfmSide) * 4 + 1;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return std::unexpected(pfm_error(SequenceErrorCode::missing_file, path, "no such file"));
  if (size > kMaxBytes) {
    return std::unexpected(pfm_error(SequenceErrorCode::bad_image, path, "file too large"));
  }
  auto bytes = slurp(path, static_cast<std::size_t>(size));
  if (!bytes) return std::unexpected(bytes.error());
  std::string why;
  const auto header = parse_header(*bytes, why);
  if (!header) return std::unexpected(pfm_error(SequenceErrorCode::bad_image, path, why));
  const PfmInfo info = header->info;
  const std::size_t expected =
      static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height) * 4;
  if (bytes->size() - header->data_offset != expected) {
    return std::unexpected(pfm_error(SequenceErrorCode::bad_image, path,
                                     "expected " + std::to_string(expected) +
                                         " data bytes after the header, file has " +
                                         std::to_string(bytes->size() - header->data_offset)));
  }
  FloatImage image(info.width, info.height);
  const bool swap = header->little_endian != (std::endian::native == std::endian::little);
  std::size_t at = header->data_offset;
  for (int y = info.height - 1; y >= 0; --y) {
    for (float& v : image.view().row(y)) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, bytes->data() + at, 4);
      if (swap) bits = std::byteswap(bits);
      v = std::bit_cast<float>(bits);
      at += 4;
    }
  }
  return image;
}

}  // namespace marvel::sim
