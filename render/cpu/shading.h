#pragma once

// The VRML97 shading pieces the CPU renderers share (ISO/IEC 14772-1 §4.14): the lighting
// equation, texture lookup, Background colours and Fog.

#include <vector>

#include "runtime/render_list.h"

namespace volscene {

/// A light as seen from a shaded point's frame: world-space, headlight resolved.
struct ShadingLight {
  const Light* light = nullptr;
  /// Unit direction the light travels (directional and spot lights).
  glm::dvec3 direction{0.0, 0.0, -1.0};
};

/// The lights that reach a batch or volume: the global ones and its scoped ones.
std::vector<ShadingLight> lightsFor(const RenderList& list, const std::vector<uint32_t>& scoped);

/// OErgb + Σ on·attenuation·spot·ILrgb·(ambient + diffuse + specular), VRML97 §4.14.4,
/// without fog; `normal` and `toViewer` unit length, `diffuse` the ODrgb the tables pick.
/// Specular is 0 where N·L ≤ 0, as OpenGL has it. Not clamped.
glm::dvec3 vrmlLighting(const std::vector<ShadingLight>& lights, const SurfaceMaterial& material,
                        const glm::dvec3& diffuse, const glm::dvec3& point,
                        const glm::dvec3& normal, const glm::dvec3& toViewer);

/// Bilinear lookup at texture coordinate (s, t), t = 0 the bottom row, repeating or
/// clamping to the edge texel per axis.
glm::dvec4 sampleTexture(const TextureImage& texture, glm::dvec2 st);

/// The Background colour seen along a world direction: skyColor by angle from the zenith
/// (skyColor[0] alone when no skyAngle), groundColor by angle from the nadir.
glm::dvec3 backgroundColor(const Background& background, const glm::dvec3& direction);

/// VRML97 fog interpolant f0 at viewer distance dV: 1 = no fog, 0 = all fog colour.
double fogFactor(const Fog& fog, double distance);

}  // namespace volscene
