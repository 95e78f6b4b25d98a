#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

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
  /// Tessellated geometry by node, kept across frames, with the revisions (Node::revision
  /// summed over the node and the nodes its fields hold) it was made from.
  struct CachedMesh {
    uint64_t revision = 0;
    std::shared_ptr<const Mesh> mesh;
  };
  std::map<const Node*, CachedMesh> meshes;
  /// Clip geometry transforms recorded when an `attach` Clip was first seen, by the clip
  /// shape's node path.
  std::map<uint64_t, glm::mat4> attachedAt;
};

/// What a traversal saw that the event runtime reacts to: where the environmental and
/// pointing sensors are, and which LOD levels were shown.
struct TraversalObservations {
  /// A sensor node as reached in this frame, with its local-to-world transform.
  struct Placed {
    const Node* node = nullptr;
    glm::mat4 model{1.0f};
  };
  /// ProximitySensor and VisibilitySensor nodes, once per path that reaches them.
  std::vector<Placed> environmentSensors;
  /// LOD and VolumeLOD nodes with the index of the level they showed.
  std::vector<std::pair<const Node*, int32_t>> levels;
  /// Pointing sensors that the same geometry enables: the sensors among the children of
  /// the innermost group above it that has any (VRML97 §4.6.7.5).
  std::vector<std::vector<Placed>> pointingGroups;
  /// What drew one render-list entry: its Shape (the X3D volume node for VolumeData), its
  /// geometry node, and its index into pointingGroups (-1: no sensor enables it).
  struct Drawn {
    const Node* shape = nullptr;
    const Node* geometry = nullptr;
    int32_t pointingGroup = -1;
  };
  /// One per RenderList::surfaces entry, and one per RenderList::volumes entry.
  std::vector<Drawn> surfaces, volumes;
};

/// Choices that come from the viewer rather than the world.
struct TraversalOptions {
  /// The Viewpoint to bind: its DEF name, its description, or its index in file order;
  /// empty binds the first one (VRML97 §4.6.10).
  std::string viewpoint;
  /// True while the user navigates or a pointing sensor is active (VolumeLOD's
  /// interactionLevel applies).
  bool interacting = false;
  /// Bindable nodes bound by events (the event runtime's stack tops); each one set
  /// replaces the file-order (or `viewpoint`) choice.
  const Node* boundViewpoint = nullptr;
  const Node* boundNavigationInfo = nullptr;
  const Node* boundBackground = nullptr;
  const Node* boundFog = nullptr;
  /// When set, receives what the event runtime needs from this frame.
  TraversalObservations* observations = nullptr;
  /// Where a viewer's user has navigated to: this position and orientation replace the
  /// bound Viewpoint's, so LOD distances, Billboards, generated texture coordinates and the
  /// environmental sensors follow the user. Null: the Viewpoint's.
  const Camera* userCamera = nullptr;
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
/// The viewpoint `nameOrIndex` names (its DEF name, its description, or its index in
/// `viewpoints`; the last of several with that name), or null.
const ViewpointInfo* findViewpoint(const std::vector<ViewpointInfo>& viewpoints,
                                   std::string_view nameOrIndex);

/// The bindable nodes of the world by type, each list in file order (not those inside
/// Inlines): the first of each is bound at load (VRML97 §4.6.10).
struct BindableNodes {
  std::vector<const Node*> viewpoints, navigationInfos, backgrounds, fogs;
};
BindableNodes listBindables(const Scene& scene);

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
