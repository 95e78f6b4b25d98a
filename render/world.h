#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "nodes/scene.h"
#include "parser/diagnostics.h"
#include "parser/parser.h"
#include "render/gl/gl_renderer.h"
#include "render/cpu/shearwarp.h"
#include "render/image.h"
#include "runtime/events.h"
#include "runtime/traversal.h"
#include "runtime/volume_cache.h"

namespace volscene {

/// The rendering methods of SPEC §6.
enum class RenderMethod { reference, raycast, slices3d, slices2d, shearwarp };

std::string_view renderMethodName(RenderMethod method);
std::optional<RenderMethod> renderMethodFromName(std::string_view name);

/// How one frame is rendered.
struct RenderSettings {
  int width = 512;
  int height = 512;
  RenderMethod method = RenderMethod::raycast;
  /// Sample step in units of the smallest voxel spacing (SPEC §6).
  float step = 1.0f;
  /// Pre-integrated classification, for the methods that have it.
  bool preIntegrated = false;
  /// Worker threads for the CPU methods; 0: all cores.
  int threads = 0;
  /// The camera turned this many degrees about the vertical axis through the world's
  /// bounding-box centre (`--orbit`).
  float orbitDegrees = 0.0f;
  TraversalOptions traversal;
  /// When set, receives the eye-space depth of the first opaque hit per pixel.
  DepthImage* depth = nullptr;
};

/// A rendered frame, or why there is none.
struct RenderResult {
  RgbaImage image;
  std::string error;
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
  /// Sends an event to the node DEF'd as `node` (field "set_x", "x" or an eventIn); the
  /// value's type must be the field's. Empty on success, else the reason.
  std::string sendEvent(std::string_view node, std::string_view field, const FieldValue& value);
  /// Reads a field, exposedField or eventOut (its latest event) of the node DEF'd as `node`.
  FieldRead readField(std::string_view node, std::string_view field) const;
  /// The pointing device moved or its button changed, over the last frame built.
  void pointer(const PointerInput& input);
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

 private:
  World() = default;
  RenderResult renderGl(const RenderList& list, const RenderSettings& settings);
  static std::unique_ptr<World> assemble(ParseResult parsed);

  std::unique_ptr<Scene> scene_;
  Diagnostics diagnostics_;
  VolumeCache volumes_;
  TraversalResources resources_;
  /// The GL renderer, made on the first frame a GL method draws.
  std::unique_ptr<GlRenderer> gl_;
  std::unique_ptr<EventRuntime> events_;
  /// The last frame, which pointer input picks against.
  RenderList lastList_;
  TraversalObservations lastSeen_;
  bool haveFrame_ = false;
  /// Classified volumes of the `shearwarp` method, kept from frame to frame.
  ShearWarpCache shearWarp_;
};

/// `camera` turned `degrees` about the vertical axis through `centre`.
Camera orbitCamera(const Camera& camera, glm::vec3 centre, float degrees);

}  // namespace volscene
