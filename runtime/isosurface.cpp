#include "runtime/isosurface.h"

#include <algorithm>
#include <array>
#include <unordered_map>

namespace volscene {
namespace {

// The six tetrahedra of the Kuhn subdivision: each walks from corner 0 to corner 7 adding
// one axis at a time, in one of the six axis orders. Corners are numbered x + 2y + 4z.
constexpr std::array<std::array<int, 4>, 6> kuhnTetrahedra = {{
    {0, 1, 3, 7},
    {0, 1, 5, 7},
    {0, 2, 3, 7},
    {0, 2, 6, 7},
    {0, 4, 5, 7},
    {0, 4, 6, 7},
}};

class Extractor {
 public:
  Extractor(const VolumeData& volume, const IsoSurfaceParameters& p)
      : volume_(volume), p_(p), step_(std::max(p.step, 1)) {
    for (int a = 0; a < 3; ++a) samples_[a] = (volume.dims[a] - 1) / step_ + 1;
    float span = p.valueRange.y - p.valueRange.x;
    scale_ = span != 0.0f ? 1.0f / span : 0.0f;
    normalMatrix_ = glm::transpose(glm::inverse(glm::mat3(p.indexToLocal)));
  }

  Mesh run() {
    mesh_.solid = false;
    if (glm::any(glm::lessThan(samples_, glm::ivec3(2)))) return std::move(mesh_);
    for (int z = 0; z + 1 < samples_.z; ++z)
      for (int y = 0; y + 1 < samples_.y; ++y)
        for (int x = 0; x + 1 < samples_.x; ++x) cell({x, y, z});
    return std::move(mesh_);
  }

 private:
  // Sample-grid point to voxel index; the last sample sits on the last voxel.
  glm::ivec3 voxelOf(glm::ivec3 g) const { return glm::min(g * step_, volume_.dims - 1); }

  float valueAt(glm::ivec3 g) const {
    glm::ivec3 v = voxelOf(g);
    return (static_cast<float>(volume_.value(v.x, v.y, v.z)) - p_.valueRange.x) * scale_;
  }

  // Central differences in voxel index space, one-sided at the border.
  glm::vec3 gradientAt(glm::ivec3 g) const {
    glm::ivec3 v = voxelOf(g);
    glm::vec3 out;
    for (int a = 0; a < 3; ++a) {
      glm::ivec3 lo = v, hi = v;
      lo[a] = std::max(v[a] - 1, 0);
      hi[a] = std::min(v[a] + 1, volume_.dims[a] - 1);
      float d = static_cast<float>(hi[a] - lo[a]);
      out[a] = d > 0.0f ? static_cast<float>(volume_.value(hi.x, hi.y, hi.z) -
                                             volume_.value(lo.x, lo.y, lo.z)) *
                              scale_ / d
                        : 0.0f;
    }
    return out;
  }

  uint64_t key(glm::ivec3 g) const {
    return (static_cast<uint64_t>(g.z) * static_cast<uint64_t>(samples_.y) +
            static_cast<uint64_t>(g.y)) *
               static_cast<uint64_t>(samples_.x) +
           static_cast<uint64_t>(g.x);
  }

  // The vertex where the surface crosses the grid edge a–b, made once per edge. Every
  // Kuhn edge joins a point to one that is no smaller along any axis, so the lower point
  // and the axes it steps along name the edge.
  uint32_t edgeVertex(glm::ivec3 a, float va, glm::ivec3 b, float vb) {
    if (key(a) > key(b)) {
      std::swap(a, b);
      std::swap(va, vb);
    }
    glm::ivec3 d = b - a;
    uint64_t edge = key(a) * 8 + static_cast<uint64_t>(d.x | d.y << 1 | d.z << 2);
    auto [it, inserted] = edges_.try_emplace(edge, static_cast<uint32_t>(mesh_.positions.size()));
    if (!inserted) return it->second;
    float t = va == vb ? 0.5f : std::clamp((p_.value - va) / (vb - va), 0.0f, 1.0f);
    glm::vec3 index = glm::mix(glm::vec3(voxelOf(a)), glm::vec3(voxelOf(b)), t);
    glm::vec3 normal = normalMatrix_ * -glm::mix(gradientAt(a), gradientAt(b), t);
    float length = glm::length(normal);
    mesh_.positions.push_back(glm::vec3(p_.indexToLocal * glm::vec4(index, 1.0f)));
    mesh_.normals.push_back(length > 0.0f ? normal / length : glm::vec3(0.0f, 0.0f, 1.0f));
    return it->second;
  }

  void triangle(uint32_t a, uint32_t b, uint32_t c, glm::vec3 towardLow) {
    glm::vec3 n = glm::cross(mesh_.positions[b] - mesh_.positions[a],
                             mesh_.positions[c] - mesh_.positions[a]);
    if (glm::dot(n, towardLow) < 0.0f) std::swap(b, c);
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }

  void cell(glm::ivec3 origin) {
    std::array<glm::ivec3, 8> corner;
    std::array<float, 8> value;
    int inside = 0;
    for (int c = 0; c < 8; ++c) {
      corner[c] = origin + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      value[c] = valueAt(corner[c]);
      inside += value[c] >= p_.value;
    }
    if (inside == 0 || inside == 8) return;
    for (const auto& tet : kuhnTetrahedra) tetrahedron(tet, corner, value);
  }

  void tetrahedron(const std::array<int, 4>& tet, const std::array<glm::ivec3, 8>& corner,
                   const std::array<float, 8>& value) {
    std::array<int, 4> high{}, low{};
    int highCount = 0, lowCount = 0;
    for (int c : tet) (value[c] >= p_.value ? high[highCount++] : low[lowCount++]) = c;
    if (highCount == 0 || lowCount == 0) return;
    auto vertex = [&](int a, int b) {
      return edgeVertex(corner[a], value[a], corner[b], value[b]);
    };
    auto centroid = [&](const std::array<int, 4>& set, int count) {
      glm::vec3 sum(0.0f);
      for (int i = 0; i < count; ++i)
        sum += glm::vec3(p_.indexToLocal * glm::vec4(voxelOf(corner[set[i]]), 1.0f));
      return sum / static_cast<float>(count);
    };
    glm::vec3 towardLow = centroid(low, lowCount) - centroid(high, highCount);
    if (highCount == 1 || lowCount == 1) {
      // One corner apart from the other three: one triangle around it.
      int apart = highCount == 1 ? high[0] : low[0];
      const auto& others = highCount == 1 ? low : high;
      triangle(vertex(apart, others[0]), vertex(apart, others[1]), vertex(apart, others[2]),
               towardLow);
      return;
    }
    // Two and two: the quad through the four crossing edges, as two triangles.
    uint32_t a = vertex(high[0], low[0]), b = vertex(high[0], low[1]);
    uint32_t c = vertex(high[1], low[1]), d = vertex(high[1], low[0]);
    triangle(a, b, c, towardLow);
    triangle(a, c, d, towardLow);
  }

  const VolumeData& volume_;
  const IsoSurfaceParameters& p_;
  int step_;
  glm::ivec3 samples_{0};
  float scale_ = 1.0f;
  glm::mat3 normalMatrix_{1.0f};
  Mesh mesh_;
  std::unordered_map<uint64_t, uint32_t> edges_;
};

}  // namespace

Mesh extractIsoSurface(const VolumeData& volume, const IsoSurfaceParameters& parameters) {
  if (!volume.voxels || volume.voxels->size() < volume.voxelCount() * voxelSize(volume.type))
    return {};
  return Extractor(volume, parameters).run();
}

}  // namespace volscene
