#include "render/gl/gl_styles.h"

#include <algorithm>
#include <cmath>

namespace volscene::gl {
namespace {

// Operation codes, as applyStyleOp in gl_shaders.cpp reads them.
enum class Op : int {
  boundary = 1,
  silhouette = 2,
  edge = 3,
  toneMapped = 4,
  cartoon = 5,
  shaded = 6,
  blended = 7,
  opacityMap = 8
};

void push(std::vector<glm::vec4>& ops, Op op, glm::vec3 p, glm::vec4 a = glm::vec4(0.0f),
          glm::vec4 b = glm::vec4(0.0f)) {
  ops.push_back(glm::vec4(static_cast<float>(op), p));
  ops.push_back(a);
  ops.push_back(b);
}

/// Flattens one style into out.ops. `transferFirst`: the VolumeData's own style, whose first
/// opacity map at depth 1 the traversal put into the transfer function; `inBlend`: inside a
/// Blended style.
bool flatten(const VolumeStyle& style, int depth, bool transferFirst, bool inBlend,
             RaycastStyle& out) {
  using K = VolumeStyle::Kind;
  std::vector<glm::vec4>& ops = out.ops;
  if (!style.enabled) return true;
  switch (style.kind) {
    case K::opacityMap:
      if (transferFirst && depth == 1 && ops.empty()) return true;
      push(ops, Op::opacityMap, {static_cast<float>(out.maps.size()), 0.0f, 0.0f});
      out.maps.push_back(style.transfer);
      out.opacityAnywhere = true;
      return true;
    case K::projection:  // only a VolumeData's own style, handled by raycastStyle
      return false;
    case K::blended: {
      if (inBlend) return false;
      if (!style.voxels || !style.voxels->voxels) return true;  // the first volume alone
      // A TABLE weight without an image is its constant (-1).
      glm::vec2 tables(-1.0f);
      for (int i = 0; i < 2; ++i) {
        bool table =
            (i == 0 ? style.weightFunction1 : style.weightFunction2) == VolumeStyle::Weight::table;
        const auto& image = i == 0 ? style.weightTransferFunction1 : style.weightTransferFunction2;
        if (!table || !image || image->width <= 0) continue;
        if (image->height <= 0 || image->texels.size() < static_cast<size_t>(image->width) *
                                                             static_cast<size_t>(image->height))
          return false;
        tables[i] = static_cast<float>(out.tables.size());
        out.tables.push_back(image);
      }
      size_t at = ops.size();
      push(ops, Op::blended,
           {static_cast<float>(style.weightFunction1), static_cast<float>(style.weightFunction2),
            0.0f},
           {style.weightConstant1, style.weightConstant2, static_cast<float>(out.volumes.size()),
            0.0f},
           glm::vec4(tables, 0.0f, 0.0f));
      out.volumes.push_back({style.voxels, style.voxelsRange});
      out.opacityAnywhere = true;
      for (const VolumeStyle& inner : style.styles)
        if (!flatten(inner, depth + 1, false, true, out)) return false;
      ops[at].w = static_cast<float>((ops.size() - at) / 3 - 1);
      return true;
    }
    case K::boundaryEnhancement:
      push(ops, Op::boundary, {style.retainedOpacity, style.boundaryOpacity, style.opacityFactor});
      return true;
    case K::silhouetteEnhancement:
      push(ops, Op::silhouette,
           {style.silhouetteRetainedOpacity, style.silhouetteBoundaryOpacity,
            style.silhouetteSharpness});
      return true;
    case K::edgeEnhancement:
      push(ops, Op::edge, {std::cos(style.gradientThreshold), 0.0f, 0.0f}, style.edgeColor);
      return true;
    case K::toneMapped:
      push(ops, Op::toneMapped, glm::vec3(0.0f), style.coolColor, style.warmColor);
      return true;
    case K::cartoon:
      push(ops, Op::cartoon, {static_cast<float>(style.colorSteps), 0.0f, 0.0f},
           style.orthogonalColor, style.parallelColor);
      return true;
    case K::shaded:
      if (style.material) {
        const SurfaceMaterial& m = *style.material;
        push(ops, Op::shaded, {m.ambientIntensity, m.shininess, 1.0f - m.transparency},
             glm::vec4(m.specularColor, 0.0f), glm::vec4(m.emissiveColor, 0.0f));
      }
      return true;
    case K::composed:
      for (const VolumeStyle& inner : style.styles)
        if (!flatten(inner, depth + 1, transferFirst, inBlend, out)) return false;
      return true;
  }
  return false;
}

/// One segment's or surface's style as an entry: its op range in out.ops.
bool flattenEntry(const VolumeStyle& style, RaycastStyle& out, glm::ivec2& range) {
  int first = static_cast<int>(out.ops.size() / 3);
  if (!flatten(style, 0, false, false, out)) return false;
  range = {first, static_cast<int>(out.ops.size() / 3) - first};
  return true;
}

}  // namespace

std::optional<RaycastStyle> raycastStyle(const VolumeStyling& styling) {
  using D = VolumeStyling::Data;
  RaycastStyle out;
  out.data = styling.data;
  if (styling.data == D::volume) {
    if (styling.styles.size() == 1 && styling.styles[0].enabled &&
        styling.styles[0].kind == VolumeStyle::Kind::projection) {
      out.projection = 1 + static_cast<int>(styling.styles[0].type);
      out.intensityThreshold = styling.styles[0].intensityThreshold;
      return out;
    }
    for (const VolumeStyle& style : styling.styles)
      if (!flatten(style, 0, true, false, out)) return std::nullopt;
    return out;
  }
  std::vector<glm::ivec2> ranges(styling.styles.size());
  for (size_t i = 0; i < styling.styles.size(); ++i)
    if (!flattenEntry(styling.styles[i], out, ranges[i])) return std::nullopt;
  if (styling.data == D::segmented) {
    // Identifiers with no style are drawn by the default classification, unless disabled.
    size_t count = std::max(ranges.size(), styling.segmentEnabled.size());
    for (size_t i = 0; i < count; ++i) {
      glm::ivec2 r = i < ranges.size() ? ranges[i] : glm::ivec2(0);
      bool enabled = i >= styling.segmentEnabled.size() || styling.segmentEnabled[i];
      out.entries.emplace_back(r, enabled ? 1 : 0, 0);
    }
    if (styling.segmentIdentifiers && styling.segmentIdentifiers->voxels) {
      out.segmentVolume = static_cast<int>(out.volumes.size());
      out.volumes.push_back({styling.segmentIdentifiers, {0.0f, 1.0f}});
    }
    return out;
  }
  // Iso-surfaces: surface i takes style i, the last style the rest.
  out.surfaceTolerance = styling.surfaceTolerance;
  for (size_t i = 0; i < styling.surfaceValues.size(); ++i) {
    glm::ivec2 r = ranges.empty() ? glm::ivec2(0) : ranges[std::min(i, ranges.size() - 1)];
    out.entries.emplace_back(r, 1, glm::floatBitsToInt(styling.surfaceValues[i]));
  }
  return out;
}

StylePlacement appendStyle(const RaycastStyle& style, FrameStyles& frame) {
  int opBase = static_cast<int>(frame.ops.size() / 3);
  int volumeBase = static_cast<int>(frame.volumes.size());
  int mapBase = static_cast<int>(frame.maps.size());
  int entryBase = static_cast<int>(frame.entries.size());
  float tableBase = static_cast<float>(frame.tables.size());
  for (size_t i = 0; i + 2 < style.ops.size(); i += 3) {
    glm::vec4 p = style.ops[i], a = style.ops[i + 1], b = style.ops[i + 2];
    if (p.x == static_cast<float>(Op::blended)) {
      a.z += static_cast<float>(volumeBase);
      for (int t = 0; t < 2; ++t)
        if (b[t] >= 0.0f) b[t] += tableBase;
    }
    if (p.x == static_cast<float>(Op::opacityMap)) p.y += static_cast<float>(mapBase);
    frame.ops.insert(frame.ops.end(), {p, a, b});
  }
  frame.tables.insert(frame.tables.end(), style.tables.begin(), style.tables.end());
  for (glm::ivec4 e : style.entries) frame.entries.emplace_back(e.x + opBase, e.y, e.z, e.w);
  frame.volumes.insert(frame.volumes.end(), style.volumes.begin(), style.volumes.end());
  frame.maps.insert(frame.maps.end(), style.maps.begin(), style.maps.end());
  StylePlacement placed;
  bool own = style.data == VolumeStyling::Data::volume;
  placed.range = {opBase, own ? static_cast<int>(style.ops.size() / 3) : 0, style.projection,
                  glm::floatBitsToInt(style.intensityThreshold)};
  int data = style.data == VolumeStyling::Data::segmented    ? 1
             : style.data == VolumeStyling::Data::isoSurface ? 2
                                                             : 0;
  int w = style.data == VolumeStyling::Data::isoSurface
              ? glm::floatBitsToInt(style.surfaceTolerance)
          : style.segmentVolume >= 0 ? style.segmentVolume + volumeBase
                                     : -1;
  placed.set = {data + (style.opacityAnywhere ? 16 : 0), entryBase,
                static_cast<int>(style.entries.size()), w};
  return placed;
}

}  // namespace volscene::gl
