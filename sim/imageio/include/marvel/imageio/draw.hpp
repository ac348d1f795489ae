// Minimal raster drawing on RGB pictures for the tools: clipped rectangles and a 3x5 pixel font.
#pragma once

#include <string_view>

#include "marvel/imageio/image.hpp"

namespace marvel::imageio {

/// Fills the w x h rectangle with top-left (x, y), clipped to the image.
void fill_rect(ImageRgb8& image, int x, int y, int w, int h, Rgb8 colour);

/// Draws `text` with its top-left at (x, y) in a 3x5 pixel font scaled by `scale` (>= 1).
/// Glyphs exist for "0123456789.-"; other characters leave a blank cell. Clipped to the image.
void draw_text(ImageRgb8& image, int x, int y, std::string_view text, int scale, Rgb8 colour);

/// Width in pixels of `text` drawn by draw_text at `scale` (4 columns per glyph, no trailing gap).
[[nodiscard]] int text_width(std::string_view text, int scale);

}  // namespace marvel::imageio
