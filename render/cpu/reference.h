#pragma once

// The CPU `reference` renderer: the compositing rule of SPEC §5 evaluated per pixel with
// exact ray–triangle hits, trilinear interpolation, post-classification and a step of 1/8
// of the smallest voxel spacing. Every other method is measured against it.

#include "render/image.h"
#include "runtime/render_list.h"

namespace volscene {

/// How `renderReference` runs.
struct ReferenceOptions {
  /// Worker threads; 0 = std::thread::hardware_concurrency(). The image does not depend on it.
  int threads = 0;
  /// Scales the step (SPEC `--step S`): S · (smallest voxel spacing in world units) / 8.
  float step = 1.0f;
  /// When set, receives per pixel the eye-space depth (distance along the view direction,
  /// positive in front of the viewer) of the opaque surface that ends the ray, or +infinity.
  DepthImage* depth = nullptr;
};

/// Renders `list` at width × height pixels. Pixel (0, 0) is the top-left corner; alpha is 1
/// (the background is opaque). Empty when a side is not positive.
RgbaImage renderReference(const RenderList& list, int width, int height,
                          const ReferenceOptions& options = {});

}  // namespace volscene
