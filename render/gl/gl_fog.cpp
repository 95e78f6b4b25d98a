#include "render/gl/gl_fog.h"

#include <glm/gtc/type_ptr.hpp>

namespace volscene::gl {
namespace {

constexpr const char* fogSource = R"glsl(
#define FOG 1
uniform vec3 fogColor;
uniform vec2 fogRange;  // x visibilityRange, y 1 for EXPONENTIAL
vec3 fogged(vec3 color, float distance) {
  float range = fogRange.x;
  float f = distance >= range ? 0.0
            : fogRange.y > 0.5 ? exp(-distance / (range - distance))
                               : (range - distance) / range;
  return mix(fogColor, color, f);
}
)glsl";

constexpr const char* noFogSource = R"glsl(
#define FOG 0
#define fogged(color, distance) (color)
)glsl";

}  // namespace

bool fogOn(const Fog& fog) {
  return fog.visibilityRange > 0.0f;
}

std::string fogShader(bool fog) {
  return fog ? fogSource : noFogSource;
}

void setFogUniforms(Functions& gl, GLuint program, const Fog& fog) {
  gl.ProgramUniform3fv(program, gl.GetUniformLocation(program, "fogColor"), 1,
                       glm::value_ptr(fog.color));
  gl.ProgramUniform2f(program, gl.GetUniformLocation(program, "fogRange"), fog.visibilityRange,
                      fog.exponential ? 1.0f : 0.0f);
}

}  // namespace volscene::gl
