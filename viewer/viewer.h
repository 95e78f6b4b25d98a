#pragma once
// The interactive viewer of `volscene view`: one GLFW window with three viewports (the
// scene, the selected node alone, and a Dear ImGui panel with the node tree, the selected
// node's fields, the rendering switches, the frame-time graph and memory), navigation as
// the bound NavigationInfo asks, pointing sensors, and input that can be recorded and
// replayed.
#include <memory>
#include <string>

#include "render/world.h"
#include "runtime/navigation.h"
#include "viewer/input_script.h"

namespace volscene {

/// How the viewer starts.
struct ViewerOptions {
  /// Window size in pixels.
  int width = 1100;
  int height = 640;
  /// The method, step and pre-integration of full-quality frames.
  GlRenderOptions render;
  /// While the user navigates or drags a sensor, the step is this many times coarser.
  float interactionCoarsening = 2.0f;
  /// The Viewpoint to bind first: its DEF name, description or file-order index.
  std::string viewpoint;
  /// Start (and Home) framing the scene's bounds along the default view direction even
  /// where a Viewpoint is bound (`--view-all`).
  bool viewAll = false;
  /// Write the window to this file after `screenshotAfter` frames, then close.
  std::string screenshot;
  int screenshotAfter = 1;
  /// Play these events (the pointer and keys of the window are then ignored); world and
  /// navigation time run 1/30 s a frame, so a replay is the same on every machine.
  std::vector<InputEvent> replay;
  /// Write every event handled to this file.
  std::string record;
  /// False: the window stays hidden (tests).
  bool visible = true;
};

/// Where a viewport lies in the window, in pixels from the top left.
struct ViewportRect {
  int x = 0, y = 0, width = 0, height = 0;
};

/// The scene viewport's draw times so far (each includes building the render list and
/// waiting for the GL), split by interaction frames and full-quality ones.
struct ViewerTimings {
  int interactingDraws = 0, fullDraws = 0;
  double interactingMedianMs = 0.0, fullMedianMs = 0.0;
};

/// An open viewer window on a world (which must outlive it).
class Viewer {
 public:
  /// Opens the window and the GL context; null with an error in `diagnostics` when there
  /// is no display or no OpenGL 4.5 core context.
  static std::unique_ptr<Viewer> open(World& world, const ViewerOptions& options,
                                      Diagnostics& diagnostics);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;
  /// Handles input, advances time and draws one frame; false once the window is to close.
  bool frame();
  /// Runs frames until the window closes; 0, or 1 when a screenshot or the record file
  /// could not be written.
  int run();
  /// Frames drawn so far.
  uint64_t frames() const;
  const Navigator& navigator() const;
  /// The node the inspector shows, or null.
  const Node* selected() const;
  /// The scene's viewport in the window.
  ViewportRect sceneViewport() const;
  ViewerTimings timings() const;
  /// Errors met while running (a script's bad `set`, a file not written).
  const Diagnostics& diagnostics() const;
  /// The viewer's state (viewer/viewer_impl.h), shared by its own sources.
  struct Impl;

 private:
  explicit Viewer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace volscene
