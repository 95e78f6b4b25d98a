#include "render/gl/gl_clip_mask.h"

#include <algorithm>
#include <cmath>

#include "render/cpu/bvh.h"

namespace volscene::gl {
namespace {

// Mask cells per axis at most (the atlas stacks the masks along z within the 3D texture
// limit as well).
constexpr int maxCells = 256;
// Masks unused for this many frames are dropped.
constexpr uint64_t maskLifetime = 120;

}  // namespace

std::vector<uint8_t> voxeliseMesh(const Mesh& mesh, glm::vec3 lo, glm::vec3 hi, glm::ivec3 dims) {
  size_t nx = static_cast<size_t>(std::max(dims.x, 0)),
         ny = static_cast<size_t>(std::max(dims.y, 0)),
         nz = static_cast<size_t>(std::max(dims.z, 0));
  std::vector<uint8_t> voxels(nx * ny * nz, 0);
  TriangleBvh bvh(bvhTrianglesOf(mesh));
  if (bvh.size() == 0 || voxels.empty()) return voxels;
  glm::dvec3 cell = (glm::dvec3(hi) - glm::dvec3(lo)) / glm::dvec3(dims);
  // Rays start left of the grid, so a crossing's t is its x distance from there.
  double start = static_cast<double>(lo.x) - 1.0 - std::abs(static_cast<double>(hi.x - lo.x));
  std::vector<BvhHit> hits;
  std::vector<double> xs;
  for (size_t k = 0; k < nz; ++k)
    for (size_t j = 0; j < ny; ++j) {
      glm::dvec3 origin(start, lo.y + (static_cast<double>(j) + 0.5) * cell.y,
                        lo.z + (static_cast<double>(k) + 0.5) * cell.z);
      hits.clear();
      bvh.intersectAll({origin, glm::dvec3(1.0, 0.0, 0.0)}, 0.0, INFINITY, hits);
      xs.clear();
      for (const BvhHit& h : hits) xs.push_back(start + h.t);
      std::sort(xs.begin(), xs.end());
      uint8_t* row = voxels.data() + (k * ny + j) * nx;
      size_t crossed = 0;
      for (size_t i = 0; i < nx; ++i) {
        double x = lo.x + (static_cast<double>(i) + 0.5) * cell.x;
        while (crossed < xs.size() && xs[crossed] < x) ++crossed;
        row[i] = crossed % 2 == 1 ? 255 : 0;
      }
    }
  return voxels;
}

std::vector<ClipMaskPlacement> ClipMaskAtlas::prepare(Functions& gl,
                                                      const std::vector<ClipMaskRequest>& requests,
                                                      int max3dTexture) {
  ++frame_;
  std::vector<ClipMaskPlacement> placements(requests.size());
  int perAxis =
      std::min(maxCells, max3dTexture / std::max<int>(static_cast<int>(requests.size()), 1));
  std::vector<std::pair<const Mesh*, glm::ivec3>> layout;
  std::vector<const Mask*> used;
  bool revoxelised = false;
  for (size_t r = 0; r < requests.size(); ++r) {
    const ClipMaskRequest& request = requests[r];
    if (!request.mesh || request.mesh->positions.empty() || perAxis < 3) continue;
    const Mesh& mesh = *request.mesh;
    glm::vec3 lo = mesh.positions[0], hi = lo;
    for (const glm::vec3& p : mesh.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    glm::vec3 extent = hi - lo;
    float cell =
        request.cell > 0.0f ? request.cell : std::max({extent.x, extent.y, extent.z}) / 128.0f;
    if (!(cell > 0.0f)) continue;
    // Cells inside the bounding box, then one outside cell on each side, so that the edge
    // texels of every mask are empty and filtering never reads a neighbour in the atlas.
    glm::ivec3 inner =
        glm::clamp(glm::ivec3(glm::ceil(extent / cell)), glm::ivec3(1), glm::ivec3(perAxis - 2));
    glm::vec3 size = glm::max(extent / glm::vec3(inner), glm::vec3(cell * 1e-3f));
    glm::ivec3 dims = inner + 2;
    Mask& mask = masks_[&mesh];
    if (mask.mesh.lock() != request.mesh || mask.dims != dims) {
      mask.mesh = request.mesh;
      mask.dims = dims;
      mask.lo = lo - size;
      mask.hi = lo + size * glm::vec3(inner + 1);
      mask.voxels = voxeliseMesh(mesh, mask.lo, mask.hi, dims);
      revoxelised = true;
    }
    mask.lastFrame = frame_;
    placements[r].centre = 0.5f * (mask.lo + mask.hi);
    placements[r].size = mask.hi - mask.lo;
    placements[r].valid = true;
    layout.emplace_back(&mesh, dims);
    used.push_back(&mask);
  }
  glm::ivec3 atlas(1, 1, 0);
  for (const auto& [mesh, dims] : layout)
    atlas = glm::ivec3(std::max(atlas.x, dims.x), std::max(atlas.y, dims.y), atlas.z + dims.z);
  int z = 0;
  for (size_t r = 0, m = 0; r < requests.size(); ++r) {
    if (!placements[r].valid) continue;
    glm::ivec3 dims = layout[m++].second;
    placements[r].atlas = glm::vec4(static_cast<float>(dims.x) / static_cast<float>(atlas.x),
                                    static_cast<float>(dims.y) / static_cast<float>(atlas.y),
                                    static_cast<float>(z) / static_cast<float>(atlas.z),
                                    static_cast<float>(dims.z) / static_cast<float>(atlas.z));
    z += dims.z;
  }
  if ((revoxelised || layout != layout_) && !layout.empty()) {
    gl.DeleteTextures(1, &texture_);
    gl.CreateTextures(GL_TEXTURE_3D, 1, &texture_);
    gl.TextureStorage3D(texture_, 1, GL_R8, atlas.x, atlas.y, atlas.z);
    const uint8_t zero = 0;
    gl.ClearTexImage(texture_, 0, GL_RED, GL_UNSIGNED_BYTE, &zero);
    z = 0;
    for (size_t m = 0; m < layout.size(); ++m) {
      glm::ivec3 dims = layout[m].second;
      gl.TextureSubImage3D(texture_, 0, 0, 0, z, dims.x, dims.y, dims.z, GL_RED, GL_UNSIGNED_BYTE,
                           used[m]->voxels.data());
      z += dims.z;
    }
    for (GLenum p : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      gl.TextureParameteri(texture_, p, GL_CLAMP_TO_EDGE);
    gl.TextureParameteri(texture_, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(texture_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    layout_ = layout;
    ++uploads_;
  }
  for (auto it = masks_.begin(); it != masks_.end();)
    if (it->second.mesh.expired() || frame_ - it->second.lastFrame > maskLifetime)
      it = masks_.erase(it);
    else
      ++it;
  return placements;
}

void ClipMaskAtlas::release(Functions& gl) {
  gl.DeleteTextures(1, &texture_);
  texture_ = 0;
  layout_.clear();
}

}  // namespace volscene::gl
