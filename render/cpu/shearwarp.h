#pragma once

// The CPU `shearwarp` method: Lacroute & Levoy's shear-warp factorisation (SIGGRAPH 1994).
// Each volume is classified once per principal viewing axis into a run-length-encoded
// volume; its slices are composited front to back into a sheared base-plane (intermediate)
// image with bilinear resampling within each slice, skipping transparent voxel runs and
// opaque pixel runs; the base-plane image is then warped to the final image. Parallel
// projection (`perspective FALSE`) shears the slices; perspective also scales each slice
// (Lacroute's perspective factorisation).
//
// Where it departs from `reference`: classification is per voxel before interpolation
// (pre-classified extinction and emission are interpolated, not data values); one sample per
// slice, each standing for its slab of the ray; surfaces inside a volume's box are traced per
// base-plane pixel (so their edges there have the base plane's resolution) and composited
// between the slices that bracket them, surfaces outside every box at full resolution;
// several volumes are each composited whole and the layers mixed per pixel in the order the
// pixel's ray enters their boxes (exact where boxes do not overlap, wrong where they do);
// the sample step (`--step`) does not apply: there is one sample per slice.

#include <cstddef>
#include <memory>

#include "render/image.h"
#include "runtime/render_list.h"

namespace volscene {

/// How `renderShearWarp` runs.
struct ShearWarpOptions {
  /// Worker threads; 0 = std::thread::hardware_concurrency(). The image does not depend on it.
  int threads = 0;
  /// Base-plane pixels per voxel along each base-plane axis; 1 is Lacroute & Levoy's choice.
  float oversample = 1.0f;
  /// When set, receives per pixel the eye-space depth of the opaque surface that ends the
  /// ray, or +infinity (as ReferenceOptions::depth).
  DepthImage* depth = nullptr;
  /// When set, receives the first volume's base-plane image at its own size: composited
  /// colour, alpha = 1 − transmittance (empty when no volume is drawn).
  RgbaImage* intermediate = nullptr;
};

/// The run-length-encoded classified volumes, kept across frames: one per volume instance,
/// data, classification and principal axis. A volume is classified again only when one of
/// these changes. Safe to use from one render at a time.
class ShearWarpCache {
 public:
  ShearWarpCache();
  ~ShearWarpCache();
  ShearWarpCache(const ShearWarpCache&) = delete;
  ShearWarpCache& operator=(const ShearWarpCache&) = delete;

  /// How many classified volumes have been built so far.
  size_t builds() const;
  /// How many are held now.
  size_t size() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  friend RgbaImage renderShearWarp(const RenderList&, int, int, const ShearWarpOptions&,
                                   ShearWarpCache*);
};

/// Renders `list` at width × height pixels by shear-warp. Pixel (0, 0) is the top-left
/// corner; alpha is 1. A volume with `intermediate TRUE` shows its base-plane image scaled to
/// the output size instead. `cache` (optional) keeps classified volumes for the next frame.
/// Empty when a side is not positive.
RgbaImage renderShearWarp(const RenderList& list, int width, int height,
                          const ShearWarpOptions& options = {}, ShearWarpCache* cache = nullptr);

}  // namespace volscene
