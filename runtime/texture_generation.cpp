#include "runtime/texture_generation.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace volscene {

std::optional<TexCoordMode> texCoordModeOf(std::string_view mode) {
  static const std::unordered_map<std::string_view, TexCoordMode> modes = {
      {"SPHERE", TexCoordMode::sphere},
      {"SPHERE-LOCAL", TexCoordMode::sphereLocal},
      {"CAMERASPACENORMAL", TexCoordMode::cameraSpaceNormal},
      {"CAMERASPACEPOSITION", TexCoordMode::cameraSpacePosition},
      {"CAMERASPACEREFLECTIONVECTOR", TexCoordMode::cameraSpaceReflectionVector},
      {"COORD", TexCoordMode::coord},
      {"COORD-EYE", TexCoordMode::coordEye},
  };
  auto it = modes.find(mode);
  if (it == modes.end()) return std::nullopt;
  return it->second;
}

namespace {

glm::vec3 safeNormalize(glm::vec3 v, glm::vec3 fallback) {
  float length = glm::length(v);
  return length > 0.0f && std::isfinite(length) ? v / length : fallback;
}

// OpenGL's GL_SPHERE_MAP of a reflection vector.
glm::vec2 sphereMap(glm::vec3 r) {
  float m = 2.0f * glm::length(r + glm::vec3(0.0f, 0.0f, 1.0f));
  return m > 0.0f ? glm::vec2(r) / m + 0.5f : glm::vec2(0.5f);
}

}  // namespace

std::shared_ptr<const Mesh> withGeneratedTexCoords(const Mesh& mesh, TexCoordMode mode,
                                                   const glm::mat4& modelView) {
  auto out = std::make_shared<Mesh>(mesh);
  const size_t n = mesh.positions.size();
  const bool local = mode == TexCoordMode::sphereLocal || mode == TexCoordMode::coord;
  const glm::mat4 toFrame = local ? glm::mat4(1.0f) : modelView;
  const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(toFrame)));
  out->texCoords.resize(n);
  for (size_t i = 0; i < n; ++i) {
    glm::vec3 p = glm::vec3(toFrame * glm::vec4(mesh.positions[i], 1.0f));
    glm::vec3 normal = i < mesh.normals.size()
                           ? safeNormalize(normalMatrix * mesh.normals[i], glm::vec3(0, 0, 1))
                           : glm::vec3(0, 0, 1);
    // The view direction: from the eye to the vertex in camera space; along −z locally.
    glm::vec3 view = local ? glm::vec3(0, 0, -1) : safeNormalize(p, glm::vec3(0, 0, -1));
    glm::vec3 reflected = glm::reflect(view, normal);
    glm::vec2 st(0.0f);
    switch (mode) {
      case TexCoordMode::sphere:
      case TexCoordMode::sphereLocal:
        st = sphereMap(reflected);
        break;
      case TexCoordMode::cameraSpaceNormal:
        st = glm::vec2(normal);
        break;
      case TexCoordMode::cameraSpaceReflectionVector:
        st = glm::vec2(reflected);
        break;
      case TexCoordMode::cameraSpacePosition:
      case TexCoordMode::coord:
      case TexCoordMode::coordEye:
        st = glm::vec2(p);
        break;
    }
    out->texCoords[i] = st;
  }
  return out;
}

namespace {

enum class Combine {
  modulate,
  modulate2x,
  modulate4x,
  replace,
  selectArg1,
  selectArg2,
  add,
  addSigned,
  addSigned2x,
  subtract,
  off,
};

std::optional<Combine> combineOf(std::string_view name) {
  static const std::unordered_map<std::string_view, Combine> modes = {
      {"MODULATE", Combine::modulate},
      {"MODULATE2X", Combine::modulate2x},
      {"MODULATE4X", Combine::modulate4x},
      {"REPLACE", Combine::replace},
      {"SELECTARG1", Combine::selectArg1},
      {"SELECTARG2", Combine::selectArg2},
      {"ADD", Combine::add},
      {"ADDSIGNED", Combine::addSigned},
      {"ADDSIGNED2X", Combine::addSigned2x},
      {"SUBTRACT", Combine::subtract},
      {"OFF", Combine::off},
  };
  auto it = modes.find(name);
  if (it == modes.end()) return std::nullopt;
  return it->second;
}

float apply(Combine mode, float arg1, float arg2) {
  switch (mode) {
    case Combine::modulate:
      return arg1 * arg2;
    case Combine::modulate2x:
      return 2.0f * arg1 * arg2;
    case Combine::modulate4x:
      return 4.0f * arg1 * arg2;
    case Combine::replace:
    case Combine::selectArg1:
      return arg1;
    case Combine::selectArg2:
    case Combine::off:
      return arg2;
    case Combine::add:
      return arg1 + arg2;
    case Combine::addSigned:
      return arg1 + arg2 - 0.5f;
    case Combine::addSigned2x:
      return 2.0f * (arg1 + arg2 - 0.5f);
    case Combine::subtract:
      return arg1 - arg2;
  }
  return arg1;
}

}  // namespace

std::shared_ptr<TextureImage> combineTextureStages(
    const std::vector<std::shared_ptr<const TextureImage>>& textures,
    const std::vector<std::string>& modes, std::string& why) {
  if (textures.empty() || !textures[0]) {
    why = "a stage has no image";
    return nullptr;
  }
  const TextureImage& first = *textures[0];
  auto out = std::make_shared<TextureImage>();
  out->width = first.width;
  out->height = first.height;
  out->repeatS = first.repeatS;
  out->repeatT = first.repeatT;
  out->texels.assign(first.texels.size(), glm::vec4(1.0f));
  bool color = false, alpha = false;
  for (size_t stage = 0; stage < textures.size(); ++stage) {
    const auto& texture = textures[stage];
    if (!texture) {
      why = "stage " + std::to_string(stage) + " has no image";
      return nullptr;
    }
    if (texture->width != first.width || texture->height != first.height ||
        texture->texels.size() != first.texels.size() || texture->repeatS != first.repeatS ||
        texture->repeatT != first.repeatT) {
      why = "its images differ in size or repeat flags";
      return nullptr;
    }
    // "RGB,ALPHA": the part after a comma is the alpha channel's mode.
    std::string name = stage < modes.size() ? modes[stage] : "MODULATE";
    size_t comma = name.find(',');
    std::string alphaName = comma == std::string::npos ? name : name.substr(comma + 1);
    if (comma != std::string::npos) name.resize(comma);
    auto rgbMode = combineOf(name), alphaMode = combineOf(alphaName);
    if (!rgbMode || !alphaMode) {
      why = "mode \"" + (rgbMode ? alphaName : name) + "\" is not drawn";
      return nullptr;
    }
    if (*rgbMode == Combine::off) continue;
    color = color || texture->components >= 3;
    alpha = alpha || texture->components == 2 || texture->components == 4;
    for (size_t i = 0; i < out->texels.size(); ++i) {
      glm::vec4 arg1 = texture->texels[i], &result = out->texels[i];
      for (int c = 0; c < 3; ++c)
        result[c] = std::clamp(apply(*rgbMode, arg1[c], result[c]), 0.0f, 1.0f);
      result.a = std::clamp(apply(*alphaMode, arg1.a, result.a), 0.0f, 1.0f);
    }
  }
  out->components = (color ? 3 : 1) + (alpha ? 1 : 0);
  return out;
}

}  // namespace volscene
