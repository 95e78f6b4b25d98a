#pragma once

// Scenes whose pixels have a closed form, shared by the CPU methods' analytic tests: a
// volume of one value filling a box, and flat quads in front of or inside it.

#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <vector>

#include "runtime/render_list.h"

namespace volscene {

/// A square facing +z at depth z.
inline SurfaceBatch quad(float half, float z, glm::vec4 color) {
  auto mesh = std::make_shared<Mesh>();
  mesh->positions = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  mesh->colors.assign(4, color);
  mesh->indices = {0, 1, 2, 0, 2, 3};
  mesh->solid = false;
  SurfaceBatch batch;
  batch.mesh = mesh;
  batch.material.lit = false;
  return batch;
}

/// A uint8 volume of one value, filling lo .. hi, classified to `color` and `alpha` per
/// `unit` world units.
inline VolumeInstance constantBox(glm::vec3 lo, glm::vec3 hi, glm::vec3 color, float alpha,
                                  float unit, glm::ivec3 dims) {
  auto data = std::make_shared<VolumeData>();
  data->dims = dims;
  data->valueRange = glm::dvec2(200.0);
  data->voxels = makeOwnedVoxels(
      std::vector<std::byte>(static_cast<size_t>(dims.x * dims.y * dims.z), std::byte{200}));
  VolumeInstance v;
  v.data = data;
  glm::vec3 voxel = (hi - lo) / glm::vec3(dims);
  v.indexToWorld = glm::scale(glm::translate(glm::mat4(1.0f), lo + 0.5f * voxel), voxel);
  v.valueRange = {0.0f, 255.0f};
  v.transfer.color = {color, color};
  v.transfer.opacity = {alpha, alpha};
  v.unitDistanceWorld = unit;
  return v;
}

}  // namespace volscene
