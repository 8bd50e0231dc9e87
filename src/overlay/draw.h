// SPDX-License-Identifier: MIT
// Drawing primitives for overlays: lines, rectangles, marks and a 5x7 bitmap font.
#pragma once

#include "cuboid/image_view.h"

namespace cuboid::overlay {

/// Line from (x0, y0) to (x1, y1), `thickness` pixels wide; clipped to the image.
void drawLine(const ImageView<Rgb8>& img, float x0, float y0, float x1, float y1, Rgb8 color, int thickness = 1);
/// Closed polygon through `n` points (xy pairs).
void drawPolygon(const ImageView<Rgb8>& img, const float (*pts)[2], int n, Rgb8 color, int thickness = 1);
/// Axis-aligned rectangle outline, inclusive corners.
void drawBox(const ImageView<Rgb8>& img, int x0, int y0, int x1, int y1, Rgb8 color, int thickness = 1);
/// Filled axis-aligned rectangle, inclusive corners, clipped.
void fillBox(const ImageView<Rgb8>& img, int x0, int y0, int x1, int y1, Rgb8 color);
/// A "+" mark of half-size `r` at (x, y).
void drawCross(const ImageView<Rgb8>& img, float x, float y, int r, Rgb8 color, int thickness = 1);
/// Text in a 5x7 font (digits, a-z, A-Z drawn as a-z, and " .,:;-+%/()[]=#?"), `scale`
/// pixels a font dot, top-left at (x, y). Unknown characters draw as '?'. Returns the x after
/// the last character.
int drawText(const ImageView<Rgb8>& img, int x, int y, const char* text, Rgb8 color, int scale = 1);
/// Width in pixels of `text` at `scale`.
int textWidth(const char* text, int scale = 1);

}  // namespace cuboid::overlay
