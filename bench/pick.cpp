// Picking speed: rays through a 128³ engine-block volume (its first sample above the pick
// threshold, clip region applied) and through its iso-surface, the first pick of a frame
// (which prepares the frame's triangles) and the picks after it.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"

namespace {

using namespace volscene;
namespace fs = std::filesystem;

// The engine block as a clipped volume, and beside it its iso-surface (IsoSurface of the
// same data), seen by a 256 x 256 image.
std::unique_ptr<World> pickWorld(bool surface) {
  const fs::path dir = fs::temp_directory_path() / "volscene-bench-pick";
  fs::create_directories(dir);
  const fs::path volume = dir / "engine.nrrd";
  if (!fs::exists(volume))
    writeNrrd(volume.string(), *generateVolume(GeneratedVolume::engineBlock, glm::ivec3(128)),
              false);
  const std::string shape =
      surface
          ? R"(Shape { geometry IsoSurface { value 0.5 volume Volume { url "engine.nrrd" } } })"
          : R"(Clip { mode "outside" clipGeometry Shape { geometry Box { size 0.8 0.8 3 } } children
  Shape { appearance Appearance { texture TransferFunction { key [0 0.3 1] color [0 0 0, 1 1 1, 1 1 1] opacity [0 0 1] } }
          geometry Volume { url "engine.nrrd" } } })";
  std::ofstream(dir / "world.wrl") << "#VRML V2.0 utf8\nViewpoint { position 0 0.5 3.5 }\n"
                                   << shape << "\n";
  auto world = World::load((dir / "world.wrl").string());
  world->renderList({});
  return world;
}

constexpr int kSize = 256;

// Picks on a 16 x 16 grid of pixels over the image, one frame.
void pickGrid(benchmark::State& state, World& world) {
  int hits = 0;
  for (int y = 8; y < kSize; y += 16)
    for (int x = 8; x < kSize; x += 16) hits += world.pick(x, y, kSize, kSize) ? 1 : 0;
  state.counters["hits"] = hits;
}

void BM_PickVolume(benchmark::State& state) {
  auto world = pickWorld(false);
  for (auto _ : state) pickGrid(state, *world);
  state.SetItemsProcessed(state.iterations() * 256);
}
BENCHMARK(BM_PickVolume)->Unit(benchmark::kMillisecond);

void BM_PickIsoSurface(benchmark::State& state) {
  auto world = pickWorld(true);
  for (auto _ : state) pickGrid(state, *world);
  state.SetItemsProcessed(state.iterations() * 256);
}
BENCHMARK(BM_PickIsoSurface)->Unit(benchmark::kMillisecond);

// A new frame alone (the iso-surface mesh is kept from frame to frame).
void BM_FrameIsoSurface(benchmark::State& state) {
  auto world = pickWorld(true);
  size_t triangles = 0;
  for (auto _ : state) {
    RenderList list = world->renderList({});
    triangles = list.surfaces.empty() ? 0 : list.surfaces[0].mesh->indices.size() / 3;
  }
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_FrameIsoSurface)->Unit(benchmark::kMillisecond);

// A new frame, then its first pick: the traversal and the picker's triangle BVH.
void BM_FrameAndFirstPickIsoSurface(benchmark::State& state) {
  auto world = pickWorld(true);
  for (auto _ : state) {
    world->renderList({});
    benchmark::DoNotOptimize(world->pick(kSize / 2, kSize / 2, kSize, kSize));
  }
}
BENCHMARK(BM_FrameAndFirstPickIsoSurface)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
