#pragma once

// The CPU `cpuraycast` method: the reference's walk along each pixel's ray (the same surface,
// line, point and `slice k` fragments, box, clip and fragment events, in the same exact
// order) with the GL ray caster's sampling in between: one post-classified sample at the
// centre of each equal step no longer than the step (`--step S` voxels, default one), the
// transfer function read from a 4096-entry table, bricks of 8³ voxels whose values have no
// opacity jumped, rays ended below transmittance 1/1000. Where an interval holds a volume with
// X3D render styles or members of a sorted MultiVolume, it is integrated by the reference's
// rule at that step. Implemented beside the reference, in reference.cpp, whose walk it shares.

#include <memory>

#include "render/image.h"
#include "runtime/render_list.h"

namespace volscene {

/// How `renderCpuRaycast` runs.
struct CpuRaycastOptions {
  /// Worker threads; 0 = std::thread::hardware_concurrency(). The image does not depend on it.
  int threads = 0;
  /// Sample step in units of the smallest voxel spacing (SPEC `--step S`).
  float step = 1.0f;
  /// When set, receives per pixel the eye-space depth of the opaque surface that ends the
  /// ray, or +infinity (as ReferenceOptions::depth).
  DepthImage* depth = nullptr;
};

/// The volumes' brick value ranges, kept across frames: one set per voxel buffer, made when
/// a frame first draws it and dropped with the buffer. Safe to use from one render at a time.
class CpuRaycastCache {
 public:
  CpuRaycastCache();
  ~CpuRaycastCache();
  CpuRaycastCache(const CpuRaycastCache&) = delete;
  CpuRaycastCache& operator=(const CpuRaycastCache&) = delete;

  /// How many voxel buffers have had their brick ranges computed so far.
  size_t builds() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  friend RgbaImage renderCpuRaycast(const RenderList&, int, int, const CpuRaycastOptions&,
                                    CpuRaycastCache*);
};

/// Renders `list` at width × height pixels by CPU ray casting. Pixel (0, 0) is the top-left
/// corner; alpha is 1. `cache` (optional) keeps brick ranges for the next frame. Empty when a
/// side is not positive.
RgbaImage renderCpuRaycast(const RenderList& list, int width, int height,
                           const CpuRaycastOptions& options = {}, CpuRaycastCache* cache = nullptr);

}  // namespace volscene
