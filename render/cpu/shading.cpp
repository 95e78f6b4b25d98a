#include "render/cpu/shading.h"

#include <algorithm>
#include <cmath>

namespace volscene {

namespace {

glm::dvec3 safeNormalize(const glm::dvec3& v, const glm::dvec3& fallback) {
  double len = glm::length(v);
  return len > 0.0 ? v / len : fallback;
}

/// Colours at ascending angles, colours[0] at angle 0 and colours[i] at angles[i-1], the
/// last colour beyond the last angle; `colors` is not empty.
glm::dvec3 interpolateByAngle(const std::vector<float>& angles,
                              const std::vector<glm::vec3>& colors, double angle) {
  size_t n = std::min(angles.size(), colors.size() - 1);
  double previous = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double next = angles[i];
    if (angle <= next) {
      double span = next - previous;
      double f = span > 0.0 ? (angle - previous) / span : 1.0;
      return glm::mix(glm::dvec3(colors[i]), glm::dvec3(colors[i + 1]), std::clamp(f, 0.0, 1.0));
    }
    previous = next;
  }
  return glm::dvec3(colors[n]);
}

}  // namespace

std::vector<ShadingLight> lightsFor(const RenderList& list, const std::vector<uint32_t>& scoped) {
  glm::dvec3 forward = glm::dvec3(glm::mat3_cast(list.camera.orientation) * glm::vec3(0, 0, -1));
  std::vector<ShadingLight> lights;
  auto add = [&](const Light& light) {
    // The headlight points where the viewer looks, whatever the traversal stored.
    glm::dvec3 dir = light.headlight ? forward : glm::dvec3(light.direction);
    lights.push_back({&light, safeNormalize(dir, glm::dvec3(0.0, 0.0, -1.0))});
  };
  for (const Light& light : list.lights)
    if (light.global) add(light);
  for (uint32_t index : scoped)
    if (index < list.lights.size() && !list.lights[index].global) add(list.lights[index]);
  return lights;
}

glm::dvec3 vrmlLighting(const std::vector<ShadingLight>& lights, const SurfaceMaterial& material,
                        const glm::dvec3& diffuse, const glm::dvec3& point,
                        const glm::dvec3& normal, const glm::dvec3& toViewer) {
  glm::dvec3 sum(0.0);
  for (const ShadingLight& shading : lights) {
    const Light& light = *shading.light;
    glm::dvec3 toLight = -shading.direction;
    double attenuation = 1.0, spot = 1.0;
    if (light.kind != Light::Kind::directional) {
      glm::dvec3 offset = glm::dvec3(light.position) - point;
      double dL = glm::length(offset);
      if (dL > static_cast<double>(light.radius)) continue;  // on_i = 0 beyond the radius
      toLight = safeNormalize(offset, glm::dvec3(0.0, 0.0, 1.0));
      glm::dvec3 a(light.attenuation);
      attenuation = 1.0 / std::max(a.x + a.y * dL + a.z * dL * dL, 1.0);
      if (light.kind == Light::Kind::spot) {
        double angle = std::acos(std::clamp(glm::dot(-toLight, shading.direction), -1.0, 1.0));
        double cutOff = light.cutOffAngle, beam = light.beamWidth;
        if (angle >= cutOff) continue;
        spot = angle <= beam ? 1.0 : (angle - cutOff) / (beam - cutOff);
      }
    }
    double intensity = light.intensity;
    glm::dvec3 ambient = static_cast<double>(light.ambientIntensity) * diffuse *
                         static_cast<double>(material.ambientIntensity);
    double nDotL = glm::dot(normal, toLight);
    glm::dvec3 lit = ambient;
    if (nDotL > 0.0) {
      glm::dvec3 h = safeNormalize(toLight + toViewer, normal);
      double nDotH = std::max(glm::dot(normal, h), 0.0);
      lit += intensity * diffuse * nDotL +
             intensity * glm::dvec3(material.specularColor) *
                 std::pow(nDotH, static_cast<double>(material.shininess) * 128.0);
    }
    sum += glm::dvec3(light.color) * attenuation * spot * lit;
  }
  return glm::dvec3(material.emissiveColor) + sum;
}

glm::dvec4 sampleTexture(const TextureImage& texture, glm::dvec2 st) {
  int w = texture.width, h = texture.height;
  if (w <= 0 || h <= 0 || texture.texels.size() < static_cast<size_t>(w) * static_cast<size_t>(h))
    return glm::dvec4(1.0);
  auto wrap = [](int i, int n, bool repeat) {
    if (repeat) return ((i % n) + n) % n;
    return std::clamp(i, 0, n - 1);
  };
  // Clamp-to-edge also clamps the coordinate, as GL_CLAMP_TO_EDGE does.
  if (!texture.repeatS) st.x = std::clamp(st.x, 0.0, 1.0);
  if (!texture.repeatT) st.y = std::clamp(st.y, 0.0, 1.0);
  double x = st.x * w - 0.5, y = st.y * h - 0.5;
  double fx = std::floor(x), fy = std::floor(y);
  if (!std::isfinite(fx) || !std::isfinite(fy) || std::abs(fx) > 1e9 || std::abs(fy) > 1e9)
    return glm::dvec4(texture.texels[0]);
  int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  double ax = x - fx, ay = y - fy;
  auto texel = [&](int i, int j) {
    int tx = wrap(i, w, texture.repeatS), ty = wrap(j, h, texture.repeatT);
    return glm::dvec4(
        texture.texels[static_cast<size_t>(ty) * static_cast<size_t>(w) + static_cast<size_t>(tx)]);
  };
  glm::dvec4 bottom = glm::mix(texel(x0, y0), texel(x0 + 1, y0), ax);
  glm::dvec4 top = glm::mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), ax);
  return glm::mix(bottom, top, ay);
}

glm::dvec3 backgroundColor(const Background& background, const glm::dvec3& direction) {
  glm::dvec3 d = safeNormalize(direction, glm::dvec3(0.0, 0.0, -1.0));
  double fromZenith = std::acos(std::clamp(d.y, -1.0, 1.0));
  const double pi = 3.14159265358979323846;
  if (!background.groundAngle.empty() && background.groundColor.size() >= 2) {
    double fromNadir = pi - fromZenith;
    if (fromNadir <= background.groundAngle.back())
      return interpolateByAngle(background.groundAngle, background.groundColor, fromNadir);
  }
  if (background.skyColor.empty()) return glm::dvec3(0.0);
  return interpolateByAngle(background.skyAngle, background.skyColor, fromZenith);
}

double fogFactor(const Fog& fog, double distance) {
  double range = fog.visibilityRange;
  if (range <= 0.0) return 1.0;
  if (distance >= range) return 0.0;
  return fog.exponential ? std::exp(-distance / (range - distance)) : (range - distance) / range;
}

}  // namespace volscene
