#pragma once

// Meshed clip solids (a closed IndexedFaceSet in Clip.clipGeometry) for the GL methods: each
// mesh is voxelised on the CPU into an inside/outside mask over its bounding box, by ray
// parity, at cells no larger than the frame's voxels, and the masks are packed along z into
// one 3D texture that every clipped sample and fragment reads (gl_shaders.cpp insideShape).

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "render/gl/gl_functions.h"
#include "runtime/mesh.h"

namespace volscene::gl {

/// The texture unit the mask atlas is bound to: above every unit the volume passes use
/// (2 + 4 × their largest volume count).
constexpr GLuint clipMaskUnit = 34;

/// Inside (255) or outside (0) the closed triangle mesh at the centres of a `dims` grid of
/// cells over [lo, hi], x fastest; a point is inside when a ray from it along +x crosses the
/// mesh an odd number of times (the watertight BVH counts shared edges once).
std::vector<uint8_t> voxeliseMesh(const Mesh& mesh, glm::vec3 lo, glm::vec3 hi, glm::ivec3 dims);

/// One meshed clip shape to mask: the mesh (in the shape frame) and the largest cell edge,
/// in shape-frame units, that keeps the mask as fine as the volumes it clips.
struct ClipMaskRequest {
  std::shared_ptr<const Mesh> mesh;
  float cell = 0.0f;
};

/// Where a request's mask lies: its box in the shape frame (centre, size) and, in atlas
/// texture coordinates, the scale of x and y and the offset and scale of z for a point's
/// box coordinate in [0,1]³. `valid` is false for a mesh with no triangles (nothing inside).
struct ClipMaskPlacement {
  glm::vec3 centre{0.0f};
  glm::vec3 size{0.0f};
  glm::vec4 atlas{0.0f};
  bool valid = false;
};

/// The masks of a frame's meshed clip shapes in one R8 3D texture, rebuilt only when the
/// set of meshes or their resolutions change (a mesh is keyed by its object: a changed mesh
/// is a new one).
class ClipMaskAtlas {
 public:
  /// Voxelises what is not cached, uploads the atlas if its contents changed and returns one
  /// placement per request, in order.
  std::vector<ClipMaskPlacement> prepare(Functions& gl,
                                         const std::vector<ClipMaskRequest>& requests,
                                         int max3dTexture);
  /// The atlas texture; 0 before any mask was made.
  GLuint texture() const { return texture_; }
  /// Number of times the atlas was uploaded.
  uint64_t uploads() const { return uploads_; }
  /// Deletes the texture (the context must be current).
  void release(Functions& gl);

 private:
  struct Mask {
    std::weak_ptr<const Mesh> mesh;
    glm::ivec3 dims{0};
    glm::vec3 lo{0.0f}, hi{0.0f};
    std::vector<uint8_t> voxels;
    uint64_t lastFrame = 0;
  };

  std::unordered_map<const Mesh*, Mask> masks_;
  std::vector<std::pair<const Mesh*, glm::ivec3>> layout_;  // what the atlas holds, in z order
  GLuint texture_ = 0;
  uint64_t frame_ = 0, uploads_ = 0;
};

}  // namespace volscene::gl
