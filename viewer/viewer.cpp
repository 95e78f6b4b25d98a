#include "viewer/viewer.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "render/image.h"
#include "viewer/transfer_editor.h"
#include "viewer/viewer_impl.h"

namespace volscene {
namespace {

constexpr double replayFrameSeconds = 1.0 / 30.0;
// The step stays coarse this long after the last wheel click.
constexpr double wheelInteractionSeconds = 0.25;

constexpr std::pair<int, std::string_view> keyNames[] = {
    {GLFW_KEY_W, "W"},
    {GLFW_KEY_A, "A"},
    {GLFW_KEY_S, "S"},
    {GLFW_KEY_D, "D"},
    {GLFW_KEY_Q, "Q"},
    {GLFW_KEY_E, "E"},
    {GLFW_KEY_H, "H"},
    {GLFW_KEY_N, "N"},
    {GLFW_KEY_UP, "Up"},
    {GLFW_KEY_DOWN, "Down"},
    {GLFW_KEY_LEFT, "Left"},
    {GLFW_KEY_RIGHT, "Right"},
    {GLFW_KEY_PAGE_UP, "PageUp"},
    {GLFW_KEY_PAGE_DOWN, "PageDown"},
    {GLFW_KEY_HOME, "Home"},
    {GLFW_KEY_F12, "F12"},
    {GLFW_KEY_ESCAPE, "Escape"},
};

constexpr std::string_view buttonNames[] = {"left", "middle", "right"};

double realSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Viewer::Impl& implOf(GLFWwindow* window) {
  return *static_cast<Viewer::Impl*>(glfwGetWindowUserPointer(window));
}

// The window's callbacks only queue events; the frame handles them in order, so live
// input, a replay and a recording go through the same code.
void onCursor(GLFWwindow* window, double x, double y) {
  InputEvent event;
  event.kind = InputEvent::Kind::move;
  event.x = static_cast<float>(x);
  event.y = static_cast<float>(y);
  implOf(window).queue(event);
}

void onButton(GLFWwindow* window, int button, int action, int) {
  Viewer::Impl& viewer = implOf(window);
  bool captured = viewer.imgui && ImGui::GetIO().WantCaptureMouse;
  if (button > GLFW_MOUSE_BUTTON_MIDDLE || (captured && action == GLFW_PRESS)) return;
  InputEvent event;
  event.kind = action == GLFW_PRESS ? InputEvent::Kind::press : InputEvent::Kind::release;
  // GLFW numbers left, right, middle.
  event.name = buttonNames[button == GLFW_MOUSE_BUTTON_LEFT    ? 0
                           : button == GLFW_MOUSE_BUTTON_RIGHT ? 2
                                                               : 1];
  viewer.queue(event);
}

void onScroll(GLFWwindow* window, double, double y) {
  Viewer::Impl& viewer = implOf(window);
  if (viewer.imgui && ImGui::GetIO().WantCaptureMouse) return;
  InputEvent event;
  event.kind = InputEvent::Kind::wheel;
  event.x = static_cast<float>(y);
  viewer.queue(event);
}

void onKey(GLFWwindow* window, int key, int, int action, int) {
  Viewer::Impl& viewer = implOf(window);
  if (action == GLFW_REPEAT || (viewer.imgui && ImGui::GetIO().WantCaptureKeyboard)) return;
  for (const auto& [code, name] : keyNames)
    if (code == key) {
      InputEvent event;
      event.kind = action == GLFW_PRESS ? InputEvent::Kind::keydown : InputEvent::Kind::keyup;
      event.name = name;
      viewer.queue(event);
    }
}

DragButton dragButtonOf(std::string_view name) {
  return name == "middle"  ? DragButton::middle
         : name == "right" ? DragButton::right
                           : DragButton::left;
}

}  // namespace

Viewer::Impl::~Impl() {
  // Reading cannot be cut short; a window closed while loading waits for it.
  if (loader.joinable()) loader.join();
  if (imgui) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (renderer && renderer->platform().makeCurrent()) {
    gl.DeleteFramebuffers(1, &nodeFramebuffer);
    gl.DeleteTextures(1, &nodeTexture);
  }
}

void Viewer::Impl::queue(InputEvent event) {
  // A replay owns the input: the window's pointer and keys would make it differ per run.
  if (!options.replay.empty()) return;
  pending.push_back(std::move(event));
}

bool Viewer::Impl::interacting() const {
  return navigating || sensorDragged || keys.any() || clock - lastWheel < wheelInteractionSeconds;
}

bool Viewer::Impl::inScene(glm::vec2 p) const {
  return p.x >= static_cast<float>(scene.x) && p.y >= static_cast<float>(scene.y) &&
         p.x < static_cast<float>(scene.x + scene.width) &&
         p.y < static_cast<float>(scene.y + scene.height);
}

PointerInput Viewer::Impl::ray(bool buttonDown) const {
  PointerInput input = pointerRay(navigator.camera(), pointer - glm::vec2(scene.x, scene.y),
                                  {scene.width, scene.height});
  input.buttonDown = buttonDown;
  return input;
}

void Viewer::Impl::handle(InputEvent event) {
  // Recorded to the tenth of a millisecond: the frame clock's sums are not worth more.
  event.time = std::round(clock * 1e4) / 1e4;
  // A `set` is recorded by edit(), which the panel's widgets call too.
  if (record.is_open() && event.kind != InputEvent::Kind::set)
    record << formatInputEvent(event) << '\n';
  using K = InputEvent::Kind;
  switch (event.kind) {
    case K::move: {
      glm::vec2 delta = glm::vec2(event.x, event.y) - pointer;
      pointer = {event.x, event.y};
      if (navigating) {
        navigator.drag(delta, navigationButton, static_cast<float>(scene.height));
      } else if (sensorDragged || inScene(pointer)) {
        world.pointer(ray(sensorDragged));
      }
      return;
    }
    case K::press:
      if (!inScene(pointer) || navigating || sensorDragged) return;
      if (event.name == "left") {
        // A pointing sensor under the pointer takes the drag; else navigation does.
        world.pointer(ray(true));
        if (world.events().sensorActive()) {
          sensorDragged = true;
          return;
        }
      }
      navigating = true;
      navigationButton = dragButtonOf(event.name);
      pressedAt = pointer;
      return;
    case K::release:
      if (sensorDragged && event.name == "left") {
        world.pointer(ray(false));
        sensorDragged = false;
      } else if (navigating && dragButtonOf(event.name) == navigationButton) {
        navigating = false;
        // A click that did not drag selects what it points at.
        if (navigationButton == DragButton::left && glm::distance(pointer, pressedAt) < 3.0f)
          selectAtPointer();
      }
      return;
    case K::wheel:
      if (!inScene(pointer)) return;
      navigator.wheel(event.x);
      lastWheel = clock;
      return;
    case K::keydown:
    case K::keyup:
      key(event.name, event.kind == K::keydown);
      return;
    case K::select: {
      auto found = world.scene().namedNodes.find(event.name);
      if (found == world.scene().namedNodes.end()) {
        diagnostics.error({}, "select: no node DEF'd as \"" + event.name + "\"");
        return;
      }
      select(found->second);
      return;
    }
    case K::set: {
      auto found = world.scene().namedNodes.find(event.name);
      int index = found == world.scene().namedNodes.end()
                      ? -1
                      : found->second->type().findField(event.field);
      if (index < 0) {
        diagnostics.error({}, "set: no field " + event.name + "." + event.field);
        return;
      }
      FieldType type = found->second->type().fields[static_cast<size_t>(index)].type;
      auto value = parseFieldValueText(event.value, type);
      if (!value) {
        diagnostics.error({}, "set " + event.name + "." + event.field + ": \"" + event.value +
                                  "\" is no " + std::string(fieldTypeName(type)));
        return;
      }
      edit(*found->second, event.field, *value);
      return;
    }
    case K::screenshot:
      screenshotRequest = event.name;
      return;
    case K::close:
      glfwSetWindowShouldClose(window, GLFW_TRUE);
      return;
  }
}

void Viewer::Impl::key(const std::string& name, bool down) {
  float held = down ? 1.0f : 0.0f;
  if (name == "W" || name == "Up") keys.forward = held;
  if (name == "S" || name == "Down") keys.backward = held;
  if (name == "A") keys.left = held;
  if (name == "D") keys.right = held;
  if (name == "Left") keys.turnLeft = held;
  if (name == "Right") keys.turnRight = held;
  if (name == "E") keys.up = held;
  if (name == "Q") keys.down = held;
  if (!down) return;
  int current = 0;
  for (size_t i = 0; i < viewpoints.size(); ++i)
    if (viewpoints[i].node == boundViewpoint) current = static_cast<int>(i);
  int count = static_cast<int>(viewpoints.size());
  if (name == "PageDown") bindViewpoint(cycleIndex(current, count, 1));
  if (name == "PageUp") bindViewpoint(cycleIndex(current, count, -1));
  if (name == "Home") resetNavigation();
  if (name == "H") navigator.toggleHeadlight();
  if (name == "N") navigator.nextMode();
  if (name == "F12") screenshotRequest = "volscene-" + std::to_string(frameCount) + ".png";
  if (name == "Escape") glfwSetWindowShouldClose(window, GLFW_TRUE);
}

void Viewer::Impl::select(Node* node) {
  selected = node;
  nodeDirty = true;
  shown = node;
  transferNode = node ? transferFunctionOf(*node) : nullptr;
  histogram.clear();
  activePoint = -1;
  if (!transferNode) return;
  Node* shape = shapeUsing(world.scene(), *transferNode);
  if (!shape) return;
  shown = shape;
  RenderList list = world.renderListOf(*shape, {});
  if (!list.volumes.empty() && list.volumes[0].data)
    histogram = valueHistogram(*list.volumes[0].data, list.volumes[0].valueRange, 128);
}

void Viewer::Impl::selectAtPointer() {
  // The world's pick with threshold 0: a volume is selected anywhere in its box, so a
  // faint one (or one seen through its empty bore) can still be chosen.
  PointerInput input = ray(false);
  PickOptions anywhere = world.pickOptions();
  anywhere.opacityThreshold = 0.0f;
  std::optional<PickResult> hit = world.pick(input.origin, input.direction, anywhere);
  // The render list hands out const nodes of this (mutable) world's scene.
  if (hit && hit->node) select(const_cast<Node*>(hit->node));
}

void Viewer::Impl::edit(Node& node, const std::string& field, const FieldValue& value) {
  std::string error = world.events().sendEvent(node, field, value);
  if (!error.empty()) {
    diagnostics.error({}, error);
    return;
  }
  int index = node.type().findField(field);
  auto text = index < 0
                  ? std::nullopt
                  : fieldValueText(value, node.type().fields[static_cast<size_t>(index)].type);
  if (record.is_open() && text && !node.name().empty()) {
    InputEvent event;
    event.time = std::round(clock * 1e4) / 1e4;
    event.kind = InputEvent::Kind::set;
    event.name = node.name();
    event.field = field;
    event.value = *text;
    record << formatInputEvent(event) << '\n';
  }
}

void Viewer::Impl::bindViewpoint(int index) {
  if (index < 0 || index >= static_cast<int>(viewpoints.size())) return;
  // Through the event runtime, so the bind stack, isBound and bindTime are the world's;
  // listViewpoints hands out const nodes of this (mutable) world's scene.
  Node& node = const_cast<Node&>(*viewpoints[static_cast<size_t>(index)].node);
  world.events().sendEvent(node, "set_bind", true);
}

void Viewer::Impl::resetNavigation() {
  RenderList list = world.renderList({}, scene.width, scene.height);
  Bounds box = list.bounds();
  glm::vec3 centre = box.empty() ? glm::vec3(0.0f) : box.centre();
  boundViewpoint = world.events().bound("Viewpoint");
  if (boundViewpoint) centre = centreOfRotation(*boundViewpoint, list.camera, centre);
  // Without a bound Viewpoint the default camera may sit inside the scene (a volume in
  // millimetres): Home frames the scene's bounds along the default view direction.
  Camera start = list.camera;
  if ((options.viewAll || !boundViewpoint) && !box.empty())
    start = frameBounds(box, list.camera.fieldOfView);
  navigator.reset(start, centre, navigationInfoOf(world.events().bound("NavigationInfo")));
  sceneDirty = true;
}

void Viewer::Impl::layout() {
  glm::ivec2 size(0);
  glfwGetFramebufferSize(window, &size.x, &size.y);
  size = glm::max(size, glm::ivec2(1));
  if (size == windowSize) return;
  windowSize = size;
  panelWidth = std::clamp(size.x * 7 / 20, std::min(260, size.x / 2), 420);
  scene = {0, 0, std::max(1, size.x - panelWidth), size.y};
  renderer->resizeFrame(scene.width, scene.height);
  sceneDirty = true;
  nodeDirty = selected != nullptr;
}

void Viewer::Impl::drawNodeView() {
  nodeDirty = false;
  if (!shown) return;
  int side = std::max(16, panelWidth - 24);
  if (side != nodeSide) {
    gl.DeleteFramebuffers(1, &nodeFramebuffer);
    gl.DeleteTextures(1, &nodeTexture);
    gl.CreateTextures(GL_TEXTURE_2D, 1, &nodeTexture);
    gl.TextureStorage2D(nodeTexture, 1, GL_RGBA8, side, side);
    gl.TextureParameteri(nodeTexture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(nodeTexture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.CreateFramebuffers(1, &nodeFramebuffer);
    gl.NamedFramebufferTexture(nodeFramebuffer, GL_COLOR_ATTACHMENT0, nodeTexture, 0);
    nodeSide = side;
  }
  RenderList list = world.renderListOf(*shown, {});
  nodeSurfaces = list.surfaces.size();
  nodeVolumes = list.volumes.size();
  list.camera = frameBounds(list.bounds(), 0.8f);
  std::erase_if(list.lights, [](const Light& light) { return light.headlight; });
  Light headlight;
  headlight.headlight = true;
  list.lights.push_back(headlight);
  // Drawn at the scene's size; its centre square (the field of view spans the smaller
  // side) is the node's picture.
  renderer->draw(list, options.render, diagnostics);
  int square = std::min(scene.width, scene.height);
  renderer->blitInto({(scene.width - square) / 2, (scene.height - square) / 2, square, square},
                     {0, 0, side, side}, nodeFramebuffer);
  sceneDirty = true;
}

void Viewer::Impl::drawScene() {
  bool moving = interacting();
  uint64_t events = world.events().eventCount();
  GlRenderOptions render = options.render;
  if (moving) render.step *= options.interactionCoarsening;
  const Camera& camera = navigator.camera();
  bool changed =
      sceneDirty || moving != drewInteracting || events != drawnEvents ||
      camera.position != drawnCamera.position || camera.orientation != drawnCamera.orientation ||
      navigator.headlight() != drawnHeadlight || render.method != drawnRender.method ||
      render.step != drawnRender.step || render.preIntegrated != drawnRender.preIntegrated;
  if (!changed) return;
  TraversalOptions traversal;
  traversal.interacting = moving;
  traversal.userCamera = &camera;
  double start = realSeconds();
  sceneList = world.renderList(traversal, scene.width, scene.height);
  navigator.apply(sceneList);
  renderer->draw(sceneList, render, diagnostics);
  renderer->finish();
  frameTimes.push_back({static_cast<float>((realSeconds() - start) * 1000.0), moving});
  allFrameTimes.push_back(frameTimes.back());
  if (frameTimes.size() > 240) frameTimes.erase(frameTimes.begin());
  sceneDirty = false;
  drewInteracting = moving;
  // Events the traversal itself caused (LOD level_changed) do not ask for another frame.
  drawnEvents = world.events().eventCount();
  drawnCamera = camera;
  drawnHeadlight = navigator.headlight();
  drawnRender = render;
  // A sensor or LOD reacting to this frame may change the picture the next one shows.
  if (drawnEvents != events) nodeDirty = nodeDirty || selected != nullptr;
}

void Viewer::Impl::writeScreenshot(const std::string& path) {
  RgbaImage image(windowSize.x, windowSize.y);
  std::vector<unsigned char> pixels(static_cast<size_t>(windowSize.x) * windowSize.y * 4);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, windowSize.x, windowSize.y, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  // GL rows run from the bottom.
  for (int y = 0; y < windowSize.y; ++y)
    for (int x = 0; x < windowSize.x; ++x) {
      const unsigned char* p =
          &pixels[(static_cast<size_t>(windowSize.y - 1 - y) * windowSize.x + x) * 4];
      image.at(x, y) = glm::vec4(p[0], p[1], p[2], 255.0f) / 255.0f;
    }
  std::string error = writeImage(image, path);
  if (!error.empty()) {
    diagnostics.error({}, "screenshot: " + error);
    failed = true;
  }
}

std::unique_ptr<Viewer> Viewer::open(World& world, const ViewerOptions& options,
                                     Diagnostics& diagnostics) {
  auto impl = std::make_unique<Impl>(world, options);
  Impl& m = *impl;
  m.renderer = GlRenderer::createWindow(options.width, options.height, options.visible,
                                        "volscene view " + world.scene().url, diagnostics);
  if (!m.renderer) return nullptr;
  m.renderer->platform().makeCurrent();
  m.window = glfwGetCurrentContext();
  std::string missing = m.gl.load(m.renderer->platform().procAddress());
  if (!missing.empty()) {
    diagnostics.error({}, "GL: no " + missing + " in this context");
    return nullptr;
  }
  if (!options.record.empty()) {
    m.record.open(options.record, std::ios::binary);
    if (!m.record) {
      diagnostics.error({}, options.record + ": cannot be written");
      return nullptr;
    }
    m.record << "# volscene view input: seconds, then the event\n";
  }
  glfwSetWindowUserPointer(m.window, &m);
  glfwSetCursorPosCallback(m.window, onCursor);
  glfwSetMouseButtonCallback(m.window, onButton);
  glfwSetScrollCallback(m.window, onScroll);
  glfwSetKeyCallback(m.window, onKey);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  // The backend chains to the callbacks above.
  ImGui_ImplGlfw_InitForOpenGL(m.window, true);
  ImGui_ImplOpenGL3_Init("#version 450");
  m.imgui = true;
  m.viewpoints = listViewpoints(world.scene());
  m.layout();
  m.lastRealTime = m.loadStart = realSeconds();
  if (!options.viewpoint.empty()) {
    // By DEF name, description or file-order index, as `render --viewpoint` reads it.
    int found = -1;
    for (size_t i = 0; i < m.viewpoints.size(); ++i)
      if (m.viewpoints[i].name == options.viewpoint ||
          m.viewpoints[i].description == options.viewpoint ||
          std::to_string(i) == options.viewpoint)
        found = static_cast<int>(i);
    if (found < 0) {
      diagnostics.error({}, "no Viewpoint named \"" + options.viewpoint + "\"");
      return nullptr;
    }
    m.bindViewpoint(found);
  }
  glm::ivec2 size(m.scene.width, m.scene.height);
  m.world.setReadProgress([&m](const std::string&, double share) { m.loadShare = share; });
  m.loader = std::thread([&m, size] {
    m.world.renderList({}, size.x, size.y);
    m.loadDone = true;
  });
  return std::unique_ptr<Viewer>(new Viewer(std::move(impl)));
}

Viewer::Viewer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Viewer::~Viewer() = default;

bool Viewer::frame() {
  Impl& m = *impl_;
  glfwPollEvents();
  if (glfwWindowShouldClose(m.window)) return false;
  m.renderer->platform().makeCurrent();
  if (m.loading && m.showLoading()) return true;
  double now = realSeconds();
  double seconds =
      m.options.replay.empty() ? std::min(now - m.lastRealTime, 0.1) : replayFrameSeconds;
  m.lastRealTime = now;
  m.layout();
  if (m.options.replay.empty()) {
    std::vector<InputEvent> events = std::exchange(m.pending, {});
    for (InputEvent& event : events) m.handle(std::move(event));
  } else {
    // Events up to this frame's time, with a little slack for times written in decimals.
    while (m.replayNext < m.options.replay.size() &&
           m.options.replay[m.replayNext].time <= m.clock + 1e-9)
      m.handle(m.options.replay[m.replayNext++]);
  }
  if (m.keys.any()) m.navigator.move(m.keys, static_cast<float>(seconds));
  m.world.advanceTime(seconds);
  // A Viewpoint bound by an event (or PageUp/PageDown) moves the camera there.
  if (m.world.events().bound("Viewpoint") != m.boundViewpoint) m.resetNavigation();
  if (m.nodeDirty && !m.interacting()) m.drawNodeView();
  m.drawScene();

  m.gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  float clear[] = {0.1f, 0.1f, 0.1f, 1.0f};
  m.gl.ClearNamedFramebufferfv(0, GL_COLOR, 0, clear);
  // GL counts rows from the bottom; the scene sits at the window's top left.
  const ViewportRect& s = m.scene;
  m.renderer->blitInto({0, 0, s.width, s.height},
                       {s.x, m.windowSize.y - s.y - s.height, s.width, s.height});
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  drawPanel(m);
  ImGui::Render();
  m.gl.Viewport(0, 0, m.windowSize.x, m.windowSize.y);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

  ++m.frameCount;
  if (!m.options.screenshot.empty() &&
      m.frameCount == static_cast<uint64_t>(std::max(1, m.options.screenshotAfter))) {
    m.writeScreenshot(m.options.screenshot);
    glfwSetWindowShouldClose(m.window, GLFW_TRUE);
  }
  if (!m.screenshotRequest.empty()) m.writeScreenshot(std::exchange(m.screenshotRequest, {}));
  glfwSwapBuffers(m.window);
  // Replayed frames keep exact multiples of the frame time, so event times compare exactly.
  m.clock = m.options.replay.empty() ? m.clock + seconds
                                     : static_cast<double>(m.frameCount) * replayFrameSeconds;
  return !glfwWindowShouldClose(m.window);
}

bool Viewer::Impl::showLoading() {
  pending.clear();
  if (loadDone) {
    loader.join();
    world.setReadProgress(nullptr);
    loading = false;
    resetNavigation();
    lastRealTime = realSeconds();
    return false;
  }
  layout();
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  float clear[] = {0.1f, 0.1f, 0.1f, 1.0f};
  gl.ClearNamedFramebufferfv(0, GL_COLOR, 0, clear);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  ImGui::SetNextWindowPos(
      ImVec2(static_cast<float>(windowSize.x) * 0.5f, static_cast<float>(windowSize.y) * 0.5f),
      ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::Begin("loading", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove);
  double seconds = realSeconds() - loadStart;
  ImGui::Text("Reading the volumes of %s", world.scene().url.c_str());
  // The readers report the share of the current file read; before the first report the
  // bar sweeps to show the window is alive.
  const double share = loadShare.load();
  float filled =
      share >= 0.0 ? static_cast<float>(share) : static_cast<float>(std::fmod(seconds, 2.0) / 2.0);
  char label[48];
  if (share >= 0.0)
    std::snprintf(label, sizeof label, "%.0f %%  %.1f s", share * 100.0, seconds);
  else
    std::snprintf(label, sizeof label, "%.1f s", seconds);
  ImGui::ProgressBar(filled, ImVec2(320.0f, 0.0f), label);
  ImGui::End();
  ImGui::Render();
  gl.Viewport(0, 0, windowSize.x, windowSize.y);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  glfwSwapBuffers(window);
  // Polls at a modest rate: the reading thread wants the cores.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  return true;
}

int Viewer::run() {
  while (frame()) {
  }
  return impl_->failed ? 1 : 0;
}

uint64_t Viewer::frames() const {
  return impl_->frameCount;
}
const Navigator& Viewer::navigator() const {
  return impl_->navigator;
}
const Node* Viewer::selected() const {
  return impl_->selected;
}
ViewportRect Viewer::sceneViewport() const {
  return impl_->scene;
}
ViewerTimings Viewer::timings() const {
  std::vector<double> interacting, full;
  for (const Impl::FrameTime& t : impl_->allFrameTimes)
    (t.interacting ? interacting : full).push_back(t.ms);
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  ViewerTimings out;
  out.interactingDraws = static_cast<int>(interacting.size());
  out.fullDraws = static_cast<int>(full.size());
  out.interactingMedianMs = median(interacting);
  out.fullMedianMs = median(full);
  return out;
}

const Diagnostics& Viewer::diagnostics() const {
  return impl_->diagnostics;
}

}  // namespace volscene
