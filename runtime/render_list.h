#pragma once

// The render list: what a traversal of the world produces for one frame, as plain data
// that the CPU reference, shear-warp and the GL methods all consume and that tests can
// inspect. Everything is in world space unless a member says otherwise. No GL types.

#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/mesh.h"
#include "runtime/volume_data.h"

namespace volscene {

/// The viewer's camera, from the bound Viewpoint (or the default one).
struct Camera {
  glm::vec3 position{0.0f, 0.0f, 10.0f};
  glm::quat orientation{1.0f, 0.0f, 0.0f, 0.0f};
  /// Radians, across the smaller image side (VRML97 Viewpoint).
  float fieldOfView = 0.785398f;
  float nearDistance = 0.1f;
  float farDistance = 1000.0f;

  /// World to eye space (eye looks down -z, y up).
  glm::mat4 viewMatrix() const;
  /// Eye to clip space for an image of width × height pixels (OpenGL conventions).
  glm::mat4 projectionMatrix(int width, int height) const;
};

/// A light source; `global` lights light everything, scoped DirectionalLights only the
/// batches and volumes that list them in `scopedLights`.
struct Light {
  enum class Kind : uint8_t { directional, point, spot };
  Kind kind = Kind::directional;
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  float ambientIntensity = 0.0f;
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};
  glm::vec3 attenuation{1.0f, 0.0f, 0.0f};
  float radius = 100.0f;
  float beamWidth = 1.570796f;
  float cutOffAngle = 0.785398f;
  /// True for the NavigationInfo headlight.
  bool headlight = false;
  /// False for a scoped light (VRML97 DirectionalLight): it lights only the batches and
  /// volumes whose scopedLights list it.
  bool global = true;
};

/// The VRML97 Material, or `lit == false` when the Appearance has none (unlit: the
/// texture or colour, else white).
struct SurfaceMaterial {
  bool lit = true;
  glm::vec3 diffuseColor{0.8f};
  glm::vec3 emissiveColor{0.0f};
  glm::vec3 specularColor{0.0f};
  float ambientIntensity = 0.2f;
  float shininess = 0.2f;
  float transparency = 0.0f;
};

/// A 2D texture image in linear RGBA, rows from the bottom (texture coordinate t = 0).
struct TextureImage {
  int width = 0;
  int height = 0;
  /// 1 (intensity), 2 (intensity, alpha), 3 (RGB) or 4 (RGBA), as VRML counts them.
  int components = 0;
  std::vector<glm::vec4> texels;
  bool repeatS = true;
  bool repeatT = true;
};

/// One drawable surface: a mesh in its local frame, placed by `modelMatrix`.
struct SurfaceBatch {
  /// Stable across frames for the same node path, so GPU caches can key on it.
  uint64_t id = 0;
  std::shared_ptr<const Mesh> mesh;
  glm::mat4 modelMatrix{1.0f};
  SurfaceMaterial material;
  std::shared_ptr<const TextureImage> texture;
  glm::mat3 textureTransform{1.0f};
  /// Indices into RenderList::lights of the scoped lights that reach this batch.
  std::vector<uint32_t> scopedLights;
  /// Indices into RenderList::clipRegions; a fragment is kept only if every region keeps it.
  std::vector<uint32_t> clipRegions;

  /// True when it must be composited in depth order (transparency or texture alpha).
  bool translucent() const;
};

/// A piecewise-linear classification: colour and opacity per key in [0,1]; opacity is
/// what a sample reaches over `unitDistance` local units (SPEC §2).
struct TransferFunction {
  std::vector<float> key{0.0f, 1.0f};
  std::vector<glm::vec3> color{glm::vec3(0.0f), glm::vec3(1.0f)};
  std::vector<float> opacity{0.0f, 1.0f};
  float unitDistance = 0.0f;

  /// Colour (rgb) and opacity (a) at normalised value v, clamped to the first/last key.
  glm::vec4 evaluate(float v) const;
  bool operator==(const TransferFunction&) const = default;
};

/// One analytic or meshed solid of a clip region, in its own frame.
struct ClipShape {
  enum class Kind : uint8_t { box, sphere, cylinder, cone, mesh, halfSpace };
  Kind kind = Kind::box;
  /// World to the shape's frame (the shape's transform, inverted).
  glm::mat4 worldToShape{1.0f};
  glm::vec3 size{2.0f};  ///< box
  float radius = 1.0f;   ///< sphere, cylinder; cone: bottomRadius
  float height = 2.0f;   ///< cylinder, cone
  /// halfSpace: kept where dot(plane.xyz, p) + plane.w >= 0 in the shape frame.
  glm::vec4 plane{0.0f, 1.0f, 0.0f, 0.0f};
  /// mesh: a closed triangle mesh in the shape frame.
  std::shared_ptr<const Mesh> mesh;
};

/// A Clip node's region: the union of its shapes, keeping what is inside or outside.
struct ClipRegion {
  enum class Mode : uint8_t { inside, outside };
  Mode mode = Mode::inside;
  std::vector<ClipShape> shapes;
};

/// An X3D volume render style (ISO/IEC 19775-1 §41.4) as plain data: its kind and the
/// node's parameters; Composed holds its styles in order, Blended its one style in `styles`.
/// Styles act per sample on the normalised value v and the classified colour and opacity.
struct VolumeStyle {
  enum class Kind : uint8_t {
    opacityMap,
    projection,
    shaded,
    boundaryEnhancement,
    edgeEnhancement,
    silhouetteEnhancement,
    toneMapped,
    cartoon,
    composed,
    blended,
  };
  enum class Projection : uint8_t { max, min, average };
  /// BlendedVolumeStyle weightFunction1/2: CONSTANT, ALPHA1, ALPHA2, ONE_MINUS_ALPHA1,
  /// ONE_MINUS_ALPHA2, TABLE.
  enum class Weight : uint8_t { constant, alpha1, alpha2, oneMinusAlpha1, oneMinusAlpha2, table };

  Kind kind = Kind::opacityMap;
  bool enabled = true;
  TransferFunction transfer;  ///< opacityMap
  Projection type = Projection::max;
  float intensityThreshold = 0.0f;
  /// shaded with lighting TRUE: the material that lights it.
  std::optional<SurfaceMaterial> material;
  float retainedOpacity = 0.2f, boundaryOpacity = 0.9f, opacityFactor = 2.0f;
  glm::vec4 edgeColor{0.0f, 0.0f, 0.0f, 1.0f};
  float gradientThreshold = 0.4f;
  float silhouetteRetainedOpacity = 1.0f, silhouetteBoundaryOpacity = 0.0f,
        silhouetteSharpness = 0.5f;
  glm::vec4 coolColor{0.0f, 0.0f, 1.0f, 0.0f}, warmColor{1.0f, 1.0f, 0.0f, 0.0f};
  int32_t colorSteps = 4;
  glm::vec4 orthogonalColor{1.0f}, parallelColor{0.0f, 0.0f, 0.0f, 1.0f};
  std::vector<VolumeStyle> styles;  ///< composed; blended: the style of `voxels`
  /// blended: the second volume (sampled at the same relative position) and its value range.
  std::shared_ptr<const VolumeData> voxels;
  glm::vec2 voxelsRange{0.0f, 1.0f};
  float weightConstant1 = 0.5f, weightConstant2 = 0.5f;
  Weight weightFunction1 = Weight::constant, weightFunction2 = Weight::constant;
  /// TABLE weights: looked up at (s, t) = (opacity 1, opacity 2).
  std::shared_ptr<const TextureImage> weightTransferFunction1, weightTransferFunction2;
};

/// How an X3D volume data node styles its samples; absent for a Volume node and for a
/// VolumeData whose style is a plain opacity map or Shaded (`transfer` and `material` say it).
struct VolumeStyling {
  enum class Data : uint8_t { volume, segmented, isoSurface };
  Data data = Data::volume;
  /// volume: one style; segmented: one per segment identifier; isoSurface: one per surface
  /// value, the last one for the rest. A missing style is the default classification.
  std::vector<VolumeStyle> styles;
  /// segmented: the identifier per voxel (nearest voxel, its value), same relative placement;
  /// null: every voxel is segment 0.
  std::shared_ptr<const VolumeData> segmentIdentifiers;
  /// segmented: a segment whose entry is FALSE is not drawn; missing entries are TRUE.
  std::vector<bool> segmentEnabled;
  /// isoSurface: normalised values, contourStepSize multiples already added.
  std::vector<float> surfaceValues;
  /// isoSurface: crossings where the gradient magnitude (normalised value per voxel) is
  /// below this are not drawn.
  float surfaceTolerance = 0.0f;
};

/// One volume to draw: its data, how it is placed and classified.
struct VolumeInstance {
  uint64_t id = 0;
  std::shared_ptr<const VolumeData> data;
  /// Voxel index (i, j, k) to world: the node's transform times the data's indexToLocal
  /// (or the `size` box). The box is index -0.5 .. dims-0.5.
  glm::mat4 indexToWorld{1.0f};
  /// Data values mapped to [0,1] before classification.
  glm::vec2 valueRange{0.0f, 1.0f};
  TransferFunction transfer;
  /// unitDistance resolved to world units (0 in the node means the smallest spacing).
  float unitDistanceWorld = 1.0f;
  /// Present when the Appearance has a Material: gradient-lit samples.
  std::optional<SurfaceMaterial> material;
  std::vector<uint32_t> scopedLights;
  std::vector<uint32_t> clipRegions;
  bool perspective = true;
  bool intermediate = false;
  int32_t slice = -1;
  int32_t sliceAxis = 2;
  /// Volumes with the same non-negative group belong to one `sorted` MultiVolume: each
  /// is composited whole, back to front. -1: mixed exactly with every other volume.
  int32_t sortedGroup = -1;
  /// X3D render styles, segments and iso-surfaces (SegmentedVolumeData, IsoSurfaceVolumeData).
  std::optional<VolumeStyling> styling;

  /// What Material.transparency t leaves of each sample's extinction, in every method:
  /// 1 − t clamped to [0, 1] (1 without a Material; a t out of range or NaN is clamped).
  double extinctionScale() const;
};

/// Background colours (VRML97 Background without textures).
struct Background {
  std::vector<float> skyAngle;
  std::vector<glm::vec3> skyColor{glm::vec3(0.0f)};
  std::vector<float> groundAngle;
  std::vector<glm::vec3> groundColor;
};

/// VRML97 Fog; visibilityRange 0 disables it.
struct Fog {
  glm::vec3 color{1.0f};
  bool exponential = false;
  float visibilityRange = 0.0f;
};

/// An axis-aligned box in world space; empty when min > max.
struct Bounds {
  glm::vec3 min{1e30f};
  glm::vec3 max{-1e30f};
  bool empty() const { return min.x > max.x; }
  void extend(glm::vec3 p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  glm::vec3 centre() const { return (min + max) * 0.5f; }
};

/// Everything one frame draws.
struct RenderList {
  Camera camera;
  Background background;
  Fog fog;
  std::vector<Light> lights;
  std::vector<SurfaceBatch> surfaces;
  std::vector<VolumeInstance> volumes;
  std::vector<ClipRegion> clipRegions;

  /// The box around every surface and volume (clip regions ignored).
  Bounds bounds() const;
};

}  // namespace volscene
