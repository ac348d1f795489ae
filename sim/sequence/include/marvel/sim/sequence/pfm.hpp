// Lossless float ground-truth images of a sequence: the Portable Float Map (PFM, grey "Pf").
#pragma once

#include <filesystem>
#include <string>

#include "marvel/core/image.hpp"
#include "marvel/imageio/image.hpp"
#include "marvel/sim/sequence/sequence_error.hpp"

namespace marvel::sim {

/// A float image owning its pixels (row 0 at the top, packed).
using FloatImage = imageio::Image<float>;

/// Width and height from a PFM header.
struct PfmInfo {
  int width = 0;
  int height = 0;
};

/// Writes `image` as "Pf\n<width> <height>\n-1.0\n" followed by width*height little-endian
/// IEEE-754 float32 samples, rows from the bottom row up (the PFM convention). Bit-exact: every
/// float (infinities and NaN payloads included) reads back identically. Errors:
/// invalid_argument (empty image), io_error. `durable`: fsync the file before returning.
[[nodiscard]] SequenceResult<void> write_pfm(const std::filesystem::path& path,
                                             core::ConstImageF32 image, bool durable = true);

/// Reads only the header. Errors: missing_file, bad_image (not a grey PFM, bad size fields).
[[nodiscard]] SequenceResult<PfmInfo> read_pfm_info(const std::filesystem::path& path);

/// Reads a grey PFM of either byte order (scale < 0: little-endian, > 0: big-endian).
/// Errors: missing_file, bad_image (bad header, wrong data length; max 16384 x 16384).
[[nodiscard]] SequenceResult<FloatImage> read_pfm(const std::filesystem::path& path);

}  // namespace marvel::sim
