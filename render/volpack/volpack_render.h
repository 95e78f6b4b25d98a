#pragma once

// Lacroute's VolPack, the original shear-warp library (Debian libvolpack1-dev), rendering
// one volume of a render list, so that the bench can set our `shearwarp` beside it. This
// piece is optional: it is built, as the library volscene_volpack, only where VolPack is
// found, and the core library never depends on it.
//
// What it draws: the render list's first volume, classified per voxel from its transfer
// function (colour and opacity by a lookup on the data value quantised to 8 bits, the
// opacity converted to one voxel's spacing), unlit, over a black background, with
// VolPack's parallel projection: the parallel rays of `perspective FALSE` (those through
// the pixel rays' points at the volume centre's eye depth). Surfaces, clipping and other
// volumes are not drawn.

#include <memory>
#include <string>

#include "render/image.h"
#include "runtime/render_list.h"

namespace volscene {

/// A VolPack image, or why there is none.
struct VolpackImage {
  RgbaImage image;
  std::string error;
};

/// A VolPack context with its classified volume, kept from frame to frame; the volume is
/// classified again only when the instance's data or classification change.
class VolpackRenderer {
 public:
  VolpackRenderer();
  ~VolpackRenderer();
  VolpackRenderer(const VolpackRenderer&) = delete;
  VolpackRenderer& operator=(const VolpackRenderer&) = delete;

  /// Renders the first volume of `list` seen by its camera at width × height pixels.
  VolpackImage render(const RenderList& list, int width, int height);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace volscene
