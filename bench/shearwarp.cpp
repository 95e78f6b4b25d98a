// Time per frame of the CPU shear-warp method against the CPU reference on the same render
// list: a 128³ blobs volume (sparse) and a 128³ Marschner–Lobb volume (dense), at 256×256
// and 512×512, viewed 30° off a volume axis. Each shear-warp run reports its PSNR against
// the reference image of the same size as the counter "psnr_dB".
#include "render/cpu/shearwarp.h"

#include <benchmark/benchmark.h>

#include <glm/gtc/quaternion.hpp>
#include <map>
#include <utility>

#include "render/cpu/reference.h"
#include "runtime/volume_generate.h"

namespace volscene {
namespace {

RenderList benchScene(GeneratedVolume kind, bool perspective) {
  // Generated once per kind: a 128³ volume takes a while to make.
  static std::map<GeneratedVolume, std::shared_ptr<VolumeData>> volumes;
  auto& data = volumes[kind];
  if (!data) data = generateVolume(kind, glm::ivec3(128));
  RenderList list;
  list.camera.orientation = glm::angleAxis(glm::radians(30.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  list.camera.position = list.camera.orientation * glm::vec3(0.0f, 0.0f, 4.0f);
  list.camera.fieldOfView = 0.8f;
  VolumeInstance volume;
  volume.id = 1;
  volume.data = data;
  volume.indexToWorld = glm::mat4(data->indexToLocal());
  volume.valueRange = {0.0f, 255.0f};
  volume.transfer.key = {0.0f, 0.3f, 1.0f};
  volume.transfer.color = {glm::vec3(0.0f), glm::vec3(1.0f, 0.5f, 0.1f), glm::vec3(1.0f)};
  volume.transfer.opacity = {0.0f, 0.02f, 0.2f};
  volume.unitDistanceWorld = 2.0f / 128.0f;
  volume.perspective = perspective;
  list.volumes.push_back(volume);
  return list;
}

const char* kindName(GeneratedVolume kind) {
  return kind == GeneratedVolume::blobs ? "blobs" : "marschner-lobb";
}

/// The reference image per (kind, projection, size), rendered once for the PSNR counters.
const RgbaImage& referenceImage(GeneratedVolume kind, bool perspective, int size) {
  static std::map<std::tuple<GeneratedVolume, bool, int>, RgbaImage> images;
  auto& image = images[{kind, perspective, size}];
  if (image.empty()) image = renderReference(benchScene(kind, perspective), size, size);
  return image;
}

// Arguments: image side, volume (0 blobs, 1 Marschner–Lobb), perspective (0/1).
GeneratedVolume kindOf(const benchmark::State& state) {
  return state.range(1) == 0 ? GeneratedVolume::blobs : GeneratedVolume::marschnerLobb;
}

void BM_ShearWarp(benchmark::State& state) {
  int size = static_cast<int>(state.range(0));
  GeneratedVolume kind = kindOf(state);
  bool perspective = state.range(2) != 0;
  RenderList list = benchScene(kind, perspective);
  ShearWarpCache cache;
  RgbaImage image = renderShearWarp(list, size, size, {}, &cache);  // classifies
  for (auto _ : state) {
    image = renderShearWarp(list, size, size, {}, &cache);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.counters["psnr_dB"] = psnr(image, referenceImage(kind, perspective, size));
  state.SetLabel(std::string(kindName(kind)) + (perspective ? " perspective" : " parallel"));
}

void BM_ShearWarpClassify(benchmark::State& state) {
  GeneratedVolume kind = kindOf(state);
  RenderList list = benchScene(kind, true);
  for (auto _ : state) {
    ShearWarpCache cache;  // a cold cache: classification and run-length encoding included
    RgbaImage image = renderShearWarp(list, 256, 256, {}, &cache);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.SetLabel(std::string(kindName(kind)) + ", cold cache, 256x256");
}

void BM_Reference(benchmark::State& state) {
  int size = static_cast<int>(state.range(0));
  GeneratedVolume kind = kindOf(state);
  bool perspective = state.range(2) != 0;
  RenderList list = benchScene(kind, perspective);
  for (auto _ : state) {
    RgbaImage image = renderReference(list, size, size);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.SetLabel(std::string(kindName(kind)) + (perspective ? " perspective" : " parallel"));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int kind : {0, 1})
    for (int size : {256, 512})
      for (int perspective : {1, 0}) b->Args({size, kind, perspective});
}

BENCHMARK(BM_ShearWarp)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ShearWarpClassify)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Reference)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace volscene

BENCHMARK_MAIN();
