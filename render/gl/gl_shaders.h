#pragma once

// GLSL 4.50 sources of the GL renderer. The buffer layouts here mirror the structs in
// gl_renderer.cpp (std430).

#include <string>

namespace volscene::gl {

/// Surface vertex shader.
std::string surfaceVertexShader();
/// Surface fragment shader; `capture` appends translucent fragments to per-pixel lists
/// instead of writing colour.
std::string surfaceFragmentShader(bool capture);
/// Full-screen triangle.
std::string fullscreenVertexShader();
/// The ray caster: sorts the pixel's captured fragments and integrates `volumeCount`
/// volumes between them, in front of the opaque surface or the background.
std::string raycastFragmentShader(int volumeCount);

}  // namespace volscene::gl
