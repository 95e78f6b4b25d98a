// `volscene view WORLD` (SPEC §7): the interactive window. Its options parse the same in a
// build without the viewer, which then says what it lacks.
#include <cstdio>
#include <memory>
#include <string>

#include "tools/cli.h"
#ifdef VOLSCENE_HAVE_VIEWER
#include "viewer/viewer.h"
#endif

namespace volscene {
namespace {

struct ViewCommandOptions {
  std::string world;
  RenderMethod method = RenderMethod::raycast;
  float step = 1.0f;
  bool preIntegrated = false;
  int width = 1100, height = 640;
  std::string viewpoint, screenshot, replay, record;
  int screenshotAfter = 1;
  bool viewAll = false;
};

#ifdef VOLSCENE_HAVE_VIEWER

int view(const CLI::App& command, const ViewCommandOptions& o) {
  ViewerOptions options;
  options.render.method = o.method == RenderMethod::slices3d   ? GlMethod::slices3d
                          : o.method == RenderMethod::slices2d ? GlMethod::slices2d
                                                               : GlMethod::raycast;
  options.render.step = o.step;
  options.render.preIntegrated = o.preIntegrated;
  options.width = o.width;
  options.height = o.height;
  options.viewpoint = o.viewpoint;
  options.screenshot = o.screenshot;
  options.screenshotAfter = o.screenshotAfter;
  options.record = o.record;
  options.viewAll = o.viewAll;
  if (!o.screenshot.empty())
    if (std::string error = checkImageOutput(o.screenshot, ImageContent::colour); !error.empty())
      return usageError(command, "--screenshot " + error);
  if (!o.replay.empty()) {
    InputScript script = readInputScript(o.replay);
    if (!script.error.empty()) return usageError(command, script.error);
    options.replay = std::move(script.events);
  }
  auto world = World::load(o.world);
  for (const auto& d : world->diagnostics().all()) std::fprintf(stderr, "%s\n", d.str().c_str());
  if (!world->ok()) return 1;
  if (std::string error = unknownViewpoint(*world, o.world, o.viewpoint); !error.empty()) {
    std::fprintf(stderr, "volscene view: %s\n", error.c_str());
    return 1;
  }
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

int view(const CLI::App&, const ViewCommandOptions&) {
  std::fprintf(stderr,
               "volscene view: this volscene was built without the viewer; it needs GLFW "
               "(libglfw3-dev) and Dear ImGui (libimgui-dev) when CMake runs\n");
  return 1;
}

#endif

}  // namespace

Subcommand addViewCommand(CLI::App& top) {
  auto o = std::make_shared<ViewCommandOptions>();
  CLI::App* app = top.add_subcommand("view", "show a world in a window: navigation, inspector");
  app->add_option("WORLD", o->world,
                  "the world file, or a volume file or DICOM folder opened as a world")
      ->required();
  addMethodOption(*app, o->method,
                  {RenderMethod::raycast, RenderMethod::slices3d, RenderMethod::slices2d});
  addStepOption(*app, o->step);
  app->add_flag("--preintegrated", o->preIntegrated, "pre-integrated classification");
  app->add_flag("--view-all", o->viewAll,
                "start (and Home) framing the scene's bounds along the default view direction");
  addSizeOption(*app, o->width, o->height);
  app->add_option("--viewpoint", o->viewpoint,
                  "the Viewpoint to bind first: DEF name, description or index in file order")
      ->type_name("NAME|N");
  CLI::Option* screenshot =
      app->add_option("--screenshot", o->screenshot, "write the window to FILE, then close")
          ->type_name("FILE");
  app->add_option("--after", o->screenshotAfter, "take the screenshot after N frames")
      ->type_name("N")
      ->check(CLI::PositiveNumber)
      ->needs(screenshot);
  app->add_option("--replay", o->replay, "play the input events of FILE (see --record)")
      ->type_name("FILE");
  app->add_option("--record", o->record, "write every input event handled to FILE")
      ->type_name("FILE");
  return {app, [app, o] { return view(*app, *o); }};
}

}  // namespace volscene
