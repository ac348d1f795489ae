// Shared codec helpers: whole-file reading and writing, size limits, quoting of file bytes.
#include "codec.hpp"

#include <cerrno>
#include <cstdio>
#include <memory>
#include <system_error>

namespace marvel::imageio::detail {
namespace {

struct FileCloser {
  void operator()(std::FILE* file) const noexcept {
    if (file != nullptr) std::fclose(file);  // NOLINT(cert-err33-c): errors of reads don't matter
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

std::string errno_text(int error) { return std::generic_category().message(error); }

}  // namespace

std::string quoted(std::span<const std::uint8_t> bytes, std::size_t max_chars) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text = "'";
  const std::size_t n = bytes.size() < max_chars ? bytes.size() : max_chars;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t c = bytes[i];
    if (c == '\r') {
      text += "\\r";
    } else if (c == '\n') {
      text += "\\n";
    } else if (c >= 0x20 && c < 0x7f && c != '\\' && c != '\'') {
      text += static_cast<char>(c);
    } else {
      text += "\\x";
      text += kHex[c >> 4];
      text += kHex[c & 0xf];
    }
  }
  text += "'";
  if (bytes.size() > n) text += "...";
  return text;
}

IoResult<void> check_size_limits(std::uint64_t width, std::uint64_t height,
                                 const ReadOptions& options, std::string_view name) {
  const auto max_width = static_cast<std::uint64_t>(options.max_width < 0 ? 0 : options.max_width);
  const auto max_height =
      static_cast<std::uint64_t>(options.max_height < 0 ? 0 : options.max_height);
  if (width > max_width) {
    return fail(
        ImageIoErrorCode::too_large, name,
        "width " + std::to_string(width) + " exceeds the limit " + std::to_string(max_width));
  }
  if (height > max_height) {
    return fail(
        ImageIoErrorCode::too_large, name,
        "height " + std::to_string(height) + " exceeds the limit " + std::to_string(max_height));
  }
  // Both are at most INT_MAX here, so the product cannot overflow 64 bits.
  if (width * height > options.max_pixels) {
    return fail(ImageIoErrorCode::too_large, name,
                std::to_string(width) + "x" + std::to_string(height) + " = " +
                    std::to_string(width * height) + " pixels exceeds the limit " +
                    std::to_string(options.max_pixels));
  }
  return {};
}

IoResult<void> check_target_size(const DecodeTarget& target, int width, int height,
                                 std::string_view name) {
  if (target.image.width() == width && target.image.height() == height) return {};
  return fail(ImageIoErrorCode::size_mismatch, name,
              "image is " + std::to_string(width) + "x" + std::to_string(height) + ", expected " +
                  std::to_string(target.image.width()) + "x" +
                  std::to_string(target.image.height()) + " (the size of the caller's image)");
}

IoResult<void> read_file_bytes_into(const std::filesystem::path& path, std::uint64_t max_bytes,
                                    std::vector<std::uint8_t>& bytes) {
  const std::string name = path.string();
  bytes.clear();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) {
    return fail(ImageIoErrorCode::open_failed, name, "no such file");
  }
  if (ec) return fail(ImageIoErrorCode::open_failed, name, "cannot open: " + ec.message());
  if (status.type() == std::filesystem::file_type::directory) {
    return fail(ImageIoErrorCode::open_failed, name, "is a directory, not a file");
  }
  if (status.type() != std::filesystem::file_type::regular) {
    return fail(ImageIoErrorCode::open_failed, name, "not a regular file");
  }
  errno = 0;
  const FilePtr file(std::fopen(path.c_str(), "rb"));
  if (file == nullptr) {
    return fail(ImageIoErrorCode::open_failed, name,
                "cannot open for reading: " + errno_text(errno));
  }
  const auto too_large = [&] {
    return fail(ImageIoErrorCode::too_large, name,
                "file is larger than the limit of " + std::to_string(max_bytes) + " bytes");
  };
  // Read the size the file has now in one go (no reallocation within the capacity), then
  // whatever a growing file appended meanwhile.
  const auto size_hint = std::filesystem::file_size(path, ec);
  if (!ec && size_hint > max_bytes) return too_large();
  if (!ec) bytes.resize(static_cast<std::size_t>(size_hint));
  const std::size_t first =
      bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), file.get());
  if (first < bytes.size()) {
    bytes.resize(first);
  } else {
    std::array<std::uint8_t, 4096> chunk{};
    for (;;) {
      const std::size_t got = std::fread(chunk.data(), 1, chunk.size(), file.get());
      if (got > max_bytes - bytes.size()) return too_large();
      bytes.insert(bytes.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got));
      if (got < chunk.size()) break;
    }
  }
  if (std::ferror(file.get()) != 0) {
    return fail(ImageIoErrorCode::open_failed, name,
                "read error after " + std::to_string(bytes.size()) + " bytes");
  }
  return {};
}

IoResult<std::vector<std::uint8_t>> read_file_bytes(const std::filesystem::path& path,
                                                    std::uint64_t max_bytes) {
  std::vector<std::uint8_t> bytes;
  if (auto ok = read_file_bytes_into(path, max_bytes, bytes); !ok) {
    return std::unexpected(ok.error());
  }
  return bytes;
}

IoResult<void> write_file_bytes(const std::filesystem::path& path,
                                std::span<const std::uint8_t> bytes) {
  const std::string name = path.string();
  errno = 0;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    return fail(ImageIoErrorCode::write_failed, name,
                "cannot open for writing: " + errno_text(errno));
  }
  std::string problem;
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file) != bytes.size()) {
    problem = "write error: " + errno_text(errno);
  }
  if (std::fclose(file) != 0 && problem.empty()) problem = "error closing: " + errno_text(errno);
  if (!problem.empty()) {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
    return fail(ImageIoErrorCode::write_failed, name, problem);
  }
  return {};
}

}  // namespace marvel::imageio::detail
