#pragma once

// A bounding volume hierarchy over world-space triangles with a watertight ray test that
// reports every hit along a ray exactly once, also where the ray passes through a shared
// edge or vertex (so a translucent quad split on its diagonal is composited once, and a
// parity count through a closed mesh is right).

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <unordered_map>
#include <vector>

#include "runtime/mesh.h"

namespace volscene {

/// A ray in double precision; `direction` need not be unit length (t is in its units).
struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};
};

/// One triangle to intersect, with what the caller needs to find its source again.
struct BvhTriangle {
  glm::dvec3 v0{0.0}, v1{0.0}, v2{0.0};
  /// Caller's tags: the batch and the triangle's index within its mesh, say.
  uint32_t batch = 0;
  uint32_t index = 0;
};

/// The triangles of a triangle mesh in its own frame, tagged with batch 0 and their index;
/// indices out of range are skipped, and a line or point mesh gives none.
std::vector<BvhTriangle> bvhTrianglesOf(const Mesh& mesh);

/// One ray–triangle hit: distance and barycentric weights of v0, v1, v2.
struct BvhHit {
  double t = 0.0;
  uint32_t triangle = 0;  ///< index into the BVH's triangles
  glm::dvec3 barycentric{0.0};
};

/// A median-split BVH, built once and read by many threads.
class TriangleBvh {
 public:
  TriangleBvh() = default;
  explicit TriangleBvh(std::vector<BvhTriangle> triangles);

  /// Appends every hit with tMin < t < tMax to `hits`, in no particular order.
  void intersectAll(const Ray& ray, double tMin, double tMax, std::vector<BvhHit>& hits) const;
  const BvhTriangle& triangle(uint32_t i) const { return triangles_[i]; }
  size_t size() const { return triangles_.size(); }

 private:
  struct Node {
    glm::dvec3 lo{0.0}, hi{0.0};
    uint32_t first = 0;  ///< leaf: first triangle; inner: index of the second child
    uint32_t count = 0;  ///< triangles in a leaf, 0 for an inner node
  };
  uint32_t build(uint32_t first, uint32_t count, int depth);

  std::vector<BvhTriangle> triangles_;
  std::vector<Node> nodes_;
};

/// Object-space BVHs of the meshes a scene draws, kept from frame to frame, so that picking
/// after a frame indexes only the meshes it has not seen before.
class MeshBvhCache {
 public:
  /// The BVH of `mesh` in its own frame (bvhTrianglesOf), built on first use.
  const TriangleBvh& of(const std::shared_ptr<const Mesh>& mesh);
  /// Drops the BVHs of meshes not in `drawn`.
  void keepOnly(const std::vector<const Mesh*>& drawn);
  size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::shared_ptr<const Mesh> mesh;  ///< held, so that its address is not reused
    TriangleBvh bvh;
  };
  std::unordered_map<const Mesh*, Entry> entries_;
};

}  // namespace volscene
