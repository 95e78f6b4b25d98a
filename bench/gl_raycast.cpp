// Frame times of the GL `raycast` method on OSMesa: a generated 256³ uint8 volume with a
// colour and opacity ramp at 512×512, steps 1 and 0.5, alone and with a translucent
// sphere and an opaque box inside it. Prints GL_RENDERER, first-frame time (upload and
// shader compilation included) and frames per second after warm-up.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/gtc/matrix_transform.hpp>

#include "render/gl/gl_renderer.h"

namespace {

using namespace volscene;
using Clock = std::chrono::steady_clock;

std::shared_ptr<VolumeData> generatedVolume(int n) {
  auto data = std::make_shared<VolumeData>();
  data->dims = glm::ivec3(n);
  data->valueRange = {0.0, 255.0};
  std::vector<std::byte> bytes(static_cast<size_t>(n) * static_cast<size_t>(n) *
                               static_cast<size_t>(n));
  size_t at = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        // A soft ball with ripples: empty corners, varied density inside.
        glm::vec3 p = (glm::vec3(i, j, k) + 0.5f) / static_cast<float>(n) * 2.0f - 1.0f;
        float r = glm::length(p);
        float v = std::clamp(1.0f - r, 0.0f, 1.0f) *
                  (0.75f + 0.25f * std::sin(12.0f * p.x) * std::cos(9.0f * p.y));
        bytes[at++] = static_cast<std::byte>(
            static_cast<int>(std::lround(255.0f * std::clamp(v * 1.6f, 0.0f, 1.0f))));
      }
  data->voxels = makeOwnedVoxels(std::move(bytes));
  return data;
}

std::shared_ptr<Mesh> sphereMesh(float radius, int rings, int segments) {
  auto m = std::make_shared<Mesh>();
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      float theta = 3.14159265f * static_cast<float>(r) / static_cast<float>(rings);
      float phi = 6.2831853f * static_cast<float>(s) / static_cast<float>(segments);
      glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                  std::sin(theta) * std::sin(phi));
      m->positions.push_back(radius * n);
      m->normals.push_back(n);
    }
  auto at = [&](int r, int s) { return static_cast<uint32_t>(r * (segments + 1) + s); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s)
      m->indices.insert(m->indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s + 1), at(r, s),
                                           at(r + 1, s + 1), at(r + 1, s)});
  m->solid = false;
  return m;
}

std::shared_ptr<Mesh> boxMesh(float half) {
  auto m = std::make_shared<Mesh>();
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {-1.0f, 1.0f}) {
      glm::vec3 n(0.0f), u(0.0f), v(0.0f);
      n[axis] = sign;
      u[(axis + 1) % 3] = 1.0f;
      v[(axis + 2) % 3] = 1.0f;
      uint32_t base = static_cast<uint32_t>(m->positions.size());
      for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
        m->positions.push_back(half * (n + c.x * u + c.y * v));
        m->normals.push_back(n);
      }
      m->indices.insert(m->indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
  m->solid = false;
  return m;
}

RenderList scene(const std::shared_ptr<VolumeData>& data, bool surfaces) {
  RenderList list;
  list.camera.position = {0.6f, 0.8f, 3.6f};
  list.camera.orientation =
      glm::quatLookAt(glm::normalize(-list.camera.position), glm::vec3(0, 1, 0));
  Light head;
  head.headlight = true;
  list.lights.push_back(head);
  VolumeInstance v;
  v.id = 1;
  v.data = data;
  float spacing = 2.0f / static_cast<float>(data->dims.x);
  v.indexToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f + 0.5f * spacing)) *
                   glm::scale(glm::mat4(1.0f), glm::vec3(spacing));
  v.valueRange = {0.0f, 255.0f};
  v.transfer.key = {0.0f, 0.3f, 1.0f};
  v.transfer.color = {{0.0f, 0.0f, 1.0f}, {0.0f, 0.8f, 0.6f}, {1.0f, 0.3f, 0.0f}};
  v.transfer.opacity = {0.0f, 0.0f, 0.6f};
  v.unitDistanceWorld = spacing * 8.0f;
  list.volumes.push_back(v);
  if (surfaces) {
    SurfaceBatch sphere;
    sphere.id = 2;
    sphere.mesh = sphereMesh(0.5f, 48, 96);
    sphere.modelMatrix = glm::translate(glm::mat4(1.0f), glm::vec3(0.2f, 0.1f, 0.2f));
    sphere.material.diffuseColor = {0.9f, 0.9f, 0.2f};
    sphere.material.transparency = 0.5f;
    list.surfaces.push_back(sphere);
    SurfaceBatch box;
    box.id = 3;
    box.mesh = boxMesh(0.3f);
    box.modelMatrix = glm::translate(glm::mat4(1.0f), glm::vec3(-0.3f, -0.2f, -0.1f));
    box.material.diffuseColor = {0.8f, 0.2f, 0.2f};
    list.surfaces.push_back(box);
  }
  return list;
}

}  // namespace

int main(int argc, char** argv) {
  int size = argc > 1 ? std::atoi(argv[1]) : 512;
  int timed = argc > 2 ? std::atoi(argv[2]) : 5;
  auto data = generatedVolume(256);
  std::printf("%-28s %6s %14s %8s %12s\n", "scene", "step", "first_ms", "fps", "fragments");
  for (bool surfaces : {false, true})
    for (float step : {1.0f, 0.5f}) {
      Diagnostics diagnostics;
      auto renderer = GlRenderer::createHeadless(size, size, diagnostics);
      if (!renderer) {
        std::fprintf(stderr, "%s\n", diagnostics.str().c_str());
        return 1;
      }
      static bool printed = false;
      if (!printed) {
        std::printf("# GL_VERSION %s | GL_RENDERER %s | %dx%d\n", renderer->glVersion().c_str(),
                    renderer->glRenderer().c_str(), size, size);
        printed = true;
      }
      RenderList list = scene(data, surfaces);
      GlRenderOptions options;
      options.step = step;
      auto t0 = Clock::now();
      renderer->draw(list, options, diagnostics);
      renderer->finish();
      double first = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      renderer->draw(list, options, diagnostics);  // warm-up
      renderer->finish();
      auto t1 = Clock::now();
      for (int f = 0; f < timed; ++f) renderer->draw(list, options, diagnostics);
      renderer->finish();
      double seconds = std::chrono::duration<double>(Clock::now() - t1).count();
      if (diagnostics.hasErrors()) std::fprintf(stderr, "%s\n", diagnostics.str().c_str());
      std::printf("%-28s %6.2f %14.1f %8.2f %12llu\n",
                  surfaces ? "volume+sphere+box" : "volume alone", static_cast<double>(step), first,
                  timed / seconds, static_cast<unsigned long long>(renderer->stats().fragments));
    }
  return 0;
}
