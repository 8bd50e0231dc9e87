// SPDX-License-Identifier: MIT
// Overlay composition: regions, detections, labels.
#include "overlay/overlay.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "overlay/draw.h"
#include "overlay/png.h"

namespace cuboid::overlay {
namespace {

constexpr Rgb8 kBlack{0, 0, 0};
constexpr Rgb8 kWhite{255, 255, 255};

bool hasCorners(const Detection& d) {
  for (const auto& c : d.cornersPx) {
    if (c[0] != 0.f || c[1] != 0.f) return true;
  }
  return false;
}

// A label on a dark plate so it reads on any background.
void label(const ImageView<Rgb8>& img, int x, int y, const char* text, Rgb8 color) {
  const int w = textWidth(text);
  if (x + w >= img.width) x = img.width - w - 1;
  if (x < 0) x = 0;
  if (y < 0) y = 0;
  if (y + 9 >= img.height) y = img.height - 10;
  fillBox(img, x - 1, y - 1, x + w, y + 8, kBlack);
  drawText(img, x, y, text, color);
}

}  // namespace

void OverlayRenderer::configure(int width, int height) {
  canvas_.allocate(width, height);
  pngCapacity_ = pngEncodedSize(width, height);
  png_.reset(pngCapacity_ ? new unsigned char[pngCapacity_] : nullptr);
}

ByteSpan OverlayRenderer::render(const ImageView<const Rgb8>& color, const FrameResult& result, const Config& config) {
  const ImageView<Rgb8>& img = canvas_.view();
  if (img.empty() || color.width != img.width || color.height != img.height) return ByteSpan();

  // Step 1: the camera image, slightly darkened so the annotations stand out.
  for (int y = 0; y < img.height; ++y) {
    const Rgb8* src = color.row(y);
    Rgb8* dst = img.row(y);
    for (int x = 0; x < img.width; ++x) {
      dst[x] = Rgb8{static_cast<std::uint8_t>(src[x].r * 3 / 4), static_cast<std::uint8_t>(src[x].g * 3 / 4),
                    static_cast<std::uint8_t>(src[x].b * 3 / 4)};
    }
  }

  auto classColor = [&](int id) { return id >= 0 && id < static_cast<int>(config.classes.size()) ? config.classes[id].drawColor : kWhite; };
  auto className = [&](int id) { return id >= 0 && id < static_cast<int>(config.classes.size()) ? config.classes[id].name.c_str() : "?"; };
  char text[96];

  // Step 2: unconfirmed regions: thin boxes with a "?" label.
  for (const Region& r : result.regions) {
    drawBox(img, r.bbox[0], r.bbox[1], r.bbox[2], r.bbox[3], classColor(r.classId), 1);
    std::snprintf(text, sizeof text, "%s?", className(r.classId));
    label(img, r.bbox[0], r.bbox[1] - 10, text, classColor(r.classId));
  }

  // Step 3: detections: the top face (or a box around the centre), a cross, a label.
  for (const Detection& d : result.detections) {
    const Rgb8 c = classColor(d.classId);
    if (hasCorners(d)) {
      drawPolygon(img, d.cornersPx, 4, kBlack, 4);
      drawPolygon(img, d.cornersPx, 4, c, 2);
    } else {
      const int x = static_cast<int>(d.pixel[0]), y = static_cast<int>(d.pixel[1]);
      drawBox(img, x - 12, y - 12, x + 12, y + 12, c, 2);
    }
    drawCross(img, d.pixel[0], d.pixel[1], 6, kBlack, 3);
    drawCross(img, d.pixel[0], d.pixel[1], 6, kWhite, 1);
    std::snprintf(text, sizeof text, "%s z=%.2fm %.2f", className(d.classId), static_cast<double>(d.centerM[2]),
                  static_cast<double>(d.score));
    label(img, static_cast<int>(d.pixel[0]) + 9, static_cast<int>(d.pixel[1]) - 4, text, c);
  }

  // Step 4: status line.
  std::snprintf(text, sizeof text, "frame %u  bricks %zu  regions %zu  %.2f ms", result.frame, result.detections.size(),
                result.regions.size(), result.ms);
  label(img, 3, 3, text, kWhite);

  const std::size_t n = encodePng(canvas_.view().asConst(), MutableByteSpan(png_.get(), pngCapacity_));
  return ByteSpan(png_.get(), n);
}

}  // namespace cuboid::overlay
