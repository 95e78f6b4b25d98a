// `volscene view WORLD [--method M] [--step S] [--size WxH] [--viewpoint NAME|N]
//  [--screenshot FILE [--after N]] [--replay FILE] [--record FILE] [--view-all]` (SPEC §7);
// WORLD may be a volume file or a DICOM folder, opened as the world built around it.
#include <cstdio>
#include <string>
#include <string_view>

#include "render/world.h"
#include "tools/args.h"
#include "tools/commands.h"
#ifdef VOLSCENE_HAVE_VIEWER
#include "viewer/viewer.h"
#endif

namespace volscene {

#ifdef VOLSCENE_HAVE_VIEWER
namespace {

int usage(const std::string& message) {
  std::fprintf(stderr,
               "volscene view: %s\nusage: volscene view WORLD [--method raycast|slices3d|slices2d] "
               "[--step S] [--size WxH] [--viewpoint NAME|N] [--screenshot FILE [--after N]] "
               "[--replay FILE] [--record FILE] [--view-all]\n",
               message.c_str());
  return 2;
}

}  // namespace

int runView(int argc, char** argv) {
  std::string worldPath;
  ViewerOptions options;
  for (int i = 0; i < argc; ++i) {
    std::string_view arg = argv[i];
    std::string_view value = i + 1 < argc ? argv[i + 1] : "";
    if (arg == "--view-all") {  // the one switch without a value
      options.viewAll = true;
      continue;
    }
    if (arg.starts_with("--")) {
      if (i + 1 >= argc) return usage("missing value after " + std::string(arg));
      ++i;
    }
    if (arg == "--method") {
      auto method = renderMethodFromName(value);
      if (method == RenderMethod::raycast)
        options.render.method = GlMethod::raycast;
      else if (method == RenderMethod::slices3d)
        options.render.method = GlMethod::slices3d;
      else if (method == RenderMethod::slices2d)
        options.render.method = GlMethod::slices2d;
      else
        return usage("the viewer draws with the GL methods: raycast, slices3d, slices2d");
    } else if (arg == "--step") {
      if (!parseNumber(value, options.render.step) || !(options.render.step > 0.0f))
        return usage("--step wants a positive number");
    } else if (arg == "--size") {
      if (!parseSize(value, options.width, options.height)) return usage("--size wants WxH");
    } else if (arg == "--viewpoint") {
      options.viewpoint = value;
    } else if (arg == "--screenshot") {
      options.screenshot = value;
    } else if (arg == "--after") {
      if (!parseNumber(value, options.screenshotAfter) || options.screenshotAfter < 1)
        return usage("--after wants a frame count >= 1");
    } else if (arg == "--replay") {
      InputScript script = readInputScript(std::string(value));
      if (!script.error.empty()) return usage(script.error);
      options.replay = std::move(script.events);
    } else if (arg == "--record") {
      options.record = value;
    } else if (arg.starts_with("-")) {
      return usage("unknown option " + std::string(arg));
    } else if (worldPath.empty()) {
      worldPath = arg;
    } else {
      return usage("unexpected argument " + std::string(arg));
    }
  }
  if (worldPath.empty()) return usage("WORLD is required");
  auto world = World::load(worldPath);
  for (const auto& d : world->diagnostics().all()) std::fprintf(stderr, "%s\n", d.str().c_str());
  if (!world->ok()) return 1;
  Diagnostics diagnostics;
  auto viewer = Viewer::open(*world, options, diagnostics);
  if (!viewer) {
    std::fprintf(stderr, "volscene view: %s\n", diagnostics.str().c_str());
    return 1;
  }
  int status = viewer->run();
  for (const auto& d : viewer->diagnostics().all()) std::fprintf(stderr, "%s\n", d.str().c_str());
  ViewerTimings t = viewer->timings();
  std::printf(
      "frames %llu draws %d full_median_ms %.1f interacting %d interacting_median_ms %.1f\n",
      static_cast<unsigned long long>(viewer->frames()), t.fullDraws, t.fullMedianMs,
      t.interactingDraws, t.interactingMedianMs);
  return viewer->diagnostics().hasErrors() ? 1 : status;
}

#else

int runView(int, char**) {
  std::fprintf(stderr,
               "volscene view: this volscene was built without the viewer; it needs GLFW "
               "(libglfw3-dev) and Dear ImGui (libimgui-dev) when CMake runs\n");
  return 1;
}

#endif

}  // namespace volscene
