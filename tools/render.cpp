// `volscene render WORLD -o OUT` (SPEC §7): renders frames of a world to image files.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tools/cli.h"

namespace volscene {
namespace {

struct RenderCommandOptions {
  std::string world, out, depth;
  RenderSettings settings;
  int frames = 1;
  float orbit = 0.0f;
  double time = 0.0;
  bool stats = false;
};

// OUT may hold %d: each frame is written with its number.
std::string framePath(const std::string& pattern, int frame) {
  size_t at = pattern.find("%d");
  if (at == std::string::npos) return pattern;
  return pattern.substr(0, at) + std::to_string(frame) + pattern.substr(at + 2);
}

std::string methodsWhere(bool (*has)(RenderMethod)) {
  std::string names;
  for (RenderMethod m : renderMethods())
    if (has(m)) names += (names.empty() ? "" : ", ") + std::string(renderMethodName(m));
  return names;
}

// Why the options cannot be rendered, before anything is loaded; empty when they can.
std::string unusable(const RenderCommandOptions& o) {
  const std::string method(renderMethodName(o.settings.method));
  if (!o.depth.empty() && !methodWritesDepth(o.settings.method))
    return "--depth: " + method + " writes no depth image (" + methodsWhere(methodWritesDepth) +
           " do)";
  if (o.settings.preIntegrated && !methodHasPreIntegration(o.settings.method))
    return "--preintegrated: " + method + " has no pre-integration (" +
           methodsWhere(methodHasPreIntegration) + " have)";
  if (std::string error = checkImageOutput(framePath(o.out, 0), ImageContent::colour);
      !error.empty())
    return "-o " + error;
  if (!o.depth.empty())
    if (std::string error = checkImageOutput(framePath(o.depth, 0), ImageContent::depth);
        !error.empty())
      return "--depth " + error;
  return {};
}

int render(const CLI::App& command, RenderCommandOptions& o) {
  if (std::string error = unusable(o); !error.empty()) return usageError(command, error);
  RenderSettings& settings = o.settings;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto world = World::load(o.world);
  size_t reported = 0;
  auto report = [&] {
    const auto& all = world->diagnostics().all();
    for (; reported < all.size(); ++reported)
      std::fprintf(stderr, "%s\n", all[reported].str().c_str());
  };
  report();
  if (!world->ok()) return 1;
  if (std::string error = unknownViewpoint(*world, o.world, settings.traversal.viewpoint);
      !error.empty()) {
    std::fprintf(stderr, "volscene render: %s\n", error.c_str());
    return 1;
  }

  std::vector<double> frameMs;
  DepthImage depth;
  // Frame k shows world time T + k/30 s.
  constexpr double frameSeconds = 1.0 / 30.0;
  for (int frame = 0; frame < o.frames; ++frame) {
    const auto frameStart = frame == 0 ? start : Clock::now();
    std::string timeError = world->setTime(o.time + frameSeconds * frame);
    if (!timeError.empty()) {
      std::fprintf(stderr, "volscene render: %s\n", timeError.c_str());
      return 1;
    }
    settings.orbitDegrees = o.orbit * static_cast<float>(frame);
    settings.depth = o.depth.empty() ? nullptr : &depth;
    RenderResult result = world->render(settings);
    report();
    if (!result.error.empty()) {
      std::fprintf(stderr, "volscene render: %s\n", result.error.c_str());
      return 1;
    }
    if (frame == 0 && settings.method == RenderMethod::automatic)
      std::fprintf(stderr, "volscene render: method auto: %s (%s)\n",
                   std::string(renderMethodName(result.method)).c_str(),
                   result.methodReason.c_str());
    // Which GL it ran on, so that a user on a GPU machine sees whether they got the GPU.
    bool drewWithGl = result.method == RenderMethod::raycast ||
                      result.method == RenderMethod::slices3d ||
                      result.method == RenderMethod::slices2d;
    if (frame == 0 && drewWithGl && !world->glDescription().empty())
      std::fprintf(stderr, "volscene render: GL %s\n", world->glDescription().c_str());
    frameMs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - frameStart).count());
    bool every = o.out.find("%d") != std::string::npos;
    if (every || frame == o.frames - 1) {
      std::string error = writeImage(result.image, framePath(o.out, frame));
      if (error.empty() && !o.depth.empty())
        error = writeDepthImage(depth, framePath(o.depth, frame));
      if (!error.empty()) {
        std::fprintf(stderr, "volscene render: %s\n", error.c_str());
        return 1;
      }
    }
  }
  if (!world->ok()) return 1;
  if (o.frames > 1) {
    std::vector<double> rest(frameMs.begin() + 1, frameMs.end());
    std::nth_element(rest.begin(), rest.begin() + static_cast<long>(rest.size() / 2), rest.end());
    std::printf("frames %d first_ms %.1f median_ms %.1f\n", o.frames, frameMs[0],
                rest[rest.size() / 2]);
  }
  if (const GlStats* s = world->glStats(); o.stats && s)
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

}  // namespace

Subcommand addRenderCommand(CLI::App& top) {
  auto o = std::make_shared<RenderCommandOptions>();
  RenderSettings& s = o->settings;
  CLI::App* app = top.add_subcommand("render", "render frames of a world to image files");
  app->add_option("WORLD", o->world,
                  "the world file, or a volume file or DICOM folder opened as a world")
      ->required();
  app->add_option("-o,--output", o->out,
                  "image file, any format OpenImageIO writes (.png, .jpg, .tif, .exr...); "
                  "%d is replaced by the frame number and writes every frame")
      ->required()
      ->type_name("OUT");
  addSizeOption(*app, s.width, s.height);
  app->add_option("--viewpoint", s.traversal.viewpoint,
                  "the Viewpoint to bind: DEF name, description or index in file order")
      ->type_name("NAME|N");
  addMethodOption(*app, s.method, renderMethods());
  addStepOption(*app, s.step);
  app->add_flag("--preintegrated", s.preIntegrated,
                "pre-integrated classification (" + methodsWhere(methodHasPreIntegration) + ")");
  app->add_option("--time", o->time, "world time of the first frame, in seconds")
      ->type_name("T")
      ->check(CLI::NonNegativeNumber);
  CLI::Option* frames =
      app->add_option("--frames", o->frames,
                      "render N frames, world time advancing 1/30 s per frame; prints timings")
          ->type_name("N")
          ->check(CLI::PositiveNumber);
  app->add_option("--orbit", o->orbit, "turn the camera DEG degrees per frame about the world")
      ->type_name("DEG")
      ->needs(frames);
  app->add_option("--depth", o->depth,
                  "also write the eye-space depth of the first opaque hit (.exr, .tif; " +
                      methodsWhere(methodWritesDepth) + ")")
      ->type_name("OUT");
  app->add_option("--threads", s.threads, "worker threads of the CPU methods (0: all cores)")
      ->type_name("N")
      ->check(CLI::NonNegativeNumber);
  app->add_option_function<std::string>(
         "--platform",
         [&s](const std::string& name) {
           auto platform = gl::headlessPlatformFromName(name);
           if (!platform) throw CLI::ValidationError("--platform", "wants osmesa or egl");
           s.platform = *platform;
         },
         "where the GL methods get their context: osmesa or egl")
      ->type_name("P");
  app->add_option("--texture-budget", s.textureBudget,
                  "GL methods: voxel texture bytes per volume before it is paged (0: none)")
      ->type_name("BYTES");
  app->add_flag("--stats", o->stats, "print the GL renderer's upload counters");
  app->add_flag("--view-all", s.viewAll,
                "frame the scene's bounds along the default view direction instead of the "
                "bound Viewpoint");
  return {app, [app, o] { return render(*app, *o); }};
}

}  // namespace volscene
