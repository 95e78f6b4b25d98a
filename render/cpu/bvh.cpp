#include "render/cpu/bvh.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>
#include <utility>

namespace volscene {

namespace {

constexpr uint32_t kLeafSize = 4;
constexpr int kMaxDepth = 64;

glm::dvec3 centroid(const BvhTriangle& tri) {
  return (tri.v0 + tri.v1 + tri.v2) / 3.0;
}

/// Ray precomputation of the watertight test (Woop, Benthin, Wald 2013): the ray is
/// sheared onto +z, so edge functions of a shared edge are exact negatives of each other.
struct ShearedRay {
  glm::dvec3 origin;
  int kx = 0, ky = 1, kz = 2;
  double sx = 0.0, sy = 0.0, sz = 1.0;

  explicit ShearedRay(const Ray& ray) : origin(ray.origin) {
    glm::dvec3 a = glm::abs(ray.direction);
    kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
    kx = (kz + 1) % 3;
    ky = (kx + 1) % 3;
    if (ray.direction[kz] < 0.0) std::swap(kx, ky);  // keeps the winding
    sx = ray.direction[kx] / ray.direction[kz];
    sy = ray.direction[ky] / ray.direction[kz];
    sz = 1.0 / ray.direction[kz];
  }
  glm::dvec3 project(const glm::dvec3& v) const {
    glm::dvec3 p = v - origin;
    return {p[kx] - sx * p[kz], p[ky] - sy * p[kz], sz * p[kz]};
  }
};

/// Which of two triangles sharing an edge owns a ray through it: the one that runs the
/// edge "upwards" (a top-left rule); its neighbour runs it the other way.
bool ownsEdge(const glm::dvec3& from, const glm::dvec3& to) {
  double dy = to.y - from.y;
  return dy > 0.0 || (dy == 0.0 && to.x > from.x);
}

bool intersect(const ShearedRay& ray, const BvhTriangle& tri, double tMin, double tMax,
               BvhHit& hit) {
  glm::dvec3 a = ray.project(tri.v0), b = ray.project(tri.v1), c = ray.project(tri.v2);
  double u = c.x * b.y - c.y * b.x;  // edge b -> c
  double v = a.x * c.y - a.y * c.x;  // edge c -> a
  double w = b.x * a.y - b.y * a.x;  // edge a -> b
  if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return false;
  double det = u + v + w;
  if (det == 0.0) return false;
  if ((u == 0.0 && !ownsEdge(b, c)) || (v == 0.0 && !ownsEdge(c, a)) ||
      (w == 0.0 && !ownsEdge(a, b)))
    return false;
  double t = (u * a.z + v * b.z + w * c.z) / det;
  if (!(t > tMin && t < tMax)) return false;
  hit.t = t;
  hit.barycentric = glm::dvec3(u, v, w) / det;
  return true;
}

bool hitsBox(const glm::dvec3& origin, const glm::dvec3& inverse, const glm::dvec3& lo,
             const glm::dvec3& hi, double tMin, double tMax) {
  for (int axis = 0; axis < 3; ++axis) {
    double t0 = (lo[axis] - origin[axis]) * inverse[axis];
    double t1 = (hi[axis] - origin[axis]) * inverse[axis];
    if (t0 > t1) std::swap(t0, t1);
    // NaN (a ray in the slab's plane) leaves the interval as it is.
    if (t0 > tMin) tMin = t0;
    if (t1 < tMax) tMax = t1;
    if (tMin > tMax) return false;
  }
  return true;
}

}  // namespace

std::vector<BvhTriangle> bvhTrianglesOf(const Mesh& mesh) {
  std::vector<BvhTriangle> tris;
  if (mesh.primitive != Primitive::triangles) return tris;
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    uint32_t a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
    if (a >= mesh.positions.size() || b >= mesh.positions.size() || c >= mesh.positions.size())
      continue;
    tris.push_back({glm::dvec3(mesh.positions[a]), glm::dvec3(mesh.positions[b]),
                    glm::dvec3(mesh.positions[c]), 0, static_cast<uint32_t>(i / 3)});
  }
  return tris;
}

TriangleBvh::TriangleBvh(std::vector<BvhTriangle> triangles) : triangles_(std::move(triangles)) {
  if (triangles_.empty()) return;
  nodes_.reserve(2 * triangles_.size() / kLeafSize + 2);
  build(0, static_cast<uint32_t>(triangles_.size()), 0);
}

uint32_t TriangleBvh::build(uint32_t first, uint32_t count, int depth) {
  uint32_t index = static_cast<uint32_t>(nodes_.size());
  nodes_.push_back({});
  glm::dvec3 lo(INFINITY), hi(-INFINITY), clo(INFINITY), chi(-INFINITY);
  for (uint32_t i = first; i < first + count; ++i) {
    const BvhTriangle& tri = triangles_[i];
    lo = glm::min(glm::min(lo, tri.v0), glm::min(tri.v1, tri.v2));
    hi = glm::max(glm::max(hi, tri.v0), glm::max(tri.v1, tri.v2));
    clo = glm::min(clo, centroid(tri));
    chi = glm::max(chi, centroid(tri));
  }
  // A little slack so that rounding in the slab test never loses a triangle on a face.
  glm::dvec3 pad = (hi - lo) * 1e-9 + 1e-12 * (glm::abs(lo) + glm::abs(hi)) + 1e-300;
  nodes_[index].lo = lo - pad;
  nodes_[index].hi = hi + pad;
  glm::dvec3 extent = chi - clo;
  int axis = extent.x > extent.y ? (extent.x > extent.z ? 0 : 2) : (extent.y > extent.z ? 1 : 2);
  if (count <= kLeafSize || depth >= kMaxDepth || extent[axis] <= 0.0) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  uint32_t half = count / 2;
  // Ties broken by the tags, so the tree (and the order hits are found in) is reproducible.
  std::nth_element(triangles_.begin() + first, triangles_.begin() + first + half,
                   triangles_.begin() + first + count,
                   [axis](const BvhTriangle& x, const BvhTriangle& y) {
                     double cx = centroid(x)[axis], cy = centroid(y)[axis];
                     if (cx != cy) return cx < cy;
                     return std::pair(x.batch, x.index) < std::pair(y.batch, y.index);
                   });
  build(first, half, depth + 1);
  uint32_t second = build(first + half, count - half, depth + 1);
  nodes_[index].first = second;
  nodes_[index].count = 0;
  return index;
}

void TriangleBvh::intersectAll(const Ray& ray, double tMin, double tMax,
                               std::vector<BvhHit>& hits) const {
  if (nodes_.empty()) return;
  ShearedRay sheared(ray);
  glm::dvec3 inverse = 1.0 / ray.direction;
  uint32_t stack[2 * kMaxDepth + 4];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!hitsBox(ray.origin, inverse, node.lo, node.hi, tMin, tMax)) continue;
    if (node.count == 0) {
      uint32_t self = static_cast<uint32_t>(&node - nodes_.data());
      stack[top++] = node.first;
      stack[top++] = self + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      BvhHit hit;
      if (intersect(sheared, triangles_[i], tMin, tMax, hit)) {
        hit.triangle = i;
        hits.push_back(hit);
      }
    }
  }
}

const TriangleBvh& MeshBvhCache::of(const std::shared_ptr<const Mesh>& mesh) {
  auto found = entries_.find(mesh.get());
  if (found != entries_.end()) return found->second.bvh;
  return entries_.emplace(mesh.get(), Entry{mesh, TriangleBvh(bvhTrianglesOf(*mesh))})
      .first->second.bvh;
}

void MeshBvhCache::keepOnly(const std::vector<const Mesh*>& drawn) {
  std::unordered_set<const Mesh*> keep(drawn.begin(), drawn.end());
  std::erase_if(entries_, [&](const auto& entry) { return !keep.contains(entry.first); });
}

}  // namespace volscene
