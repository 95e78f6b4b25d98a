#pragma once

// Scenes whose pixels have a closed form, shared by the CPU methods' analytic tests: a
// volume of one value filling a box, and flat quads in front of or inside it.

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <memory>
#include <vector>

#include "render/image.h"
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
                                  float unit, glm::ivec3 dims = {4, 4, 8}) {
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

/// A scene and the closed form of its centre pixel (an odd image's centre ray is the view
/// axis) and of that pixel's depth (+∞ when no opaque surface ends the ray).
struct AnalyticCase {
  RenderList list;
  glm::dvec3 centre{0.0};
  float depth = std::numeric_limits<float>::infinity();
};

/// The camera at z = 10 looking down −z; a box 6 wide and 2 deep around the origin of colour
/// (0.9, 0.5, 0.2), opacity 0.3 per 0.5 units; and a quad across the axis at depth z of
/// colour q and opacity `opacity`. The volume in front of the quad, the quad "over", the
/// volume behind unless the quad is opaque.
inline AnalyticCase quadInsideConstantBox(float z, float opacity) {
  const glm::vec3 color(0.9f, 0.5f, 0.2f), q(0.1f, 0.8f, 0.3f);
  AnalyticCase out;
  out.list.camera.fieldOfView = 0.5f;
  out.list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, color, 0.3f, 0.5f, {6, 6, 8}));
  out.list.surfaces.push_back(quad(1.0f, z, glm::vec4(q, opacity)));
  double sigma = -std::log(1.0 - 0.3) / 0.5;
  double front = std::exp(-sigma * (1.0 - z)), back = std::exp(-sigma * (1.0 + z));
  glm::dvec3 c(color), dq(q), a(opacity);
  out.centre = c * (1.0 - front) + front * (a * dq + (1.0 - a) * c * (1.0 - back));
  if (opacity >= 1.0f) out.depth = 10.0f - z;
  return out;
}

/// Checks an odd-sized image's centre pixel and depth against the case's closed form, the
/// colour within `tolerance`.
inline void expectCentre(const RgbaImage& image, const DepthImage& depth, const AnalyticCase& scene,
                         float tolerance) {
  int x = image.width / 2, y = image.height / 2;
  glm::vec3 got(image.at(x, y));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], scene.centre[k], tolerance) << "channel " << k;
  if (std::isinf(scene.depth))
    EXPECT_TRUE(std::isinf(depth.at(x, y))) << depth.at(x, y);
  else
    EXPECT_NEAR(depth.at(x, y), scene.depth, 1e-4f);
}

}  // namespace volscene
