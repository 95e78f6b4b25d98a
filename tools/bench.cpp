// `volscene bench [WORLD…] --out DIR [--quick] [--size WxH] [--frames N] [--no-scaling]
// [--sweeps] [--readme README.md]`: speed against accuracy for every method, its cost as the
// scene grows, the stability sweeps, and the method table made from them (DIR/methods.md,
// and in the README), as tables and charts.
#include "render/bench.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "render/bench_scaling.h"
#include "render/method_table.h"
#include "render/sweep.h"
#ifdef VOLSCENE_HAVE_VOLPACK
#include "render/volpack/volpack_bench.h"
#endif
#include "tools/cli.h"

namespace volscene {
namespace {

struct BenchCommandOptions {
  std::vector<std::string> worlds;
  std::string out, readme;
  bool quick = false, noScaling = false, sweeps = false;
  int width = 256, height = 256, frames = 5;
  const CLI::Option* size = nullptr;
  const CLI::Option* framesOption = nullptr;
};

int bench(const CLI::App& command, const BenchCommandOptions& o) {
  BenchOptions options;
  ScalingOptions scaling;
  options.worlds = o.worlds;
  if (o.quick) {
    // About a minute: one size down, three steps, two timed frames.
    options.width = options.height = 128;
    options.steps = {2.0f, 1.0f, 0.5f};
    options.frames = 2;
    // The large sizes take minutes: they are left to the full run.
    scaling.volumeSizes = {64, 128};
    scaling.imageSizes = {64, 128, 256};
    scaling.triangleCounts = {10, 100, 1000, 10000};
  }
  // Given sizes and counts win over --quick's, wherever they stand.
  if (o.size->count() > 0) {
    options.width = o.width;
    options.height = o.height;
  }
  if (o.framesOption->count() > 0) options.frames = o.frames;
  const bool runScalingCharts = !o.noScaling;
  const bool sweeps = o.sweeps;
  const std::string& out = o.out;
  const std::string& readme = o.readme;
  if (options.worlds.empty() && !runScalingCharts && !sweeps && readme.empty())
    return usageError(command,
                      "nothing to measure: name worlds, or drop --no-scaling, or add "
                      "--sweeps or --readme");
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

}  // namespace

Subcommand addBenchCommand(CLI::App& top) {
  auto o = std::make_shared<BenchCommandOptions>();
  CLI::App* app = top.add_subcommand(
      "bench", "measure every method's speed against accuracy; tables, charts, the method table");
  app->add_option("WORLD", o->worlds, "worlds to measure the methods on");
  app->add_option("--out", o->out, "folder for the tables and charts")
      ->required()
      ->type_name("DIR");
  app->add_flag("--quick", o->quick, "about a minute: smaller sizes, fewer steps and frames");
  o->size = addSizeOption(*app, o->width, o->height);
  o->framesOption = app->add_option("--frames", o->frames, "timed frames after a warm-up one")
                        ->type_name("N")
                        ->check(CLI::PositiveNumber)
                        ->capture_default_str();
  app->add_flag("--no-scaling", o->noScaling, "leave out the cost-as-the-scene-grows charts");
  app->add_flag("--sweeps", o->sweeps, "also run the stability sweeps");
  app->add_option("--readme", o->readme, "also write the method table into this README")
      ->type_name("README.md");
  return {app, [app, o] { return bench(*app, *o); }};
}

}  // namespace volscene
