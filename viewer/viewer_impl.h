#pragma once
// The viewer's state, shared by the frame loop (viewer.cpp) and the ImGui panel
// (panel.cpp). Not installed: only the viewer's own sources include it.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <atomic>
#include <fstream>
#include <thread>
#include <vector>

#include "render/gl/gl_functions.h"
#include "viewer/viewer.h"

namespace volscene {

struct Viewer::Impl {
  Impl(World& w, const ViewerOptions& o) : world(w), options(o) {}
  ~Impl();

  World& world;
  ViewerOptions options;
  Diagnostics diagnostics;
  std::unique_ptr<GlRenderer> renderer;
  GLFWwindow* window = nullptr;
  gl::Functions gl;
  bool imgui = false;

  // The first frame's volumes are read on this thread while the window shows progress;
  // nothing else touches the world until it is done.
  std::thread loader;
  std::atomic<bool> loadDone{false};
  /// The share of the volume file being read, from the reader's progress (-1: none yet).
  std::atomic<double> loadShare{-1.0};
  bool loading = true;
  double loadStart = 0.0;

  // Navigation and the viewpoints it starts from.
  Navigator navigator;
  const Node* boundViewpoint = nullptr;
  std::vector<ViewpointInfo> viewpoints;

  // Input: events from the window's callbacks wait here for the next frame.
  std::vector<InputEvent> pending;
  size_t replayNext = 0;
  std::ofstream record;
  glm::vec2 pointer{0.0f};
  glm::vec2 pressedAt{0.0f};
  bool navigating = false;
  DragButton navigationButton = DragButton::left;
  bool sensorDragged = false;
  MoveKeys keys;
  double lastWheel = -1e9;

  // Time: seconds since the window opened (1/30 s a frame when replaying).
  double clock = 0.0;
  double lastRealTime = 0.0;
  uint64_t frameCount = 0;

  // Layout, in framebuffer pixels from the top left.
  glm::ivec2 windowSize{0};
  ViewportRect scene;
  int panelWidth = 0;

  // What the scene viewport shows and when it must be drawn again.
  RenderList sceneList;
  bool sceneDirty = true;
  bool drewInteracting = false;
  uint64_t drawnEvents = ~uint64_t{0};
  Camera drawnCamera;
  bool drawnHeadlight = true;
  GlRenderOptions drawnRender;

  // The selected node alone, drawn into its own texture.
  Node* selected = nullptr;
  bool nodeDirty = false;
  uint32_t nodeTexture = 0, nodeFramebuffer = 0;
  int nodeSide = 0;
  size_t nodeVolumes = 0, nodeSurfaces = 0;
  // The transfer function of the selection, and the histogram of the volume it classifies.
  Node* transferNode = nullptr;
  /// What the node view draws: the selection, or for a transfer function the Shape it
  /// classifies.
  Node* shown = nullptr;
  std::vector<float> histogram;
  int activePoint = -1;

  // Frame times of the scene's draws (ms), and whether each one was an interaction frame.
  struct FrameTime {
    float ms = 0.0f;
    bool interacting = false;
  };
  /// The graph's last 240 draws, and every draw for timings().
  std::vector<FrameTime> frameTimes, allFrameTimes;
  std::string screenshotRequest;
  bool failed = false;

  bool interacting() const;
  void handle(InputEvent event);
  void key(const std::string& name, bool down);
  void select(Node* node);
  /// Selects the Shape under the pointer: the nearest surface or volume box it meets.
  void selectAtPointer();
  /// Sends a value through the event runtime, as sendEvent does, and records it.
  void edit(Node& node, const std::string& field, const FieldValue& value);
  void bindViewpoint(int index);
  void resetNavigation();
  void layout();
  void drawNodeView();
  void drawScene();
  void writeScreenshot(const std::string& path);
  PointerInput ray(bool buttonDown) const;
  bool inScene(glm::vec2 p) const;
  void queue(InputEvent event);
  /// One frame of the loading screen; false once loading has finished (and was joined).
  bool showLoading();
};

/// Draws the ImGui panel at the right of the window.
void drawPanel(Viewer::Impl& viewer);

}  // namespace volscene
