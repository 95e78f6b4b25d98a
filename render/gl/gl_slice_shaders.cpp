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

// SPEC §5: extinction of volume v at continuous voxel index `index`, and its colour (lit
// by the gradient where the volume has a Material).
float classify(int v, vec3 index, vec3 world, vec3 dir, out vec3 color) {
  vec3 dims = volumes[v].dims.xyz;
  vec3 coord = (index + 0.5) / dims;
  vec4 cls = volumes[v].classify;
  float value = clamp(texelValue(v, coord) * cls.x + cls.y, 0.0, 1.0);
  vec4 c = texture(transfer[v], (value * (TRANSFER_SIZE - 1.0) + 0.5) / TRANSFER_SIZE);
  float sigma = -log(1.0 - min(c.a, 0.999999)) * cls.z;
  color = c.rgb;
  if (cls.w > 0.0 && sigma > 0.0) {
    vec3 h = 1.0 / dims;
    vec3 g = vec3(texelValue(v, coord + vec3(h.x, 0, 0)) - texelValue(v, coord - vec3(h.x, 0, 0)),
                  texelValue(v, coord + vec3(0, h.y, 0)) - texelValue(v, coord - vec3(0, h.y, 0)),
                  texelValue(v, coord + vec3(0, 0, h.z)) - texelValue(v, coord - vec3(0, 0, h.z)));
    vec3 gw = mat3(volumes[v].gradientToWorld) * (g * cls.x);
    if (dot(gw, gw) > 1e-12) {
      vec3 n = normalize(gw);
      if (dot(n, -dir) < 0.0) n = -n;
      color = vrmlLighting(world, n, -dir, color, volumes[v].specular.rgb, volumes[v].specular.w,
                           volumes[v].material.x, vec3(0.0), volumes[v].lists.x, volumes[v].lists.y);
    }
  }
  return sigma;
}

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
    float t = atCentre ? clamp(tCentre, a, b) : 0.5 * (a + b);
    vec3 world = cameraPosition + t * dir;
    if (!clipKeeps(world, volumes[v].lists.z, volumes[v].lists.w)) continue;
    vec3 color;
    float sigma = classify(v, origin + t * step, world, dir, color) * (b - a);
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

std::string sliceFragmentShader(int volumeCount) {
  return volumeShaderPrelude(volumeCount) + sliceSource;
}

std::string slabSurfaceFragmentShader() {
  return surfaceFragmentShaderWithMain(slabSurfaceMainSource);
}

}  // namespace volscene::gl
