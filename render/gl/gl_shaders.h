#pragma once

// GLSL 4.50 sources of the GL renderer. The buffer layouts here mirror the structs in
// gl_renderer.cpp (std430).

#include <string>
#include <string_view>

namespace volscene::gl {

/// Surface vertex shader.
std::string surfaceVertexShader();
/// Surface fragment shader; `capture` appends translucent fragments to per-pixel lists
/// instead of writing colour; `fog`: fragments fogged by their distance (gl_fog.h).
std::string surfaceFragmentShader(bool capture, bool fog);
/// Surface fragment shader with the caller's `main` (lights, clips, surfaceColor() and
/// fogged() defined).
std::string surfaceFragmentShaderWithMain(std::string_view mainSource, bool fog);
/// Surface vertex shader that also clips to the slab uniforms slabAxis, slabBounds, slabOrigin.
std::string slabSurfaceVertexShader();
/// Texture units of the ray caster's style volumes (consecutive from the first) and of its
/// opacity-map table, above the volume and clip mask units.
constexpr unsigned styleMapUnit = 47;
constexpr unsigned styleVolumeUnit = 48;
constexpr unsigned styleTableUnit = 56;
/// Style volumes and weight tables one frame may sample.
constexpr int maxStyleVolumes = 8;
constexpr int maxStyleTables = 8;

/// Version, VOLUME_COUNT, lights, clip regions and the volume buffer, for volume passes.
std::string volumeShaderPrelude(int volumeCount);
/// Sampling, classification (transfer and pre-integration tables) and gradient shading of
/// the volumes, after volumeShaderPrelude and the LIT and PRE_INTEGRATED switches.
std::string volumeSamplingShader();
/// The X3D render styles (gl_styles.h) applied to a volume's samples, shared by ray casting
/// and slicing: after volumeSamplingShader, compiled where STYLED is 1 (with styleDefines).
std::string volumeStyleShader();
/// The style shader's switches: how many style volumes and weight tables a frame samples,
/// whether it has opacity maps, and their texture units.
std::string styleDefines(int styleVolumes, bool styleMaps, int styleTables);
/// Full-screen triangle.
std::string fullscreenVertexShader();
/// What a ray casting shader is specialised for: the frame's volume count, whether it has
/// translucent fragments to sort, clipped volumes, lit (Material) volumes, `slice k`
/// volumes, `sorted` MultiVolume members, `perspective FALSE` volumes, pre-integration,
/// paged volumes, X3D render styles and Fog.
struct RaycastVariant {
  int volumeCount = 0;
  bool fragments = false;
  bool clipped = false;
  bool lit = false;
  bool slices = false;
  bool sorted = false;
  bool parallel = false;
  bool preIntegrated = false;
  bool paged = false;
  /// Some volume has X3D render styles (gl_styles.h); `projected`: a ProjectionVolumeStyle.
  bool styled = false;
  bool projected = false;
  /// Some volume is an IsoSurfaceVolumeData; `styleVolumes`: the frame's second volumes and
  /// segment identifiers (gl_styles.h StyleVolume); `styleMaps`: opacity maps in styles.
  bool iso = false;
  int styleVolumes = 0;
  bool styleMaps = false;
  /// Blended TABLE weight images in the frame.
  int styleTables = 0;
  /// Samples and fragments fogged by their distance from the eye (gl_fog.h).
  bool fog = false;

  /// A key that tells variants apart.
  int key() const {
    return volumeCount | (fragments ? 256 : 0) | (clipped ? 512 : 0) | (lit ? 1024 : 0) |
           (slices ? 2048 : 0) | (sorted ? 4096 : 0) | (parallel ? 8192 : 0) |
           (preIntegrated ? 16384 : 0) | (paged ? 32768 : 0) | (styled ? 65536 : 0) |
           (projected ? 131072 : 0) | (fog ? 262144 : 0) | (iso ? 524288 : 0) |
           (styleMaps ? 1048576 : 0) | (styleVolumes << 21) | (styleTables << 25);
  }
};

/// The ray caster: sorts the pixel's captured fragments and integrates the volumes
/// between them, in front of the opaque surface or the background.
std::string raycastFragmentShader(const RaycastVariant& variant);

}  // namespace volscene::gl
