#pragma once

// The CPU `reference` renderer: the compositing rule of SPEC §5 evaluated per pixel with
// exact ray–triangle hits, trilinear interpolation, post-classification and a step of 1/8
// of the smallest voxel spacing. Every other method is measured against it.

#include <memory>
#include <optional>
#include <vector>

#include "render/cpu/bvh.h"
#include "render/image.h"
#include "runtime/events.h"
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

/// A surface or `slice k` fragment on a ray: shaded, fogged and kept by its clip regions.
struct SurfaceFragment {
  double t = 0.0;
  glm::dvec3 color{0.0};
  double alpha = 0.0;
  uint64_t order = 0;  ///< ties at equal t: batch and triangle, slices after surfaces
};

/// The surfaces, lines, points and `slice k` rectangles of a render list prepared as the
/// reference prepares them, for CPU methods that composite volumes their own way
/// (shear-warp). Read-only after
/// construction, so many threads may trace at once; `list` must outlive it.
class SurfaceTracer {
 public:
  /// Lines and points are drawn with their footprint in an image of width × height pixels.
  SurfaceTracer(const RenderList& list, int width, int height);
  ~SurfaceTracer();
  SurfaceTracer(const SurfaceTracer&) = delete;
  SurfaceTracer& operator=(const SurfaceTracer&) = delete;

  /// True when there is no surface and no slice to hit.
  bool empty() const;
  /// The fragments on `ray` (unit direction) with tNear < t < tFar, in compositing order, up
  /// to and including the first opaque one. `hits` is scratch space. True when the last
  /// fragment is opaque.
  bool trace(const Ray& ray, double tNear, double tFar, std::vector<BvhHit>& hits,
             std::vector<SurfaceFragment>& fragments) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The ray through the centre of pixel (x, y) of a width × height image (pixel (0, 0) top
/// left), from the eye, with the distances of the near and far planes along it.
struct PixelRay {
  Ray ray;
  double tNear = 0.0, tFar = 0.0;
};
PixelRay pixelRay(const Camera& camera, int width, int height, int x, int y);

/// How RayPicker finds volumes.
struct PickOptions {
  /// A volume is hit at its first sample (clip regions applied) whose classified opacity
  /// (the transfer function's, reached over unitDistance) reaches this. The default takes
  /// the first sample that removes a tenth of the light over unitDistance; 0 makes the
  /// whole box pickable, above 1 only surfaces are picked.
  float opacityThreshold = 0.1f;
  /// Scales the sample step, as ReferenceOptions::step does; the hit is then refined to
  /// where the opacity crosses the threshold.
  float step = 1.0f;
};

/// Picks along rays through a render list as the reference renders it: exact ray–triangle
/// hits on surfaces (translucent ones included; not the culled back faces of solid meshes
/// nor what clip regions remove), and volumes and `slice k` rectangles where their classified
/// opacity first reaches the threshold. `list` must outlive it. Each mesh's BVH is built on
/// the first pick that reaches it, in `meshes` when given (kept across frames by the caller),
/// so picks sharing a cache are not to run concurrently.
class RayPicker {
 public:
  explicit RayPicker(const RenderList& list, MeshBvhCache* meshes = nullptr);
  ~RayPicker();
  RayPicker(const RayPicker&) = delete;
  RayPicker& operator=(const RayPicker&) = delete;

  /// The nearest hit on `ray` (unit direction) with tMin < t < tMax, or none.
  std::optional<PickHit> pick(const Ray& ray, double tMin, double tMax,
                              const PickOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace volscene
