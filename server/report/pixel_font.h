// A 3 x 5 pixel font for plot labels: digits, letters (lower case drawn as upper case) and
// . - : / % ( ) _ = + , * (enough for titles, legends and numbers, so the plots need no font
// library). Each font pixel is drawn as a scale x scale block; a glyph
// advances 4 * scale pixels. Other characters advance without drawing. Thread-safe.
#ifndef SMOKE_SERVER_REPORT_PIXEL_FONT_H_
#define SMOKE_SERVER_REPORT_PIXEL_FONT_H_

#include "absl/strings/string_view.h"
#include "image/rgb_image.h"

namespace smoke::report {

inline constexpr int kGlyphWidth = 3;
inline constexpr int kGlyphHeight = 5;

// Width in pixels of `text` drawn at `scale` (no trailing gap).
int TextWidth(absl::string_view text, int scale);

// Draws `text` with its top-left corner at (x, y).
void DrawText(image::RgbImage* image, int x, int y, absl::string_view text, int scale,
              image::Rgb color);

}  // namespace smoke::report

#endif  // SMOKE_SERVER_REPORT_PIXEL_FONT_H_
