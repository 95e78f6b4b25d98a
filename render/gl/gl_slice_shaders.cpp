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
#define TRANSFER_SIZE 4096.0
layout(binding = 1) uniform sampler2D opaqueDistance;
layout(binding = 2) uniform sampler3D voxels[VOLUME_COUNT];
layout(binding = 2 + VOLUME_COUNT) uniform sampler1D transfer[VOLUME_COUNT];
layout(binding = 2 + 2 * VOLUME_COUNT) uniform sampler3D occupancy[VOLUME_COUNT];
uniform mat4 inverseViewProjection;
uniform vec3 cameraPosition;
uniform vec3 cameraForward;
uniform vec3 stackAxis;
uniform float nearDistance;
uniform float farDistance;
uniform vec2 viewportSize;
flat in vec4 sliceParams;
layout(location = 0) out vec4 fragColor;

float texelValue(int v, vec3 coord) { return texture(voxels[v], coord).r; }

// False where the brick around `index` (widened by its neighbours) has no opacity.
bool occupied(int v, vec3 index) {
  return texelFetch(occupancy[v], ivec3(floor((index + 0.5) / volumes[v].dims.w)), 0).r > 0.0;
}

// Volume v's normalised value at continuous voxel index `index`.
float sampleValue(int v, vec3 index) {
  vec4 cls = volumes[v].classify;
  return clamp(texelValue(v, (index + 0.5) / volumes[v].dims.xyz) * cls.x + cls.y, 0.0, 1.0);
}

// `color` lit by the gradient where the volume has a Material (SPEC §2).
vec3 shade(int v, vec3 index, vec3 world, vec3 dir, vec3 color) {
  vec4 cls = volumes[v].classify;
  if (cls.w <= 0.0) return color;
  vec3 dims = volumes[v].dims.xyz;
  vec3 coord = (index + 0.5) / dims;
  vec3 h = 1.0 / dims;
  vec3 g = vec3(texelValue(v, coord + vec3(h.x, 0, 0)) - texelValue(v, coord - vec3(h.x, 0, 0)),
                texelValue(v, coord + vec3(0, h.y, 0)) - texelValue(v, coord - vec3(0, h.y, 0)),
                texelValue(v, coord + vec3(0, 0, h.z)) - texelValue(v, coord - vec3(0, 0, h.z)));
  vec3 gw = mat3(volumes[v].gradientToWorld) * (g * cls.x);
  if (dot(gw, gw) <= 1e-12) return color;
  vec3 n = normalize(gw);
  if (dot(n, -dir) < 0.0) n = -n;
  return vrmlLighting(world, n, -dir, color, volumes[v].specular.rgb, volumes[v].specular.w,
                      volumes[v].material.x, vec3(0.0), volumes[v].lists.x, volumes[v].lists.y);
}

#if PRE_INTEGRATED
#define TABLE_SIZE 256.0
layout(binding = 2 + 3 * VOLUME_COUNT) uniform sampler2D preIntegration[VOLUME_COUNT];
uniform float slabThickness;

// Engel et al.: the slab's colour and opacity for the values at its front and back, from
// the table built for slabThickness; other path lengths scale its optical depth.
float classify(int v, vec3 front, vec3 back, vec3 world, vec3 dir, out vec3 color) {
  vec2 values = vec2(sampleValue(v, front), sampleValue(v, back));
  vec4 e = texture(preIntegration[v], (values * (TABLE_SIZE - 1.0) + 0.5) / TABLE_SIZE);
  float alpha = min(e.a, 0.999999);
  color = alpha > 0.0 ? e.rgb / alpha : vec3(0.0);
  float sigma = -log(1.0 - alpha) / slabThickness;
  if (sigma > 0.0) color = shade(v, 0.5 * (front + back), world, dir, color);
  return sigma;
}
#else
// SPEC §5: extinction and colour of the sample in the middle of the segment.
float classify(int v, vec3 front, vec3 back, vec3 world, vec3 dir, out vec3 color) {
  vec3 index = 0.5 * (front + back);
  float value = sampleValue(v, index);
  vec4 c = texture(transfer[v], (value * (TRANSFER_SIZE - 1.0) + 0.5) / TRANSFER_SIZE);
  // The table holds extinction per unitDistance (see classFor in gl_renderer.cpp).
  float sigma = c.a * volumes[v].classify.z;
  color = sigma > 0.0 ? shade(v, index, world, dir, c.rgb) : c.rgb;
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
    float sigma = classify(v, front, back, world, dir, color) * (b - a);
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
         (preIntegrated ? "1" : "0") + "\n" + sliceSource;
}

std::string slabSurfaceFragmentShader() {
  return surfaceFragmentShaderWithMain(slabSurfaceMainSource);
}

}  // namespace volscene::gl
