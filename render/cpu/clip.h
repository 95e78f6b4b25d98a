#pragma once

// Clip regions for the CPU renderers: point membership per sample or fragment, and the
// distances along a ray where membership can change (so that a step never straddles a
// clip boundary and a constant volume is clipped exactly).

#include <vector>

#include "render/cpu/bvh.h"
#include "runtime/render_list.h"

namespace volscene {

/// A ClipRegion prepared for queries: mesh shapes get a BVH in their own frame.
class PreparedClipRegion {
 public:
  explicit PreparedClipRegion(const ClipRegion& region);

  /// True when the region keeps the world point (inside or outside the union, by mode).
  bool keeps(const glm::dvec3& world) const;
  /// Appends every t in (tMin, tMax) where the ray crosses a shape's surface (a superset:
  /// extra splits are harmless).
  void crossings(const Ray& worldRay, double tMin, double tMax, std::vector<double>& ts) const;

 private:
  struct Shape {
    ClipShape shape;
    glm::dmat4 worldToShape{1.0};
    TriangleBvh bvh;
  };
  bool contains(const Shape& s, const glm::dvec3& world) const;

  ClipRegion::Mode mode_;
  std::vector<Shape> shapes_;
};

}  // namespace volscene
