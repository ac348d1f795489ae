// Error values of the image I/O library: what went wrong, in which file, and why.
#pragma once

#include <cstdint>
#include <expected>
#include <string>
#include <string_view>

namespace marvel::imageio {

/// The kind of failure of a read, decode, encode or write call. Every failing call returns
/// exactly one of these inside an ImageIoError; nothing in the library throws or aborts.
enum class ImageIoErrorCode : std::uint8_t {
  /// The file could not be opened or read: it does not exist, is a directory or not a regular
  /// file, permission is denied, or an I/O error occurred while reading.
  open_failed,
  /// The first bytes are no supported signature (PNG, PGM "P2" or "P5"), e.g. a PNG whose
  /// 8-byte signature is damaged, or a text file.
  bad_magic,
  /// The header is malformed or holds impossible values: a non-numeric or negative PGM field,
  /// a zero width or height, a PGM maxval outside 1..65535, a PNG size above 2^31 - 1.
  bad_header,
  /// The file ends too early: it is empty, or ends inside the signature, the header, the pixel
  /// data or a PNG chunk (including a missing IEND).
  truncated,
  /// The header's size exceeds the ReadOptions limits (found before any pixel memory is
  /// allocated), the file is larger than ReadOptions::max_file_bytes, or memory ran out.
  too_large,
  /// Valid but not handled by this library: other Netpbm formats (P1, P3, P4, P6, P7), or a
  /// SampleMode::raw read whose sample range does not fit the requested pixel type.
  unsupported,
  /// The data contradicts its own format: a sample above maxval, a non-numeric P2 sample, a PNG
  /// CRC or zlib error, a palette index beyond the palette, any other error reported by libpng.
  corrupt,
  /// A writer was given an image it cannot store: an empty image, a sample above the requested
  /// maxval, or an out-of-range maxval.
  invalid_argument,
  /// The output file could not be created, written completely or closed.
  write_failed,
  /// A decode_*_into() / read_*_into() call: the file's width and height differ from the caller's
  /// image view (the message names both sizes).
  size_mismatch,
};

/// Stable name of a code, equal to its enumerator ("truncated", "too_large", ...).
[[nodiscard]] std::string_view to_string(ImageIoErrorCode code) noexcept;

/// A failed image I/O call: the code, the file concerned and a description of the problem.
struct ImageIoError {
  ImageIoErrorCode code = ImageIoErrorCode::corrupt;
  /// The file as the caller named it, or the name given to decode_*() / "<memory>" for encode_*().
  std::string path;
  /// The problem without the path, e.g. "expected 65536 pixel bytes after the header, file has
  /// 1000". Never contains raw file bytes: untrusted text is quoted with non-printables escaped.
  std::string message;

  /// The full one-line message naming the file, the code and the problem:
  /// "data/x.pgm: truncated: expected 65536 pixel bytes after the header, file has 1000".
  [[nodiscard]] std::string describe() const;
};

/// The value of a successful image I/O call, or why it failed.
template <class T>
using IoResult = std::expected<T, ImageIoError>;

}  // namespace marvel::imageio
