// SPDX-License-Identifier: MIT
// OverlayRenderer: a colour frame annotated with detections and regions, as a PNG.
#pragma once

#include <cstdint>
#include <memory>

#include "cuboid/config.h"
#include "cuboid/detection.h"
#include "cuboid/image_view.h"
#include "cuboid/span.h"

namespace cuboid::overlay {

/// Draws, on a copy of the colour image: each unconfirmed region as a thin box in its
/// class colour with its name; each detection as its top-face rectangle (thick, class
/// colour, black rim), a centre cross and a label "name z=2.41m 0.97"; and a status line
/// (frame, detections, ms). Buffers are sized once by configure(); render() does not allocate.
class OverlayRenderer {
public:
  void configure(int width, int height);
  /// The annotated image of the last render().
  ImageView<const Rgb8> image() const { return canvas_.view(); }
  /// Renders and encodes; the returned bytes stay valid until the next call.
  ByteSpan render(const ImageView<const Rgb8>& color, const FrameResult& result, const Config& config);

private:
  Image<Rgb8> canvas_;
  std::unique_ptr<unsigned char[]> png_;
  std::size_t pngCapacity_ = 0;
};

}  // namespace cuboid::overlay
