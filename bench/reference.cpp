// Render time of the CPU reference: a 64³ volume with a few triangles at 256×256.
#include "render/cpu/reference.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace volscene {
namespace {

/// A 64³ uint8 sphere-like blob (density falls off from the centre), a translucent and an
/// opaque quad crossing it, a headlight.
RenderList benchScene() {
  const int n = 64;
  auto data = std::make_shared<VolumeData>();
  data->dims = glm::ivec3(n);
  std::vector<std::byte> bytes(static_cast<size_t>(n * n * n));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        glm::vec3 p = (glm::vec3(i, j, k) + 0.5f) / static_cast<float>(n) - 0.5f;
        float v = std::max(0.0f, 1.0f - 2.0f * glm::length(p));
        bytes[static_cast<size_t>((k * n + j) * n + i)] =
            static_cast<std::byte>(std::lround(255.0f * v));
      }
  data->voxels = makeOwnedVoxels(std::move(bytes));
  data->valueRange = {0.0, 255.0};

  RenderList list;
  list.camera.position = {0.0f, 0.0f, 3.0f};
  VolumeInstance volume;
  volume.data = data;
  volume.indexToWorld =
      glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f + 1.0f / n)), glm::vec3(2.0f / n));
  volume.valueRange = {0.0f, 255.0f};
  volume.transfer.key = {0.0f, 0.3f, 1.0f};
  volume.transfer.color = {glm::vec3(0.0f), glm::vec3(1.0f, 0.5f, 0.1f), glm::vec3(1.0f)};
  volume.transfer.opacity = {0.0f, 0.1f, 0.8f};
  volume.unitDistanceWorld = 2.0f / n;
  list.volumes.push_back(volume);

  auto quadMesh = [](float z, glm::vec4 color) {
    auto mesh = std::make_shared<Mesh>();
    mesh->positions = {{-0.8f, -0.8f, z}, {0.8f, -0.8f, z}, {0.8f, 0.8f, z}, {-0.8f, 0.8f, z}};
    mesh->colors.assign(4, color);
    mesh->indices = {0, 1, 2, 0, 2, 3};
    return mesh;
  };
  SurfaceBatch translucent;
  translucent.mesh = quadMesh(0.1f, glm::vec4(0.2f, 0.9f, 0.3f, 0.4f));
  translucent.modelMatrix = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(1.0f, 0.0f, 0.0f));
  SurfaceBatch opaque;
  opaque.mesh = quadMesh(-0.3f, glm::vec4(1.0f));
  opaque.modelMatrix = glm::rotate(glm::mat4(1.0f), -0.5f, glm::vec3(0.0f, 1.0f, 0.0f));
  list.surfaces = {translucent, opaque};
  Light headlight;
  headlight.headlight = true;
  list.lights.push_back(headlight);
  return list;
}

void BM_Reference(benchmark::State& state) {
  RenderList list = benchScene();
  ReferenceOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    RgbaImage image = renderReference(list, 256, 256, options);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.SetLabel("64^3 volume + 4 triangles, 256x256");
}
BENCHMARK(BM_Reference)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace volscene

BENCHMARK_MAIN();
