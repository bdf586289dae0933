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
constexpr std::array<Glyph, 26> kLetters = {{
    {02, 05, 07, 05, 05},  // A
    {06, 05, 06, 05, 06},  // B
    {03, 04, 04, 04, 03},  // C
    {06, 05, 05, 05, 06},  // D
    {07, 04, 06, 04, 07},  // E
    {07, 04, 06, 04, 04},  // F
    {03, 04, 05, 05, 03},  // G
    {05, 05, 07, 05, 05},  // H
    {07, 02, 02, 02, 07},  // I
    {01, 01, 01, 05, 02},  // J
    {05, 05, 06, 05, 05},  // K
    {04, 04, 04, 04, 07},  // L
    {05, 07, 07, 05, 05},  // M
    {06, 05, 05, 05, 05},  // N
    {02, 05, 05, 05, 02},  // O
    {06, 05, 06, 04, 04},  // P
    {02, 05, 05, 06, 03},  // Q
    {06, 05, 06, 05, 05},  // R
    {03, 04, 02, 01, 06},  // S
    {07, 02, 02, 02, 02},  // T
    {05, 05, 05, 05, 07},  // U
    {05, 05, 05, 05, 02},  // V
    {05, 05, 07, 07, 05},  // W
    {05, 05, 02, 05, 05},  // X
    {05, 05, 02, 02, 02},  // Y
    {07, 01, 02, 04, 07},  // Z
}};
constexpr Glyph kDot = {00, 00, 00, 00, 02};
constexpr Glyph kMinus = {00, 00, 07, 00, 00};
constexpr Glyph kColon = {00, 02, 00, 02, 00};
constexpr Glyph kSlash = {01, 01, 02, 04, 04};
constexpr Glyph kPercent = {05, 01, 02, 04, 05};
constexpr Glyph kOpen = {01, 02, 02, 02, 01};
constexpr Glyph kClose = {04, 02, 02, 02, 04};
constexpr Glyph kUnderscore = {00, 00, 00, 00, 07};
constexpr Glyph kEquals = {00, 07, 00, 07, 00};
constexpr Glyph kPlus = {00, 02, 07, 02, 00};
constexpr Glyph kComma = {00, 00, 00, 02, 04};
constexpr Glyph kStar = {00, 05, 02, 05, 00};

const Glyph* GlyphOf(char c) {
  if (c >= '0' && c <= '9') return &kDigits[static_cast<size_t>(c - '0')];
  if (c >= 'A' && c <= 'Z') return &kLetters[static_cast<size_t>(c - 'A')];
  if (c >= 'a' && c <= 'z') return &kLetters[static_cast<size_t>(c - 'a')];
  switch (c) {
    case '.':
      return &kDot;
    case '-':
      return &kMinus;
    case ':':
      return &kColon;
    case '/':
      return &kSlash;
    case '%':
      return &kPercent;
    case '(':
      return &kOpen;
    case ')':
      return &kClose;
    case '_':
      return &kUnderscore;
    case '=':
      return &kEquals;
    case '+':
      return &kPlus;
    case ',':
      return &kComma;
    case '*':
      return &kStar;
    default:
      return nullptr;
  }
}

}  // namespace

int TextWidth(absl::string_view text, int scale) {
  if (text.empty()) return 0;
  return static_cast<int>(text.size()) * (kGlyphWidth + 1) * scale - scale;
}

void DrawText(image::RgbImage* image, int x, int y, absl::string_view text, int scale,
              image::Rgb color) {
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
