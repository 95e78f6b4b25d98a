#include "render/gl/gl_slice_shaders.h"

#include "render/gl/gl_fog.h"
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

// The line volume v is sampled along, shared by slices and rectangles.
constexpr const char* volumeLineSource = R"glsl(
uniform vec3 cameraPosition;
uniform vec3 cameraForward;

// The world line volume v is sampled along for the pixel ray `dir`, t keeping the ray's eye
// depth: the ray itself, or for perspective FALSE the parallel ray through the ray's point at
// the box centre's depth (SPEC §2), as raycast and the reference take it; `pathScale` is the
// line's world length per unit t.
void volumeLine(int v, vec3 dir, out vec3 origin, out vec3 direction, out float pathScale) {
  origin = cameraPosition;
  direction = dir;
  pathScale = 1.0;
#if PARALLEL
  float cosine = dot(dir, cameraForward);
  float centreDepth = dot(volumes[v].centre.xyz - cameraPosition, cameraForward);
  if (volumes[v].centre.w == 0.0 && centreDepth > 0.0 && cosine > 0.0) {
    origin = cameraPosition + dir * (centreDepth / cosine) - centreDepth * cameraForward;
    direction = cosine * cameraForward;
    pathScale = cosine;
  }
#endif
}

// Where the line with index point `origin` at t = 0 and `step` per unit t runs through
// volume v's box: (enter, exit) in t.
vec2 boxSpan(int v, vec3 origin, vec3 step) {
  vec3 inv = mix(1.0 / step, vec3(1e30), equal(step, vec3(0.0)));
  vec3 e0 = (vec3(-0.5) - origin) * inv;
  vec3 e1 = (volumes[v].dims.xyz - 0.5 - origin) * inv;
  vec3 lo = min(e0, e1), hi = max(e0, e1);
  return vec2(max(max(lo.x, lo.y), lo.z), min(min(hi.x, hi.y), hi.z));
}

// volumeLine, and the same line in volume v's index space (`origin` at t = 0, `step` per
// unit t): where it runs through the box (boxSpan).
vec2 indexLine(int v, vec3 dir, out vec3 worldOrigin, out vec3 worldStep, out float pathScale,
               out vec3 origin, out vec3 step) {
  volumeLine(v, dir, worldOrigin, worldStep, pathScale);
  origin = (volumes[v].worldToIndex * vec4(worldOrigin, 1.0)).xyz;
  step = (volumes[v].worldToIndex * vec4(worldStep, 0.0)).xyz;
  return boxSpan(v, origin, step);
}
)glsl";

// The pixel's ray, shared by slices and projections: its direction, and the distances
// along it of the near plane and of the opaque surface (or the far plane).
constexpr const char* pixelRaySource = R"glsl(
layout(binding = 1) uniform sampler2D opaqueDistance;
uniform mat4 inverseViewProjection;
uniform float nearDistance;
uniform float farDistance;
uniform vec2 viewportSize;

void pixelRay(out vec3 dir, out float tNear, out float tEnd) {
  vec2 ndc = gl_FragCoord.xy / viewportSize * 2.0 - 1.0;
  vec4 farPoint = inverseViewProjection * vec4(ndc, 1.0, 1.0);
  dir = normalize(farPoint.xyz / farPoint.w - cameraPosition);
  float cosine = dot(dir, cameraForward);
  float surface = texelFetch(opaqueDistance, ivec2(gl_FragCoord.xy), 0).r;
  tNear = nearDistance / cosine;
  tEnd = surface >= 0.0 ? surface : farDistance / cosine;
}
)glsl";

constexpr const char* sliceSource = R"glsl(
uniform vec3 stackAxis;
flat in vec4 sliceParams;
layout(location = 0) out vec4 fragColor;
#if LAYERS > 1
// Layers 0 … LAYERS-2 of the current piece between cuts (sortedCut), premultiplied; the last
// layer goes straight into the output, behind them.
layout(binding = 1, rgba32f) uniform coherent image2DArray layerImage;
#endif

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
  if (sigma > 0.0) c.rgb = shade(v, coord, world, -dir, c.rgb);
#if STYLED
  // The X3D styles act on the post-classified sample, as in ray casting.
  styleVolumeSample(v, coord, world, -dir, volumes[v].classify, c, sigma);
#endif
  color = c.rgb;
  return sigma;
}
#endif

#if ISO
// An IsoSurfaceVolumeData is not integrated: a surface its values cross between the ends of
// its segment [a, b] is a fragment, as ray casting finds it between consecutive samples
// (consecutive slices' segments meet end to end, so each crossing is found once). The
// nearest such fragment of the slice is kept in `nearest` at `tNearest`: premultiplied,
// fogged.
void isoSegment(int v, vec3 worldOrigin, vec3 worldStep, vec3 origin, vec3 step, float a,
                float b, inout float tNearest, inout vec4 nearest) {
  vec3 worldA = worldOrigin + a * worldStep, worldB = worldOrigin + b * worldStep;
  if (!clipKeeps(worldA, volumes[v].lists.z, volumes[v].lists.w) ||
      !clipKeeps(worldB, volumes[v].lists.z, volumes[v].lists.w))
    return;
  vec4 cls = volumes[v].classify;
  float front = texelValue(v, coordOf(v, origin + a * step)) * cls.x + cls.y;
  float back = texelValue(v, coordOf(v, origin + b * step)) * cls.x + cls.y;
  float tHit;
  int surface;
  vec4 c;
  if (!isoCrossing(v, a, front, b, back, tHit, surface) || tHit >= tNearest) return;
  vec3 world = worldOrigin + tHit * worldStep;
  if (!isoSurfaceColor(v, surface, coordOf(v, origin + tHit * step), world,
                       -normalize(worldStep), c))
    return;
  float alpha = clamp(c.a, 0.0, 1.0);
  tNearest = tHit;
  nearest = vec4(fogged(c.rgb, distance(world, cameraPosition)) * alpha, alpha);
}
#endif

// Premultiplied colour and opacity of optical depth `depth` with emission `emission` (σC
// integrated over the same path).
vec4 segmentOf(float depth, vec3 emission) {
  float alpha = 1.0 - exp(-depth);
  return vec4(emission / depth * alpha, alpha);
}

void main() {
  vec3 dir;
  float tNear, tEnd;
  pixelRay(dir, tNear, tEnd);
  int flags = int(sliceParams.w);

  // Per volume: its box along its line, in front of the opaque surface; the part of that in
  // the slice's interval; and there one sample's extinction (per unit t) and colour. Sorted
  // layers keep them all, and the boxes and lines of the volumes the slice does not sample.
#if LAYERS > 1
  float enter[VOLUME_COUNT], leave[VOLUME_COUNT], segA[VOLUME_COUNT], segB[VOLUME_COUNT];
  float sigma[VOLUME_COUNT];
  vec3 lineOrigin[VOLUME_COUNT], lineStep[VOLUME_COUNT];
  vec3 color[VOLUME_COUNT];
  // The slice's interval on the lines of the volumes it samples.
  float t0 = 1e30, t1 = -1e30;
#else
  // One sample per volume over its own share of the interval; overlapping volumes add
  // extinction and emission (SPEC §5).
  float depth = 0.0;
  vec3 emission = vec3(0.0);
#endif
  // The nearest iso-surface fragment in the interval, premultiplied.
  float isoT = 1e30;
  vec4 isoFragment = vec4(0.0);
  for (int v = 0; v < VOLUME_COUNT; ++v) {
#if LAYERS > 1
    sigma[v] = 0.0;
    segA[v] = 1e30;
    segB[v] = -1e30;
#else
    if ((flags & (1 << v)) == 0) continue;
#endif
    vec3 worldOrigin, worldStep, origin, step;
    float pathScale;
    vec2 span = indexLine(v, dir, worldOrigin, worldStep, pathScale, origin, step);
    float boxEnter = max(span.x, tNear);
    float boxExit = min(span.y, tEnd);
    // A `slice k` volume is a rectangle drawn with the translucent surfaces.
    if (volumes[v].order.z >= 0) boxExit = -1e30;
#if PROJECTED
    // A projected volume is drawn before the slices (sliceProjectionFragmentShader).
    if (styleRanges[v].z != 0) boxExit = -1e30;
#endif
#if LAYERS > 1
    enter[v] = boxEnter;
    leave[v] = boxExit;
    lineOrigin[v] = worldOrigin;
    lineStep[v] = worldStep;
#endif
    if ((flags & (1 << v)) == 0 || boxExit <= boxEnter) continue;
    float offset = dot(stackAxis, worldOrigin - cameraPosition);
    float along = dot(stackAxis, worldStep);
    bool crosses = abs(along) > 1e-6;
    float s0 = -1e30, s1 = 1e30;
    if (crosses) {
      s0 = (sliceParams.x - offset) / along;
      s1 = (sliceParams.y - offset) / along;
      if (s0 > s1) {
        float swap = s0;
        s0 = s1;
        s1 = swap;
      }
    } else if (offset < sliceParams.x || offset > sliceParams.y) {
      continue;
    }
    float a = max(boxEnter, s0), b = min(boxExit, s1);
    if (b <= a) continue;
#if ISO
    if ((styleSets[v].x & 15) == 2) {
      isoSegment(v, worldOrigin, worldStep, origin, step, a, b, isoT, isoFragment);
      continue;
    }
#endif
#if LAYERS > 1
    t0 = min(t0, max(s0, tNear));
    t1 = max(t1, min(s1, tEnd));
#endif
    // Object-aligned slices sample on their plane; the others in the middle of the segment,
    // or across it when pre-integrated.
    bool atCentre = flags >= 256 && crosses;
    float t = atCentre ? clamp((sliceParams.z - offset) / along, a, b) : 0.5 * (a + b);
    vec3 world = worldOrigin + t * worldStep;
#if LAYERS < 2
    // The share of the segment the clip regions keep, cut at their surfaces (sorted layers
    // clip each piece between cuts instead, the clip surfaces among the cuts).
    float kept = keptLength(v, worldOrigin, worldStep, a, b);
    if (!(kept > 0.0)) continue;
#endif
    vec3 front = origin + (atCentre ? t : a) * step;
    vec3 back = origin + (atCentre ? t : b) * step;
    if (!occupied(v, front) && !occupied(v, back)) continue;
    vec3 c;
    float s = classify(v, front, back, world, normalize(worldStep), (b - a) * pathScale, c) *
              pathScale;
    c = fogged(c, distance(world, cameraPosition));
#if LAYERS > 1
    sigma[v] = s;
    color[v] = c;
    segA[v] = a;
    segB[v] = b;
#else
    depth += s * kept;
    emission += s * kept * c;
#endif
  }

#if LAYERS > 1
  // SPEC §2 sorted MultiVolume, as raycast and the reference composite it: the box faces and
  // clip surfaces cut the ray (sortedCut), and in each piece the k-th nearest member of a
  // group present there is layer k, composited whole behind layers 0 … k-1 (volumes of no
  // group are layer 0). Back to front: the layers of the piece being crossed gather in the
  // layer image, and each cut flushes them over what lies behind.
  if (!(t1 > t0)) {
    if (isoFragment.a <= 0.0) discard;
    fragColor = isoFragment;
    return;
  }
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 held[LAYERS];
  for (int l = 0; l + 1 < LAYERS; ++l) held[l] = imageLoad(layerImage, ivec3(pixel, l));
  vec4 result = vec4(0.0);
  float hi = t1;
  for (int i = 0; i < SORTED_CUTS && hi > t0; ++i) {
    float lo = i + 1 < SORTED_CUTS ? sortedCut(hi, t0, enter, leave, lineOrigin, lineStep, true) : t0;
    float middle = 0.5 * (lo + hi);
    int layer[VOLUME_COUNT];
    sortedLayers(middle, enter, leave, layer);
    bool kept[VOLUME_COUNT];
    for (int v = 0; v < VOLUME_COUNT; ++v)
      kept[v] = sigma[v] > 0.0 && middle >= segA[v] && middle < segB[v] &&
                clipKeeps(lineOrigin[v] + middle * lineStep[v], volumes[v].lists.z,
                          volumes[v].lists.w);
    for (int l = 0; l < LAYERS; ++l) {
      float depth = 0.0;
      vec3 emission = vec3(0.0);
      for (int v = 0; v < VOLUME_COUNT; ++v)
        if (layer[v] == l && kept[v]) {
          depth += sigma[v] * (hi - lo);
          emission += sigma[v] * (hi - lo) * color[v];
        }
      if (depth <= 0.0) continue;
      vec4 piece = segmentOf(depth, emission);
      if (l + 1 == LAYERS) result = piece + (1.0 - piece.a) * result;
      else held[l] = piece + (1.0 - piece.a) * held[l];
    }
    if (lo > t0)
      for (int l = LAYERS - 2; l >= 0; --l) {
        result = held[l] + (1.0 - held[l].a) * result;
        held[l] = vec4(0.0);
      }
    hi = lo;
  }
  for (int l = 0; l + 1 < LAYERS; ++l) imageStore(layerImage, ivec3(pixel, l), held[l]);
  fragColor = result;
#else
  if (depth <= 0.0 && isoFragment.a <= 0.0) discard;
  fragColor = depth > 0.0 ? segmentOf(depth, emission) : vec4(0.0);
#endif
  // Within its slice an iso-surface fragment lies in front of the integrated volumes (their
  // order inside one interval is not resolved).
  fragColor = isoFragment + (1.0 - isoFragment.a) * fragColor;
}
)glsl";

// ProjectionVolumeStyle, as raycast's projectVolumes: the nearest projection in front of the
// opaque surface replaces it.
constexpr const char* projectionSource = R"glsl(
uniform mat4 viewProjection;
uniform float stepLength;
layout(location = 0) out vec4 fragColor;
layout(location = 1) out float fragDistance;
void main() {
  vec3 dir;
  float tNear, tEnd;
  pixelRay(dir, tNear, tEnd);
  bool found = false;
  float nearest = tEnd;
  vec3 color = vec3(0.0);
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    if (styleRanges[v].z == 0) continue;
    vec3 worldOrigin, worldStep, origin, step;
    float pathScale;
    vec2 span = indexLine(v, dir, worldOrigin, worldStep, pathScale, origin, step);
    vec3 dims = volumes[v].dims.xyz;
    float tBest, grey;
    if (!projectLine(v, worldOrigin, worldStep, (origin + 0.5) / dims, step / dims,
                     max(span.x, tNear), min(span.y, tEnd), stepLength, tBest, grey))
      continue;
    if (found && tBest >= nearest) continue;
    nearest = tBest;
    color = fogged(vec3(grey), distance(worldOrigin + tBest * worldStep, cameraPosition));
    found = true;
  }
  if (!found) discard;
  fragColor = vec4(color, 1.0);
  fragDistance = nearest;
  vec4 clip = viewProjection * vec4(cameraPosition + nearest * dir, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
)glsl";

constexpr const char* rectangleVertexSource = R"glsl(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 1) in float volume;
uniform mat4 viewProjection;
// The slab between two planes perpendicular to slabAxis, as distances along it from the
// camera, as the translucent surfaces are clipped.
uniform vec3 slabAxis;
uniform vec2 slabBounds;
uniform vec3 slabOrigin;
out vec3 worldPosition;
flat out int sliceVolume;
void main() {
  worldPosition = position;
  sliceVolume = int(volume);
  gl_Position = viewProjection * vec4(position, 1.0);
  float along = dot(slabAxis, position - slabOrigin);
  gl_ClipDistance[0] = along - slabBounds.x;
  gl_ClipDistance[1] = slabBounds.y - along;
}
)glsl";

// `slice k` (SPEC §2), as raycast's sliceFragments and the reference: the rectangle of voxel
// centres k along the slice axis, classified, its opacity reached over one voxel.
constexpr const char* rectangleSource = R"glsl(
in vec3 worldPosition;
flat in int sliceVolume;
layout(location = 0) out vec4 fragColor;
void main() {
  int v = sliceVolume;
  if (!clipKeeps(worldPosition, volumes[v].lists.z, volumes[v].lists.w)) discard;
#if MARK
  fragColor = vec4(1.0);
#else
  vec3 index = (volumes[v].worldToIndex * vec4(worldPosition, 1.0)).xyz;
  index[volumes[v].order.w] = float(volumes[v].order.z);
  vec3 coord = (index + 0.5) / volumes[v].dims.xyz;
  vec4 c = transferAt(v, sampleValue(v, coord));
  if (c.a > 0.0) c.rgb = shade(v, coord, worldPosition, normalize(cameraPosition - worldPosition), c.rgb);
  float alpha = 1.0 - exp(-c.a * volumes[v].slab.x);
  if (alpha <= 0.0) discard;
  fragColor = vec4(fogged(c.rgb, distance(worldPosition, cameraPosition)) * alpha, alpha);
#endif
}
)glsl";

constexpr const char* slabSurfaceMainSource = R"glsl(
layout(location = 0) out vec4 fragColor;
void main() {
  if (!clipKeeps(worldPosition, lists.z, lists.w)) discard;
  vec4 c = surfaceColor();
  if (c.a <= 0.0) discard;
  c.a = clamp(c.a, 0.0, 1.0);
  fragColor = MARK ? vec4(1.0)
                  : vec4(fogged(c.rgb, distance(worldPosition, cameraPosition)) * c.a, c.a);
}
)glsl";

// A slab's translucent fragments, captured into per-pixel lists (the surface capture shader),
// sorted by distance and composited nearest first: premultiplied, "over" what lies behind.
// The nearest SORTED_FRAGMENTS of a pixel are kept.
constexpr const char* slabSortSource = R"glsl(#version 450 core
#define SORTED_FRAGMENTS 32
layout(binding = 0, r32ui) uniform readonly uimage2D headImage;
layout(std430, binding = 4) readonly buffer NodeBuffer { uvec4 nodes[]; };
layout(location = 0) out vec4 fragColor;
void main() {
  float t[SORTED_FRAGMENTS];
  vec4 c[SORTED_FRAGMENTS];
  int n = 0;
  uint node = imageLoad(headImage, ivec2(gl_FragCoord.xy)).r;
  // A bounded walk, as ray casting's (an unbounded one misbehaves on llvmpipe).
  for (int j = 0; j < 4096 && node != 0xffffffffu; ++j) {
    uvec4 f = nodes[node];
    node = f.w;
    float d = uintBitsToFloat(f.z);
    int i;
    if (n < SORTED_FRAGMENTS) i = n++;
    else if (d < t[SORTED_FRAGMENTS - 1]) i = SORTED_FRAGMENTS - 1;
    else continue;
    for (; i > 0 && t[i - 1] > d; --i) {
      t[i] = t[i - 1];
      c[i] = c[i - 1];
    }
    t[i] = d;
    c[i] = vec4(unpackHalf2x16(f.x), unpackHalf2x16(f.y));
  }
  if (n == 0) discard;
  vec4 result = vec4(0.0);
  for (int i = 0; i < n; ++i) result += (1.0 - result.a) * vec4(c[i].rgb * c[i].a, c[i].a);
  fragColor = result;
}
)glsl";

constexpr const char* layerFlushSource = R"glsl(
layout(binding = 1, rgba32f) uniform coherent image2DArray layerImage;
layout(binding = 0) uniform sampler2D markTexture;
layout(location = 0) out vec4 fragColor;
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  if (!EVERYWHERE && texelFetch(markTexture, pixel, 0).r <= 0.0) discard;
  vec4 result = vec4(0.0);
  for (int l = imageSize(layerImage).z - 1; l >= 0; --l) {
    vec4 held = imageLoad(layerImage, ivec3(pixel, l));
    result = held + (1.0 - held.a) * result;
    imageStore(layerImage, ivec3(pixel, l), vec4(0.0));
  }
  fragColor = result;
}
)glsl";

std::string define(const char* name, int value) {
  return std::string("#define ") + name + " " + std::to_string(value) + "\n";
}

/// `source` with `defines` right after its #version line.
std::string withDefines(std::string source, const std::string& defines) {
  source.insert(source.find('\n') + 1, defines);
  return source;
}

std::string volumeDefines(const SliceVariant& variant) {
  return define("PRE_INTEGRATED", variant.preIntegrated ? 1 : 0) +
         define("PAGED", variant.paged ? 1 : 0) + define("PARALLEL", variant.parallel ? 1 : 0) +
         define("LAYERS", variant.layers) + define("STYLED", variant.styles.styled ? 1 : 0) +
         define("ISO", variant.styles.iso ? 1 : 0) +
         define("PROJECTED", variant.styles.projected ? 1 : 0) +
         styleDefines(variant.styles.volumes, variant.styles.maps, variant.styles.tables);
}

}  // namespace

std::string sliceVertexShader() {
  return sliceVertexSource;
}

std::string sliceFragmentShader(const SliceVariant& variant) {
  return withDefines(volumeShaderPrelude(variant.volumeCount) + fogShader(variant.fog) +
                         volumeSamplingShader() + volumeStyleShader() + volumeLineSource +
                         pixelRaySource + sliceSource,
                     volumeDefines(variant));
}

std::string sliceProjectionFragmentShader(const SliceVariant& variant) {
  return withDefines(volumeShaderPrelude(variant.volumeCount) + fogShader(variant.fog) +
                         volumeSamplingShader() + volumeStyleShader() + volumeLineSource +
                         pixelRaySource + projectionSource,
                     volumeDefines(variant));
}

std::string sliceRectangleVertexShader() {
  return rectangleVertexSource;
}

std::string sliceRectangleFragmentShader(const SliceVariant& variant, bool mark) {
  SliceVariant v = variant;
  v.preIntegrated = false;
  return withDefines(volumeShaderPrelude(v.volumeCount) + fogShader(v.fog) +
                         volumeSamplingShader() + volumeLineSource + rectangleSource,
                     volumeDefines(v) + define("MARK", mark ? 1 : 0));
}

std::string slabSurfaceFragmentShader(bool mark, bool fog) {
  return withDefines(surfaceFragmentShaderWithMain(slabSurfaceMainSource, fog),
                     std::string("#define MARK ") + (mark ? "true" : "false") + "\n");
}

std::string slabSortFragmentShader() {
  return slabSortSource;
}

std::string layerFlushFragmentShader(bool everywhere) {
  return std::string("#version 450 core\n#define EVERYWHERE ") + (everywhere ? "true" : "false") +
         "\n" + layerFlushSource;
}

}  // namespace volscene::gl
