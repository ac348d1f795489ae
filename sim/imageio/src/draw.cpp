// Clipped rectangles and the 3x5 pixel font of the tools' pictures.
#include "marvel/imageio/draw.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace marvel::imageio {
namespace {

/// Glyphs of "0123456789.-", rows top to bottom, 3 bits each (bit 2 = left column).
constexpr std::array<std::array<std::uint8_t, 5>, 12> kGlyphs{{
    {7, 5, 5, 5, 7},
    {2, 6, 2, 2, 7},
    {7, 1, 7, 4, 7},
    {7, 1, 7, 1, 7},
    {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7},
    {7, 4, 7, 5, 7},
    {7, 1, 1, 1, 1},
    {7, 5, 7, 5, 7},
    {7, 5, 7, 1, 7},
    {0, 0, 0, 0, 2},
    {0, 0, 7, 0, 0},
}};

int glyph_index(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c == '.') return 10;
  if (c == '-') return 11;
  return -1;
}

}  // namespace

void fill_rect(ImageRgb8& image, int x, int y, int w, int h, Rgb8 colour) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, image.width()), y1 = std::min(y + h, image.height());
  for (int yy = y0; yy < y1; ++yy) {
    for (int xx = x0; xx < x1; ++xx) image(xx, yy) = colour;
  }
}

void draw_text(ImageRgb8& image, int x, int y, std::string_view text, int scale, Rgb8 colour) {
  scale = std::max(1, scale);
  for (const char ch : text) {
    const int g = glyph_index(ch);
    if (g >= 0) {
      const auto& glyph = kGlyphs[static_cast<std::size_t>(g)];
      for (int row = 0; row < 5; ++row) {
        for (int col = 0; col < 3; ++col) {
          if (((glyph[static_cast<std::size_t>(row)] >> (2 - col)) & 1) == 0) continue;
          fill_rect(image, x + col * scale, y + row * scale, scale, scale, colour);
        }
      }
    }
    x += 4 * scale;
  }
}

int text_width(std::string_view text, int scale) {
  scale = std::max(1, scale);
  return text.empty() ? 0 : static_cast<int>(text.size()) * 4 * scale - scale;
}

}  // namespace marvel::imageio
