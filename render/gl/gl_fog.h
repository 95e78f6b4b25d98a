#pragma once

// VRML97 Fog in the GL methods, by the reference's equation (fogFactor in
// render/cpu/shading.cpp): a colour at eye distance d is mixed toward the fog colour by
// 1 - f(d), with f = (r - d) / r (LINEAR) or exp(-d / (r - d)) (EXPONENTIAL), 0 from r on.

#include <string>

#include "render/gl/gl_functions.h"
#include "runtime/render_list.h"

namespace volscene::gl {

/// True when the frame's Fog is on (a positive visibilityRange).
bool fogOn(const Fog& fog);
/// GLSL: the FOG switch and `vec3 fogged(vec3 color, float distance)`; without fog a macro
/// that is the colour itself, so unfogged shaders pay nothing.
std::string fogShader(bool fog);
/// Sets the fog uniforms of a program compiled with fogShader(true).
void setFogUniforms(Functions& gl, GLuint program, const Fog& fog);

}  // namespace volscene::gl
