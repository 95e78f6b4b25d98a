// Parse throughput (MB/s of world text) and peak heap while parsing: the corpus worlds, and
// a generated IndexedFaceSet world of about 60 MB (numbers dominate, as in scanned models).
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "parser/parser.h"

namespace {

// Heap bytes in use and their peak, counted by the global operator new below.
std::atomic<size_t> heapNow{0};
std::atomic<size_t> heapPeak{0};

}  // namespace

// GCC cannot see that these free() calls pair with the malloc() in operator new.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(size_t size) {
  // A size header in front of each block lets delete subtract what new added.
  void* block = std::malloc(size + sizeof(std::max_align_t));
  if (!block) throw std::bad_alloc();
  *static_cast<size_t*>(block) = size;
  const size_t now = heapNow.fetch_add(size) + size;
  size_t peak = heapPeak.load();
  while (now > peak && !heapPeak.compare_exchange_weak(peak, now)) {
  }
  return static_cast<char*>(block) + sizeof(std::max_align_t);
}
void operator delete(void* p) noexcept {
  if (!p) return;
  void* block = static_cast<char*>(p) - sizeof(std::max_align_t);
  heapNow.fetch_sub(*static_cast<size_t*>(block));
  std::free(block);
}
void operator delete(void* p, size_t) noexcept {
  operator delete(p);
}

namespace volscene {
namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The uncompressed corpus worlds, read once.
const std::vector<std::pair<std::string, std::string>>& corpus() {
  static const auto files = [] {
    std::vector<std::pair<std::string, std::string>> out;
    const fs::path dir = fs::path(VOLSCENE_CORPUS_DIR) / "worlds";
    if (!fs::is_directory(dir)) return out;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (entry.is_regular_file() && (ext == ".wrl" || ext == ".x3dv"))
        out.emplace_back(entry.path().string(), readFile(entry.path()));
    }
    return out;
  }();
  return files;
}

// A grid of side x side points as one IndexedFaceSet of quads, written to a temporary
// file (and read back, as a world file would be) once per run.
const std::string& largeWorld() {
  static const std::string text = [] {
    constexpr int side = 1000;
    const fs::path path = fs::temp_directory_path() / "volscene_bench_ifs.wrl";
    {
      std::FILE* f = std::fopen(path.c_str(), "w");
      std::fputs(
          "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n coord Coordinate { point [\n", f);
      for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i)
          std::fprintf(f, "%.6f %.6f %.6f,\n", i * 0.001 - 0.5, j * 0.001 - 0.5,
                       0.01 * ((i * 7 + j * 13) % 100) - 0.5);
      std::fputs("] }\n coordIndex [\n", f);
      for (int j = 0; j + 1 < side; ++j)
        for (int i = 0; i + 1 < side; ++i) {
          const int a = j * side + i;
          std::fprintf(f, "%d %d %d %d -1\n", a, a + 1, a + side + 1, a + side);
        }
      std::fputs("] } }\n", f);
      std::fclose(f);
    }
    std::string out = readFile(path);
    fs::remove(path);
    return out;
  }();
  return text;
}

ParseOptions benchOptions() {
  ParseOptions options;
  options.loadUrls = false;
  return options;
}

// Runs `parse` per iteration; reports MB/s and the peak heap of one parse over its input.
template <class Parse>
void measure(benchmark::State& state, size_t bytes, Parse parse) {
  size_t peak = 0;
  for (auto _ : state) {
    const size_t before = heapNow.load();
    heapPeak.store(before);
    parse();
    peak = std::max(peak, heapPeak.load() - before);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["input_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["peak_heap_MB"] = static_cast<double>(peak) / 1e6;
  state.counters["peak_over_input"] = static_cast<double>(peak) / static_cast<double>(bytes);
}

void BM_ParseLargeIndexedFaceSet(benchmark::State& state) {
  const std::string& text = largeWorld();
  const ParseOptions options = benchOptions();
  measure(state, text.size(), [&] {
    ParseResult r = parseWorld(text, "large.wrl", options);
    if (!r.ok()) state.SkipWithError(r.diagnostics.str().substr(0, 200).c_str());
    benchmark::DoNotOptimize(r.scene.get());
  });
}
BENCHMARK(BM_ParseLargeIndexedFaceSet)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_ParseCorpus(benchmark::State& state) {
  const auto& files = corpus();
  if (files.empty()) {
    state.SkipWithError("no corpus");
    return;
  }
  size_t bytes = 0;
  for (const auto& [name, text] : files) bytes += text.size();
  const ParseOptions options = benchOptions();
  measure(state, bytes, [&] {
    for (const auto& [name, text] : files) {
      ParseResult r = parseWorld(text, name, options);
      benchmark::DoNotOptimize(r.scene.get());
    }
  });
}
BENCHMARK(BM_ParseCorpus)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace volscene

BENCHMARK_MAIN();
