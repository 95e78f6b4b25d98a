#include "render/gl/gl_slice_shaders.h"

#include "render/gl/gl_shaders.h"

namespace volscene::gl {
namespace {

constexpr const char* sliceVertexSource = R"glsl(#version 450 core
layout(location = 0) in vec3 position;
// x, y: the slice's interval along the stack axis, as distances from the camera; z: its
// centre; w: the bit mask of the volumes it samples, + 256 when sampled at the centre plane.
layout(location = 1) in vec4 slice;
flat out vec4 sliceParams;
void main() {
  sliceParams = slice;
  gl_Position = vec4(position, 1.0);
}
)glsl";

constexpr const char* sliceSource = R"glsl(
layout(binding = 1) uniform sampler2D opaqueDistance;
uniform mat4 inverseViewProjection;
uniform vec3 cameraPosition;
uniform vec3 cameraForward;
uniform vec3 stackAxis;
uniform float nearDistance;
uniform float farDistance;
uniform vec2 viewportSize;
flat in vec4 sliceParams;
layout(location = 0) out vec4 fragColor;

// False where the brick around `index` (widened by its neighbours) has no opacity.
bool occupied(int v, vec3 index) {
  return texelFetch(occupancy[v], ivec3(floor((index + 0.5) / volumes[v].dims.w)), 0).r > 0.0;
}

vec3 coordOf(int v, vec3 index) { return (index + 0.5) / volumes[v].dims.xyz; }

#if PRE_INTEGRATED
// The slab's colour and extinction from the values at its front, middle and back.
float classify(int v, vec3 front, vec3 back, vec3 world, vec3 dir, float length, out vec3 color) {
  vec3 middle = coordOf(v, 0.5 * (front + back));
  vec4 e = preIntegratedSample(v, coordOf(v, front), middle, coordOf(v, back), length);
  color = e.a > 0.0 ? shade(v, middle, world, -dir, e.rgb) : e.rgb;
  return e.a;
}
#else
// SPEC §5: extinction and colour of the sample in the middle of the segment.
float classify(int v, vec3 front, vec3 back, vec3 world, vec3 dir, float length, out vec3 color) {
  vec3 coord = coordOf(v, 0.5 * (front + back));
  vec4 c = transferAt(v, sampleValue(v, coord));
  float sigma = c.a * volumes[v].classify.z;
  color = sigma > 0.0 ? shade(v, coord, world, -dir, c.rgb) : c.rgb;
  return sigma;
}
#endif

void main() {
  vec2 ndc = gl_FragCoord.xy / viewportSize * 2.0 - 1.0;
  vec4 farPoint = inverseViewProjection * vec4(ndc, 1.0, 1.0);
  vec3 dir = normalize(farPoint.xyz / farPoint.w - cameraPosition);
  float cosine = dot(dir, cameraForward);
  float surface = texelFetch(opaqueDistance, ivec2(gl_FragCoord.xy), 0).r;
  float tNear = nearDistance / cosine;
  float tEnd = surface >= 0.0 ? surface : farDistance / cosine;

  // The ray's part inside the slice's interval, in front of the opaque surface.
  float along = dot(dir, stackAxis);
  bool crosses = abs(along) > 1e-6;
  float t0 = -1e30, t1 = 1e30;
  if (crosses) {
    t0 = sliceParams.x / along;
    t1 = sliceParams.y / along;
    if (t0 > t1) {
      float swap = t0;
      t0 = t1;
      t1 = swap;
    }
  } else if (sliceParams.x > 0.0 || sliceParams.y < 0.0) {
    discard;
  }
  t0 = max(t0, tNear);
  t1 = min(t1, tEnd);
  if (t1 <= t0) discard;
  int flags = int(sliceParams.w);
  bool atCentre = flags >= 256 && crosses;
  float tCentre = crosses ? sliceParams.z / along : 0.0;

  // One sample per volume over its own share of the interval; overlapping volumes add
  // extinction and emission (SPEC §5).
  float depth = 0.0;
  vec3 emission = vec3(0.0);
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    if ((flags & (1 << v)) == 0) continue;
    vec3 origin = (volumes[v].worldToIndex * vec4(cameraPosition, 1.0)).xyz;
    vec3 step = (volumes[v].worldToIndex * vec4(dir, 0.0)).xyz;
    vec3 inv = 1.0 / step;
    vec3 e0 = (vec3(-0.5) - origin) * inv;
    vec3 e1 = (volumes[v].dims.xyz - 0.5 - origin) * inv;
    vec3 lo = min(e0, e1), hi = max(e0, e1);
    float a = max(max(max(lo.x, lo.y), lo.z), t0);
    float b = min(min(min(hi.x, hi.y), hi.z), t1);
    if (b <= a) continue;
    // Object-aligned slices sample on their plane; the others in the middle of the segment,
    // or across it when pre-integrated.
    float t = atCentre ? clamp(tCentre, a, b) : 0.5 * (a + b);
    vec3 world = cameraPosition + t * dir;
    if (!clipKeeps(world, volumes[v].lists.z, volumes[v].lists.w)) continue;
    vec3 front = origin + (atCentre ? t : a) * step;
    vec3 back = origin + (atCentre ? t : b) * step;
    if (!occupied(v, front) && !occupied(v, back)) continue;
    vec3 color;
    float sigma = classify(v, front, back, world, dir, b - a, color) * (b - a);
    depth += sigma;
    emission += sigma * color;
  }
  if (depth <= 0.0) discard;
  float alpha = 1.0 - exp(-depth);
  fragColor = vec4(emission / depth * alpha, alpha);
}
)glsl";

constexpr const char* slabSurfaceMainSource = R"glsl(
layout(location = 0) out vec4 fragColor;
void main() {
  if (!clipKeeps(worldPosition, lists.z, lists.w)) discard;
  vec4 c = surfaceColor();
  if (c.a <= 0.0) discard;
  c.a = clamp(c.a, 0.0, 1.0);
  fragColor = vec4(c.rgb * c.a, c.a);
}
)glsl";

}  // namespace

std::string sliceVertexShader() {
  return sliceVertexSource;
}

std::string sliceFragmentShader(int volumeCount, bool preIntegrated) {
  return volumeShaderPrelude(volumeCount) + "#define PRE_INTEGRATED " +
         (preIntegrated ? "1" : "0") + "\n" + volumeSamplingShader() + sliceSource;
}

std::string slabSurfaceFragmentShader() {
  return surfaceFragmentShaderWithMain(slabSurfaceMainSource);
}

}  // namespace volscene::gl
