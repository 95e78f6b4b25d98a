// `volscene render WORLD -o OUT [--size WxH] [--viewpoint NAME|N] [--method M] [--step S]
//  [--preintegrated] [--time T] [--frames N [--orbit DEG]] [--depth OUT.exr] [--threads N]
//  [--platform osmesa|egl] [--texture-budget BYTES] [--stats] [--view-all]` (SPEC §7).
// WORLD may be a volume file or a DICOM folder, opened as the world built around it.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "render/world.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace volscene {
namespace {

// OUT may hold %d: each frame is written with its number.
std::string framePath(const std::string& pattern, int frame) {
  size_t at = pattern.find("%d");
  if (at == std::string::npos) return pattern;
  return pattern.substr(0, at) + std::to_string(frame) + pattern.substr(at + 2);
}

int usage(const char* message) {
  std::fprintf(stderr,
               "volscene render: %s\nusage: volscene render WORLD -o OUT [--size WxH] "
               "[--viewpoint NAME|N] [--method M] [--step S] [--preintegrated] [--time T] "
               "[--frames N [--orbit DEG]] [--depth OUT.exr] [--threads N] "
               "[--platform osmesa|egl] [--texture-budget BYTES] [--stats] [--view-all]\n",
               message);
  return 2;
}

}  // namespace

int runRender(int argc, char** argv) {
  std::string worldPath, out, depthPath;
  RenderSettings settings;
  int frames = 1;
  float orbit = 0.0f;
  double time = 0.0;
  bool printStats = false;
  for (int i = 0; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--stats") {
      printStats = true;
      continue;
    }
    if (arg == "--view-all") {
      settings.viewAll = true;
      continue;
    }
    bool hasValue = i + 1 < argc;
    std::string_view value = hasValue ? argv[i + 1] : "";
    if (arg == "--preintegrated") {  // the one switch without a value
      settings.preIntegrated = true;
      continue;
    }
    if (arg.starts_with("--") || arg == "-o") {
      if (!hasValue) return usage(("missing value after " + std::string(arg)).c_str());
      ++i;
    }
    if (arg == "-o") {
      out = value;
    } else if (arg == "--size") {
      if (!parseSize(value, settings.width, settings.height)) return usage("--size wants WxH");
    } else if (arg == "--viewpoint") {
      settings.traversal.viewpoint = value;
    } else if (arg == "--method") {
      auto method = renderMethodFromName(value);
      if (!method)
        return usage("unknown --method (reference raycast slices3d slices2d shearwarp cpuraycast)");
      settings.method = *method;
    } else if (arg == "--step") {
      if (!parseNumber(value, settings.step) || !(settings.step > 0.0f))
        return usage("--step wants a positive number");
    } else if (arg == "--frames") {
      if (!parseNumber(value, frames) || frames < 1) return usage("--frames wants a count >= 1");
    } else if (arg == "--orbit") {
      if (!parseNumber(value, orbit)) return usage("--orbit wants degrees");
    } else if (arg == "--depth") {
      depthPath = value;
    } else if (arg == "--threads") {
      if (!parseNumber(value, settings.threads) || settings.threads < 0)
        return usage("--threads wants a count");
    } else if (arg == "--platform") {
      auto platform = gl::headlessPlatformFromName(value);
      if (!platform) return usage("unknown --platform (osmesa egl)");
      settings.platform = *platform;
    } else if (arg == "--texture-budget") {
      if (!parseNumber(value, settings.textureBudget))
        return usage("--texture-budget wants a byte count");
    } else if (arg == "--time") {
      if (!parseNumber(value, time) || !(time >= 0.0)) return usage("--time wants seconds >= 0");
    } else if (arg.starts_with("-")) {
      return usage(("unknown option " + std::string(arg)).c_str());
    } else if (worldPath.empty()) {
      worldPath = arg;
    } else {
      return usage(("unexpected argument " + std::string(arg)).c_str());
    }
  }
  if (worldPath.empty() || out.empty()) return usage("WORLD and -o OUT are required");

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto world = World::load(worldPath);
  size_t reported = 0;
  auto report = [&] {
    const auto& all = world->diagnostics().all();
    for (; reported < all.size(); ++reported)
      std::fprintf(stderr, "%s\n", all[reported].str().c_str());
  };
  report();
  if (!world->ok()) return 1;

  std::vector<double> frameMs;
  DepthImage depth;
  // Frame k shows world time T + k/30 s.
  constexpr double frameSeconds = 1.0 / 30.0;
  for (int frame = 0; frame < frames; ++frame) {
    const auto frameStart = frame == 0 ? start : Clock::now();
    std::string timeError = world->setTime(time + frameSeconds * frame);
    if (!timeError.empty()) {
      std::fprintf(stderr, "volscene render: %s\n", timeError.c_str());
      return 1;
    }
    settings.orbitDegrees = orbit * static_cast<float>(frame);
    settings.depth = depthPath.empty() ? nullptr : &depth;
    RenderResult result = world->render(settings);
    report();
    if (!result.error.empty()) {
      std::fprintf(stderr, "volscene render: %s\n", result.error.c_str());
      return 1;
    }
    // Which GL it ran on, so that a user on a GPU machine sees whether they got the GPU.
    if (frame == 0 && !world->glDescription().empty())
      std::fprintf(stderr, "volscene render: GL %s\n", world->glDescription().c_str());
    frameMs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - frameStart).count());
    bool every = out.find("%d") != std::string::npos;
    if (every || frame == frames - 1) {
      std::string error = writeImage(result.image, framePath(out, frame));
      if (error.empty() && !depthPath.empty())
        error = writeDepthImage(depth, framePath(depthPath, frame));
      if (!error.empty()) {
        std::fprintf(stderr, "volscene render: %s\n", error.c_str());
        return 1;
      }
    }
  }
  if (!world->ok()) return 1;
  if (frames > 1) {
    std::vector<double> rest(frameMs.begin() + 1, frameMs.end());
    std::nth_element(rest.begin(), rest.begin() + static_cast<long>(rest.size() / 2), rest.end());
    std::printf("frames %d first_ms %.1f median_ms %.1f\n", frames, frameMs[0],
                rest[rest.size() / 2]);
  }
  if (const GlStats* s = world->glStats(); printStats && s)
    std::printf(
        "gl volume_bytes_uploaded %llu pages_uploaded %llu pages_evicted %llu "
        "resident_page_bytes %llu gpu_bytes_held %llu\n",
        static_cast<unsigned long long>(s->volumeBytes),
        static_cast<unsigned long long>(s->pageUploads),
        static_cast<unsigned long long>(s->pageEvictions),
        static_cast<unsigned long long>(s->residentPageBytes),
        static_cast<unsigned long long>(s->gpuBytesHeld));
  return 0;
}

}  // namespace volscene
