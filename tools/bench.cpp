// `volscene bench [WORLD…] --out DIR [--quick] [--size WxH] [--frames N] [--sweeps]
// [--readme README.md]`: speed against accuracy for every method, as tables and charts, the
// stability sweeps, and the method table made from both (DIR/methods.md, and in the README).
#include "render/bench.h"

#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>

#include "render/method_table.h"
#include "render/sweep.h"
#include "tools/commands.h"

namespace volscene {

int runBenchCommand(int argc, char** argv) {
  BenchOptions options;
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
  if (out.empty() || (options.worlds.empty() && !sweeps && readme.empty())) {
    std::fprintf(stderr,
                 "usage: volscene bench [WORLD...] --out DIR [--quick] [--size WxH] [--frames N] "
                 "[--sweeps] [--readme README.md]\n");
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
    std::printf("wrote %s/results.csv, %s/results.md and one chart per world\n", out.c_str(),
                out.c_str());
  }
  if (sweeps) {
    SweepOptions sweepOptions;
    sweepOptions.threads = options.threads;
    std::string error = writeSweepResults(runSweeps(sweepOptions, progress), out);
    if (!error.empty()) {
      std::fprintf(stderr, "volscene bench: %s\n", error.c_str());
      return 1;
    }
    std::printf("wrote %s/sweep-*.csv and one chart per sweep\n", out.c_str());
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
