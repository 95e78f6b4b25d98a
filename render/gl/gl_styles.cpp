#include "render/gl/gl_styles.h"

#include <cmath>

namespace volscene::gl {
namespace {

// Operation codes, as applyVolumeStyles in gl_shaders.cpp reads them.
enum class Op : int {
  boundary = 1,
  silhouette = 2,
  edge = 3,
  toneMapped = 4,
  cartoon = 5,
  shaded = 6
};

void push(std::vector<glm::vec4>& ops, Op op, glm::vec3 p, glm::vec4 a = glm::vec4(0.0f),
          glm::vec4 b = glm::vec4(0.0f)) {
  ops.push_back(glm::vec4(static_cast<float>(op), p));
  ops.push_back(a);
  ops.push_back(b);
}

// `depth` 1: a child of the VolumeData's own ComposedVolumeStyle.
bool flatten(const VolumeStyle& style, int depth, bool& mapped, std::vector<glm::vec4>& ops) {
  using K = VolumeStyle::Kind;
  if (!style.enabled) return true;
  switch (style.kind) {
    case K::opacityMap:
      // The traversal put the sequence's first opacity map into the transfer function.
      if (mapped || depth != 1 || !ops.empty()) return false;
      mapped = true;
      return true;
    case K::projection:  // only a VolumeData's own style, handled by raycastStyle
    case K::blended:
      return false;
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
        if (!flatten(inner, depth + 1, mapped, ops)) return false;
      return true;
  }
  return false;
}

}  // namespace

std::optional<RaycastStyle> raycastStyle(const VolumeStyling& styling) {
  if (styling.data != VolumeStyling::Data::volume) return std::nullopt;
  RaycastStyle out;
  if (styling.styles.size() == 1 && styling.styles[0].enabled &&
      styling.styles[0].kind == VolumeStyle::Kind::projection) {
    out.projection = 1 + static_cast<int>(styling.styles[0].type);
    out.intensityThreshold = styling.styles[0].intensityThreshold;
    return out;
  }
  bool mapped = false;
  for (const VolumeStyle& style : styling.styles)
    if (!flatten(style, 0, mapped, out.ops)) return std::nullopt;
  return out;
}

}  // namespace volscene::gl
