// SPDX-License-Identifier: MIT
// Overlay drawing: integer rasterisation, clipped, no allocation.
#include "overlay/draw.h"

#include <cmath>
#include <cstring>

namespace cuboid::overlay {
namespace {

// 5x7 glyphs, one string per glyph: 7 rows of 5 columns, '#' = ink. Drawn for this project.
struct Glyph {
  char c;
  const char* rows;
};
constexpr Glyph kGlyphs[] = {
    {'0', ".###.#...##..###.#.###..##...#.###."}, {'1', "..#...##....#....#....#....#...###."},
    {'2', ".###.#...#....#...#...#...#...#####"}, {'3', "####.....#....#.###.....#....#####."},
    {'4', "...#...##..#.#.#..#.#####...#....#."}, {'5', "######....####.....#....##...#.###."},
    {'6', "..##..#...#....####.#...##...#.###."}, {'7', "#####....#...#...#...#....#....#..."},
    {'8', ".###.#...##...#.###.#...##...#.###."}, {'9', ".###.#...##...#.####....#...#..##.."},
    {'a', "...........###.....#.#####...#.####"}, {'b', "#....#....#.##.##..##...##...#####."},
    {'c', "...........###.#....#....#...#.###."}, {'d', "....#....#.##.##..###...##...#.####"},
    {'e', "...........###.#...#######.....###."}, {'f', "..##..#..#.#...###...#....#....#..."},
    {'g', "......#####...##...#.####....#.###."}, {'h', "#....#....#.##.##..##...##...##...#"},
    {'i', "..#........##....#....#....#...###."}, {'j', "...#........##....#....#.#..#..##.."},
    {'k', "#....#....#..#.#.#..##...#.#..#..#."}, {'l', ".##....#....#....#....#....#...###."},
    {'m', "..........##.#.#.#.##.#.##...##...#"}, {'n', "..........#.##.##..##...##...##...#"},
    {'o', "...........###.#...##...##...#.###."}, {'p', "..........####.#...#####.#....#...."},
    {'q', "...........##.##..##.####....#....#"}, {'r', "..........#.##.##..##....#....#...."},
    {'s', "...........#####.....###.....#####."}, {'t', ".#....#...###...#....#....#..#..##."},
    {'u', "..........#...##...##...##..##.##.#"}, {'v', "..........#...##...##...#.#.#...#.."},
    {'w', "..........#...##...##.#.##.#.#.#.#."}, {'x', "..........#...#.#.#...#...#.#.#...#"},
    {'y', "..........#...##...#.####....#.###."}, {'z', "..........#####...#...#...#...#####"},
    {' ', "..................................."}, {'.', "..........................##...##.."},
    {',', ".....................##....#...#..."}, {':', "......##...##........##...##......."},
    {';', "......##...##........##....#...#..."}, {'-', "...............#####..............."},
    {'+', ".......#....#..#####..#....#......."}, {'%', "##...##..#...#...#...#...#..##...##"},
    {'/', ".........#...#...#...#...#........."}, {'(', "...#...#...#....#....#.....#.....#."},
    {')', ".#.....#.....#....#....#...#...#..."}, {'[', ".###..#....#....#....#....#....###."},
    {']', ".###....#....#....#....#....#..###."}, {'=', "..........#####.....#####.........."},
    {'#', ".#.#..#.#.#####.#.#.#####.#.#..#.#."}, {'?', ".###.#...#....#...#...#.........#.."},
};

const char* glyphRows(char c) {
  if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  for (const Glyph& g : kGlyphs) {
    if (g.c == c) return g.rows;
  }
  return glyphRows('?');
}

void plot(const ImageView<Rgb8>& img, int x, int y, Rgb8 color) {
  if (img.contains(x, y)) img.at(x, y) = color;
}

}  // namespace

void fillBox(const ImageView<Rgb8>& img, int x0, int y0, int x1, int y1, Rgb8 color) {
  if (x0 < 0) x0 = 0;
  if (y0 < 0) y0 = 0;
  if (x1 >= img.width) x1 = img.width - 1;
  if (y1 >= img.height) y1 = img.height - 1;
  for (int y = y0; y <= y1; ++y) {
    Rgb8* row = img.row(y);
    for (int x = x0; x <= x1; ++x) row[x] = color;
  }
}

void drawLine(const ImageView<Rgb8>& img, float x0, float y0, float x1, float y1, Rgb8 color, int thickness) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  // Step along the longer axis one pixel at a time; a square brush gives the thickness.
  const float dx = x1 - x0, dy = y1 - y0;
  const float len = std::fmax(std::fabs(dx), std::fabs(dy));
  // Lines far outside the image are not worth walking (and may be huge after projection).
  if (len > 4.0f * static_cast<float>(img.width + img.height)) return;
  const int steps = static_cast<int>(std::ceil(len));
  const int half = thickness / 2;
  for (int i = 0; i <= steps; ++i) {
    const float t = steps == 0 ? 0.f : static_cast<float>(i) / static_cast<float>(steps);
    const int x = static_cast<int>(std::lround(x0 + t * dx));
    const int y = static_cast<int>(std::lround(y0 + t * dy));
    for (int oy = -half; oy < thickness - half; ++oy)
      for (int ox = -half; ox < thickness - half; ++ox) plot(img, x + ox, y + oy, color);
  }
}

void drawPolygon(const ImageView<Rgb8>& img, const float (*pts)[2], int n, Rgb8 color, int thickness) {
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    drawLine(img, pts[i][0], pts[i][1], pts[j][0], pts[j][1], color, thickness);
  }
}

void drawBox(const ImageView<Rgb8>& img, int x0, int y0, int x1, int y1, Rgb8 color, int thickness) {
  const float p[4][2] = {{static_cast<float>(x0), static_cast<float>(y0)},
                         {static_cast<float>(x1), static_cast<float>(y0)},
                         {static_cast<float>(x1), static_cast<float>(y1)},
                         {static_cast<float>(x0), static_cast<float>(y1)}};
  drawPolygon(img, p, 4, color, thickness);
}

void drawCross(const ImageView<Rgb8>& img, float x, float y, int r, Rgb8 color, int thickness) {
  const auto fr = static_cast<float>(r);
  drawLine(img, x - fr, y, x + fr, y, color, thickness);
  drawLine(img, x, y - fr, x, y + fr, color, thickness);
}

int textWidth(const char* text, int scale) { return static_cast<int>(std::strlen(text)) * 6 * scale; }

int drawText(const ImageView<Rgb8>& img, int x, int y, const char* text, Rgb8 color, int scale) {
  for (const char* c = text; *c != '\0'; ++c) {
    const char* rows = glyphRows(*c);
    for (int gy = 0; gy < 7; ++gy) {
      for (int gx = 0; gx < 5; ++gx) {
        if (rows[gy * 5 + gx] != '#') continue;
        fillBox(img, x + gx * scale, y + gy * scale, x + gx * scale + scale - 1, y + gy * scale + scale - 1, color);
      }
    }
    x += 6 * scale;
  }
  return x;
}

}  // namespace cuboid::overlay
