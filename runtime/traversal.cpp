#include "runtime/traversal.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <unordered_map>

#include "runtime/geometry_nodes.h"
#include "runtime/interpolate.h"
#include "runtime/isosurface.h"
#include "runtime/texture_generation.h"

namespace volscene {
namespace {

// The node types the traversal treats specially, looked up once per type name.
enum class Kind {
  other,
  group,
  transform,
  billboard,
  switchNode,
  lod,
  inlineNode,
  shape,
  directionalLight,
  pointLight,
  spotLight,
  clip,
  multiVolume,
  segmentalReplacer,
  volumeLod,
  environmentSensor,
  pointingSensor,
  volumeData,
};

Kind kindOf(const NodeType& type) {
  static const std::unordered_map<std::string_view, Kind> kinds = {
      {"Group", Kind::group},
      {"StaticGroup", Kind::group},
      {"Collision", Kind::group},
      {"Anchor", Kind::group},
      {"CADAssembly", Kind::group},
      {"CADLayer", Kind::group},
      {"CADPart", Kind::transform},
      {"Transform", Kind::transform},
      {"Billboard", Kind::billboard},
      {"Switch", Kind::switchNode},
      {"LOD", Kind::lod},
      {"Inline", Kind::inlineNode},
      {"Shape", Kind::shape},
      {"DirectionalLight", Kind::directionalLight},
      {"PointLight", Kind::pointLight},
      {"SpotLight", Kind::spotLight},
      {"Clip", Kind::clip},
      {"MultiVolume", Kind::multiVolume},
      {"SegmentalReplacer", Kind::segmentalReplacer},
      {"VolumeLOD", Kind::volumeLod},
      {"ProximitySensor", Kind::environmentSensor},
      {"VisibilitySensor", Kind::environmentSensor},
      {"TouchSensor", Kind::pointingSensor},
      {"PlaneSensor", Kind::pointingSensor},
      {"CylinderSensor", Kind::pointingSensor},
      {"SphereSensor", Kind::pointingSensor},
      {"VolumeData", Kind::volumeData},
      {"SegmentedVolumeData", Kind::volumeData},
      {"IsoSurfaceVolumeData", Kind::volumeData},
  };
  auto it = kinds.find(type.name);
  return it == kinds.end() ? Kind::other : it->second;
}

const std::vector<Node*>& nodesOf(const Node& node, std::string_view name) {
  static const std::vector<Node*> none;
  const auto* value = node.find<std::vector<Node*>>(name);
  return value ? *value : none;
}

const Node* nodeOf(const Node& node, std::string_view name) {
  const Node* const* value = node.find<Node*>(name);
  return value ? renderedNode(*value) : nullptr;
}

glm::mat4 transformMatrix(const Node& node) {
  // VRML97 §6.52: T × C × R × SR × S × −SR × −C.
  glm::vec3 center = valueOr(node, "center", glm::vec3(0.0f));
  glm::mat4 scaleOrientation =
      glm::mat4_cast(toQuat(valueOr(node, "scaleOrientation", Rotation{})));
  glm::mat4 m = glm::translate(glm::mat4(1.0f), valueOr(node, "translation", glm::vec3(0.0f)));
  m = glm::translate(m, center);
  m *= glm::mat4_cast(toQuat(valueOr(node, "rotation", Rotation{})));
  m *= scaleOrientation;
  m = glm::scale(m, valueOr(node, "scale", glm::vec3(1.0f)));
  m *= glm::transpose(scaleOrientation);
  return glm::translate(m, -center);
}

// The mean scale of a matrix, for lengths (radii, fog range, unit distances).
float meanScale(const glm::mat4& m) {
  return std::cbrt(std::abs(glm::determinant(glm::mat3(m))));
}

uint64_t mixHash(uint64_t seed, uint64_t value) {
  // splitmix64 over the pair: stable and well spread for node paths.
  uint64_t z = seed ^ (value + 0x9e3779b97f4a7c15ull + (seed << 6) + (seed >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

Camera cameraOf(const Node& viewpoint, const glm::mat4& model) {
  Camera camera;
  camera.position =
      glm::vec3(model * glm::vec4(valueOr(viewpoint, "position", glm::vec3(0, 0, 10)), 1.0f));
  glm::mat3 rotation(model);
  for (int c = 0; c < 3; ++c) rotation[c] = glm::normalize(rotation[c]);
  camera.orientation = glm::normalize(glm::quat_cast(rotation) *
                                      toQuat(valueOr(viewpoint, "orientation", Rotation{})));
  camera.fieldOfView = valueOr(viewpoint, "fieldOfView", 0.785398f);
  return camera;
}

// The first pass: bindable nodes in file order, with their transforms. It visits every
// child of every group (bindables are bound by file order, not by what a Switch shows).
struct Bindables {
  std::vector<ViewpointInfo> viewpoints;
  std::vector<const Node*> navigationInfos;
  std::vector<const Node*> backgrounds;
  std::vector<std::pair<const Node*, glm::mat4>> fogs;

  void collect(const Node* node, const glm::mat4& model, int depth) {
    node = renderedNode(node);
    if (!node || depth > 256) return;
    const std::string& type = node->type().name;
    if (type == "Viewpoint") {
      viewpoints.push_back({node, node->name(), valueOr(*node, "description", std::string()),
                            cameraOf(*node, model)});
      return;
    }
    if (type == "NavigationInfo") navigationInfos.push_back(node);
    if (type == "Background") backgrounds.push_back(node);
    if (type == "Fog") fogs.emplace_back(node, model);
    if (!hasRole(node->type().roles, NodeRole::child)) return;
    glm::mat4 inner =
        kindOf(node->type()) == Kind::transform ? model * transformMatrix(*node) : model;
    for (std::string_view field : {"children", "choice", "level"})
      for (const Node* child : nodesOf(*node, field)) collect(child, inner, depth + 1);
  }
};

TransferFunction transferFromTable(const Node& table) {
  TransferFunction transfer;
  transfer.key = valueOr(table, "key", transfer.key);
  transfer.color = valueOr(table, "color", transfer.color);
  transfer.opacity = valueOr(table, "opacity", transfer.opacity);
  transfer.unitDistance = valueOr(table, "unitDistance", 0.0f);
  return transfer;
}

// An image used as a lookup table: its middle row, left = 0, keys at the texel centres
// (what linear filtering of that row gives). Images without alpha use luminance as opacity.
TransferFunction transferFromImage(const TextureImage& image) {
  TransferFunction transfer;
  transfer.key.clear();
  transfer.color.clear();
  transfer.opacity.clear();
  const int row = image.height / 2;
  for (int x = 0; x < image.width; ++x) {
    glm::vec4 texel = image.texels[static_cast<size_t>(row * image.width + x)];
    transfer.key.push_back((static_cast<float>(x) + 0.5f) / static_cast<float>(image.width));
    transfer.color.push_back(glm::vec3(texel));
    bool hasAlpha = image.components == 2 || image.components == 4;
    transfer.opacity.push_back(
        hasAlpha ? texel.a : glm::dot(glm::vec3(texel), glm::vec3(0.2126f, 0.7152f, 0.0722f)));
  }
  return transfer;
}

SurfaceMaterial materialOf(const Node* material) {
  SurfaceMaterial out;
  if (!material) {
    out.lit = false;
    out.diffuseColor = glm::vec3(1.0f);
    return out;
  }
  out.diffuseColor = valueOr(*material, "diffuseColor", out.diffuseColor);
  out.emissiveColor = valueOr(*material, "emissiveColor", out.emissiveColor);
  out.specularColor = valueOr(*material, "specularColor", out.specularColor);
  out.ambientIntensity = valueOr(*material, "ambientIntensity", out.ambientIntensity);
  out.shininess = valueOr(*material, "shininess", out.shininess);
  out.transparency = valueOr(*material, "transparency", out.transparency);
  if (material->type().name == "UnlitMaterial") {
    out.lit = false;
    out.diffuseColor = out.emissiveColor;
  }
  return out;
}

glm::mat3 textureTransformOf(const Node* node) {
  // MultiTexture draws one coordinate set, transformed by the first transform.
  if (node && node->type().name == "MultiTextureTransform") {
    const auto& transforms = nodesOf(*node, "textureTransform");
    node = transforms.empty() ? nullptr : renderedNode(transforms.front());
  }
  if (!node) return glm::mat3(1.0f);
  // VRML97 §6.49: Tc' = −C × S × R × C × T × Tc, in homogeneous 2D.
  auto translate = [](glm::vec2 t) {
    glm::mat3 m(1.0f);
    m[2] = glm::vec3(t, 1.0f);
    return m;
  };
  glm::vec2 c = valueOr(*node, "center", glm::vec2(0.0f));
  float angle = valueOr(*node, "rotation", 0.0f);
  glm::vec2 s = valueOr(*node, "scale", glm::vec2(1.0f));
  glm::mat3 rotate(1.0f);
  rotate[0] = glm::vec3(std::cos(angle), std::sin(angle), 0.0f);
  rotate[1] = glm::vec3(-std::sin(angle), std::cos(angle), 0.0f);
  glm::mat3 scale(1.0f);
  scale[0][0] = s.x;
  scale[1][1] = s.y;
  return translate(-c) * scale * rotate * translate(c) *
         translate(valueOr(*node, "translation", glm::vec2(0.0f)));
}

class Traverser {
 public:
  Traverser(const Scene& scene, const TraversalOptions& options, TraversalResources& resources,
            Diagnostics& diagnostics)
      : root_(scene), options_(options), resources_(resources), diagnostics_(diagnostics) {}

  RenderList run() {
    Bindables bindables;
    for (const Node* node : root_.rootNodes) bindables.collect(node, glm::mat4(1.0f), 0);
    bindCamera(bindables);
    bindEnvironment(bindables);
    State state;
    state.scene = &root_;
    traverseChildren(root_.rootNodes, state);
    finishCamera();
    return std::move(list_);
  }

 private:
  struct State {
    glm::mat4 model{1.0f};
    std::vector<uint32_t> scopedLights;
    std::vector<uint32_t> clipRegions;
    int32_t sortedGroup = -1;
    int32_t pointingGroup = -1;
    uint64_t path = 0;
    const Scene* scene = nullptr;
    int depth = 0;
  };

  void bindCamera(const Bindables& bindables) {
    const ViewpointInfo* bound = bindables.viewpoints.empty() ? nullptr : &bindables.viewpoints[0];
    if (!options_.viewpoint.empty()) {
      bound = findViewpoint(bindables.viewpoints, options_.viewpoint);
      if (!bound)
        diagnostics_.warning({std::make_shared<const std::string>(root_.url)},
                             "no Viewpoint named \"" + options_.viewpoint + "\"; using the first");
      if (!bound && !bindables.viewpoints.empty()) bound = &bindables.viewpoints[0];
    }
    if (options_.boundViewpoint)
      for (const ViewpointInfo& v : bindables.viewpoints)
        if (v.node == options_.boundViewpoint) bound = &v;
    if (bound) list_.camera = bound->camera;
    if (options_.userCamera) {
      list_.camera.position = options_.userCamera->position;
      list_.camera.orientation = options_.userCamera->orientation;
    }
    headlight_ = true;
    const Node* nav = options_.boundNavigationInfo;
    if (!nav && !bindables.navigationInfos.empty()) nav = bindables.navigationInfos[0];
    if (nav) {
      headlight_ = valueOr(*nav, "headlight", true);
      const auto avatar = valueOr(*nav, "avatarSize", std::vector<float>{0.25f, 1.6f, 0.75f});
      if (!avatar.empty() && avatar[0] > 0.0f) list_.camera.nearDistance = avatar[0] * 0.5f;
      float limit = valueOr(*nav, "visibilityLimit", 0.0f);
      if (limit > 0.0f) visibilityLimit_ = limit;
    }
  }

  void bindEnvironment(const Bindables& bindables) {
    const Node* bg = options_.boundBackground;
    if (!bg && !bindables.backgrounds.empty()) bg = bindables.backgrounds[0];
    if (bg) {
      list_.background.skyColor = valueOr(*bg, "skyColor", list_.background.skyColor);
      list_.background.skyAngle = valueOr(*bg, "skyAngle", list_.background.skyAngle);
      list_.background.groundColor = valueOr(*bg, "groundColor", list_.background.groundColor);
      list_.background.groundAngle = valueOr(*bg, "groundAngle", list_.background.groundAngle);
    }
    std::pair<const Node*, glm::mat4> bound{nullptr, glm::mat4(1.0f)};
    for (const auto& entry : bindables.fogs)
      if (!bound.first || entry.first == options_.boundFog) bound = entry;
    if (const auto& [fog, model] = bound; fog) {
      list_.fog.color = valueOr(*fog, "color", list_.fog.color);
      list_.fog.exponential = valueOr(*fog, "fogType", std::string("LINEAR")) == "EXPONENTIAL";
      list_.fog.visibilityRange = valueOr(*fog, "visibilityRange", 0.0f) * meanScale(model);
    }
  }

  // The headlight follows the camera; the far plane encloses the world (or the
  // NavigationInfo visibilityLimit) so nothing the world holds is cut away.
  void finishCamera() {
    Camera& camera = list_.camera;
    if (headlight_) {
      Light light;
      light.headlight = true;
      light.direction = camera.orientation * glm::vec3(0.0f, 0.0f, -1.0f);
      list_.lights.push_back(light);
    }
    Bounds box = list_.bounds();
    float far = 1000.0f;
    if (!box.empty()) {
      float reach = glm::length(box.max - box.min) + glm::length(box.centre() - camera.position);
      far = std::max(far, reach * 1.01f);
    }
    camera.farDistance = visibilityLimit_ > 0.0f ? visibilityLimit_ : far;
  }

  void traverseChildren(const std::vector<Node*>& children, const State& state) {
    State inner = state;
    // Scoped lights light their siblings and the siblings' descendants only.
    for (const Node* child : children) {
      const Node* light = renderedNode(child);
      Kind kind = light ? kindOf(light->type()) : Kind::other;
      bool isLight =
          kind == Kind::directionalLight || kind == Kind::pointLight || kind == Kind::spotLight;
      if (isLight && !globalLight(*light) && addLight(*light, state.model, false))
        inner.scopedLights.push_back(static_cast<uint32_t>(list_.lights.size() - 1));
    }
    // An enabled ClipPlane clips its siblings and their descendants (X3D Rendering §11.4.1).
    for (const Node* child : children) {
      const Node* plane = renderedNode(child);
      if (plane && plane->type().name == "ClipPlane" && valueOr(*plane, "enabled", true))
        if (auto region = clipPlaneRegion(*plane, state.model)) {
          list_.clipRegions.push_back(std::move(*region));
          inner.clipRegions.push_back(static_cast<uint32_t>(list_.clipRegions.size() - 1));
        }
    }
    if (TraversalObservations* seen = options_.observations) {
      // The sensors among these children take over from those of the groups above.
      std::vector<TraversalObservations::Placed> sensors;
      for (const Node* child : children) {
        const Node* sensor = renderedNode(child);
        if (sensor && kindOf(sensor->type()) == Kind::pointingSensor)
          sensors.push_back({sensor, state.model});
      }
      if (!sensors.empty()) {
        seen->pointingGroups.push_back(std::move(sensors));
        inner.pointingGroup = static_cast<int32_t>(seen->pointingGroups.size() - 1);
      }
    }
    for (size_t i = 0; i < children.size(); ++i) {
      State childState = inner;
      childState.path = mixHash(state.path, i);
      traverse(children[i], childState);
    }
  }

  // The half-space dot(plane.xyz, p) + plane.w >= 0 of the plane's local frame.
  static std::optional<ClipRegion> clipPlaneRegion(const Node& node, const glm::mat4& model) {
    glm::vec4 plane = valueOr(node, "plane", glm::vec4(0.0f, 1.0f, 0.0f, 0.0f));
    float det = glm::determinant(glm::mat3(model));
    if (glm::length(glm::vec3(plane)) == 0.0f || det == 0.0f || !std::isfinite(det))
      return std::nullopt;
    ClipShape shape;
    shape.kind = ClipShape::Kind::halfSpace;
    shape.worldToShape = glm::inverse(model);
    shape.plane = plane;
    ClipRegion region;
    region.shapes.push_back(shape);
    return region;
  }

  void traverse(const Node* node, State state) {
    node = renderedNode(node);
    if (!node) return;
    if (++state.depth > 512) {
      diagnostics_.warnOnce(
          "traversal-depth", node->location(),
          "the scene graph is nested more than 512 deep here; deeper nodes are not drawn");
      return;
    }
    state.path = mixHash(state.path, reinterpret_cast<uintptr_t>(node));
    switch (kindOf(node->type())) {
      case Kind::group:
        traverseChildren(nodesOf(*node, "children"), state);
        break;
      case Kind::transform:
        state.model *= transformMatrix(*node);
        traverseChildren(nodesOf(*node, "children"), state);
        break;
      case Kind::billboard:
        state.model *= billboardMatrix(*node, state.model);
        traverseChildren(nodesOf(*node, "children"), state);
        break;
      case Kind::switchNode:
        traverseSwitch(*node, state);
        break;
      case Kind::lod:
        traverseLevel(*node, lodLevel(*node, state), state);
        break;
      case Kind::volumeLod:
        traverseLevel(*node, volumeLodLevel(*node, state), state);
        break;
      case Kind::inlineNode:
        traverseInline(*node, state);
        break;
      case Kind::shape:
        addShape(*node, state);
        break;
      case Kind::pointLight:
      case Kind::spotLight:
      case Kind::directionalLight:
        if (globalLight(*node)) addLight(*node, state.model, true);
        break;
      case Kind::clip:
        traverseClip(*node, state);
        break;
      case Kind::multiVolume:
        if (valueOr(*node, "composite", std::string("interleaved")) == "sorted")
          state.sortedGroup = nextSortedGroup_++;
        traverseChildren(nodesOf(*node, "children"), state);
        break;
      case Kind::segmentalReplacer:
        traverseReplacer(*node, state);
        break;
      case Kind::volumeData:
        addX3dVolume(*node, state);
        break;
      case Kind::environmentSensor:
        if (options_.observations)
          options_.observations->environmentSensors.push_back({node, state.model});
        break;
      case Kind::pointingSensor:
      case Kind::other:
        break;
    }
  }

  void traverseSwitch(const Node& node, const State& state) {
    const auto& choice =
        nodesOf(node, "choice").empty() ? nodesOf(node, "children") : nodesOf(node, "choice");
    int which = valueOr(node, "whichChoice", -1);
    if (which >= 0 && static_cast<size_t>(which) < choice.size())
      traverseChildren({choice[static_cast<size_t>(which)]}, state);
  }

  const std::vector<Node*>& levelsOf(const Node& node) const {
    return nodesOf(node, "level").empty() ? nodesOf(node, "children") : nodesOf(node, "level");
  }

  // The level a distance selects: the number of ranges it has passed (VRML97 §6.26).
  int lodLevel(const Node& node, const State& state) const {
    const auto ranges = valueOr(node, "range", std::vector<float>{});
    if (ranges.empty()) return 0;  // the browser's choice: the most detailed
    glm::vec3 centre =
        glm::vec3(state.model * glm::vec4(valueOr(node, "center", glm::vec3(0.0f)), 1.0f));
    float distance = glm::length(list_.camera.position - centre);
    return static_cast<int>(std::upper_bound(ranges.begin(), ranges.end(), distance) -
                            ranges.begin());
  }

  int volumeLodLevel(const Node& node, const State& state) const {
    int forced = valueOr(node, "forceLevel", -1);
    if (forced >= 0) return forced;
    int interaction = valueOr(node, "interactionLevel", -1);
    if (options_.interacting && interaction >= 0) return interaction;
    return lodLevel(node, state);
  }

  // Past the last level, the last one shows (VRML97 §6.26).
  void traverseLevel(const Node& node, int level, const State& state) {
    const auto& levels = levelsOf(node);
    if (levels.empty()) return;
    size_t chosen = std::min(static_cast<size_t>(std::max(level, 0)), levels.size() - 1);
    if (options_.observations)
      options_.observations->levels.emplace_back(&node, static_cast<int32_t>(chosen));
    traverseChildren({levels[chosen]}, state);
  }

  glm::mat4 billboardMatrix(const Node& node, const glm::mat4& model) const {
    // VRML97 §6.6: turn the local Z axis toward the viewer, about axisOfRotation, or
    // fully (with local Y following the viewer's up) when the axis is 0 0 0.
    glm::mat4 toLocal = glm::inverse(model);
    glm::vec3 viewer = glm::vec3(toLocal * glm::vec4(list_.camera.position, 1.0f));
    glm::vec3 axis = valueOr(node, "axisOfRotation", glm::vec3(0.0f, 1.0f, 0.0f));
    if (glm::length(axis) == 0.0f) {
      glm::vec3 z = glm::normalize(viewer);
      glm::vec3 up =
          glm::normalize(glm::mat3(toLocal) * (list_.camera.orientation * glm::vec3(0, 1, 0)));
      glm::vec3 x = glm::cross(up, z);
      if (glm::length(x) < 1e-6f) return glm::mat4(1.0f);
      x = glm::normalize(x);
      return glm::mat4(glm::vec4(x, 0), glm::vec4(glm::cross(z, x), 0), glm::vec4(z, 0),
                       glm::vec4(0, 0, 0, 1));
    }
    axis = glm::normalize(axis);
    glm::vec3 toViewer = viewer - glm::dot(viewer, axis) * axis;
    if (glm::length(toViewer) < 1e-6f) return glm::mat4(1.0f);
    toViewer = glm::normalize(toViewer);
    glm::vec3 z = glm::vec3(0, 0, 1) - glm::dot(glm::vec3(0, 0, 1), axis) * axis;
    if (glm::length(z) < 1e-6f) return glm::mat4(1.0f);
    z = glm::normalize(z);
    float angle = std::atan2(glm::dot(glm::cross(z, toViewer), axis), glm::dot(z, toViewer));
    return glm::rotate(glm::mat4(1.0f), angle, axis);
  }

  void traverseInline(const Node& node, const State& state) {
    auto it = state.scene->inlineScenes.find(&node);
    if (it == state.scene->inlineScenes.end() || !it->second) return;
    State inner = state;
    inner.scene = it->second;
    traverseChildren(it->second->rootNodes, inner);
  }

  // VRML97 DirectionalLights are scoped and its point and spot lights global; X3D's
  // `global` field says so for each (its defaults are the same).
  static bool globalLight(const Node& light) {
    return valueOr(light, "global", kindOf(light.type()) != Kind::directionalLight);
  }

  bool addLight(const Node& node, const glm::mat4& model, bool global) {
    if (!valueOr(node, "on", true)) return false;
    Light light;
    light.global = global;
    light.color = valueOr(node, "color", light.color);
    light.intensity = valueOr(node, "intensity", light.intensity);
    light.ambientIntensity = valueOr(node, "ambientIntensity", light.ambientIntensity);
    Kind kind = kindOf(node.type());
    if (kind == Kind::directionalLight) {
      light.kind = Light::Kind::directional;
      light.direction =
          glm::normalize(glm::mat3(model) * valueOr(node, "direction", light.direction));
    } else {
      light.kind = kind == Kind::spotLight ? Light::Kind::spot : Light::Kind::point;
      light.position =
          glm::vec3(model * glm::vec4(valueOr(node, "location", glm::vec3(0.0f)), 1.0f));
      light.attenuation = valueOr(node, "attenuation", light.attenuation);
      light.radius = valueOr(node, "radius", light.radius) * meanScale(model);
      if (kind == Kind::spotLight) {
        light.direction =
            glm::normalize(glm::mat3(model) * valueOr(node, "direction", light.direction));
        light.beamWidth = valueOr(node, "beamWidth", light.beamWidth);
        light.cutOffAngle = valueOr(node, "cutOffAngle", light.cutOffAngle);
      }
    }
    list_.lights.push_back(light);
    return true;
  }

  // Collects the clip shapes under a clipGeometry list (Shapes, possibly inside
  // Transforms and Groups) into one region.
  void collectClipShapes(const std::vector<Node*>& nodes, const glm::mat4& model, uint64_t path,
                         bool attach, const Scene& scene, ClipRegion& region, int depth) {
    for (size_t i = 0; i < nodes.size(); ++i) {
      const Node* node = renderedNode(nodes[i]);
      if (!node || depth > 64) continue;
      uint64_t childPath = mixHash(mixHash(path, i), reinterpret_cast<uintptr_t>(node));
      Kind kind = kindOf(node->type());
      if (kind == Kind::transform || kind == Kind::group) {
        glm::mat4 inner = kind == Kind::transform ? model * transformMatrix(*node) : model;
        collectClipShapes(nodesOf(*node, "children"), inner, childPath, attach, scene, region,
                          depth + 1);
        continue;
      }
      if (kind != Kind::shape) {
        diagnostics_.warnOnce(
            "clip-" + node->type().name, node->location(),
            "Clip: " + node->type().name + " is not clip geometry; it is ignored");
        continue;
      }
      const Node* geometry = nodeOf(*node, "geometry");
      if (!geometry) continue;
      glm::mat4 shapeToWorld = model;
      if (attach) {
        // The kept part stays fixed in the clip geometry's frame as it was when first seen.
        auto [it, inserted] = resources_.attachedAt.try_emplace(childPath, model);
        (void)inserted;
        attachMotion_ = model * glm::inverse(it->second);
      }
      auto shape = clipShapeOf(*geometry, shapeToWorld, scene, diagnostics_);
      if (shape) region.shapes.push_back(*shape);
    }
  }

  void traverseClip(const Node& node, State state) {
    const auto& children = nodesOf(node, "children");
    if (!valueOr(node, "enabled", true)) {
      traverseChildren(children, state);
      return;
    }
    std::string mode = valueOr(node, "mode", std::string("inside"));
    ClipRegion region;
    region.mode = mode == "outside" ? ClipRegion::Mode::outside : ClipRegion::Mode::inside;
    if (mode != "inside" && mode != "outside" && mode != "attach")
      diagnostics_.warnOnce("clip-mode-" + mode, node.location(),
                            "Clip: unknown mode \"" + mode + "\"; using \"inside\"");
    attachMotion_ = glm::mat4(1.0f);
    collectClipShapes(nodesOf(node, "clipGeometry"), state.model, state.path, mode == "attach",
                      *state.scene, region, 0);
    list_.clipRegions.push_back(std::move(region));
    state.clipRegions.push_back(static_cast<uint32_t>(list_.clipRegions.size() - 1));
    // Attached children move with the clip geometry (the region already does).
    state.model = attachMotion_ * state.model;
    traverseChildren(children, state);
  }

  void traverseReplacer(const Node& node, const State& state) {
    const Node* surface = nodeOf(node, "surface");
    const Node* volume = nodeOf(node, "volume");
    if (!valueOr(node, "enabled", true)) {
      if (surface) traverse(surface, state);
      return;
    }
    for (auto mode : {ClipRegion::Mode::inside, ClipRegion::Mode::outside}) {
      const Node* part = mode == ClipRegion::Mode::inside ? volume : surface;
      if (!part) continue;
      ClipRegion region;
      region.mode = mode;
      collectClipShapes(nodesOf(node, "region"), state.model, state.path, false, *state.scene,
                        region, 0);
      list_.clipRegions.push_back(std::move(region));
      State inner = state;
      inner.clipRegions.push_back(static_cast<uint32_t>(list_.clipRegions.size() - 1));
      inner.path = mixHash(state.path, static_cast<uint64_t>(mode));
      traverse(part, inner);
    }
  }

  std::shared_ptr<const TextureImage> textureOf(const Node& texture, const Scene& scene) {
    const std::string& type = texture.type().name;
    if (type == "ImageTexture") {
      for (const std::string& url : valueOr(texture, "url", std::vector<std::string>{})) {
        std::string path = resolveUrl(scene.url, url);
        if (path.empty()) {
          diagnostics_.warning(texture.location(),
                               "ImageTexture: only local files are read; skipping \"" + url + "\"");
          continue;
        }
        if (!resources_.loadTexture) return nullptr;
        auto image = resources_.loadTexture(path, diagnostics_);
        if (image) {
          auto repeated = std::make_shared<TextureImage>(*image);
          repeated->repeatS = valueOr(texture, "repeatS", true);
          repeated->repeatT = valueOr(texture, "repeatT", true);
          return repeated;
        }
      }
      return nullptr;
    }
    if (type == "PixelTexture") {
      auto image = textureFromPixels(valueOr(texture, "image", PixelImage{}));
      if (!image) return nullptr;
      image->repeatS = valueOr(texture, "repeatS", true);
      image->repeatT = valueOr(texture, "repeatT", true);
      return image;
    }
    if (type == "MultiTexture") return multiTextureOf(texture, scene);
    diagnostics_.warnOnce("unrendered-" + type, texture.location(),
                          type + " is parsed but not rendered");
    return nullptr;
  }

  // The stages combined into one image; where they cannot be, the first stage alone.
  std::shared_ptr<const TextureImage> multiTextureOf(const Node& multi, const Scene& scene) {
    std::vector<std::shared_ptr<const TextureImage>> stages;
    for (const Node* stage : nodesOf(multi, "texture"))
      if (const Node* texture = renderedNode(stage)) stages.push_back(textureOf(*texture, scene));
    if (stages.empty()) return nullptr;
    std::string why;
    auto modes = valueOr(multi, "mode", std::vector<std::string>{});
    if (!valueOr(multi, "source", std::vector<std::string>{}).empty() ||
        !valueOr(multi, "function", std::vector<std::string>{}).empty())
      why = "source and function are not drawn";
    else if (auto combined = combineTextureStages(stages, modes, why))
      return combined;
    diagnostics_.warnOnce("multitexture-" + why, multi.location(),
                          "MultiTexture: " + why + "; only its first texture is drawn");
    return stages.front();
  }

  // Texture coordinates from a TextureCoordinateGenerator (or the first coordinate set of a
  // MultiTextureCoordinate that is one), made each frame: most modes follow the camera.
  std::shared_ptr<const Mesh> generatedTexCoords(const Node& geometry,
                                                 std::shared_ptr<const Mesh> mesh,
                                                 const State& state) {
    const Node* source = nodeOf(geometry, "texCoord");
    if (source && source->type().name == "MultiTextureCoordinate") {
      const auto& sets = nodesOf(*source, "texCoord");
      source = sets.empty() ? nullptr : renderedNode(sets.front());
    }
    if (!source || source->type().name != "TextureCoordinateGenerator" ||
        mesh->primitive != Primitive::triangles)
      return mesh;
    std::string name = valueOr(*source, "mode", std::string("SPHERE"));
    auto mode = texCoordModeOf(name);
    if (!mode) {
      diagnostics_.warnOnce("texcoordgen-" + name, source->location(),
                            "TextureCoordinateGenerator: mode \"" + name +
                                "\" is not drawn; the default texture coordinates are used");
      return mesh;
    }
    return withGeneratedTexCoords(*mesh, *mode, list_.camera.viewMatrix() * state.model);
  }

  void addShape(const Node& shape, const State& state) {
    const Node* geometry = nodeOf(shape, "geometry");
    if (!geometry) return;
    const Node* appearance = nodeOf(shape, "appearance");
    const Node* material = appearance ? nodeOf(*appearance, "material") : nullptr;
    const Node* texture = appearance ? nodeOf(*appearance, "texture") : nullptr;
    if (geometry->type().name == "Volume") {
      addVolume(*geometry, material, texture, state);
      noteDrawn(&TraversalObservations::volumes, list_.volumes.size(), shape, *geometry, state);
      return;
    }
    auto mesh = meshOf(*geometry, state);
    if (!mesh || mesh->indices.empty()) return;
    mesh = generatedTexCoords(*geometry, std::move(mesh), state);
    SurfaceBatch batch;
    batch.id = state.path;
    batch.mesh = std::move(mesh);
    batch.modelMatrix = state.model;
    batch.material = materialOf(material);
    if (texture) batch.texture = textureOf(*texture, *state.scene);
    if (appearance)
      batch.textureTransform = textureTransformOf(nodeOf(*appearance, "textureTransform"));
    batch.scopedLights = state.scopedLights;
    batch.clipRegions = state.clipRegions;
    list_.surfaces.push_back(std::move(batch));
    noteDrawn(&TraversalObservations::surfaces, list_.surfaces.size(), shape, *geometry, state);
  }

  // Records what drew the newest of `count` render-list entries, when there is a new one.
  void noteDrawn(std::vector<TraversalObservations::Drawn> TraversalObservations::*which,
                 size_t count, const Node& shape, const Node& geometry, const State& state) {
    if (!options_.observations) return;
    auto& drawn = options_.observations->*which;
    if (drawn.size() >= count) return;
    drawn.resize(count);
    drawn.back() = {&shape, &geometry, state.pointingGroup};
  }

  // A mesh is made again when the geometry node, or a node it holds (Coordinate, Normal,
  // an IsoSurface's Volume), was changed by an event since it was made.
  std::shared_ptr<const Mesh> meshOf(const Node& geometry, const State& state) {
    const uint64_t revision = deepRevision(geometry, 0);
    auto& cached = resources_.meshes[&geometry];
    if (!cached.mesh || cached.revision != revision)
      cached = {revision, geometry.type().name == "IsoSurface"
                              ? isoSurfaceOf(geometry, state)
                              : tessellateNode(geometry, *state.scene, diagnostics_)};
    return cached.mesh;
  }

  // Revisions only grow, so their sum over a node and the nodes it holds changes
  // whenever any of them does.
  static uint64_t deepRevision(const Node& node, int depth) {
    uint64_t sum = node.revision;
    if (depth >= 4) return sum;
    for (size_t i = 0; i < node.valueCount(); ++i) {
      const Node* const* one = std::get_if<Node*>(&node.value(i));
      if (const Node* held = one ? renderedNode(*one) : nullptr)
        sum += deepRevision(*held, depth + 1);
    }
    return sum;
  }

  // The data a Volume node names: the first of its urls that reads.
  std::shared_ptr<const VolumeData> volumeDataOf(const Node& node, const Scene& scene) {
    for (const std::string& url : valueOr(node, "url", std::vector<std::string>{})) {
      std::string path = resolveUrl(scene.url, url);
      if (path.empty()) {
        diagnostics_.warning(node.location(),
                             "Volume: only local files are read; skipping \"" + url + "\"");
        continue;
      }
      if (!resources_.loadVolume) return nullptr;
      if (auto data = resources_.loadVolume(path, diagnostics_)) return data;
    }
    return nullptr;
  }

  // Voxel index to the Volume node's local frame: the file's orientation and spacing, or
  // the node's `size` box.
  static glm::dmat4 indexToLocalOf(const Node& node, const VolumeData& data) {
    glm::vec3 size = valueOr(node, "size", glm::vec3(0.0f));
    if (size.x <= 0.0f || size.y <= 0.0f || size.z <= 0.0f) return data.indexToLocal();
    glm::dvec3 scale = glm::dvec3(size) / glm::dvec3(data.dims);
    return glm::translate(glm::dmat4(1.0), -glm::dvec3(size) * 0.5 + scale * 0.5) *
           glm::scale(glm::dmat4(1.0), scale);
  }

  // valueRange 0 0 means the data's own minimum and maximum.
  static glm::vec2 valueRangeOf(const Node& node, const VolumeData& data) {
    glm::vec2 range = valueOr(node, "valueRange", glm::vec2(0.0f));
    return range.x == range.y ? glm::vec2(data.valueRange) : range;
  }

  std::shared_ptr<const Mesh> isoSurfaceOf(const Node& iso, const State& state) {
    const Node* volumeNode = nodeOf(iso, "volume");
    if (!volumeNode || volumeNode->type().name != "Volume") {
      diagnostics_.warnOnce("isosurface-volume", iso.location(),
                            "IsoSurface: volume is not a Volume node; nothing is drawn");
      return nullptr;
    }
    auto data = volumeDataOf(*volumeNode, *state.scene);
    if (!data) return nullptr;
    IsoSurfaceParameters parameters;
    parameters.value = valueOr(iso, "value", 0.5f);
    parameters.step = std::max(valueOr(iso, "step", 1), 1);
    parameters.valueRange = valueRangeOf(*volumeNode, *data);
    parameters.indexToLocal = glm::mat4(indexToLocalOf(*volumeNode, *data));
    Mesh mesh = extractIsoSurface(*data, parameters);
    if (mesh.indices.empty()) return nullptr;
    return std::make_shared<const Mesh>(std::move(mesh));
  }

  // X3D voxels: an ImageTexture3D names a volume file; PixelTexture3D and ComposedTexture3D
  // hold or stack their voxels, made into a volume once per node.
  std::shared_ptr<const VolumeData> x3dVoxelsOf(const Node& voxels, const Scene& scene) {
    const std::string& type = voxels.type().name;
    if (type == "ImageTexture3D") return volumeDataOf(voxels, scene);
    auto cached = resources_.madeVolumes.find(&voxels);
    if (cached != resources_.madeVolumes.end()) return cached->second;
    std::shared_ptr<const VolumeData> made;
    if (type == "PixelTexture3D") {
      made = volumeFromPixels3d(valueOr(voxels, "image", std::vector<int32_t>{}));
    } else if (type == "ComposedTexture3D") {
      std::vector<std::shared_ptr<const TextureImage>> slices;
      for (const Node* slice : nodesOf(voxels, "texture"))
        if (const Node* texture = renderedNode(slice)) slices.push_back(textureOf(*texture, scene));
      made = volumeFromSlices(slices);
    }
    if (!made) diagnostics_.warning(voxels.location(), type + ": no voxels could be made from it");
    resources_.madeVolumes.emplace(&voxels, made);
    return made;
  }

  // Texture values are normalised by their type's range, as a texture unit would.
  static glm::vec2 textureValueRange(const VolumeData& data) {
    if (data.type == VoxelType::uint8) return {0.0f, 255.0f};
    if (data.type == VoxelType::uint16) return {0.0f, 65535.0f};
    return glm::vec2(data.valueRange);
  }

  void addX3dVolume(const Node& node, const State& state) {
    const Node* voxels = nodeOf(node, "voxels");
    if (!voxels) return;
    auto data = x3dVoxelsOf(*voxels, *state.scene);
    if (!data) return;
    VolumeInstance volume;
    volume.id = state.path;
    volume.data = data;
    // X3D: `dimensions` is the box the voxels fill, centred at the origin.
    glm::dvec3 size = glm::dvec3(valueOr(node, "dimensions", glm::vec3(1.0f)));
    glm::dvec3 scale = size / glm::dvec3(data->dims);
    volume.indexToWorld =
        state.model * glm::mat4(glm::translate(glm::dmat4(1.0), -size * 0.5 + scale * 0.5) *
                                glm::scale(glm::dmat4(1.0), scale));
    volume.valueRange = textureValueRange(*data);
    if (node.type().name == "VolumeData") {
      if (const Node* style = nodeOf(node, "renderStyle"))
        applyVolumeStyle(*style, volume, *state.scene);
    } else {
      volume.styling = stylingOf(node, *state.scene);
    }
    volume.unitDistanceWorld =
        static_cast<float>(std::min({scale.x, scale.y, scale.z})) * meanScale(state.model);
    if (volume.transfer.unitDistance > 0.0f)
      volume.unitDistanceWorld = volume.transfer.unitDistance * meanScale(state.model);
    volume.scopedLights = state.scopedLights;
    volume.clipRegions = state.clipRegions;
    volume.sortedGroup = state.sortedGroup;
    list_.volumes.push_back(std::move(volume));
    noteDrawn(&TraversalObservations::volumes, list_.volumes.size(), node, node, state);
  }

  // A VolumeData's own style: an opacity map and Shaded map onto the transfer function and
  // material every method draws; the other styles go into the volume's styling.
  void applyVolumeStyle(const Node& style, VolumeInstance& volume, const Scene& scene) {
    if (!valueOr(style, "enabled", true)) return;
    VolumeStyle made = styleOf(style, scene, true, 0);
    if (made.kind == VolumeStyle::Kind::opacityMap) {
      volume.transfer = made.transfer;
      return;
    }
    if (made.kind == VolumeStyle::Kind::shaded) {
      volume.material = made.material;
      return;
    }
    // Methods that draw no styles still classify by the first opacity map of a sequence.
    if (made.kind == VolumeStyle::Kind::composed)
      for (const VolumeStyle& inner : made.styles)
        if (inner.enabled && inner.kind == VolumeStyle::Kind::opacityMap) {
          volume.transfer = inner.transfer;
          break;
        }
    volume.styling = VolumeStyling{};
    volume.styling->styles.push_back(std::move(made));
  }

  // SegmentedVolumeData and IsoSurfaceVolumeData: a style per segment or per surface.
  VolumeStyling stylingOf(const Node& node, const Scene& scene) {
    VolumeStyling styling;
    for (const Node* style : nodesOf(node, "renderStyle"))
      if (const Node* shown = renderedNode(style))
        styling.styles.push_back(styleOf(*shown, scene, false, 0));
    if (node.type().name == "SegmentedVolumeData") {
      styling.data = VolumeStyling::Data::segmented;
      styling.segmentEnabled = valueOr(node, "segmentEnabled", std::vector<bool>{});
      if (const Node* ids = nodeOf(node, "segmentIdentifiers"))
        styling.segmentIdentifiers = x3dVoxelsOf(*ids, scene);
      return styling;
    }
    styling.data = VolumeStyling::Data::isoSurface;
    styling.surfaceTolerance = valueOr(node, "surfaceTolerance", 0.0f);
    styling.surfaceValues = valueOr(node, "surfaceValues", std::vector<float>{});
    if (nodeOf(node, "gradients"))
      diagnostics_.warnOnce("isosurface-gradients", node.location(),
                            "IsoSurfaceVolumeData: gradients is not used; the gradient is "
                            "computed from the voxels");
    // One surface value and a contour step: contours at every step within [0, 1], all
    // drawn with the first style (X3D §41.4.3).
    float step = valueOr(node, "contourStepSize", 0.0f);
    if (styling.surfaceValues.size() == 1 && step > 0.0f && std::isfinite(step)) {
      constexpr int kMaxContours = 256;
      step = std::max(step, 1.0f / kMaxContours);
      float first = styling.surfaceValues[0];
      for (float v = first - step; v >= 0.0f; v -= step) styling.surfaceValues.push_back(v);
      for (float v = first + step; v <= 1.0f; v += step) styling.surfaceValues.push_back(v);
      std::sort(styling.surfaceValues.begin(), styling.surfaceValues.end());
    }
    return styling;
  }

  static VolumeStyle::Weight weightOf(const Node& node, std::string_view field) {
    using W = VolumeStyle::Weight;
    static const std::unordered_map<std::string_view, W> weights = {
        {"CONSTANT", W::constant},
        {"ALPHA1", W::alpha1},
        {"ALPHA2", W::alpha2},
        {"ONE_MINUS_ALPHA1", W::oneMinusAlpha1},
        {"ONE_MINUS_ALPHA2", W::oneMinusAlpha2},
        {"TABLE", W::table},
    };
    auto it = weights.find(valueOr(node, field, std::string("CONSTANT")));
    return it == weights.end() ? W::constant : it->second;
  }

  // One render style node as plain data. `topLevel`: a VolumeData's own style, where a
  // ProjectionVolumeStyle may stand (it is not composable).
  VolumeStyle styleOf(const Node& node, const Scene& scene, bool topLevel, int depth) {
    using K = VolumeStyle::Kind;
    static const std::unordered_map<std::string_view, K> kinds = {
        {"OpacityMapVolumeStyle", K::opacityMap},
        {"ProjectionVolumeStyle", K::projection},
        {"ShadedVolumeStyle", K::shaded},
        {"BoundaryEnhancementVolumeStyle", K::boundaryEnhancement},
        {"EdgeEnhancementVolumeStyle", K::edgeEnhancement},
        {"SilhouetteEnhancementVolumeStyle", K::silhouetteEnhancement},
        {"ToneMappedVolumeStyle", K::toneMapped},
        {"CartoonVolumeStyle", K::cartoon},
        {"ComposedVolumeStyle", K::composed},
        {"BlendedVolumeStyle", K::blended},
    };
    VolumeStyle style;
    const std::string& type = node.type().name;
    auto kind = kinds.find(type);
    if (kind == kinds.end() || depth > 16) {
      diagnostics_.warnOnce("volume-style-" + type, node.location(),
                            type +
                                " is not a volume render style here; the default "
                                "classification is used");
      return style;
    }
    style.kind = kind->second;
    style.enabled = valueOr(node, "enabled", true);
    if (style.kind == K::projection && !topLevel) {
      diagnostics_.warnOnce("volume-style-projection-nested", node.location(),
                            "ProjectionVolumeStyle is drawn only as a VolumeData's own "
                            "renderStyle; here the default classification is used");
      style.kind = K::opacityMap;
      return style;
    }
    switch (style.kind) {
      case K::opacityMap:
        if (const Node* table = nodeOf(node, "transferFunction")) {
          if (table->type().name == "TransferFunction") {
            style.transfer = transferFromTable(*table);
          } else if (auto image = textureOf(*table, scene);
                     image && image->width > 0 && image->height > 0) {
            style.transfer = transferFromImage(*image);
          }
        }
        break;
      case K::projection: {
        std::string projection = valueOr(node, "type", std::string("MAX"));
        style.type = projection == "MIN"       ? VolumeStyle::Projection::min
                     : projection == "AVERAGE" ? VolumeStyle::Projection::average
                                               : VolumeStyle::Projection::max;
        style.intensityThreshold = valueOr(node, "intensityThreshold", 0.0f);
        break;
      }
      case K::shaded:
        if (valueOr(node, "lighting", false)) {
          style.material = materialOf(nodeOf(node, "material"));
          style.material->lit = true;
        }
        break;
      case K::boundaryEnhancement:
        style.retainedOpacity = valueOr(node, "retainedOpacity", style.retainedOpacity);
        style.boundaryOpacity = valueOr(node, "boundaryOpacity", style.boundaryOpacity);
        style.opacityFactor = valueOr(node, "opacityFactor", style.opacityFactor);
        break;
      case K::edgeEnhancement:
        style.edgeColor = valueOr(node, "edgeColor", style.edgeColor);
        style.gradientThreshold = valueOr(node, "gradientThreshold", style.gradientThreshold);
        break;
      case K::silhouetteEnhancement:
        style.silhouetteRetainedOpacity =
            valueOr(node, "silhouetteRetainedOpacity", style.silhouetteRetainedOpacity);
        style.silhouetteBoundaryOpacity =
            valueOr(node, "silhouetteBoundaryOpacity", style.silhouetteBoundaryOpacity);
        style.silhouetteSharpness = valueOr(node, "silhouetteSharpness", style.silhouetteSharpness);
        break;
      case K::toneMapped:
        style.coolColor = valueOr(node, "coolColor", style.coolColor);
        style.warmColor = valueOr(node, "warmColor", style.warmColor);
        break;
      case K::cartoon:
        style.colorSteps = std::clamp(valueOr(node, "colorSteps", style.colorSteps), 1, 64);
        style.orthogonalColor = valueOr(node, "orthogonalColor", style.orthogonalColor);
        style.parallelColor = valueOr(node, "parallelColor", style.parallelColor);
        break;
      case K::composed:
        for (const Node* inner : nodesOf(node, "renderStyle"))
          if (const Node* shown = renderedNode(inner))
            style.styles.push_back(styleOf(*shown, scene, false, depth + 1));
        break;
      case K::blended:
        if (const Node* inner = nodeOf(node, "renderStyle"))
          style.styles.push_back(styleOf(*inner, scene, false, depth + 1));
        if (const Node* voxels = nodeOf(node, "voxels")) style.voxels = x3dVoxelsOf(*voxels, scene);
        if (style.voxels) style.voxelsRange = textureValueRange(*style.voxels);
        style.weightConstant1 = valueOr(node, "weightConstant1", style.weightConstant1);
        style.weightConstant2 = valueOr(node, "weightConstant2", style.weightConstant2);
        style.weightFunction1 = weightOf(node, "weightFunction1");
        style.weightFunction2 = weightOf(node, "weightFunction2");
        for (auto [field, table] :
             {std::pair{"weightTransferFunction1", &style.weightTransferFunction1},
              std::pair{"weightTransferFunction2", &style.weightTransferFunction2}})
          if (const Node* texture = nodeOf(node, field)) *table = textureOf(*texture, scene);
        break;
    }
    return style;
  }

  void addVolume(const Node& node, const Node* material, const Node* texture, const State& state) {
    std::shared_ptr<const VolumeData> data = volumeDataOf(node, *state.scene);
    if (!data) return;
    VolumeInstance volume;
    volume.id = state.path;
    volume.data = data;
    glm::dmat4 indexToLocal = indexToLocalOf(node, *data);
    volume.indexToWorld = state.model * glm::mat4(indexToLocal);
    volume.valueRange = valueRangeOf(node, *data);
    if (texture && texture->type().name == "TransferFunction") {
      volume.transfer = transferFromTable(*texture);
    } else if (texture) {
      auto image = textureOf(*texture, *state.scene);
      if (image && image->width > 0 && image->height > 0)
        volume.transfer = transferFromImage(*image);
    }
    // unitDistance 0 means the smallest voxel spacing, in local units.
    float smallestSpacing =
        static_cast<float>(std::min({glm::length(indexToLocal[0]), glm::length(indexToLocal[1]),
                                     glm::length(indexToLocal[2])}));
    float unit =
        volume.transfer.unitDistance > 0.0f ? volume.transfer.unitDistance : smallestSpacing;
    volume.unitDistanceWorld = unit * meanScale(state.model);
    if (material) {
      volume.material = materialOf(material);
      // Material.transparency t scales extinction by (1 − t): the same as stretching the
      // distance over which the opacity is reached.
      float keep = 1.0f - volume.material->transparency;
      if (keep <= 0.0f) return;
      volume.unitDistanceWorld /= keep;
    }
    volume.scopedLights = state.scopedLights;
    volume.clipRegions = state.clipRegions;
    volume.perspective = valueOr(node, "perspective", true);
    volume.intermediate = valueOr(node, "intermediate", false);
    volume.slice = valueOr(node, "slice", -1);
    volume.sliceAxis = std::clamp(valueOr(node, "sliceAxis", 2), 0, 2);
    volume.sortedGroup = state.sortedGroup;
    list_.volumes.push_back(std::move(volume));
  }

  const Scene& root_;
  const TraversalOptions& options_;
  TraversalResources& resources_;
  Diagnostics& diagnostics_;
  RenderList list_;
  bool headlight_ = true;
  float visibilityLimit_ = 0.0f;
  int32_t nextSortedGroup_ = 0;
  glm::mat4 attachMotion_{1.0f};
};

}  // namespace

const ViewpointInfo* findViewpoint(const std::vector<ViewpointInfo>& viewpoints,
                                   std::string_view nameOrIndex) {
  const ViewpointInfo* found = nullptr;
  for (const ViewpointInfo& v : viewpoints)
    if (v.name == nameOrIndex || v.description == nameOrIndex) found = &v;
  size_t index = 0;
  auto [end, error] =
      std::from_chars(nameOrIndex.data(), nameOrIndex.data() + nameOrIndex.size(), index);
  if (!found && error == std::errc() && end == nameOrIndex.data() + nameOrIndex.size() &&
      index < viewpoints.size())
    found = &viewpoints[index];
  return found;
}

std::vector<ViewpointInfo> listViewpoints(const Scene& scene) {
  Bindables bindables;
  for (const Node* node : scene.rootNodes) bindables.collect(node, glm::mat4(1.0f), 0);
  return bindables.viewpoints;
}

BindableNodes listBindables(const Scene& scene) {
  Bindables bindables;
  for (const Node* node : scene.rootNodes) bindables.collect(node, glm::mat4(1.0f), 0);
  BindableNodes out;
  for (const ViewpointInfo& v : bindables.viewpoints) out.viewpoints.push_back(v.node);
  out.navigationInfos = std::move(bindables.navigationInfos);
  out.backgrounds = std::move(bindables.backgrounds);
  for (const auto& [fog, model] : bindables.fogs) out.fogs.push_back(fog);
  return out;
}

RenderList buildRenderList(const Scene& scene, const TraversalOptions& options,
                           TraversalResources& resources, Diagnostics& diagnostics) {
  return Traverser(scene, options, resources, diagnostics).run();
}

std::string resolveUrl(const std::string& base, const std::string& url) {
  std::string path = url;
  if (path.starts_with("file://"))
    path = path.substr(7);
  else if (path.starts_with("file:"))
    path = path.substr(5);
  if (path.find("://") != std::string::npos || path.starts_with("urn:") || path.empty()) return {};
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(base).parent_path() / p;
  return p.lexically_normal().string();
}

}  // namespace volscene
