#include "render/cpu/reference.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <thread>
#include <type_traits>
#include <unordered_map>

#include "render/cpu/bvh.h"
#include "render/cpu/clip.h"
#include "render/cpu/cpu_raycast.h"
#include "render/cpu/lines.h"
#include "render/cpu/shading.h"

namespace volscene {

namespace {

// Opacity is clamped to 1 − 2⁻²⁰ before σ = −ln(1 − α)/u, so σ stays finite (at most
// 13.9/u): a sample that reaches "opacity 1" lets 1e-6 through per unitDistance.
constexpr double kMaxOpacity = 1.0 - 1.0 / 1048576.0;
// Below this transmittance nothing behind can change a pixel by 1/255 (or by 1e-5).
constexpr double kOpaqueTransmittance = 1e-6;
// At most this many steps in one interval between events, however small the spacing.
constexpr double kMaxStepsPerInterval = 1 << 22;
constexpr int kTileSize = 16;

struct PreparedBatch {
  const SurfaceBatch* batch = nullptr;
  glm::dmat3 normalMatrix{1.0};
  /// A mirroring model matrix turns counter-clockwise local faces clockwise in world space.
  bool mirrored = false;
  std::vector<ShadingLight> lights;
};

struct PreparedVolume {
  const VolumeInstance* instance = nullptr;
  const VolumeData* data = nullptr;
  glm::dmat4 worldToIndex{1.0};
  /// Index-space gradient to world-space gradient: the inverse transpose of indexToWorld.
  glm::dmat3 gradientToWorld{1.0};
  glm::dvec3 centre{0.0};
  double step = 1.0;  ///< world units, before the step factor
  double unitDistance = 1.0;
  double extinctionScale = 1.0;  ///< 1 − Material.transparency
  double sliceThickness = 1.0;   ///< world spacing along sliceAxis
  double valueLo = 0.0, valueScale = 0.0;
  int rank = 0;  ///< order within its sorted group, nearest box centre first
  std::vector<ShadingLight> lights;
  const VolumeStyling* styling = nullptr;
};

/// One volume along one pixel's ray: world point = worldA + t·worldB (the pixel ray itself,
/// or for `perspective FALSE` the parallel ray at equal eye depth), its index-space image,
/// and the part [t0, t1] of the ray inside the box.
struct VolumeSpan {
  const PreparedVolume* volume = nullptr;
  glm::dvec3 worldA{0.0}, worldB{0.0}, indexA{0.0}, indexB{0.0};
  double t0 = 0.0, t1 = 0.0;
  double pathScale = 1.0;  ///< |worldB|: path length per unit t
  bool parallel = false;
  int layer = 0;
};

struct CastVolume;

/// A volume's samples on one interval of a cpuraycast ray, sample k at p0 + k·dp (index
/// space), and the walk through its bricks (Amanatides & Woo): the brick it is in, the k at
/// which it crosses into the next one along each axis (∞ where none is left), the k it
/// takes to cross one, and the run of samples [.., until) whose bricks are all `occupied`
/// or all empty.
struct CastSpan {
  const CastVolume* volume = nullptr;
  const VolumeSpan* span = nullptr;
  glm::vec3 p0{0.0f}, dp{0.0f};
  float pathScale = 1.0f;
  glm::ivec3 brick{0}, dir{0};
  glm::vec3 next{0.0f}, delta{0.0f};
  int until = 0;
  bool occupied = false;
};

struct Scratch {
  std::vector<CastSpan> castSpans;
  std::vector<BvhHit> hits;
  std::vector<SurfaceFragment> fragments;
  std::vector<VolumeSpan> spans;
  std::vector<double> bounds;
  std::vector<VolumeSpan*> active;
};

struct Frame {
  const RenderList* list = nullptr;
  int width = 0, height = 0;
  glm::dmat4 clipToWorld{1.0};
  glm::dvec3 eye{0.0}, forward{0.0, 0.0, -1.0};
  double stepFactor = 1.0;
  TriangleBvh bvh;
  std::vector<PreparedBatch> batches;
  std::vector<PreparedVolume> volumes;  ///< integrated along the ray
  std::vector<PreparedVolume> slices;   ///< `slice k`: one rectangle each
  ScreenLines lines;                    ///< line and point batches
  /// Projection and iso-surface volumes: their samples along a ray become fragments.
  std::vector<PreparedVolume> fragmentVolumes;
  std::vector<PreparedClipRegion> clips;
};

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

bool keptByClips(const Frame& frame, const std::vector<uint32_t>& regions, const glm::dvec3& p) {
  for (uint32_t r : regions)
    if (r < frame.clips.size() && !frame.clips[r].keeps(p)) return false;
  return true;
}

glm::dvec3 applyFog(const Frame& frame, const glm::dvec3& color, const glm::dvec3& point) {
  const Fog& fog = frame.list->fog;
  if (fog.visibilityRange <= 0.0f) return color;
  double f0 = fogFactor(fog, glm::length(point - frame.eye));
  return glm::mix(glm::dvec3(fog.color), color, f0);
}

/// The volume is usable only when its voxels are all present and its placement invertible.
bool prepareVolume(const RenderList& list, const VolumeInstance& instance, PreparedVolume& out) {
  const VolumeData* data = instance.data.get();
  if (!data || !data->voxels) return false;
  glm::ivec3 dims = data->dims;
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) return false;
  double count = static_cast<double>(dims.x) * dims.y * dims.z;
  if (count * static_cast<double>(voxelSize(data->type)) >
      static_cast<double>(data->voxels->size()))
    return false;
  glm::dmat4 indexToWorld(instance.indexToWorld);
  glm::dmat3 linear(indexToWorld);
  double det = glm::determinant(linear);
  if (!finite(indexToWorld) || det == 0.0 || !std::isfinite(det)) return false;
  out.instance = &instance;
  out.data = data;
  out.worldToIndex = glm::inverse(indexToWorld);
  out.gradientToWorld = glm::transpose(glm::inverse(linear));
  out.centre = glm::dvec3(indexToWorld * glm::dvec4(glm::dvec3(dims) * 0.5 - 0.5, 1.0));
  double spacing =
      std::min({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
  if (!(spacing > 0.0) || !std::isfinite(spacing)) return false;
  out.step = spacing / 8.0;
  int axis = std::clamp(instance.sliceAxis, 0, 2);
  out.sliceThickness = glm::length(linear[axis]);
  out.unitDistance = instance.unitDistanceWorld > 0.0f && std::isfinite(instance.unitDistanceWorld)
                         ? static_cast<double>(instance.unitDistanceWorld)
                         : spacing;
  out.extinctionScale = instance.extinctionScale();
  double lo = instance.valueRange.x, hi = instance.valueRange.y;
  out.valueLo = lo;
  // A degenerate range maps every value to 0.
  out.valueScale = hi > lo ? 1.0 / (hi - lo) : 0.0;
  out.lights = lightsFor(list, instance.scopedLights);
  out.styling = instance.styling ? &*instance.styling : nullptr;
  return true;
}

/// A projection or iso-surface volume: drawn as fragments, not integrated.
bool drawnAsFragments(const PreparedVolume& v) {
  const VolumeStyling* styling = v.styling;
  if (!styling) return false;
  if (styling->data == VolumeStyling::Data::isoSurface) return true;
  return styling->data == VolumeStyling::Data::volume && !styling->styles.empty() &&
         styling->styles[0].enabled && styling->styles[0].kind == VolumeStyle::Kind::projection;
}

/// The frame's prepared surfaces, volumes and lines; `indexSurfaces` false leaves the
/// world-space BVH empty (the picker intersects each mesh's own).
Frame prepareFrame(const RenderList& list, int width, int height, const ReferenceOptions& options,
                   bool indexSurfaces = true) {
  Frame frame;
  frame.list = &list;
  frame.width = width;
  frame.height = height;
  const Camera& camera = list.camera;
  frame.clipToWorld = glm::inverse(glm::dmat4(camera.projectionMatrix(width, height)) *
                                   glm::dmat4(camera.viewMatrix()));
  frame.eye = glm::dvec3(camera.position);
  frame.forward =
      glm::normalize(glm::dvec3(glm::mat3_cast(camera.orientation) * glm::vec3(0, 0, -1)));
  frame.stepFactor = options.step > 0.0f && std::isfinite(options.step) ? options.step : 1.0;

  for (const ClipRegion& region : list.clipRegions) frame.clips.emplace_back(region);

  std::vector<BvhTriangle> triangles;
  for (const SurfaceBatch& batch : list.surfaces) {
    if (!batch.mesh || batch.mesh->primitive != Primitive::triangles) continue;
    glm::dmat4 model(batch.modelMatrix);
    glm::dmat3 linear(model);
    double det = glm::determinant(linear);
    if (!finite(model) || det == 0.0 || !std::isfinite(det)) continue;
    uint32_t index = static_cast<uint32_t>(frame.batches.size());
    frame.batches.push_back({&batch, glm::transpose(glm::inverse(linear)), det < 0.0,
                             lightsFor(list, batch.scopedLights)});
    if (!indexSurfaces) continue;
    const Mesh& mesh = *batch.mesh;
    std::vector<glm::dvec3> world(mesh.positions.size());
    for (size_t i = 0; i < world.size(); ++i)
      world[i] = glm::dvec3(model * glm::dvec4(glm::dvec3(mesh.positions[i]), 1.0));
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
      uint32_t a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
      if (a >= world.size() || b >= world.size() || c >= world.size()) continue;
      triangles.push_back({world[a], world[b], world[c], index, static_cast<uint32_t>(i / 3)});
    }
  }
  frame.bvh = TriangleBvh(std::move(triangles));
  frame.lines = ScreenLines(list, width, height);

  for (const VolumeInstance& instance : list.volumes) {
    PreparedVolume volume;
    if (!prepareVolume(list, instance, volume)) continue;
    if (instance.slice >= 0)
      frame.slices.push_back(std::move(volume));
    else if (drawnAsFragments(volume))
      frame.fragmentVolumes.push_back(std::move(volume));
    else
      frame.volumes.push_back(std::move(volume));
  }
  // Ranks within each sorted group: nearest box centre first; ties by list order.
  for (PreparedVolume& v : frame.volumes) {
    if (v.instance->sortedGroup < 0) continue;
    double dv = glm::length(v.centre - frame.eye);
    for (const PreparedVolume& w : frame.volumes) {
      if (&w == &v || w.instance->sortedGroup != v.instance->sortedGroup) continue;
      double dw = glm::length(w.centre - frame.eye);
      if (dw < dv || (dw == dv && &w < &v)) ++v.rank;
    }
  }
  return frame;
}

template <class T>
double interpolate(const std::byte* voxels, const size_t (&at)[8], const double (&f)[3]) {
  double v[8];
  for (int c = 0; c < 8; ++c) {
    T stored;
    std::memcpy(&stored, voxels + at[c] * sizeof(T), sizeof stored);
    v[c] = static_cast<double>(stored);
  }
  double c00 = v[0] + f[0] * (v[1] - v[0]), c10 = v[2] + f[0] * (v[3] - v[2]);
  double c01 = v[4] + f[0] * (v[5] - v[4]), c11 = v[6] + f[0] * (v[7] - v[6]);
  double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
  return c0 + f[2] * (c1 - c0);
}

/// Trilinear interpolation at a continuous index (voxel centres at integers), clamped to
/// the edge voxels, of the scaled values (the scale is linear, so it applies afterwards).
double sampleVolume(const VolumeData& data, const glm::dvec3& index) {
  size_t i0[3], i1[3];
  double f[3];
  for (int axis = 0; axis < 3; ++axis) {
    int n = data.dims[axis];
    double x = std::clamp(index[axis], 0.0, static_cast<double>(n - 1));
    int lo = static_cast<int>(std::floor(x));
    if (lo >= n - 1) {
      lo = n - 1;
      x = lo;
    }
    i0[axis] = static_cast<size_t>(lo);
    i1[axis] = static_cast<size_t>(std::min(lo + 1, n - 1));
    f[axis] = x - lo;
  }
  size_t nx = static_cast<size_t>(data.dims.x), nxy = nx * static_cast<size_t>(data.dims.y);
  size_t at[8];
  for (int c = 0; c < 8; ++c)
    at[c] = ((c & 4) ? i1[2] : i0[2]) * nxy + ((c & 2) ? i1[1] : i0[1]) * nx +
            ((c & 1) ? i1[0] : i0[0]);
  const std::byte* voxels = data.voxels->data();
  double stored = visitVoxelType(
      data.type, [&](auto type) { return interpolate<decltype(type)>(voxels, at, f); });
  return stored * data.valueScale + data.valueOffset;
}

/// The index-space gradient of the stored values, by central differences.
glm::dvec3 gradientAt(const VolumeData& data, const glm::dvec3& index) {
  glm::dvec3 g(0.0);
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 e(0.0);
    e[axis] = 1.0;
    g[axis] = 0.5 * (sampleVolume(data, index + e) - sampleVolume(data, index - e));
  }
  return g;
}

/// The unit world-space normal for an index-space gradient, turned toward the viewer (two
/// sided); zero where there is no gradient.
glm::dvec3 normalOf(const PreparedVolume& v, const glm::dvec3& gradient,
                    const glm::dvec3& toViewer) {
  glm::dvec3 g = v.gradientToWorld * gradient;
  double len = glm::length(g);
  if (!(len > 0.0)) return glm::dvec3(0.0);
  glm::dvec3 normal = g / len;
  return glm::dot(normal, toViewer) < 0.0 ? -normal : normal;
}

/// The world-space gradient of the data value at a continuous index (central differences).
glm::dvec3 worldGradient(const PreparedVolume& v, const glm::dvec3& index) {
  return v.gradientToWorld * gradientAt(*v.data, index);
}

/// The transfer function's colour and opacity at a continuous index.
glm::dvec4 classifyValue(const PreparedVolume& v, const glm::dvec3& index) {
  double value = (sampleVolume(*v.data, index) - v.valueLo) * v.valueScale;
  return glm::dvec4(v.instance->transfer.evaluate(static_cast<float>(value)));
}

/// What a render style sees at one sample of one volume.
struct StyleSample {
  const PreparedVolume* volume = nullptr;
  glm::dvec3 index{0.0}, world{0.0}, toViewer{0.0};
  /// The index of the same point in a Blended style's second volume is found from this one.
  glm::ivec3 dims{1};
  glm::dvec3 normal{0.0};          ///< unit, toward the viewer; zero where the gradient is zero
  double gradientMagnitude = 0.0;  ///< normalised value per voxel
  bool surface = false;            ///< an iso-surface crossing, not a sample of extinction
};

StyleSample styleSample(const PreparedVolume& v, const VolumeData& data, double valueScale,
                        const glm::dvec3& index, const glm::dvec3& world,
                        const glm::dvec3& toViewer) {
  glm::dvec3 g = gradientAt(data, index) * valueScale;
  return {&v, index, world, toViewer, data.dims, normalOf(v, g, toViewer), glm::length(g), false};
}

/// The direction toward a light from a point.
glm::dvec3 toLight(const ShadingLight& shading, const glm::dvec3& point) {
  if (shading.light->kind == Light::Kind::directional) return -shading.direction;
  glm::dvec3 offset = glm::dvec3(shading.light->position) - point;
  double len = glm::length(offset);
  return len > 0.0 ? offset / len : -shading.direction;
}

double blendWeight(VolumeStyle::Weight weight, double constant, const TextureImage* table,
                   double alpha1, double alpha2) {
  switch (weight) {
    case VolumeStyle::Weight::constant:
      return constant;
    case VolumeStyle::Weight::alpha1:
      return alpha1;
    case VolumeStyle::Weight::alpha2:
      return alpha2;
    case VolumeStyle::Weight::oneMinusAlpha1:
      return 1.0 - alpha1;
    case VolumeStyle::Weight::oneMinusAlpha2:
      return 1.0 - alpha2;
    case VolumeStyle::Weight::table:
      return table && table->width > 0 ? sampleTexture(*table, {alpha1, alpha2}).r : constant;
  }
  return constant;
}

/// One style's per-sample equation (ISO/IEC 19775-1 §41.4) applied to colour and opacity c
/// (opacity as classified: reached over unitDistance). Styles that need a normal leave a
/// sample without gradient as it is.
glm::dvec4 applyStyle(const VolumeStyle& style, const StyleSample& at, double value, glm::dvec4 c) {
  using K = VolumeStyle::Kind;
  if (!style.enabled) return c;
  const glm::dvec3 n = at.normal;
  const bool hasNormal = glm::dot(n, n) > 0.0;
  const double nv = hasNormal ? std::min(1.0, std::abs(glm::dot(n, at.toViewer))) : 1.0;
  switch (style.kind) {
    case K::opacityMap:
      return glm::dvec4(style.transfer.evaluate(static_cast<float>(value)));
    case K::projection:
      return c;
    case K::shaded:
      // Material.transparency t scales a sample's extinction by (1 − t), as for a Volume,
      // and an iso-surface's opacity by (1 − t), as for a surface (SPEC §2).
      if (style.material) {
        double keep = std::clamp(1.0 - double(style.material->transparency), 0.0, 1.0);
        c.a = at.surface ? c.a * keep : 1.0 - std::pow(1.0 - std::min(c.a, kMaxOpacity), keep);
      }
      if (style.material && hasNormal)
        c = glm::dvec4(glm::clamp(vrmlLighting(at.volume->lights, *style.material, glm::dvec3(c),
                                               at.world, n, at.toViewer),
                                  0.0, 1.0),
                       c.a);
      return c;
    case K::boundaryEnhancement:
      // Og = Ov·(kgc + kgs·|∇f|^kge)
      c.a *= style.retainedOpacity +
             style.boundaryOpacity * std::pow(at.gradientMagnitude, double(style.opacityFactor));
      c.a = std::clamp(c.a, 0.0, 1.0);
      return c;
    case K::silhouetteEnhancement:
      // Os = Ov·(ksc + kss·(1 − |n·V|)^kse)
      if (!hasNormal) return c;
      c.a *=
          style.silhouetteRetainedOpacity +
          style.silhouetteBoundaryOpacity * std::pow(1.0 - nv, double(style.silhouetteSharpness));
      c.a = std::clamp(c.a, 0.0, 1.0);
      return c;
    case K::edgeEnhancement:
      // Where the normal turns away from the view by more than gradientThreshold:
      // Cg = Cv·|n·V| + Ce·(1 − |n·V|).
      if (hasNormal && nv < std::cos(double(style.gradientThreshold)))
        c = glm::dvec4(glm::dvec3(c) * nv + glm::dvec3(style.edgeColor) * (1.0 - nv), c.a);
      return c;
    case K::toneMapped: {
      // Gooch: Σ over lights of ((1 + L·n)/2)·warm + (1 − (1 + L·n)/2)·cool.
      if (!hasNormal) return c;
      glm::dvec3 tone(0.0);
      for (const ShadingLight& light : at.volume->lights) {
        double f = 0.5 * (1.0 + glm::dot(toLight(light, at.world), n));
        tone += f * glm::dvec3(style.warmColor) + (1.0 - f) * glm::dvec3(style.coolColor);
      }
      return glm::dvec4(glm::clamp(tone, 0.0, 1.0), c.a);
    }
    case K::cartoon: {
      // colorSteps flat bands of the angle between normal and view, from parallelColor
      // (facing the viewer) to orthogonalColor (edge on).
      if (!hasNormal) return c;
      double angle = std::acos(nv);
      int steps = std::max(1, style.colorSteps);
      int band = std::min(steps - 1, static_cast<int>(angle / (0.5 * M_PI) * steps));
      double t = steps > 1 ? static_cast<double>(band) / (steps - 1) : 0.0;
      return glm::dvec4(
          glm::mix(glm::dvec3(style.parallelColor), glm::dvec3(style.orthogonalColor), t), c.a);
    }
    case K::composed:
      for (const VolumeStyle& inner : style.styles) c = applyStyle(inner, at, value, c);
      return c;
    case K::blended: {
      if (!style.voxels || !style.voxels->voxels) return c;
      const VolumeData& other = *style.voxels;
      // The same relative position in the second volume's grid.
      glm::dvec3 index2 = (at.index + 0.5) * glm::dvec3(other.dims) / glm::dvec3(at.dims) - 0.5;
      double lo = style.voxelsRange.x, hi = style.voxelsRange.y;
      double scale = hi > lo ? 1.0 / (hi - lo) : 0.0;
      double value2 = (sampleVolume(other, index2) - lo) * scale;
      StyleSample at2 = at;
      glm::dvec3 g2 =
          gradientAt(other, index2) * scale * (glm::dvec3(at.dims) / glm::dvec3(other.dims));
      at2.normal = normalOf(*at.volume, g2, at.toViewer);
      at2.gradientMagnitude = glm::length(g2);
      at2.index = index2;
      at2.dims = other.dims;
      glm::dvec4 c2(TransferFunction{}.evaluate(static_cast<float>(value2)));
      for (const VolumeStyle& inner : style.styles) c2 = applyStyle(inner, at2, value2, c2);
      double w1 = blendWeight(style.weightFunction1, style.weightConstant1,
                              style.weightTransferFunction1.get(), c.a, c2.a);
      double w2 = blendWeight(style.weightFunction2, style.weightConstant2,
                              style.weightTransferFunction2.get(), c.a, c2.a);
      return glm::clamp(c * w1 + c2 * w2, 0.0, 1.0);
    }
  }
  return c;
}

/// The style for a sample of a styled volume, or null for the default classification;
/// `visible` false where a disabled segment holds the sample.
const VolumeStyle* styleFor(const PreparedVolume& v, const glm::dvec3& index, bool& visible) {
  visible = true;
  const VolumeStyling& styling = *v.styling;
  size_t which = 0;
  if (styling.data == VolumeStyling::Data::segmented && styling.segmentIdentifiers &&
      styling.segmentIdentifiers->voxels) {
    const VolumeData& ids = *styling.segmentIdentifiers;
    // The nearest identifier voxel at the same relative position.
    glm::dvec3 at =
        glm::round((index + 0.5) * glm::dvec3(ids.dims) / glm::dvec3(v.data->dims) - 0.5);
    double id = std::round(sampleVolume(ids, at));
    which = id > 0.0 && id < 1e9 ? static_cast<size_t>(id) : 0;
  }
  if (styling.data == VolumeStyling::Data::segmented && which < styling.segmentEnabled.size() &&
      !styling.segmentEnabled[which])
    visible = false;
  return which < styling.styles.size() ? &styling.styles[which] : nullptr;
}

/// Classified colour (lit where the volume has a Material, styled by its X3D render
/// styles, fogged) and opacity at a point.
glm::dvec4 classify(const Frame& frame, const PreparedVolume& v, const glm::dvec3& index,
                    const glm::dvec3& world, const glm::dvec3& toViewer) {
  double value = (sampleVolume(*v.data, index) - v.valueLo) * v.valueScale;
  glm::dvec4 classified(v.instance->transfer.evaluate(static_cast<float>(value)));
  if (v.styling) {
    bool visible = true;
    const VolumeStyle* style = styleFor(v, index, visible);
    if (!visible) return glm::dvec4(0.0);
    if (style)
      classified = applyStyle(*style, styleSample(v, *v.data, v.valueScale, index, world, toViewer),
                              value, classified);
    return glm::dvec4(applyFog(frame, glm::dvec3(classified), world), classified.a);
  }
  glm::dvec3 color = glm::dvec3(classified);
  if (v.instance->material) {
    glm::dvec3 normal = normalOf(v, gradientAt(*v.data, index), toViewer);
    // No gradient, no normal: the sample keeps its classified colour.
    if (glm::dot(normal, normal) > 0.0)
      color = glm::clamp(
          vrmlLighting(v.lights, *v.instance->material, color, world, normal, toViewer), 0.0, 1.0);
  }
  return glm::dvec4(applyFog(frame, color, world), classified.a);
}

/// The face normal of a hit's triangle in world space (counter-clockwise front), not unit.
glm::dvec3 faceNormal(const Frame& frame, const BvhTriangle& tri) {
  glm::dvec3 geometric = glm::cross(tri.v1 - tri.v0, tri.v2 - tri.v0);
  return frame.batches[tri.batch].mirrored ? -geometric : geometric;
}

/// The surface's unit normal at a hit: its interpolated vertex normals, else the face's
/// (the ray's reverse for a degenerate face).
glm::dvec3 surfaceNormal(const Frame& frame, const BvhTriangle& tri, const Ray& ray,
                         const BvhHit& hit) {
  const PreparedBatch& prepared = frame.batches[tri.batch];
  const Mesh& mesh = *prepared.batch->mesh;
  size_t first = static_cast<size_t>(tri.index) * 3;
  uint32_t ia = mesh.indices[first], ib = mesh.indices[first + 1], ic = mesh.indices[first + 2];
  glm::dvec3 w = hit.barycentric;
  glm::dvec3 normal = faceNormal(frame, tri);
  if (mesh.normals.size() == mesh.positions.size())
    normal = prepared.normalMatrix *
             (w.x * glm::dvec3(mesh.normals[ia]) + w.y * glm::dvec3(mesh.normals[ib]) +
              w.z * glm::dvec3(mesh.normals[ic]));
  double len = glm::length(normal);
  return len > 0.0 ? normal / len : -ray.direction;
}

/// Colour and opacity of a surface hit, by the VRML97 lit and unlit colour tables.
SurfaceFragment shadeSurface(const Frame& frame, const Ray& ray, const BvhHit& hit) {
  const BvhTriangle& tri = frame.bvh.triangle(hit.triangle);
  const PreparedBatch& prepared = frame.batches[tri.batch];
  const SurfaceBatch& batch = *prepared.batch;
  const Mesh& mesh = *batch.mesh;
  const SurfaceMaterial& material = batch.material;
  size_t first = static_cast<size_t>(tri.index) * 3;
  uint32_t ia = mesh.indices[first], ib = mesh.indices[first + 1], ic = mesh.indices[first + 2];
  glm::dvec3 w = hit.barycentric;
  glm::dvec3 point = ray.origin + hit.t * ray.direction;

  bool front = glm::dot(faceNormal(frame, tri), ray.direction) < 0.0;
  glm::dvec3 normal = surfaceNormal(frame, tri, ray, hit);
  if (!front) normal = -normal;  // the back of a non-solid face is lit as its front
  size_t n = mesh.positions.size();

  bool hasColor = mesh.colors.size() == n;
  glm::dvec4 vertexColor(1.0);
  if (hasColor)
    vertexColor = w.x * glm::dvec4(mesh.colors[ia]) + w.y * glm::dvec4(mesh.colors[ib]) +
                  w.z * glm::dvec4(mesh.colors[ic]);
  glm::dvec3 base = hasColor ? glm::dvec3(vertexColor)
                             : (material.lit ? glm::dvec3(material.diffuseColor) : glm::dvec3(1.0));
  double alpha =
      (1.0 - static_cast<double>(material.transparency)) * (hasColor ? vertexColor.a : 1.0);
  if (batch.texture && mesh.texCoords.size() == n) {
    glm::dvec2 st = w.x * glm::dvec2(mesh.texCoords[ia]) + w.y * glm::dvec2(mesh.texCoords[ib]) +
                    w.z * glm::dvec2(mesh.texCoords[ic]);
    glm::dvec3 transformed = glm::dmat3(batch.textureTransform) * glm::dvec3(st, 1.0);
    glm::dvec4 texel = sampleTexture(*batch.texture, glm::dvec2(transformed));
    int components = batch.texture->components;
    // Intensity textures modulate the colour; RGB textures replace it; alpha replaces 1 − T.
    base = components <= 2 ? base * texel.r : glm::dvec3(texel);
    if (components == 2 || components == 4) alpha = texel.a;
  }
  glm::dvec3 color = base;
  if (material.lit)
    color = vrmlLighting(prepared.lights, material, base, point, normal,
                         glm::normalize(frame.eye - point));
  color = applyFog(frame, glm::clamp(color, 0.0, 1.0), point);
  return {hit.t, color, std::clamp(alpha, 0.0, 1.0),
          (static_cast<uint64_t>(tri.batch) << 32) | tri.index};
}

/// The world line a volume is sampled along for this pixel.
VolumeSpan spanFor(const Frame& frame, const PreparedVolume& v, const Ray& ray) {
  VolumeSpan span;
  span.volume = &v;
  span.worldA = ray.origin;
  span.worldB = ray.direction;
  double cosTheta = glm::dot(ray.direction, frame.forward);
  double centreDepth = glm::dot(v.centre - frame.eye, frame.forward);
  if (!v.instance->perspective && centreDepth > 0.0 && cosTheta > 0.0) {
    // Weak perspective: the parallel ray through the pixel ray's point at the centre's
    // depth, parameterised so that t keeps its eye depth (t·cosθ) for depth ordering.
    glm::dvec3 atCentre = ray.origin + ray.direction * (centreDepth / cosTheta);
    span.worldA = atCentre - centreDepth * frame.forward;
    span.worldB = cosTheta * frame.forward;
    span.parallel = true;
  }
  span.indexA = glm::dvec3(v.worldToIndex * glm::dvec4(span.worldA, 1.0));
  span.indexB = glm::dvec3(v.worldToIndex * glm::dvec4(span.worldB, 0.0));
  span.pathScale = glm::length(span.worldB);
  span.t0 = -INFINITY;
  span.t1 = INFINITY;
  for (int axis = 0; axis < 3; ++axis) {
    double lo = -0.5, hi = v.data->dims[axis] - 0.5;
    double o = span.indexA[axis], d = span.indexB[axis];
    if (d == 0.0) {
      if (o < lo || o > hi) span.t1 = -INFINITY;
      continue;
    }
    double a = (lo - o) / d, b = (hi - o) / d;
    span.t0 = std::max(span.t0, std::min(a, b));
    span.t1 = std::min(span.t1, std::max(a, b));
  }
  return span;
}

/// Where the ray crosses a `slice k` rectangle in (tNear, tEnd), kept by its clip regions.
struct SliceCrossing {
  double t = 0.0;
  glm::dvec3 index{0.0}, world{0.0};
};
std::optional<SliceCrossing> crossSlice(const Frame& frame, const PreparedVolume& v, const Ray& ray,
                                        double tNear, double tEnd) {
  int axis = std::clamp(v.instance->sliceAxis, 0, 2);
  if (v.instance->slice >= v.data->dims[axis]) return std::nullopt;
  glm::dvec3 o = glm::dvec3(v.worldToIndex * glm::dvec4(ray.origin, 1.0));
  glm::dvec3 d = glm::dvec3(v.worldToIndex * glm::dvec4(ray.direction, 0.0));
  if (d[axis] == 0.0) return std::nullopt;
  double t = (v.instance->slice - o[axis]) / d[axis];
  if (!(t > tNear && t < tEnd)) return std::nullopt;
  glm::dvec3 index = o + t * d;
  index[axis] = v.instance->slice;
  for (int other = 0; other < 3; ++other)
    if (other != axis && (index[other] < -0.5 || index[other] > v.data->dims[other] - 0.5))
      return std::nullopt;
  glm::dvec3 world = ray.origin + t * ray.direction;
  if (!keptByClips(frame, v.instance->clipRegions, world)) return std::nullopt;
  return SliceCrossing{t, index, world};
}

/// Adds the line and point fragments on the ray before tEnd, unlit (VRML97 §4.14.2): the
/// colour per vertex, else the Material's emissiveColor (white without a Material).
void addLineFragments(const Frame& frame, const Ray& ray, double tNear, double tEnd,
                      std::vector<SurfaceFragment>& fragments) {
  frame.lines.forEachHit(ray, tNear, tEnd, [&](const LineHit& hit) {
    const SurfaceBatch& batch = frame.list->surfaces[hit.batch];
    if (!keptByClips(frame, batch.clipRegions, hit.point)) return;
    const SurfaceMaterial& material = batch.material;
    bool hasColor = batch.mesh->colors.size() == batch.mesh->positions.size();
    glm::dvec3 base =
        hasColor ? glm::dvec3(hit.color)
                 : glm::dvec3(material.lit ? material.emissiveColor : material.diffuseColor);
    double alpha =
        (1.0 - static_cast<double>(material.transparency)) * (hasColor ? hit.color.a : 1.0);
    fragments.push_back(
        {hit.t, applyFog(frame, glm::clamp(base, 0.0, 1.0), hit.point), std::clamp(alpha, 0.0, 1.0),
         (uint64_t{1} << 62) | (static_cast<uint64_t>(hit.batch) << 32) | hit.index});
  });
}

/// Adds the `slice k` rectangles the ray crosses before tEnd as fragments.
void addSliceFragments(const Frame& frame, const Ray& ray, double tNear, double tEnd,
                       std::vector<SurfaceFragment>& fragments) {
  for (size_t s = 0; s < frame.slices.size(); ++s) {
    const PreparedVolume& v = frame.slices[s];
    auto crossing = crossSlice(frame, v, ray, tNear, tEnd);
    if (!crossing) continue;
    auto [t, index, world] = *crossing;
    glm::dvec4 c = classify(frame, v, index, world, -ray.direction);
    // The classified opacity is reached over unitDistance; the slice stands for one voxel.
    double alpha =
        1.0 - std::pow(1.0 - std::min(c.a, kMaxOpacity), v.sliceThickness / v.unitDistance);
    fragments.push_back({t, glm::dvec3(c), std::clamp(alpha, 0.0, 1.0), (uint64_t{1} << 63) | s});
  }
}

struct Radiance {
  glm::dvec3 color{0.0};
  double transmittance = 1.0;

  void over(const glm::dvec3& c, double alpha) {
    color += transmittance * alpha * c;
    transmittance *= 1.0 - alpha;
  }
  bool done() const { return transmittance < kOpaqueTransmittance; }
};

/// Integrates the volumes over [ta, tb], an interval no event splits: constant σ and C per
/// step are integrated exactly, C·(1 − e^(−σh)) weighted by the transmittance in front.
void integrateInterval(const Frame& frame, double ta, double tb, Scratch& scratch,
                       Radiance& radiance) {
  double tm = 0.5 * (ta + tb);
  auto& active = scratch.active;
  active.clear();
  double step = INFINITY;
  for (VolumeSpan& span : scratch.spans)
    if (span.t0 < tm && tm < span.t1) {
      active.push_back(&span);
      step = std::min(step, span.volume->step);
    }
  if (active.empty() || !(tb > ta)) return;
  // A sorted group composites its members whole, nearest first: the k-th nearest member
  // present here goes into layer k, integrated behind layers 0 … k−1.
  int layers = 1;
  for (VolumeSpan* span : active) {
    span->layer = 0;
    int group = span->volume->instance->sortedGroup;
    if (group < 0) continue;
    for (const VolumeSpan* other : active)
      if (other->volume->instance->sortedGroup == group && other->volume->rank < span->volume->rank)
        ++span->layer;
    layers = std::max(layers, span->layer + 1);
  }
  step *= frame.stepFactor;
  double steps = std::min(std::ceil((tb - ta) / step), kMaxStepsPerInterval);
  int n = std::max(1, static_cast<int>(steps));
  double h = (tb - ta) / n;
  for (int layer = 0; layer < layers; ++layer)
    for (int k = 0; k < n; ++k) {
      double t = ta + (k + 0.5) * h;
      double sigma = 0.0;
      glm::dvec3 emission(0.0);
      for (const VolumeSpan* span : active) {
        if (span->layer != layer) continue;
        const PreparedVolume& v = *span->volume;
        glm::dvec3 world = span->worldA + t * span->worldB;
        if (!keptByClips(frame, v.instance->clipRegions, world)) continue;
        glm::dvec3 toViewer = span->parallel ? -frame.forward : glm::normalize(frame.eye - world);
        glm::dvec4 c = classify(frame, v, span->indexA + t * span->indexB, world, toViewer);
        double alpha = std::min(c.a, kMaxOpacity);
        if (!(alpha > 0.0)) continue;
        double s = -std::log1p(-alpha) / v.unitDistance * v.extinctionScale * span->pathScale;
        sigma += s;
        emission += s * glm::dvec3(c);
      }
      if (sigma <= 0.0) continue;
      double extinction = std::exp(-sigma * h);
      radiance.color += radiance.transmittance * (emission / sigma) * (1.0 - extinction);
      radiance.transmittance *= extinction;
      if (radiance.done()) return;
    }
}

/// The hits sorted by t, ties by batch and triangle, so that the order is the same on every
/// run.
void sortHits(const Frame& frame, std::vector<BvhHit>& hits) {
  std::sort(hits.begin(), hits.end(), [&](const BvhHit& a, const BvhHit& b) {
    if (a.t != b.t) return a.t < b.t;
    const BvhTriangle &ta = frame.bvh.triangle(a.triangle), &tb = frame.bvh.triangle(b.triangle);
    return std::pair(ta.batch, ta.index) < std::pair(tb.batch, tb.index);
  });
}

/// False for the back face of a solid mesh and for a fragment its clip regions remove.
bool visibleHit(const Frame& frame, const BvhTriangle& tri, const Ray& ray, const BvhHit& hit) {
  const PreparedBatch& prepared = frame.batches[tri.batch];
  if (prepared.batch->mesh->solid && glm::dot(faceNormal(frame, tri), ray.direction) >= 0.0)
    return false;
  return keptByClips(frame, prepared.batch->clipRegions, ray.origin + hit.t * ray.direction);
}

/// The surface and `slice k` fragments on the ray in (tNear, tFar), in compositing order, up
/// to the first opaque one, whose t goes to tEnd (else tFar). True when one is opaque.
bool collectFragments(const Frame& frame, const Ray& ray, double tNear, double tFar,
                      std::vector<BvhHit>& hits, std::vector<SurfaceFragment>& fragments,
                      double& tEnd) {
  hits.clear();
  frame.bvh.intersectAll(ray, tNear, tFar, hits);
  sortHits(frame, hits);
  fragments.clear();
  tEnd = tFar;
  bool opaque = false;
  for (const BvhHit& hit : hits) {
    if (!visibleHit(frame, frame.bvh.triangle(hit.triangle), ray, hit)) continue;
    fragments.push_back(shadeSurface(frame, ray, hit));
    if (fragments.back().alpha >= 1.0) {
      tEnd = hit.t;
      opaque = true;
      break;
    }
  }
  addLineFragments(frame, ray, tNear, tEnd, fragments);
  addSliceFragments(frame, ray, tNear, tEnd, fragments);
  std::sort(fragments.begin(), fragments.end(),
            [](const SurfaceFragment& a, const SurfaceFragment& b) {
              return a.t != b.t ? a.t < b.t : a.order < b.order;
            });
  // An opaque line or point in front of the first opaque triangle ends the ray there.
  auto firstOpaque = std::find_if(fragments.begin(), fragments.end(),
                                  [](const SurfaceFragment& f) { return f.alpha >= 1.0; });
  if (firstOpaque != fragments.end()) {
    tEnd = firstOpaque->t;
    opaque = true;
    fragments.erase(firstOpaque + 1, fragments.end());
  }
  return opaque;
}

/// Visits the samples of a span in [t0, t1] front to back at the volume's step, those its clip
/// regions keep, with their normalised value, until `visit` returns false.
template <class Visit>
void marchSpan(const Frame& frame, const VolumeSpan& span, double t0, double t1, Visit visit) {
  const PreparedVolume& v = *span.volume;
  double h = v.step * frame.stepFactor;
  double steps = std::min(std::ceil((t1 - t0) / h), kMaxStepsPerInterval);
  int n = std::max(1, static_cast<int>(steps));
  h = (t1 - t0) / n;
  for (int k = 0; k <= n; ++k) {
    double t = t0 + k * h;
    glm::dvec3 world = span.worldA + t * span.worldB;
    if (!keptByClips(frame, v.instance->clipRegions, world)) continue;
    glm::dvec3 index = span.indexA + t * span.indexB;
    if (!visit(t, (sampleVolume(*v.data, index) - v.valueLo) * v.valueScale)) return;
  }
}

/// ProjectionVolumeStyle: the MAX, MIN or AVERAGE of the samples in front of the first opaque
/// surface, shown as an opaque grey fragment of that value at the extreme sample's depth (the
/// span's entry for AVERAGE). With an intensityThreshold, MAX stops at the first local
/// maximum at or above it and MIN at the first local minimum at or below it.
void addProjectionFragment(const Frame& frame, const VolumeSpan& span, size_t order,
                           std::vector<SurfaceFragment>& fragments) {
  const VolumeStyle& style = span.volume->styling->styles[0];
  using P = VolumeStyle::Projection;
  const double threshold = style.intensityThreshold;
  const double sign = style.type == P::min ? -1.0 : 1.0;
  double best = -INFINITY, sum = 0.0, tBest = 0.0;
  size_t count = 0;
  marchSpan(frame, span, span.t0, span.t1, [&](double t, double value) {
    if (count++ == 0) tBest = t;
    if (style.type == P::average) {
      sum += value;
      return true;
    }
    if (sign * value > best) {
      best = sign * value;
      tBest = t;
    } else if (threshold > 0.0 && sign * value < best && sign * best >= sign * threshold) {
      return false;  // past the first local extreme beyond the threshold
    }
    return true;
  });
  if (count == 0) return;
  double value = std::clamp(
      style.type == P::average ? sum / static_cast<double>(count) : sign * best, 0.0, 1.0);
  glm::dvec3 world = span.worldA + tBest * span.worldB;
  fragments.push_back(
      {tBest, applyFog(frame, glm::dvec3(value), world), 1.0, (uint64_t{1} << 62) | order});
}

/// IsoSurfaceVolumeData: a fragment where the samples cross a surface value and the gradient
/// magnitude reaches surfaceTolerance, coloured by that surface's style from the default
/// classification of the value made opaque. Ends at the first opaque one.
void addIsoFragments(const Frame& frame, const VolumeSpan& span, size_t order,
                     std::vector<SurfaceFragment>& fragments) {
  const PreparedVolume& v = *span.volume;
  const VolumeStyling& styling = *v.styling;
  double tPrev = 0.0, prev = 0.0;
  bool first = true;
  marchSpan(frame, span, span.t0, span.t1, [&](double t, double value) {
    if (first) {
      first = false;
      tPrev = t;
      prev = value;
      return true;
    }
    double tHit = INFINITY;
    size_t surface = 0;
    for (size_t i = 0; i < styling.surfaceValues.size(); ++i) {
      double s = styling.surfaceValues[i];
      if (!((prev - s) * (value - s) < 0.0 || (value == s && prev != s))) continue;
      double tc = tPrev + (s - prev) / (value - prev) * (t - tPrev);
      if (tc < tHit) {
        tHit = tc;
        surface = i;
      }
    }
    tPrev = t;
    prev = value;
    if (!std::isfinite(tHit)) return true;
    glm::dvec3 world = span.worldA + tHit * span.worldB;
    glm::dvec3 index = span.indexA + tHit * span.indexB;
    glm::dvec3 toViewer = span.parallel ? -frame.forward : glm::normalize(frame.eye - world);
    StyleSample at = styleSample(v, *v.data, v.valueScale, index, world, toViewer);
    if (at.gradientMagnitude < styling.surfaceTolerance) return true;
    at.surface = true;
    double s = styling.surfaceValues[surface];
    glm::dvec4 c(glm::dvec3(v.instance->transfer.evaluate(static_cast<float>(s))), 1.0);
    if (!styling.styles.empty())
      c = applyStyle(styling.styles[std::min(surface, styling.styles.size() - 1)], at, s, c);
    fragments.push_back({tHit, applyFog(frame, glm::dvec3(c), world), std::clamp(c.a, 0.0, 1.0),
                         (uint64_t{1} << 62) | order});
    return fragments.back().alpha < 1.0;
  });
}

/// Adds the fragments of the projection and iso-surface volumes in front of tEnd: first the
/// iso-surfaces, which may end the ray earlier, then the projections of what lies in front.
bool addVolumeFragments(const Frame& frame, const Ray& ray, double tNear, double& tEnd,
                        std::vector<SurfaceFragment>& fragments) {
  if (frame.fragmentVolumes.empty()) return false;
  bool opaque = false;
  auto cutAtFirstOpaque = [&]() {
    std::sort(fragments.begin(), fragments.end(),
              [](const SurfaceFragment& a, const SurfaceFragment& b) {
                return a.t != b.t ? a.t < b.t : a.order < b.order;
              });
    for (size_t i = 0; i < fragments.size(); ++i)
      if (fragments[i].alpha >= 1.0) {
        if (fragments[i].t <= tEnd) {
          tEnd = fragments[i].t;
          opaque = true;
        }
        fragments.resize(i + 1);
        break;
      }
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < frame.fragmentVolumes.size(); ++i) {
      const PreparedVolume& v = frame.fragmentVolumes[i];
      bool iso = v.styling->data == VolumeStyling::Data::isoSurface;
      if (iso != (pass == 0)) continue;
      VolumeSpan span = spanFor(frame, v, ray);
      span.t0 = std::max(span.t0, tNear);
      span.t1 = std::min(span.t1, tEnd);
      if (!(span.t0 < span.t1)) continue;
      if (iso)
        addIsoFragments(frame, span, i, fragments);
      else
        addProjectionFragment(frame, span, i, fragments);
    }
    cutAtFirstOpaque();
  }
  return opaque;
}

PixelRay rayThrough(const glm::dmat4& clipToWorld, const glm::dvec3& eye, int x, int y, int width,
                    int height) {
  double ndcX = 2.0 * (x + 0.5) / width - 1.0;
  double ndcY = 1.0 - 2.0 * (y + 0.5) / height;
  auto unproject = [&](double z) {
    glm::dvec4 p = clipToWorld * glm::dvec4(ndcX, ndcY, z, 1.0);
    return glm::dvec3(p) / p.w;
  };
  glm::dvec3 nearPoint = unproject(-1.0), farPoint = unproject(1.0);
  // The ray runs between the near and far planes, as the GL methods clip it.
  return {Ray{eye, glm::normalize(farPoint - nearPoint)}, glm::length(nearPoint - eye),
          glm::length(farPoint - eye)};
}

/// Pixel (x, y) by the compositing rule, the volumes over each interval between events by
/// `integrate(ta, tb, scratch, radiance)`.
template <class Integrate>
glm::dvec3 renderPixel(const Frame& frame, int x, int y, Scratch& scratch, float* depth,
                       Integrate integrate) {
  auto [ray, tNear, tFar] =
      rayThrough(frame.clipToWorld, frame.eye, x, y, frame.width, frame.height);

  auto& fragments = scratch.fragments;
  double tEnd = tFar;
  bool opaque = collectFragments(frame, ray, tNear, tFar, scratch.hits, fragments, tEnd);
  opaque = addVolumeFragments(frame, ray, tNear, tEnd, fragments) || opaque;

  auto& bounds = scratch.bounds;
  bounds.assign({tNear, tEnd});
  scratch.spans.clear();
  for (const PreparedVolume& v : frame.volumes) {
    VolumeSpan span = spanFor(frame, v, ray);
    span.t0 = std::max(span.t0, tNear);
    span.t1 = std::min(span.t1, tEnd);
    if (!(span.t0 < span.t1)) continue;
    bounds.push_back(span.t0);
    bounds.push_back(span.t1);
    Ray line{span.worldA, span.worldB};
    for (uint32_t r : v.instance->clipRegions)
      if (r < frame.clips.size()) frame.clips[r].crossings(line, span.t0, span.t1, bounds);
    scratch.spans.push_back(span);
  }
  for (const SurfaceFragment& f : fragments) bounds.push_back(f.t);
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());

  Radiance radiance;
  size_t next = 0;
  for (size_t i = 0; i < bounds.size() && !radiance.done(); ++i) {
    for (; next < fragments.size() && fragments[next].t <= bounds[i]; ++next)
      radiance.over(fragments[next].color, fragments[next].alpha);
    if (i + 1 < bounds.size()) integrate(bounds[i], bounds[i + 1], scratch, radiance);
  }
  if (depth)
    *depth = opaque ? static_cast<float>(tEnd * glm::dot(ray.direction, frame.forward))
                    : std::numeric_limits<float>::infinity();
  if (!radiance.done())
    radiance.color +=
        radiance.transmittance * backgroundColor(frame.list->background, ray.direction);
  return radiance.color;
}

/// The image of `frame` with each pixel from `pixel(x, y, scratch, depth)`, tiles shared
/// among `threads` workers (0: one per core); the depth image filled when given.
template <class Pixel>
RgbaImage renderTiles(const Frame& frame, int threads, DepthImage* depthImage, Pixel pixel) {
  int width = frame.width, height = frame.height;
  RgbaImage image(width, height, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  if (depthImage) {
    depthImage->width = width;
    depthImage->height = height;
    depthImage->depth.assign(image.pixels.size(), std::numeric_limits<float>::infinity());
  }
  int tilesX = (width + kTileSize - 1) / kTileSize, tilesY = (height + kTileSize - 1) / kTileSize;
  int tiles = tilesX * tilesY;
  std::atomic<int> nextTile{0};
  // Each pixel is computed on its own from read-only frame data, so the image is the same
  // whichever thread renders which tile.
  auto work = [&]() {
    Scratch scratch;
    for (int tile = nextTile++; tile < tiles; tile = nextTile++) {
      int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
      for (int y = y0; y < std::min(y0 + kTileSize, height); ++y)
        for (int x = x0; x < std::min(x0 + kTileSize, width); ++x) {
          float* depth = depthImage ? &depthImage->at(x, y) : nullptr;
          image.at(x, y) = glm::vec4(glm::vec3(pixel(x, y, scratch, depth)), 1.0f);
        }
    }
  };
  threads =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::clamp(threads, 1, std::max(1, tiles));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return image;
}

// ---------------------------------------------------------------------------------------
// CPU ray casting (cpu_raycast.h): the walk above, a GL ray caster's integrator.

constexpr int kCastBrick = 8;
constexpr int kCastTableSize = 4096;
// As the GL ray caster: what lies behind changes a pixel by less than a quarter level.
constexpr double kCastTermination = 1e-3;

/// A voxel buffer's stored-value range per brick of kCastBrick³ voxels, each brick's
/// including the voxel beyond it on each axis that its samples interpolate towards.
struct BrickRanges {
  std::weak_ptr<const VoxelBuffer> voxels;
  glm::ivec3 bricks{0};
  std::vector<glm::vec2> ranges;
};

// Eight samples of one ray at a time, as vectors: the arithmetic runs in SIMD lanes and only
// the voxel and table reads go lane by lane. The vectors pass between functions by
// reference, never by value: castInterval's plain clone has no AVX, whose registers a
// by-value 32-byte vector would need (GCC warns of the ABI, clang refuses).
constexpr int kLanes = 8;
using Lanes = float __attribute__((vector_size(kLanes * sizeof(float))));
using LaneInts = int32_t __attribute__((vector_size(kLanes * sizeof(int32_t))));

inline __attribute__((always_inline)) void clampLanes(Lanes& x, float lo, float hi) {
  x = x < lo ? lo : x;
  x = x > hi ? hi : x;
}

/// Trilinear values (clamped to the edge voxels) of the samples p0 + (k + l)·dp, l < kLanes.
template <class T>
inline __attribute__((always_inline)) void trilinear(const std::byte* bytes, glm::ivec3 dims,
                                                     glm::vec3 p0, glm::vec3 dp, int k,
                                                     Lanes& values) {
  const T* voxels = reinterpret_cast<const T*>(bytes);
  const Lanes lane = Lanes{0, 1, 2, 3, 4, 5, 6, 7} + static_cast<float>(k);
  LaneInts cell[3];
  Lanes f[3];
  for (int axis = 0; axis < 3; ++axis) {
    Lanes x = p0[axis] + lane * dp[axis];
    clampLanes(x, 0.0f, static_cast<float>(dims[axis] - 1));
    // Non-negative, so truncation is the floor; the last cell is [n − 2, n − 1].
    LaneInts i = __builtin_convertvector(x, LaneInts);
    int last = std::max(dims[axis] - 2, 0);
    i = i > last ? last : i;
    cell[axis] = i;
    f[axis] = x - __builtin_convertvector(i, Lanes);
  }
  size_t nx = static_cast<size_t>(dims.x), nxy = nx * static_cast<size_t>(dims.y);
  size_t dx = dims.x > 1 ? 1 : 0, dy = dims.y > 1 ? nx : 0, dz = dims.z > 1 ? nxy : 0;
  // Read lane by lane into memory, then loaded and converted as vectors: inserting and
  // converting lanes one at a time costs more than the reads. 8- and 16-bit voxels stay
  // integers until then, and both x neighbours of a row come in one read.
  const size_t corner[8] = {0, dx, dy, dy + dx, dz, dz + dx, dz + dy, dz + dy + dx};
  constexpr bool narrow = std::is_integral_v<T> && sizeof(T) <= 2;
  using Read = std::conditional_t<narrow, int32_t, float>;
  Read read[8][kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const T* v = voxels + static_cast<size_t>(cell[2][l]) * nxy +
                 static_cast<size_t>(cell[1][l]) * nx + static_cast<size_t>(cell[0][l]);
    if constexpr (narrow) {
      if (dx == 1) {
        using Pair = std::conditional_t<sizeof(T) == 1, uint16_t, uint32_t>;
        for (int i = 0; i < 8; i += 2) {
          Pair pair;
          std::memcpy(&pair, v + corner[i], sizeof pair);
          T both[2];
          std::memcpy(both, &pair, sizeof both);
          read[i][l] = both[0];
          read[i + 1][l] = both[1];
        }
        continue;
      }
    }
    for (int i = 0; i < 8; ++i) read[i][l] = static_cast<Read>(v[corner[i]]);
  }
  Lanes c[8];
  if constexpr (narrow) {
    for (int i = 0; i < 8; ++i) {
      LaneInts ints;
      std::memcpy(&ints, read[i], sizeof ints);
      c[i] = __builtin_convertvector(ints, Lanes);
    }
  } else {
    std::memcpy(c, read, sizeof c);
  }
  Lanes c00 = c[0] + f[0] * (c[1] - c[0]), c10 = c[2] + f[0] * (c[3] - c[2]);
  Lanes c01 = c[4] + f[0] * (c[5] - c[4]), c11 = c[6] + f[0] * (c[7] - c[6]);
  Lanes c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
  values = c0 + f[2] * (c1 - c0);
}

template <class T>
void brickRangesOf(const std::byte* bytes, glm::ivec3 dims, BrickRanges& out) {
  const T* voxels = reinterpret_cast<const T*>(bytes);
  out.bricks = (dims + kCastBrick - 1) / kCastBrick;
  out.ranges.assign(
      static_cast<size_t>(out.bricks.x) * static_cast<size_t>(out.bricks.y) *
          static_cast<size_t>(out.bricks.z),
      glm::vec2(std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()));
  size_t nx = static_cast<size_t>(dims.x), nxy = nx * static_cast<size_t>(dims.y);
  // Voxel (x, y, z) belongs to brick x / 8 and, as the one beyond, to brick x / 8 − 1 when
  // x is a multiple of 8: its value widens both ranges.
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y) {
      const T* row = voxels + static_cast<size_t>(z) * nxy + static_cast<size_t>(y) * nx;
      for (int bz = z / kCastBrick; bz >= std::max(0, (z - 1) / kCastBrick); --bz)
        for (int by = y / kCastBrick; by >= std::max(0, (y - 1) / kCastBrick); --by) {
          glm::vec2* line =
              &out.ranges[(static_cast<size_t>(bz) * static_cast<size_t>(out.bricks.y) +
                           static_cast<size_t>(by)) *
                          static_cast<size_t>(out.bricks.x)];
          for (int bx = 0; bx < out.bricks.x; ++bx) {
            int x0 = std::max(0, bx * kCastBrick), x1 = std::min(dims.x - 1, (bx + 1) * kCastBrick);
            glm::vec2 r = line[bx];
            for (int x = x0; x <= x1; ++x) {
              float v = static_cast<float>(row[x]);
              r = glm::vec2(std::min(r.x, v), std::max(r.y, v));
            }
            line[bx] = r;
          }
        }
    }
}

void brickRangesFor(const VolumeData& data, BrickRanges& out) {
  visitVoxelType(data.type, [&](auto type) {
    brickRangesOf<decltype(type)>(data.voxels->data(), data.dims, out);
  });
}

/// A volume of the frame as the caster samples it: stored value → table entry, the table
/// (rgb, extinction per world unit), and which bricks a sample may find opacity in.
struct CastVolume {
  const std::byte* voxels = nullptr;
  glm::ivec3 dims{0};
  VoxelType type = VoxelType::uint8;
  float entryScale = 0.0f, entryOffset = 0.0f;  ///< entry = clamp(stored·scale + offset)
  std::vector<glm::vec4> table;
  glm::ivec3 bricks{0};
  std::vector<uint8_t> occupied;

  int entry(float stored) const {
    float e = std::clamp(stored * entryScale + entryOffset, 0.0f, kCastTableSize - 1.0f);
    return static_cast<int>(e + 0.5f);
  }
  inline __attribute__((always_inline)) void entries(const Lanes& stored, LaneInts& out) const {
    Lanes e = stored * entryScale + entryOffset;
    clampLanes(e, 0.0f, kCastTableSize - 1.0f);
    out = __builtin_convertvector(e + 0.5f, LaneInts);
  }
  bool occupiedBrick(glm::ivec3 b) const {
    return occupied[(static_cast<size_t>(b.z) * static_cast<size_t>(bricks.y) +
                     static_cast<size_t>(b.y)) *
                        static_cast<size_t>(bricks.x) +
                    static_cast<size_t>(b.x)] != 0;
  }
  /// Starts the span's brick walk at its first sample. The edge bricks reach out to the box
  /// faces (samples there take the edge voxels), where the interval ends anyway.
  void startWalk(CastSpan& s) const {
    glm::vec3 c = glm::clamp(s.p0, glm::vec3(0.0f), glm::vec3(dims - 1));
    s.brick = glm::min(glm::ivec3(c) / kCastBrick, bricks - 1);
    for (int axis = 0; axis < 3; ++axis) {
      float d = s.dp[axis];
      s.dir[axis] = d > 0.0f && s.brick[axis] < bricks[axis] - 1 ? 1
                    : d < 0.0f && s.brick[axis] > 0              ? -1
                                                                 : 0;
      if (s.dir[axis] == 0) {
        s.next[axis] = std::numeric_limits<float>::infinity();
        continue;
      }
      float face = static_cast<float>((s.brick[axis] + (s.dir[axis] > 0 ? 1 : 0)) * kCastBrick);
      s.next[axis] = (face - s.p0[axis]) / d;
      s.delta[axis] = static_cast<float>(kCastBrick) / std::abs(d);
    }
    s.until = 0;
  }
  /// Walks on through the bricks of the run that starts at the walk's brick, those all
  /// occupied or all empty as it is: sets `occupied` and `until`, the first sample past the
  /// run (at most `limit`), and leaves the walk in the brick after it.
  void walkRun(CastSpan& s, int limit) const {
    s.occupied = occupiedBrick(s.brick);
    for (;;) {
      int axis =
          s.next.x <= s.next.y ? (s.next.x <= s.next.z ? 0 : 2) : (s.next.y <= s.next.z ? 1 : 2);
      float cross = s.next[axis];
      if (!(cross < static_cast<float>(limit))) {
        s.until = limit;
        return;
      }
      s.brick[axis] += s.dir[axis];
      bool last = s.dir[axis] > 0 ? s.brick[axis] == bricks[axis] - 1 : s.brick[axis] == 0;
      s.next[axis] = last ? std::numeric_limits<float>::infinity() : cross + s.delta[axis];
      if (occupiedBrick(s.brick) != s.occupied) {
        // A sample within 10⁻⁴ step of the face may go with the far brick: it reads the
        // near brick's last voxels with a weight of at most that.
        s.until = std::max(static_cast<int>(std::ceil(cross - 1e-4f)), 0);
        return;
      }
    }
  }
};

CastVolume castVolume(const PreparedVolume& v, const BrickRanges& ranges) {
  CastVolume cast;
  const VolumeData& data = *v.data;
  cast.voxels = data.voxels->data();
  cast.dims = data.dims;
  cast.type = data.type;
  // normalised = (stored·valueScale + valueOffset − valueLo)·v.valueScale
  double scale = data.valueScale * v.valueScale * (kCastTableSize - 1);
  cast.entryScale = static_cast<float>(scale);
  cast.entryOffset =
      static_cast<float>((data.valueOffset - v.valueLo) * v.valueScale * (kCastTableSize - 1));
  cast.table.resize(kCastTableSize);
  std::vector<int> opaqueBefore(kCastTableSize + 1, 0);
  double perWorld = v.extinctionScale / v.unitDistance;
  for (int i = 0; i < kCastTableSize; ++i) {
    glm::dvec4 c(v.instance->transfer.evaluate(static_cast<float>(i) / (kCastTableSize - 1)));
    double sigma = -std::log1p(-std::clamp(c.a, 0.0, kMaxOpacity)) * perWorld;
    cast.table[static_cast<size_t>(i)] = glm::vec4(glm::vec3(c), static_cast<float>(sigma));
    opaqueBefore[static_cast<size_t>(i) + 1] =
        opaqueBefore[static_cast<size_t>(i)] + (sigma > 0.0 ? 1 : 0);
  }
  cast.bricks = ranges.bricks;
  cast.occupied.resize(ranges.ranges.size());
  for (size_t b = 0; b < ranges.ranges.size(); ++b) {
    glm::vec2 r = ranges.ranges[b];
    int e0 = cast.entry(r.x), e1 = cast.entry(r.y);
    if (e0 > e1) std::swap(e0, e1);
    cast.occupied[b] =
        opaqueBefore[static_cast<size_t>(e1) + 1] > opaqueBefore[static_cast<size_t>(e0)];
  }
  return cast;
}

/// The caster's frame: the reference's, its volumes sampled through CastVolume (same order
/// as frame.volumes).
struct CastFrame {
  Frame frame;
  std::vector<CastVolume> volumes;
};

/// e^x for x ≤ 0 in each lane, within 2·10⁻⁷ relative: 2^(x·log₂e) split into a power of
/// two and a polynomial on [−½, ½], so that the sample loop takes no libm call.
inline __attribute__((always_inline)) void expNonPositive(const Lanes& x, Lanes& out) {
  Lanes y = (x < -80.0f ? -80.0f : x) * 1.44269504f;
  // Round to nearest through truncation of a positive number.
  LaneInts i = __builtin_convertvector(y + 128.5f, LaneInts) - 128;
  Lanes f = y - __builtin_convertvector(i, Lanes);
  Lanes p =
      1.0f + f * (0.693147181f +
                  f * (0.240226507f +
                       f * (0.0555041087f +
                            f * (0.00961812911f + f * (0.00133335581f + f * 0.000154035304f)))));
  LaneInts bits = (i + 127) << 23;
  Lanes scale;
  std::memcpy(&scale, &bits, sizeof scale);
  out = p * scale;
}

/// Integrates the volumes over [ta, tb] as the GL ray caster does: equal steps no longer
/// than the step, one sample at each centre, whole empty bricks jumped. Clip regions cannot
/// change inside an interval (their crossings are events), so they are tested once.
__attribute__((target_clones("avx2,default"))) void castInterval(const CastFrame& cast, double ta,
                                                                 double tb, Scratch& scratch,
                                                                 Radiance& radiance) {
  const Frame& frame = cast.frame;
  if (radiance.transmittance < kCastTermination || !(tb > ta)) return;
  double tm = 0.5 * (ta + tb);
  auto& spans = scratch.castSpans;
  spans.clear();
  double step = INFINITY;
  int group = -1;
  for (VolumeSpan& span : scratch.spans) {
    if (!(span.t0 < tm && tm < span.t1)) continue;
    const PreparedVolume& v = *span.volume;
    const CastVolume& cv = cast.volumes[static_cast<size_t>(&v - frame.volumes.data())];
    int g = v.instance->sortedGroup;
    // Styles, and members of one sorted group sharing the interval, go by the reference's rule.
    if (v.styling || (g >= 0 && g == group))
      return integrateInterval(frame, ta, tb, scratch, radiance);
    if (g >= 0) group = g;
    if (!keptByClips(frame, v.instance->clipRegions, span.worldA + tm * span.worldB)) continue;
    CastSpan& cs = spans.emplace_back();
    cs.volume = &cv;
    cs.span = &span;
    cs.pathScale = static_cast<float>(span.pathScale);
    step = std::min(step, v.step);
  }
  if (spans.empty()) return;
  step *= frame.stepFactor;
  int n =
      static_cast<int>(std::clamp(std::ceil((tb - ta) / step - 1e-4), 1.0, kMaxStepsPerInterval));
  double h = (tb - ta) / n;
  for (CastSpan& s : spans) {
    s.p0 = glm::vec3(s.span->indexA + (ta + 0.5 * h) * s.span->indexB);
    s.dp = glm::vec3(s.span->indexB * h);
  }
  const bool fog = frame.list->fog.visibilityRange > 0.0f;
  const float hf = static_cast<float>(h);
  float transmittance = static_cast<float>(radiance.transmittance);
  glm::vec3 color(0.0f);
  for (CastSpan& s : spans) s.volume->startWalk(s);
  for (int k = 0; k < n && transmittance >= kCastTermination;) {
    // Up to kLanes samples from k on, all in occupied or all in empty runs of each span.
    int end = std::min(n, k + kLanes), next = n;
    bool sampled = false;
    for (CastSpan& s : spans) {
      while (k >= s.until) s.volume->walkRun(s, n);
      end = std::min(end, s.until);
      if (s.occupied)
        sampled = true;
      else
        next = std::min(next, s.until);
    }
    if (!sampled) {
      k = next;
      continue;
    }
    Lanes sigma{}, red{}, green{}, blue{};
    for (CastSpan& s : spans) {
      if (!s.occupied) continue;
      const CastVolume& cv = *s.volume;
      Lanes values;
      visitVoxelType(
          cv.type, [&](auto type) __attribute__((always_inline)) {
            trilinear<decltype(type)>(cv.voxels, cv.dims, s.p0, s.dp, k, values);
          });
      LaneInts entry;
      cv.entries(values, entry);
      const PreparedVolume& v = *s.span->volume;
      const bool lit = v.instance->material.has_value();
      if (!lit && !fog) {
        // Every lane, without a branch (those past `end` are not composited); the entries
        // read into memory and loaded as vectors, as the voxels are.
        float read[4][kLanes];
        for (int l = 0; l < kLanes; ++l) {
          const glm::vec4& c = cv.table[static_cast<size_t>(entry[l])];
          for (int i = 0; i < 4; ++i) read[i][l] = c[i];
        }
        Lanes entries[4];
        std::memcpy(entries, read, sizeof entries);
        Lanes extinction = entries[3] * s.pathScale;
        sigma += extinction;
        red += extinction * entries[0];
        green += extinction * entries[1];
        blue += extinction * entries[2];
        continue;
      }
      for (int l = 0; l < end - k; ++l) {
        const glm::vec4& c = cv.table[static_cast<size_t>(entry[l])];
        if (!(c.a > 0.0f)) continue;
        glm::vec3 sampleColor(c);
        if (lit || fog) {
          double t = ta + (k + l + 0.5) * h;
          glm::dvec3 world = s.span->worldA + t * s.span->worldB;
          glm::dvec3 toViewer =
              s.span->parallel ? -frame.forward : glm::normalize(frame.eye - world);
          glm::dvec3 shaded(sampleColor);
          if (lit) {
            glm::dvec3 index = s.span->indexA + t * s.span->indexB;
            glm::dvec3 normal = normalOf(v, gradientAt(*v.data, index), toViewer);
            if (glm::dot(normal, normal) > 0.0)
              shaded = glm::clamp(
                  vrmlLighting(v.lights, *v.instance->material, shaded, world, normal, toViewer),
                  0.0, 1.0);
          }
          sampleColor = glm::vec3(applyFog(frame, shaded, world));
        }
        float extinction = c.a * s.pathScale;
        sigma[l] += extinction;
        red[l] += extinction * sampleColor.r;
        green[l] += extinction * sampleColor.g;
        blue[l] += extinction * sampleColor.b;
      }
    }
    Lanes kept, exponent = -sigma * hf;
    expNonPositive(exponent, kept);
    // Colour per unit opacity of each sample (its emission over its extinction).
    Lanes weight = sigma > 0.0f ? (1.0f - kept) / (sigma > 0.0f ? sigma : 1.0f) : 0.0f;
    float r[kLanes], g[kLanes], b[kLanes], t[kLanes];
    Lanes weighted[] = {weight * red, weight * green, weight * blue};
    std::memcpy(r, &weighted[0], sizeof r);
    std::memcpy(g, &weighted[1], sizeof g);
    std::memcpy(b, &weighted[2], sizeof b);
    std::memcpy(t, &kept, sizeof t);
    for (int l = 0; l < end - k; ++l) {
      color += transmittance * glm::vec3(r[l], g[l], b[l]);
      transmittance *= t[l];
    }
    k = end;
  }
  radiance.color += glm::dvec3(color);
  radiance.transmittance = transmittance;
}

}  // namespace

RgbaImage renderReference(const RenderList& list, int width, int height,
                          const ReferenceOptions& options) {
  if (width <= 0 || height <= 0) return {};
  Frame frame = prepareFrame(list, width, height, options);
  return renderTiles(frame, options.threads, options.depth,
                     [&](int x, int y, Scratch& scratch, float* depth) {
                       return renderPixel(frame, x, y, scratch, depth,
                                          [&](double ta, double tb, Scratch& s, Radiance& r) {
                                            integrateInterval(frame, ta, tb, s, r);
                                          });
                     });
}

struct CpuRaycastCache::Impl {
  std::unordered_map<const VoxelBuffer*, BrickRanges> ranges;
  size_t builds = 0;
};

CpuRaycastCache::CpuRaycastCache() : impl_(std::make_unique<Impl>()) {}
CpuRaycastCache::~CpuRaycastCache() = default;
size_t CpuRaycastCache::builds() const {
  return impl_->builds;
}

RgbaImage renderCpuRaycast(const RenderList& list, int width, int height,
                           const CpuRaycastOptions& options, CpuRaycastCache* cache) {
  if (width <= 0 || height <= 0) return {};
  ReferenceOptions prepare;
  // The reference steps 1/8 of the smallest spacing; the caster one spacing, times S.
  prepare.step = 8.0f * (options.step > 0.0f && std::isfinite(options.step) ? options.step : 1.0f);
  CastFrame cast{prepareFrame(list, width, height, prepare), {}};
  CpuRaycastCache own;
  auto& ranges = (cache ? *cache : own).impl_->ranges;
  std::erase_if(ranges, [](const auto& entry) { return entry.second.voxels.expired(); });
  for (const PreparedVolume& v : cast.frame.volumes) {
    BrickRanges& r = ranges[v.data->voxels.get()];
    if (r.voxels.expired()) {
      r.voxels = v.data->voxels;
      brickRangesFor(*v.data, r);
      ++(cache ? *cache : own).impl_->builds;
    }
    cast.volumes.push_back(castVolume(v, r));
  }
  return renderTiles(cast.frame, options.threads, options.depth,
                     [&](int x, int y, Scratch& scratch, float* depth) {
                       return renderPixel(cast.frame, x, y, scratch, depth,
                                          [&](double ta, double tb, Scratch& s, Radiance& r) {
                                            castInterval(cast, ta, tb, s, r);
                                          });
                     });
}

struct SurfaceTracer::Impl {
  Frame frame;
};

SurfaceTracer::SurfaceTracer(const RenderList& list, int width, int height)
    : impl_(std::make_unique<Impl>(Impl{prepareFrame(list, width, height, {})})) {}

SurfaceTracer::~SurfaceTracer() = default;

bool SurfaceTracer::empty() const {
  return impl_->frame.bvh.size() == 0 && impl_->frame.slices.empty() && impl_->frame.lines.empty();
}

bool SurfaceTracer::trace(const Ray& ray, double tNear, double tFar, std::vector<BvhHit>& hits,
                          std::vector<SurfaceFragment>& fragments) const {
  double tEnd = tFar;
  return collectFragments(impl_->frame, ray, tNear, tFar, hits, fragments, tEnd);
}

// ---------------------------------------------------------------------------------------
// Picking

namespace {

/// The nearest visible surface hit: the ray taken into each batch's mesh frame against the
/// mesh's own BVH (t and the barycentric weights carry over, the map being affine), the
/// hits then ordered as the renderer orders them.
std::optional<PickHit> pickSurface(const Frame& frame, MeshBvhCache& meshes, const Ray& ray,
                                   double tMin, double tMax) {
  struct Candidate {
    BvhTriangle tri;  // in world space, tagged with its batch
    BvhHit hit;
  };
  std::vector<Candidate> candidates;
  std::vector<BvhHit> local;
  for (uint32_t b = 0; b < frame.batches.size(); ++b) {
    const SurfaceBatch& batch = *frame.batches[b].batch;
    const TriangleBvh& bvh = meshes.of(batch.mesh);
    const glm::dmat4 model(batch.modelMatrix);
    const glm::dmat4 toMesh = glm::inverse(model);
    const Ray inMesh{glm::dvec3(toMesh * glm::dvec4(ray.origin, 1.0)),
                     glm::dvec3(toMesh * glm::dvec4(ray.direction, 0.0))};
    local.clear();
    bvh.intersectAll(inMesh, tMin, tMax, local);
    auto world = [&](const glm::dvec3& p) { return glm::dvec3(model * glm::dvec4(p, 1.0)); };
    for (const BvhHit& hit : local) {
      const BvhTriangle& t = bvh.triangle(hit.triangle);
      candidates.push_back({{world(t.v0), world(t.v1), world(t.v2), b, t.index}, hit});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.hit.t != b.hit.t) return a.hit.t < b.hit.t;
    return std::pair(a.tri.batch, a.tri.index) < std::pair(b.tri.batch, b.tri.index);
  });
  for (const Candidate& c : candidates) {
    if (!visibleHit(frame, c.tri, ray, c.hit)) continue;
    const SurfaceBatch* batch = frame.batches[c.tri.batch].batch;
    const Mesh& mesh = *batch->mesh;
    glm::vec2 st(0.0f);
    if (mesh.texCoords.size() == mesh.positions.size()) {
      const size_t first = static_cast<size_t>(c.tri.index) * 3;
      const glm::vec3 w(c.hit.barycentric);
      st = w.x * mesh.texCoords[mesh.indices[first]] +
           w.y * mesh.texCoords[mesh.indices[first + 1]] +
           w.z * mesh.texCoords[mesh.indices[first + 2]];
    }
    return PickHit{PickHit::Kind::surface,
                   static_cast<uint32_t>(batch - frame.list->surfaces.data()),
                   static_cast<float>(c.hit.t),
                   glm::vec3(ray.origin + c.hit.t * ray.direction),
                   glm::vec3(surfaceNormal(frame, c.tri, ray, c.hit)),
                   st};
  }
  return std::nullopt;
}

PickHit volumeHit(const Frame& frame, const PreparedVolume& v, double t, const glm::dvec3& world,
                  glm::dvec3 normal) {
  return {PickHit::Kind::volume, static_cast<uint32_t>(v.instance - frame.list->volumes.data()),
          static_cast<float>(t), glm::vec3(world), glm::vec3(normal)};
}

/// The first sample of a volume on the ray in (tMin, tMax) that its clip regions keep and
/// whose classified opacity reaches the threshold, moved back by bisection to where the
/// opacity crosses it (to the box face or clip boundary where it is reached there).
std::optional<PickHit> pickVolume(const Frame& frame, const PreparedVolume& v, const Ray& ray,
                                  double tMin, double tMax, const PickOptions& options,
                                  std::vector<double>& bounds) {
  VolumeSpan span = spanFor(frame, v, ray);
  span.t0 = std::max(span.t0, tMin);
  span.t1 = std::min(span.t1, tMax);
  if (!(span.t0 < span.t1)) return std::nullopt;
  const Ray line{span.worldA, span.worldB};
  bounds.assign({span.t0, span.t1});
  for (uint32_t r : v.instance->clipRegions)
    if (r < frame.clips.size()) frame.clips[r].crossings(line, span.t0, span.t1, bounds);
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  const double threshold = options.opacityThreshold;
  const double step =
      v.step * (options.step > 0.0f && std::isfinite(options.step) ? options.step : 1.0);
  auto reaches = [&](double t) {
    return classifyValue(v, span.indexA + t * span.indexB).a >= threshold;
  };
  for (size_t i = 0; i + 1 < bounds.size(); ++i) {
    const double ta = bounds[i], tb = bounds[i + 1];
    // No clip boundary lies inside the interval, so its middle speaks for all of it.
    if (!keptByClips(frame, v.instance->clipRegions,
                     line.origin + 0.5 * (ta + tb) * line.direction))
      continue;
    const int n =
        std::max(1, static_cast<int>(std::min(std::ceil((tb - ta) / step), kMaxStepsPerInterval)));
    const double h = (tb - ta) / n;
    double below = ta;
    for (int k = 0; k < n; ++k) {
      double above = ta + (k + 0.5) * h;
      if (!reaches(above)) {
        below = above;
        continue;
      }
      for (int j = 0; j < 24; ++j) {
        const double mid = 0.5 * (below + above);
        (reaches(mid) ? above : below) = mid;
      }
      const glm::dvec3 index = span.indexA + above * span.indexB;
      const glm::dvec3 g = worldGradient(v, index);
      const double length = glm::length(g);
      return volumeHit(frame, v, above, line.origin + above * line.direction,
                       length > 0.0 ? -g / length : -ray.direction);
    }
  }
  return std::nullopt;
}

}  // namespace

PixelRay pixelRay(const Camera& camera, int width, int height, int x, int y) {
  const glm::dmat4 clipToWorld =
      glm::inverse(glm::dmat4(camera.projectionMatrix(std::max(width, 1), std::max(height, 1))) *
                   glm::dmat4(camera.viewMatrix()));
  return rayThrough(clipToWorld, glm::dvec3(camera.position), x, y, std::max(width, 1),
                    std::max(height, 1));
}

struct RayPicker::Impl {
  Frame frame;
  MeshBvhCache own;
  MeshBvhCache* meshes;
};

RayPicker::RayPicker(const RenderList& list, MeshBvhCache* meshes)
    : impl_(std::make_unique<Impl>(Impl{prepareFrame(list, 1, 1, {}, false), {}, meshes})) {
  if (impl_->meshes == nullptr) impl_->meshes = &impl_->own;
}

RayPicker::~RayPicker() = default;

std::optional<PickHit> RayPicker::pick(const Ray& ray, double tMin, double tMax,
                                       const PickOptions& options) const {
  const Frame& frame = impl_->frame;
  std::optional<PickHit> best = pickSurface(frame, *impl_->meshes, ray, tMin, tMax);
  auto nearer = [&](const std::optional<PickHit>& hit) {
    if (hit && (!best || hit->distance < best->distance)) best = hit;
  };
  std::vector<double> bounds;
  for (const PreparedVolume& v : frame.volumes)
    nearer(pickVolume(frame, v, ray, tMin, best ? best->distance : tMax, options, bounds));
  for (const PreparedVolume& v : frame.slices) {
    auto crossing = crossSlice(frame, v, ray, tMin, best ? best->distance : tMax);
    if (!crossing || !(classifyValue(v, crossing->index).a >= options.opacityThreshold)) continue;
    // The rectangle's normal, towards the ray's origin.
    glm::dvec3 normal = glm::normalize(v.gradientToWorld[std::clamp(v.instance->sliceAxis, 0, 2)]);
    if (glm::dot(normal, ray.direction) > 0.0) normal = -normal;
    nearer(volumeHit(frame, v, crossing->t, crossing->world, normal));
  }
  return best;
}

}  // namespace volscene
