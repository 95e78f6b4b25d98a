// Tessellation speed: a primitive, a large smoothed grid through the IndexedFaceSet
// rules, and one large concave polygon through ear clipping.

#include "runtime/tessellate.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace volscene;

void BM_Sphere(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(tessellate(SphereDesc{}, int(state.range(0))).mesh.indices.data());
}
BENCHMARK(BM_Sphere)->Arg(48)->Arg(192);

void BM_ElevationGridSmooth(benchmark::State& state) {
  ElevationGridDesc d;
  d.xDimension = d.zDimension = int32_t(state.range(0));
  d.creaseAngle = 1.0f;
  for (int32_t j = 0; j < d.zDimension; ++j)
    for (int32_t i = 0; i < d.xDimension; ++i)
      d.height.push_back(std::sin(0.1f * float(i)) * std::cos(0.07f * float(j)));
  for (auto _ : state) benchmark::DoNotOptimize(tessellate(d).mesh.indices.data());
  state.SetItemsProcessed(state.iterations() * int64_t(d.height.size()));
}
BENCHMARK(BM_ElevationGridSmooth)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_ConcavePolygon(benchmark::State& state) {
  IndexedFaceSetDesc d;
  const auto corners = int32_t(state.range(0));
  for (int32_t k = 0; k < corners; ++k) {  // a star: every other corner reflex
    const float a = 6.2831853f * float(k) / float(corners), r = k % 2 ? 0.6f : 1.0f;
    d.coord.emplace_back(r * std::cos(a), r * std::sin(a), 0.0f);
    d.coordIndex.push_back(k);
  }
  for (auto _ : state) benchmark::DoNotOptimize(tessellate(d).mesh.indices.data());
}
BENCHMARK(BM_ConcavePolygon)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
