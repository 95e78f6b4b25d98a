#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "nodes/scene.h"
#include "parser/diagnostics.h"
#include "parser/parser.h"
#include "render/cpu/shearwarp.h"
#include "render/image.h"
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
  RenderMethod method = RenderMethod::reference;
  /// Sample step in units of the smallest voxel spacing (SPEC §6).
  float step = 1.0f;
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
  ~World();

  const Scene& scene() const { return *scene_; }
  Scene& scene() { return *scene_; }
  /// Everything reported so far: parsing, then each frame's traversal and volume reads.
  const Diagnostics& diagnostics() const { return diagnostics_; }
  bool ok() const { return !diagnostics_.hasErrors(); }

  /// The render list of one frame.
  RenderList renderList(const TraversalOptions& options);
  /// Renders one frame with `settings.method`.
  RenderResult render(const RenderSettings& settings);
  /// How many volume files were actually read so far.
  size_t volumeReads() const { return volumes_.readCount(); }

 private:
  World() = default;

  std::unique_ptr<Scene> scene_;
  Diagnostics diagnostics_;
  VolumeCache volumes_;
  TraversalResources resources_;
  /// Classified volumes of the `shearwarp` method, kept from frame to frame.
  ShearWarpCache shearWarp_;
};

/// `camera` turned `degrees` about the vertical axis through `centre`.
Camera orbitCamera(const Camera& camera, glm::vec3 centre, float degrees);

}  // namespace volscene
