// `volscene bench [WORLD…] --out DIR [--quick] [--size WxH] [--frames N] [--no-scaling]
// [--sweeps] [--readme README.md]`: speed against accuracy for every method, its cost as the
// scene grows, the stability sweeps, and the method table made from them (DIR/methods.md,
// and in the README), as tables and charts.
#include "render/bench.h"

#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>

#include "render/bench_scaling.h"
#include "render/method_table.h"
#include "render/sweep.h"
#ifdef VOLSCENE_HAVE_VOLPACK
#include "render/volpack/volpack_bench.h"
#endif
#include "tools/commands.h"

namespace volscene {

int runBenchCommand(int argc, char** argv) {
  BenchOptions options;
  ScalingOptions scaling;
  bool runScalingCharts = true;
  std::string out;
  bool sweeps = false;
  std::string readme;
  for (int i = 0; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (arg == "--readme" && i + 1 < argc) {
      readme = argv[++i];
    } else if (arg == "--sweeps") {
      sweeps = true;
    } else if (arg == "--quick") {
      // About a minute: one size down, three steps, two timed frames.
      options.width = options.height = 128;
      options.steps = {2.0f, 1.0f, 0.5f};
      options.frames = 2;
      // The large sizes take minutes: they are left to the full run.
      scaling.volumeSizes = {64, 128};
      scaling.imageSizes = {64, 128, 256};
      scaling.triangleCounts = {10, 100, 1000, 10000};
    } else if (arg == "--no-scaling") {
      runScalingCharts = false;
    } else if (arg == "--frames" && i + 1 < argc) {
      std::string_view v = argv[++i];
      if (std::from_chars(v.data(), v.data() + v.size(), options.frames).ec != std::errc() ||
          options.frames < 1) {
        std::fprintf(stderr, "volscene bench: --frames wants a count >= 1\n");
        return 2;
      }
    } else if (arg == "--size" && i + 1 < argc) {
      std::string_view v = argv[++i];
      size_t x = v.find('x');
      if (x == std::string_view::npos ||
          std::from_chars(v.data(), v.data() + x, options.width).ec != std::errc() ||
          std::from_chars(v.data() + x + 1, v.data() + v.size(), options.height).ec !=
              std::errc() ||
          options.width <= 0 || options.height <= 0) {
        std::fprintf(stderr, "volscene bench: --size wants WxH\n");
        return 2;
      }
    } else if (arg.starts_with("-")) {
      std::fprintf(stderr, "volscene bench: unknown option %s\n", argv[i]);
      return 2;
    } else {
      options.worlds.emplace_back(arg);
    }
  }
  if (out.empty() || (options.worlds.empty() && !runScalingCharts && !sweeps && readme.empty())) {
    std::fprintf(stderr,
                 "usage: volscene bench [WORLD...] --out DIR [--quick] [--size WxH] [--frames N] "
                 "[--no-scaling] [--sweeps] [--readme README.md]\n");
    return 2;
  }
  auto progress = [](const std::string& line) {
    std::fprintf(stderr, "bench: %s\n", line.c_str());
  };
  if (!options.worlds.empty()) {
    std::string error = writeBenchResults(runBench(options, progress), out);
    if (!error.empty()) {
      std::fprintf(stderr, "volscene bench: %s\n", error.c_str());
      return 1;
    }
    std::printf("wrote %s/results.csv, %s/results.md and one chart per world (.svg, .png)\n",
                out.c_str(), out.c_str());
#ifdef VOLSCENE_HAVE_VOLPACK
    // VolPack renders on one thread: our shear-warp is timed on one as well.
    error = writeVolpackResults(runVolpackComparison(options.worlds, options.width, options.height,
                                                     options.frames, 1, progress),
                                out);
    if (!error.empty()) {
      std::fprintf(stderr, "volscene bench: %s\n", error.c_str());
      return 1;
    }
    std::printf("wrote %s/volpack.csv and %s/volpack.md\n", out.c_str(), out.c_str());
#else
    std::fprintf(stderr, "bench: built without VolPack: no VolPack comparison\n");
#endif
  }
  if (runScalingCharts) {
    scaling.baseImageSize = options.width;
    scaling.frames = options.frames;
    std::string error = writeScalingResults(runScaling(scaling, progress), out);
    if (!error.empty()) {
      std::fprintf(stderr, "volscene bench: %s\n", error.c_str());
      return 1;
    }
    std::printf("wrote %s/scaling-*.csv and their charts (.svg, .png)\n", out.c_str());
  }
  if (sweeps) {
    SweepOptions sweepOptions;
    sweepOptions.threads = options.threads;
    std::string error = writeSweepResults(runSweeps(sweepOptions, progress), out);
    if (!error.empty()) {
      std::fprintf(stderr, "volscene bench: %s\n", error.c_str());
      return 1;
    }
    std::printf("wrote %s/sweep-*.csv and one chart per sweep (.svg, .png)\n", out.c_str());
  }
  std::string error = writeMethodTable(out, readme);
  if (!error.empty()) {
    std::fprintf(stderr, "volscene bench: %s\n", error.c_str());
    return 1;
  }
  std::printf("wrote %s/methods.md%s%s\n", out.c_str(), readme.empty() ? "" : " and its table in ",
              readme.c_str());
  return 0;
}

}  // namespace volscene
