#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/scene.h"
#include "parser/diagnostics.h"
#include "parser/parser.h"
#include "render/cpu/cpu_raycast.h"
#include "render/cpu/reference.h"
#include "render/cpu/shearwarp.h"
#include "render/gl/gl_renderer.h"
#include "render/image.h"
#include "runtime/events.h"
#include "runtime/traversal.h"
#include "runtime/volume_cache.h"

namespace volscene {

/// The rendering methods of SPEC §6; `automatic` ("auto") stands for the one chooseMethod
/// picks for the GL at hand.
enum class RenderMethod {
  reference,
  raycast,
  slices3d,
  slices2d,
  shearwarp,
  cpuraycast,
  automatic
};

std::string_view renderMethodName(RenderMethod method);
std::optional<RenderMethod> renderMethodFromName(std::string_view name);
/// Every method, in SPEC §6 order.
std::vector<RenderMethod> renderMethods();
/// Whether `method` fills RenderSettings::depth.
bool methodWritesDepth(RenderMethod method);
/// Whether `method` has pre-integrated classification (RenderSettings::preIntegrated).
bool methodHasPreIntegration(RenderMethod method);

/// The method `auto` stands for, and why.
struct MethodChoice {
  RenderMethod method = RenderMethod::cpuraycast;
  std::string reason;
};
/// `auto`'s choice (SPEC §6) for the GL context whose GL_RENDERER is `glRenderer`: GL ray
/// casting on a hardware GPU, cpuraycast on a software rasteriser (llvmpipe, softpipe,
/// swrast) or, `glRenderer` empty, without GL (`noGl` says why).
MethodChoice chooseMethod(std::string_view glRenderer, std::string_view noGl = {});

/// How one frame is rendered.
struct RenderSettings {
  int width = 512;
  int height = 512;
  RenderMethod method = RenderMethod::automatic;
  /// Sample step in units of the smallest voxel spacing (SPEC §6).
  float step = 1.0f;
  /// Pre-integrated classification, for the methods that have it.
  bool preIntegrated = false;
  /// GL methods: bytes of voxel texture one volume may take before it is paged (0: none).
  uint64_t textureBudget = 0;
  /// Worker threads for the CPU methods; 0: all cores.
  int threads = 0;
  /// Where the GL methods get their context (`--platform`); a change makes a new one.
  gl::HeadlessPlatform platform = gl::HeadlessPlatform::osmesa;
  /// The camera turned this many degrees about the vertical axis through the world's
  /// bounding-box centre (`--orbit`).
  float orbitDegrees = 0.0f;
  /// The camera moved to frame the scene's bounds along the default view direction (-z),
  /// in place of the bound Viewpoint (`--view-all`); before any orbit.
  bool viewAll = false;
  TraversalOptions traversal;
  /// When set, receives the eye-space depth of the first opaque hit per pixel.
  DepthImage* depth = nullptr;
};

/// A rendered frame, or why there is none.
struct RenderResult {
  RgbaImage image;
  std::string error;
  /// The method that drew it, and for `auto` why it was chosen.
  RenderMethod method = RenderMethod::automatic;
  std::string methodReason;
};

/// What a pick at a pixel found: the hit, and the nodes that drew what it hit.
struct PickResult {
  PickHit hit;
  /// The Shape (the VolumeData node for X3D volumes) and its geometry node.
  const Node* node = nullptr;
  const Node* geometry = nullptr;
  /// The DEF name of `node`, or empty.
  std::string name;
};

/// A world loaded for rendering: its scene, the caches that live across frames (volumes
/// read once, meshes tessellated once), and the renderers.
class World {
 public:
  /// Loads the world file at `path`; its parse diagnostics are in diagnostics().
  static std::unique_ptr<World> load(const std::string& path, const ParseOptions& options = {});
  /// Parses a world held in memory; `fileName` names it and anchors relative urls.
  static std::unique_ptr<World> parse(std::string_view text, std::string fileName,
                                      const ParseOptions& options = {});
  ~World();

  const Scene& scene() const { return *scene_; }
  Scene& scene() { return *scene_; }
  /// Everything reported so far: parsing, then each frame's traversal and volume reads.
  const Diagnostics& diagnostics() const { return diagnostics_; }
  bool ok() const { return !diagnostics_.hasErrors(); }

  /// World time in seconds: 0 when loaded.
  double time() const { return events_->now(); }
  /// Runs the event cascade at world time `t` (not before time()); empty, or why not.
  std::string setTime(double t);
  /// Moves world time on by `seconds` and runs the cascade there.
  std::string advanceTime(double seconds);
  /// Sends an event to the node DEF'd as `node` (or "Inline.exported": see
  /// EventRuntime::sendEvent) through field "set_x", "x" or an eventIn; the value's type
  /// must be the field's. Empty on success, else the reason.
  std::string sendEvent(std::string_view node, std::string_view field, const FieldValue& value);
  /// Reads a field, exposedField or eventOut (its latest event) of the node `node` names.
  FieldRead readField(std::string_view node, std::string_view field) const;
  /// The pointing device moved or its button changed, over the last frame built: its ray
  /// picks surfaces and volumes (pickOptions()) and drives the pointing sensors.
  void pointer(const PointerInput& input);
  /// What the ray through the centre of pixel (x, y) of a width x height image of the last
  /// frame built hits first (between the near and far planes); none when it hits nothing.
  std::optional<PickResult> pick(int x, int y, int width, int height);
  /// What a world-space ray (from `origin` along `direction`) hits first in the last frame
  /// built, with `options` in place of pickOptions() when given; none when it hits nothing.
  std::optional<PickResult> pick(glm::vec3 origin, glm::vec3 direction,
                                 const std::optional<PickOptions>& options = std::nullopt);
  /// How picks treat volumes (the opacity threshold), for pick() and pointer().
  PickOptions& pickOptions() { return pickOptions_; }
  EventRuntime& events() { return *events_; }

  /// The render list of one frame, for an image of width x height pixels (for the
  /// VisibilitySensor's frustum); the environmental sensors and LODs then send their events.
  RenderList renderList(const TraversalOptions& options, int width = 1, int height = 1);
  /// The render list of `node` alone, in its own frame (the transforms above it left
  /// out), read through the world's caches; no sensor or LOD sends events for it. The
  /// camera is the default one.
  RenderList renderListOf(Node& node, const TraversalOptions& options);
  /// Renders one frame with `settings.method`.
  RenderResult render(const RenderSettings& settings);
  /// How many volume files were actually read so far.
  size_t volumeReads() const { return volumes_.readCount(); }
  /// Caps the voxel bytes kept between frames: after each frame the volumes that no frame
  /// used most recently are dropped, least recently used first, until the rest fit; a
  /// dropped volume is read again when a frame shows it. Default 2 GiB.
  void setVolumeBudget(size_t bytes) { volumes_.setBudget(bytes); }
  /// Voxel bytes of the volumes held now.
  size_t volumeBytesHeld() const { return volumes_.bytesHeld(); }
  /// Hears each volume file's read progress (the file, the share read: 0..1) from the
  /// thread that builds a frame's render list.
  void setReadProgress(std::function<void(const std::string&, double)> progress) {
    readProgress_ = std::move(progress);
  }
  /// The GL methods' context as "PLATFORM: GL_RENDERER, GL_VERSION" (which GPU, or
  /// llvmpipe), or empty before the first GL frame.
  std::string glDescription() const;
  /// The GL renderer's counters; null before a GL method has drawn.
  const GlStats* glStats() const { return gl_ ? &gl_->stats() : nullptr; }

 private:
  World() = default;
  RenderResult renderGl(const RenderList& list, const RenderSettings& settings,
                        RenderResult result);
  /// Makes the GL renderer for `settings` where there is none; empty, or why it could not
  /// (also reported in `diagnostics`).
  std::string ensureGl(const RenderSettings& settings, Diagnostics& diagnostics);
  /// What `auto` stands for with settings.platform: chosen once per platform.
  const MethodChoice& automaticMethod(const RenderSettings& settings);
  /// The last frame, built when there is none yet, with its picker.
  const RayPicker& picker();
  std::optional<PickResult> describe(const std::optional<PickHit>& hit) const;
  std::optional<PickHit> pickHit(glm::vec3 origin, glm::vec3 direction, const PickOptions& options);
  static std::unique_ptr<World> assemble(ParseResult parsed);

  std::unique_ptr<Scene> scene_;
  Diagnostics diagnostics_;
  VolumeCache volumes_;
  std::function<void(const std::string&, double)> readProgress_;
  TraversalResources resources_;
  /// The GL renderer, made on the first frame a GL method draws.
  std::unique_ptr<GlRenderer> gl_;
  gl::HeadlessPlatform glPlatform_ = gl::HeadlessPlatform::osmesa;
  /// `auto`'s choice and the platform it was made for.
  std::optional<std::pair<gl::HeadlessPlatform, MethodChoice>> automatic_;
  std::unique_ptr<EventRuntime> events_;
  /// The last frame, which pointer input picks against.
  RenderList lastList_;
  TraversalObservations lastSeen_;
  bool haveFrame_ = false;
  /// Made from lastList_ on the first pick after each frame, over the meshes' BVHs kept
  /// while frames draw them.
  std::unique_ptr<RayPicker> picker_;
  MeshBvhCache meshBvhs_;
  PickOptions pickOptions_;
  /// Classified volumes of the `shearwarp` method, kept from frame to frame.
  ShearWarpCache shearWarp_;
  /// Brick ranges of the `cpuraycast` method, kept from frame to frame.
  CpuRaycastCache cpuRaycast_;
};

/// `camera` turned `degrees` about the vertical axis through `centre`.
Camera orbitCamera(const Camera& camera, glm::vec3 centre, float degrees);

}  // namespace volscene
