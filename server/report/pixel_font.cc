#include "server/report/pixel_font.h"

#include <array>
#include <cstdint>

namespace smoke::report {
namespace {

// Rows top to bottom; bit 2 is the left column.
using Glyph = std::array<uint8_t, kGlyphHeight>;

constexpr std::array<Glyph, 10> kDigits = {{
    {07, 05, 05, 05, 07},  // 0
    {02, 06, 02, 02, 07},  // 1
    {07, 01, 07, 04, 07},  // 2
    {07, 01, 07, 01, 07},  // 3
    {05, 05, 07, 01, 01},  // 4
    {07, 04, 07, 01, 07},  // 5
    {07, 04, 07, 05, 07},  // 6
    {07, 01, 01, 01, 01},  // 7
    {07, 05, 07, 05, 07},  // 8
    {07, 05, 07, 01, 07},  // 9
}};
constexpr Glyph kDot = {00, 00, 00, 00, 02};
constexpr Glyph kMinus = {00, 00, 07, 00, 00};

const Glyph* GlyphOf(char c) {
  if (c >= '0' && c <= '9') return &kDigits[static_cast<size_t>(c - '0')];
  if (c == '.') return &kDot;
  if (c == '-') return &kMinus;
  return nullptr;
}

}  // namespace

int TextWidth(absl::string_view text, int scale) {
  if (text.empty()) return 0;
  return static_cast<int>(text.size()) * (kGlyphWidth + 1) * scale - scale;
}

void DrawText(RgbImage* image, int x, int y, absl::string_view text, int scale, Rgb color) {
  for (const char c : text) {
    if (const Glyph* glyph = GlyphOf(c); glyph != nullptr) {
      for (int row = 0; row < kGlyphHeight; ++row) {
        for (int col = 0; col < kGlyphWidth; ++col) {
          if (((*glyph)[static_cast<size_t>(row)] >> (kGlyphWidth - 1 - col)) & 1) {
            image->FillRect(x + col * scale, y + row * scale, scale, scale, color);
          }
        }
      }
    }
    x += (kGlyphWidth + 1) * scale;
  }
}

}  // namespace smoke::report
