#include "runtime/render_list.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace volscene {

glm::mat4 Camera::viewMatrix() const {
  return glm::mat4_cast(glm::conjugate(orientation)) * glm::translate(glm::mat4(1.0f), -position);
}

glm::mat4 Camera::projectionMatrix(int width, int height) const {
  // VRML97 §6.53: fieldOfView spans the smaller of the image's two sides.
  float aspect = static_cast<float>(width) / static_cast<float>(height);
  float halfSmall = std::tan(fieldOfView * 0.5f);
  float halfX = aspect >= 1.0f ? halfSmall * aspect : halfSmall;
  float halfY = aspect >= 1.0f ? halfSmall : halfSmall / aspect;
  return glm::frustum(-halfX * nearDistance, halfX * nearDistance, -halfY * nearDistance,
                      halfY * nearDistance, nearDistance, farDistance);
}

double VolumeInstance::extinctionScale() const {
  if (!material) return 1.0;
  double keep = 1.0 - static_cast<double>(material->transparency);
  return keep > 0.0 ? std::min(keep, 1.0) : 0.0;
}

bool SurfaceBatch::translucent() const {
  if (material.transparency > 0.0f) return true;
  if (texture && (texture->components == 2 || texture->components == 4))
    return std::any_of(texture->texels.begin(), texture->texels.end(),
                       [](const glm::vec4& t) { return t.a < 1.0f; });
  if (mesh && std::any_of(mesh->colors.begin(), mesh->colors.end(),
                          [](const glm::vec4& c) { return c.a < 1.0f; }))
    return true;
  return false;
}

glm::vec4 TransferFunction::evaluate(float v) const {
  const size_t n = std::min({key.size(), color.size(), opacity.size()});
  if (n == 0) return glm::vec4(v, v, v, v);
  if (v <= key[0] || n == 1) return glm::vec4(color[0], opacity[0]);
  if (v >= key[n - 1]) return glm::vec4(color[n - 1], opacity[n - 1]);
  size_t hi = static_cast<size_t>(
      std::upper_bound(key.begin(), key.begin() + static_cast<long>(n), v) - key.begin());
  size_t lo = hi - 1;
  float span = key[hi] - key[lo];
  float f = span > 0.0f ? (v - key[lo]) / span : 1.0f;
  return glm::mix(glm::vec4(color[lo], opacity[lo]), glm::vec4(color[hi], opacity[hi]), f);
}

Bounds RenderList::bounds() const {
  Bounds box;
  for (const SurfaceBatch& batch : surfaces)
    if (batch.mesh)
      for (const glm::vec3& p : batch.mesh->positions)
        box.extend(glm::vec3(batch.modelMatrix * glm::vec4(p, 1.0f)));
  for (const VolumeInstance& volume : volumes) {
    if (!volume.data) continue;
    glm::vec3 last = glm::vec3(volume.data->dims) - 0.5f;
    for (int corner = 0; corner < 8; ++corner) {
      glm::vec3 index((corner & 1) ? last.x : -0.5f, (corner & 2) ? last.y : -0.5f,
                      (corner & 4) ? last.z : -0.5f);
      box.extend(glm::vec3(volume.indexToWorld * glm::vec4(index, 1.0f)));
    }
  }
  return box;
}

}  // namespace volscene
