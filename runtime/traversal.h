#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "nodes/scene.h"
#include "parser/diagnostics.h"
#include "runtime/render_list.h"

namespace volscene {

/// What a traversal needs from outside the scene graph: file loading, and caches that
/// live across frames so that nothing is read or tessellated twice.
struct TraversalResources {
  /// Reads the volume file at an absolute path (through a cache); null after reporting.
  std::function<std::shared_ptr<const VolumeData>(const std::string& path, Diagnostics&)>
      loadVolume;
  /// Reads the image file at an absolute path (through a cache); null after reporting.
  std::function<std::shared_ptr<const TextureImage>(const std::string& path, Diagnostics&)>
      loadTexture;

  /// Volumes made from X3D PixelTexture3D and ComposedTexture3D nodes, by node.
  std::map<const Node*, std::shared_ptr<const VolumeData>> madeVolumes;
  /// Tessellated geometry by node, kept across frames.
  std::map<const Node*, std::shared_ptr<const Mesh>> meshes;
  /// Clip geometry transforms recorded when an `attach` Clip was first seen, by the clip
  /// shape's node path.
  std::map<uint64_t, glm::mat4> attachedAt;
};

/// Choices that come from the viewer rather than the world.
struct TraversalOptions {
  /// The Viewpoint to bind: its DEF name, its description, or its index in file order;
  /// empty binds the first one (VRML97 §4.6.10).
  std::string viewpoint;
  /// True while the user navigates or a pointing sensor is active (VolumeLOD's
  /// interactionLevel applies).
  bool interacting = false;
};

/// A Viewpoint found in the world, with its world transform.
struct ViewpointInfo {
  const Node* node = nullptr;
  std::string name;
  std::string description;
  Camera camera;
};

/// Every Viewpoint of the world in file order (not those inside Inlines).
std::vector<ViewpointInfo> listViewpoints(const Scene& scene);

/// Traverses the world once into the render list of one frame: the camera from the bound
/// Viewpoint, lights, background, fog, every visible surface tessellated and every visible
/// volume with its classification, transform and clip regions. Only what this frame shows
/// is read (an unchosen Switch or LOD level is never visited).
RenderList buildRenderList(const Scene& scene, const TraversalOptions& options,
                           TraversalResources& resources, Diagnostics& diagnostics);

/// Resolves `url` against the file `base` names: absolute paths stay, relative ones are
/// taken from base's folder; `file:` prefixes are dropped. Empty for non-local urls.
std::string resolveUrl(const std::string& base, const std::string& url);

}  // namespace volscene
