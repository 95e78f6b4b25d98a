#include "render/gl/gl_shaders.h"

#include <cstring>

#include "render/gl/gl_clip_mask.h"
#include "render/gl/gl_fog.h"

namespace volscene::gl {
namespace {

// Lights, clip regions and the per-object index lists into them, shared by all passes.
constexpr const char* commonSource = R"glsl(
struct LightData {
  vec4 color;        // rgb, w intensity
  vec4 position;     // xyz, w kind (0 directional, 1 point, 2 spot)
  vec4 direction;    // xyz unit, w ambientIntensity
  vec4 attenuation;  // xyz, w radius
  vec4 spot;         // x beamWidth, y cutOffAngle
};
struct ClipShapeData {
  mat4 worldToShape;
  vec4 size;    // xyz box size, w kind (0 box, 1 sphere, 2 cylinder, 3 cone, 4 mesh, 5 half space)
  vec4 params;  // x radius, y height
  vec4 plane;   // half space; mesh: the mask's place in the atlas (gl_clip_mask.h)
};
layout(std430, binding = 0) readonly buffer LightBuffer { LightData lights[]; };
layout(std430, binding = 1) readonly buffer ClipShapeBuffer { ClipShapeData clipShapes[]; };
layout(std430, binding = 2) readonly buffer ClipRegionBuffer { ivec4 clipRegions[]; };
layout(std430, binding = 3) readonly buffer IndexBuffer { int indexLists[]; };

bool insideShape(ClipShapeData s, vec3 world) {
  vec3 p = (s.worldToShape * vec4(world, 1.0)).xyz;
  int kind = int(s.size.w);
  if (kind == 0) return all(lessThanEqual(abs(p), 0.5 * s.size.xyz));
  if (kind == 1) return dot(p, p) <= s.params.x * s.params.x;
  if (kind == 2) return abs(p.y) <= 0.5 * s.params.y && dot(p.xz, p.xz) <= s.params.x * s.params.x;
  if (kind == 3) {
    float r = s.params.x * (0.5 - p.y / s.params.y);
    return abs(p.y) <= 0.5 * s.params.y && dot(p.xz, p.xz) <= r * r;
  }
  if (kind == 4) {
    // A closed mesh: its inside/outside mask over the box of size.xyz centred in the frame.
    vec3 u = p / s.size.xyz + 0.5;
    if (any(lessThan(u, vec3(0.0))) || any(greaterThan(u, vec3(1.0)))) return false;
    return textureLod(clipMaskAtlas, vec3(u.xy * s.plane.xy, s.plane.z + u.z * s.plane.w), 0.0).r >= 0.5;
  }
  return dot(s.plane.xyz, p) + s.plane.w >= 0.0;
}

// A point is kept when every listed region keeps it (SPEC §2 Clip).
bool clipKeeps(vec3 world, int offset, int count) {
  bool keep = true;
  for (int r = 0; r < count && keep; ++r) {
    ivec4 region = clipRegions[indexLists[offset + r]];
    bool inside = false;
    for (int s = 0; s < region.y && !inside; ++s) inside = insideShape(clipShapes[region.x + s], world);
    keep = inside == (region.z == 0);
  }
  return keep;
}

// VRML97 §4.14.4 lighting: emissive + sum over lights of
// on * attenuation * spot * colour * (ambient + diffuse + specular).
vec3 vrmlLighting(vec3 p, vec3 n, vec3 v, vec3 diffuse, vec3 specular, float shininess,
                  float ambientIntensity, vec3 emissive, int offset, int count) {
  vec3 sum = emissive;
  for (int i = 0; i < count; ++i) {
    LightData light = lights[indexLists[offset + i]];
    int kind = int(light.position.w);
    vec3 l;
    float factor = 1.0;
    if (kind == 0) {
      l = -light.direction.xyz;
    } else {
      vec3 d = light.position.xyz - p;
      float dist = length(d);
      l = dist > 0.0 ? d / dist : n;
      vec3 a = light.attenuation.xyz;
      factor = dist > light.attenuation.w ? 0.0 : 1.0 / max(a.x + a.y * dist + a.z * dist * dist, 1.0);
      if (kind == 2) {
        float angle = acos(clamp(dot(-l, light.direction.xyz), -1.0, 1.0));
        if (angle >= light.spot.y) factor = 0.0;
        else if (angle > light.spot.x) factor *= (angle - light.spot.y) / (light.spot.x - light.spot.y);
      }
    }
    float nl = max(dot(n, l), 0.0);
    vec3 term = light.direction.w * ambientIntensity * diffuse + light.color.w * nl * diffuse;
    if (nl > 0.0) {
      float nh = max(dot(n, normalize(l + v)), 0.0);
      float exponent = shininess * 128.0;
      term += light.color.w * specular * (exponent > 0.0 ? pow(nh, exponent) : 1.0);
    }
    sum += light.color.rgb * factor * term;
  }
  return clamp(sum, 0.0, 1.0);
}
)glsl";

constexpr const char* surfaceVertexSource = R"glsl(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 color;
layout(location = 3) in vec2 texCoord;
uniform mat4 model;
uniform mat3 normalMatrix;
uniform mat4 viewProjection;
uniform mat3 textureTransform;
#ifdef SLAB_CLIP
// The slab between two planes perpendicular to slabAxis, as distances along it from the
// camera (the slicing methods draw translucent surfaces one slab at a time).
uniform vec3 slabAxis;
uniform vec2 slabBounds;
uniform vec3 slabOrigin;
#endif
out vec3 worldPosition;
out vec3 worldNormal;
out vec4 vertexColor;
out vec2 vertexTexCoord;
void main() {
  vec4 w = model * vec4(position, 1.0);
  worldPosition = w.xyz;
  worldNormal = normalMatrix * normal;
  vertexColor = color;
  vertexTexCoord = (textureTransform * vec3(texCoord, 1.0)).xy;
  gl_Position = viewProjection * w;
#ifdef SLAB_CLIP
  float along = dot(slabAxis, w.xyz - slabOrigin);
  gl_ClipDistance[0] = along - slabBounds.x;
  gl_ClipDistance[1] = slabBounds.y - along;
#endif
}
)glsl";

constexpr const char* surfaceFragmentSource = R"glsl(
in vec3 worldPosition;
in vec3 worldNormal;
in vec4 vertexColor;
in vec2 vertexTexCoord;
uniform vec3 cameraPosition;
uniform int lit;
uniform int triangles;
uniform int hasNormals;
uniform int hasColors;
uniform int textureComponents;
uniform vec3 diffuseColor;
uniform vec3 emissiveColor;
uniform vec3 specularColor;
uniform float ambientIntensity;
uniform float shininess;
uniform float transparency;
uniform ivec4 lists;  // light offset, count, clip offset, count
layout(binding = 0) uniform sampler2D surfaceTexture;

vec4 surfaceColor() {
  vec3 diffuse = hasColors != 0 ? vertexColor.rgb : (lit != 0 ? diffuseColor : vec3(1.0));
  float alpha = (hasColors != 0 ? vertexColor.a : 1.0) * (1.0 - transparency);
  if (textureComponents > 0) {
    vec4 t = texture(surfaceTexture, vertexTexCoord);
    // VRML97 §4.14: 1/2-component textures modulate, 3/4 replace; alpha replaces.
    diffuse = textureComponents <= 2 ? diffuse * t.r : t.rgb;
    if (textureComponents == 2 || textureComponents == 4) alpha = t.a;
  }
  if (triangles == 0) return vec4(hasColors != 0 ? vertexColor.rgb : (lit != 0 ? emissiveColor : diffuseColor), alpha);
  if (lit == 0) return vec4(diffuse, alpha);
  vec3 n = hasNormals != 0 ? normalize(worldNormal)
                           : normalize(cross(dFdx(worldPosition), dFdy(worldPosition)));
  vec3 v = normalize(cameraPosition - worldPosition);
  if (dot(n, v) < 0.0) n = -n;  // two-sided lighting
  return vec4(vrmlLighting(worldPosition, n, v, diffuse, specularColor, shininess,
                           ambientIntensity, emissiveColor, lists.x, lists.y), alpha);
}
)glsl";

constexpr const char* opaqueMainSource = R"glsl(
layout(location = 0) out vec4 fragColor;
layout(location = 1) out float fragDistance;
void main() {
  if (!clipKeeps(worldPosition, lists.z, lists.w)) discard;
  fragDistance = distance(worldPosition, cameraPosition);
  fragColor = vec4(fogged(surfaceColor().rgb, fragDistance), 1.0);
}
)glsl";

// Per-pixel linked lists: a head image of node indices and a node pool, one node per
// fragment {rg half, b+alpha half, distance, next}.
constexpr const char* captureMainSource = R"glsl(
layout(early_fragment_tests) in;
layout(binding = 0, r32ui) uniform coherent uimage2D headImage;
layout(std430, binding = 4) buffer NodeBuffer { uvec4 nodes[]; };
layout(binding = 0, offset = 0) uniform atomic_uint nodeCounter;
uniform uint nodeCapacity;
void main() {
  if (!clipKeeps(worldPosition, lists.z, lists.w)) return;
  vec4 c = surfaceColor();
  if (c.a <= 0.0) return;
  c.rgb = fogged(c.rgb, distance(worldPosition, cameraPosition));
  uint index = atomicCounterIncrement(nodeCounter);
  if (index >= nodeCapacity) return;
  uint next = imageAtomicExchange(headImage, ivec2(gl_FragCoord.xy), index);
  nodes[index] = uvec4(packHalf2x16(c.rg), packHalf2x16(vec2(c.b, clamp(c.a, 0.0, 1.0))),
                       floatBitsToUint(distance(worldPosition, cameraPosition)), next);
}
)glsl";

constexpr const char* fullscreenVertexSource = R"glsl(
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)glsl";

// The volumes of a frame (VolumeGpu in gl_renderer.cpp), shared by ray casting and slicing.
constexpr const char* volumeBufferSource = R"glsl(
struct VolumeData {
  mat4 worldToIndex;
  mat4 gradientToWorld;
  vec4 dims;       // xyz voxels, w brick size
  vec4 classify;   // x, y: texel -> normalised value; z extinction scale; w lit
  vec4 specular;   // rgb, w shininess
  vec4 material;   // x ambientIntensity, yzw emissiveColor
  ivec4 lists;     // light offset, count, clip offset, count
  vec4 centre;     // xyz the box's centre (world), w 0 for parallel rays (perspective FALSE)
  ivec4 order;     // x sorted group (-1 none), y rank in it (nearest 0), z slice (-1 whole), w its axis
  vec4 slab;       // x a slice's thickness / unitDistance
  vec4 paging;     // x voxels per page (0: one whole texture), y the pages' apron
  // xyz the voxel texture's extent (a paged volume's atlas): textureSize of an element of the
  // sampler array, indexed in the sampling loops, gave another's on llvmpipe (Mesa 22.3).
  vec4 texels;
};
layout(std430, binding = 5) readonly buffer VolumeBuffer { VolumeData volumes[]; };
)glsl";

// X3D render styles (ISO/IEC 19775-1 §41.4) for ray casting and slicing, as
// render/cpu/reference.cpp evaluates them: operations from render/gl/gl_styles.cpp, three
// vec4 each. After the sampling source.
constexpr const char* volumeStyleSource = R"glsl(
// Equal steps no longer than `length` over (a, b): how many (none for an empty span).
int stepsAlong(float a, float b, float length) {
  return b > a ? max(int(ceil((b - a) / length - 1e-4)), 1) : 0;
}

#if STYLED
// Per volume: first op, op count, projection (0 none, 1 MAX, 2 MIN, 3 AVERAGE), its
// intensityThreshold's float bits.
layout(std430, binding = 8) readonly buffer StyleRangeBuffer { ivec4 styleRanges[]; };
layout(std430, binding = 9) readonly buffer StyleOpBuffer { vec4 styleOps[]; };
// Per volume (StylePlacement::set in gl_styles.h): x data kind (0 one style, 1 segmented,
// 2 iso-surfaces) + 16 where styles may give opacity the transfer function does not; y, z
// its first entry and entry count; w segmented: its identifiers' style volume (-1 none),
// iso-surfaces: surfaceTolerance's float bits.
layout(std430, binding = 10) readonly buffer StyleSetBuffer { ivec4 styleSets[]; };
// Per segment or surface: first op, op count, 1 when enabled, the surface value's bits.
layout(std430, binding = 11) readonly buffer StyleEntryBuffer { ivec4 styleEntries[]; };
// Per style volume: texel to value, x scale, y offset.
layout(std430, binding = 12) readonly buffer StyleVolumeBuffer { vec4 styleVolumeMaps[]; };
#if STYLE_VOLUMES > 0
layout(binding = STYLE_VOLUME_UNIT) uniform sampler3D styleVolumes[STYLE_VOLUMES];
#endif
#if STYLE_TABLES > 0
// Blended TABLE weights, looked up at (opacity 1, opacity 2).
layout(binding = STYLE_TABLE_UNIT) uniform sampler2D styleTables[STYLE_TABLES];
#endif
#if STYLE_MAPS
// One opacity map per row: colour and opacity (reached over unitDistance).
layout(binding = STYLE_MAP_UNIT) uniform sampler2D styleMaps;
#endif

vec3 towardLight(LightData light, vec3 p) {
  if (int(light.position.w) == 0) return -light.direction.xyz;
  vec3 d = light.position.xyz - p;
  return dot(d, d) > 0.0 ? normalize(d) : -light.direction.xyz;
}

// pow with 0^0 = 1, as C++ has it.
float powOf(float x, float e) { return x > 0.0 ? pow(x, e) : (e == 0.0 ? 1.0 : 0.0); }

// What a style sees at a sample of volume v: the gradient in normalised value per voxel, the
// unit normal toward the viewer (zero without gradient), |n.V|, the value, where it lies and
// whether it is an iso-surface crossing.
struct StyleSample {
  vec3 gradient;
  vec3 n;
  float nv;
  float value;
  vec3 world;
  vec3 toViewer;
  bool surface;
};

StyleSample styleSampleOf(int v, vec3 gradient, float value, vec3 world, vec3 toViewer,
                          bool surface) {
  vec3 gw = mat3(volumes[v].gradientToWorld) * gradient;
  bool hasNormal = dot(gw, gw) > 0.0;
  vec3 n = hasNormal ? normalize(gw) : vec3(0.0);
  if (dot(n, toViewer) < 0.0) n = -n;
  float nv = hasNormal ? min(1.0, abs(dot(n, toViewer))) : 1.0;
  return StyleSample(gradient, n, nv, value, world, toViewer, surface);
}

// The gradient of volume v's normalised value (value = texel * scale + ...) per voxel at
// texture coordinate `coord`, by central differences.
vec3 styleGradient(int v, vec3 coord, float scale) {
  vec3 h = 1.0 / volumes[v].dims.xyz;
  return 0.5 * scale *
         vec3(texelValue(v, coord + vec3(h.x, 0, 0)) - texelValue(v, coord - vec3(h.x, 0, 0)),
              texelValue(v, coord + vec3(0, h.y, 0)) - texelValue(v, coord - vec3(0, h.y, 0)),
              texelValue(v, coord + vec3(0, 0, h.z)) - texelValue(v, coord - vec3(0, 0, h.z)));
}

// Operation `at` on colour and opacity c (opacity reached over unitDistance); styles needing
// a normal leave a flat sample alone.
vec4 applyStyleOp(int v, int at, vec4 c, StyleSample s) {
  vec4 p = styleOps[at], a = styleOps[at + 1], b = styleOps[at + 2];
  int kind = int(p.x);
  bool hasNormal = dot(s.n, s.n) > 0.0;
  float nv = s.nv;
  vec3 n = s.n;
  if (kind == 1) {  // boundary: Og = Ov (kgc + kgs |grad f|^kge)
    c.a = clamp(c.a * (p.y + p.z * powOf(length(s.gradient), p.w)), 0.0, 1.0);
  } else if (kind == 2 && hasNormal) {  // silhouette: Os = Ov (ksc + kss (1 - |n.V|)^kse)
    c.a = clamp(c.a * (p.y + p.z * powOf(1.0 - nv, p.w)), 0.0, 1.0);
  } else if (kind == 3 && hasNormal && nv < p.y) {  // edge
    c.rgb = c.rgb * nv + a.rgb * (1.0 - nv);
  } else if (kind == 4 && hasNormal) {  // tone mapped (Gooch), over the volume's lights
    vec3 tone = vec3(0.0);
    for (int l = 0; l < volumes[v].lists.y; ++l) {
      float f = 0.5 * (1.0 + dot(towardLight(lights[indexLists[volumes[v].lists.x + l]], s.world), n));
      tone += f * b.rgb + (1.0 - f) * a.rgb;
    }
    c.rgb = clamp(tone, 0.0, 1.0);
  } else if (kind == 5 && hasNormal) {  // cartoon: colorSteps bands from parallel to orthogonal
    int steps = max(int(p.y), 1);
    int band = min(steps - 1, int(acos(nv) / 1.57079633 * float(steps)));
    c.rgb = mix(b.rgb, a.rgb, steps > 1 ? float(band) / float(steps - 1) : 0.0);
  } else if (kind == 6) {
    // Shaded: transparency thins extinction (an iso-surface's opacity); lit with its material.
    float keep = clamp(p.w, 0.0, 1.0);
    c.a = s.surface ? c.a * keep : 1.0 - pow(max(1.0 - c.a, 1.0 / 1048576.0), keep);
    if (hasNormal)
      c.rgb = vrmlLighting(s.world, n, s.toViewer, c.rgb, a.rgb, p.z, p.y, b.rgb,
                           volumes[v].lists.x, volumes[v].lists.y);
#if STYLE_MAPS
  } else if (kind == 8) {  // opacity map
    float size = float(textureSize(styleMaps, 0).x);
    vec2 st = vec2(clamp(s.value, 0.0, 1.0) * (size - 1.0) / size + 0.5 / size,
                   (p.y + 0.5) / float(textureSize(styleMaps, 0).y));
    c = textureLod(styleMaps, st, 0.0);
#endif
  }
  return c;
}

// BlendedVolumeStyle weightFunction: CONSTANT, ALPHA1, ALPHA2, ONE_MINUS_ALPHA1,
// ONE_MINUS_ALPHA2, TABLE (its image `table`, -1: none, the constant).
float blendWeight(int function, float constant, float table, float alpha1, float alpha2) {
#if STYLE_TABLES > 0
  if (function == 5 && table >= 0.0) return textureLod(styleTables[int(table)], vec2(alpha1, alpha2), 0.0).r;
#endif
  return function == 1 ? alpha1
         : function == 2 ? alpha2
         : function == 3 ? 1.0 - alpha1
         : function == 4 ? 1.0 - alpha2
                         : constant;
}

// `count` operations from `first` on c at texture coordinate `coord`. A Blended operation
// classifies its second volume at the same relative place by the grey ramp, applies its
// inner operations to that and mixes the two by its weights.
vec4 applyStyleOps(int v, int first, int count, vec4 c, StyleSample s, vec3 coord) {
  for (int i = 0; i < count; ++i) {
    int at = 3 * (first + i);
    if (int(styleOps[at].x) != 7) {
      c = applyStyleOp(v, at, c, s);
      continue;
    }
    vec4 p = styleOps[at], a = styleOps[at + 1], b = styleOps[at + 2];
#if STYLE_VOLUMES > 0
    int tex = int(a.z);
    vec2 map = styleVolumeMaps[tex].xy;
    vec3 h = 1.0 / vec3(textureSize(styleVolumes[tex], 0));
    float value2 = textureLod(styleVolumes[tex], coord, 0.0).r * map.x + map.y;
    vec3 d = vec3(textureLod(styleVolumes[tex], coord + vec3(h.x, 0, 0), 0.0).r -
                      textureLod(styleVolumes[tex], coord - vec3(h.x, 0, 0), 0.0).r,
                  textureLod(styleVolumes[tex], coord + vec3(0, h.y, 0), 0.0).r -
                      textureLod(styleVolumes[tex], coord - vec3(0, h.y, 0), 0.0).r,
                  textureLod(styleVolumes[tex], coord + vec3(0, 0, h.z), 0.0).r -
                      textureLod(styleVolumes[tex], coord - vec3(0, 0, h.z), 0.0).r);
    // Per voxel of the second grid, scaled by the ratio of the grids as the reference has it.
    StyleSample s2 = styleSampleOf(v, 0.5 * map.x * d * volumes[v].dims.xyz * h, value2,
                                   s.world, s.toViewer, s.surface);
    vec4 c2 = vec4(clamp(value2, 0.0, 1.0));
    for (int j = 1; j <= int(p.w); ++j) c2 = applyStyleOp(v, at + 3 * j, c2, s2);
    float w1 = blendWeight(int(p.y), a.x, b.x, c.a, c2.a);
    float w2 = blendWeight(int(p.z), a.y, b.y, c.a, c2.a);
    c = clamp(c * w1 + c2 * w2, 0.0, 1.0);
#endif
    i += int(p.w);
  }
  return c;
}

// Styles a post-classified sample of volume v at texture coordinate `coord`: c (rgb colour,
// a extinction per unitDistance) and s, its extinction with cls.z applied. A SegmentedVolumeData
// takes the style of the segment its nearest identifier voxel names; a disabled segment
// leaves nothing.
void styleVolumeSample(int v, vec3 coord, vec3 world, vec3 view, vec4 cls, inout vec4 c,
                       inout float s) {
  ivec4 set = styleSets[v];
  if (s <= 0.0 && (set.x & 16) == 0) return;
  ivec2 range = styleRanges[v].xy;
  if ((set.x & 15) == 1) {
    int segment = 0;
#if STYLE_VOLUMES > 0
    if (set.w >= 0) {
      ivec3 size = textureSize(styleVolumes[set.w], 0);
      ivec3 at = clamp(ivec3(floor(coord * vec3(size) - 0.5 + 0.5)), ivec3(0), size - 1);
      vec2 map = styleVolumeMaps[set.w].xy;
      float id = floor(texelFetch(styleVolumes[set.w], at, 0).r * map.x + map.y + 0.5);
      segment = id > 0.0 && id < 1e9 ? int(id) : 0;
    }
#endif
    if (segment >= set.z) return;  // no style: the default classification
    ivec4 entry = styleEntries[set.y + segment];
    if (entry.z == 0) {
      s = 0.0;
      return;
    }
    range = entry.xy;
  }
  if (range.y <= 0) return;
  StyleSample at = styleSampleOf(v, styleGradient(v, coord, cls.x),
                                 texelValue(v, coord) * cls.x + cls.y, world, view, false);
  vec4 styled = applyStyleOps(v, range.x, range.y, vec4(c.rgb, 1.0 - exp(-c.a)), at, coord);
  c.rgb = styled.rgb;
  s = -log(max(1.0 - styled.a, 1.0 / 1048576.0)) * cls.z;
}

// IsoSurfaceVolumeData, as the reference: where iso volume v's values `prev` at tPrev and
// `value` at t (consecutive samples) cross a surface value, placed linearly between them,
// the nearest such place `tHit` and its surface; false where none is crossed.
bool isoCrossing(int v, float tPrev, float prev, float t, float value, out float tHit,
                 out int surface) {
  ivec4 set = styleSets[v];
  tHit = 1e30;
  surface = 0;
  for (int i = 0; i < set.z; ++i) {
    float sv = intBitsToFloat(styleEntries[set.y + i].w);
    if (!((prev - sv) * (value - sv) < 0.0 || (value == sv && prev != sv))) continue;
    float tc = tPrev + (sv - prev) / (value - prev) * (t - tPrev);
    if (tc < tHit) {
      tHit = tc;
      surface = i;
    }
  }
  return tHit < 1e30;
}

// The fragment iso volume v's surface `surface` makes at texture coordinate `coord` (world
// point `world`, seen along `toViewer`): its style on the transfer colour of the surface
// value, opaque unless the style thins it; false where the gradient is under surfaceTolerance.
bool isoSurfaceColor(int v, int surface, vec3 coord, vec3 world, vec3 toViewer, out vec4 c) {
  ivec4 set = styleSets[v];
  vec3 g = styleGradient(v, coord, volumes[v].classify.x);
  c = vec4(0.0);
  if (length(g) < intBitsToFloat(set.w)) return false;
  ivec4 entry = styleEntries[set.y + surface];
  float sv = intBitsToFloat(entry.w);
  c = applyStyleOps(v, entry.x, entry.y, vec4(transferAt(v, sv).rgb, 1.0),
                    styleSampleOf(v, g, sv, world, toViewer, true), coord);
  return true;
}

// Volume v's value (normalised, not clamped) at t along its line (world point and texture
// coordinate at t = 0 and per unit t), for the styles that search the samples; false where
// its clip regions remove the point.
bool keptValueOnLine(int v, vec3 worldOrigin, vec3 worldStep, vec3 coordOrigin, vec3 coordStep,
                     float t, out float value) {
  if (!clipKeeps(worldOrigin + t * worldStep, volumes[v].lists.z, volumes[v].lists.w))
    return false;
  value = texelValue(v, coordOrigin + t * coordStep) * volumes[v].classify.x +
          volumes[v].classify.y;
  return true;
}

// ProjectionVolumeStyle, as the reference: over volume v's samples in [a, b] along its line,
// steps no longer than `length` apart, the MAX, MIN (with intensityThreshold, the first local
// extreme beyond it) or AVERAGE as `grey`, and where that fragment lies, `tBest` (the first
// sample for AVERAGE); false where the span is empty or no sample is kept.
bool projectLine(int v, vec3 worldOrigin, vec3 worldStep, vec3 coordOrigin, vec3 coordStep,
                 float a, float b, float length, out float tBest, out float grey) {
  tBest = a;
  grey = 0.0;
  if (!(b > a)) return false;
  int type = styleRanges[v].z;
  float threshold = intBitsToFloat(styleRanges[v].w);
  int n = stepsAlong(a, b, length);
  float h = (b - a) / float(n);
  float sign = type == 2 ? -1.0 : 1.0;
  float best = -1e30, sum = 0.0;
  int count = 0;
  for (int k = 0; k <= n; ++k) {
    float t = a + float(k) * h;
    float value;
    if (!keptValueOnLine(v, worldOrigin, worldStep, coordOrigin, coordStep, t, value)) continue;
    if (count++ == 0) tBest = t;
    if (type == 3) {
      sum += value;
    } else if (sign * value > best) {
      best = sign * value;
      tBest = t;
    } else if (threshold > 0.0 && sign * value < best && sign * best >= sign * threshold) {
      break;  // past the first local extreme beyond the threshold
    }
  }
  if (count == 0) return false;
  grey = clamp(type == 3 ? sum / float(count) : sign * best, 0.0, 1.0);
  return true;
}
#endif
)glsl";

// Sampling, classification and gradient shading of the frame's volumes, shared by ray
// casting and slicing (which specialise it with LIT and PRE_INTEGRATED): volume v's voxels,
// transfer table, brick occupancy and pre-integration table on units 2 + (0 … 3)·VOLUME_COUNT + v
// (ray casting: all pre-integration tables on unit 2 + 3·VOLUME_COUNT, page tables on the next).
constexpr const char* volumeSamplingSource = R"glsl(
#if VOLUME_COUNT > 0
#ifndef LIT
#define LIT 1
#endif
#define TRANSFER_SIZE 4096.0
#define TABLE_SIZE 256.0
layout(binding = 2) uniform sampler3D voxels[VOLUME_COUNT];
// Per entry: classified colour and extinction per unitDistance, -ln(1 - opacity).
layout(binding = 2 + VOLUME_COUNT) uniform sampler1D transfer[VOLUME_COUNT];
// Per brick of dims.w voxels: non-zero where a sample may have opacity.
layout(binding = 2 + 2 * VOLUME_COUNT) uniform sampler3D occupancy[VOLUME_COUNT];
#ifndef PRE_INTEGRATION_LAYERS
#define PRE_INTEGRATION_LAYERS 0
#endif
#if PRE_INTEGRATED && PRE_INTEGRATION_LAYERS
// Ray casting: volume v's table in layer v of one array, one sampler for all the volumes.
layout(binding = 2 + 3 * VOLUME_COUNT) uniform sampler2DArray preIntegrationLayers;
#define PRE_INTEGRATION_TABLE(v, at) textureLod(preIntegrationLayers, vec3(at, float(v)), 0.0)
#elif PRE_INTEGRATED
layout(binding = 2 + 3 * VOLUME_COUNT) uniform sampler2D preIntegration[VOLUME_COUNT];
#define PRE_INTEGRATION_TABLE(v, at) textureLod(preIntegration[v], at, 0.0)
#endif
#if PAGED
// Per page of a paged volume: its slot's origin in the voxel atlas, w 1 when resident. The
// paged volumes' tables lie side by side along x, volume v's from x = paging.z on; on the
// unit after the pre-integration tables (pageTableUnit in gl_shaders.h).
#if PRE_INTEGRATED && !PRE_INTEGRATION_LAYERS
layout(binding = 2 + 4 * VOLUME_COUNT) uniform isampler3D pageTables;
#else
layout(binding = 3 + 3 * VOLUME_COUNT) uniform isampler3D pageTables;
#endif
#endif

// Where volume v's texture coordinate `coord` lies in its voxel texture: the same place for
// a whole texture; in the atlas slot of the page around it for a paged one.
vec3 voxelCoord(int v, vec3 coord) {
#if PAGED
  float size = volumes[v].paging.x;
  if (size > 0.0) {
    vec3 index = coord * volumes[v].dims.xyz - 0.5;
    ivec3 pages = (ivec3(volumes[v].dims.xyz) + int(size) - 1) / int(size);
    ivec3 table = ivec3(volumes[v].paging.z, 0, 0);
    vec3 inPage = (index + 0.5) / size;
    ivec3 page = clamp(ivec3(floor(inPage)), ivec3(0), pages - 1);
    ivec4 entry = texelFetch(pageTables, page + table, 0);
    if (entry.w == 0) {
      // Not resident (empty under the classification, or culled) yet read: a pre-integrated
      // step's end or a gradient's neighbour just across from a resident page. The value is
      // in the apron of the nearest resident neighbour across one, two or three faces
      // (exact within apron - 0.5 voxels of it, that slot's edge value beyond).
      vec3 into = clamp(inPage - vec3(page), 0.0, 1.0) - 0.5;
      ivec3 toward = clamp(page + ivec3(sign(into)), ivec3(0), pages - 1) - page;
      vec3 across = (0.5 - abs(into)) * size;
      float nearest = 1e30;
      ivec3 neighbour = page;
      for (int n = 1; n < 8; ++n) {
        vec3 pick = vec3(n & 1, (n >> 1) & 1, n >> 2);
        ivec3 other = page + toward * ivec3(pick);
        ivec4 candidate = texelFetch(pageTables, other + table, 0);
        float distance = dot(pick * across, pick * across);
        if (other != page && candidate.w != 0 && distance < nearest) {
          nearest = distance;
          neighbour = other;
        }
      }
      if (neighbour != page) {
        page = neighbour;
        entry = texelFetch(pageTables, page + table, 0);
      }
    }
    float side = size + 2.0 * volumes[v].paging.y;
    vec3 local = clamp(index - (vec3(page) * size - volumes[v].paging.y), vec3(0.0), vec3(side - 1.0));
    return (vec3(entry.xyz) + local + 0.5) / volumes[v].texels.xyz;
  }
#endif
  return coord;
}

float texelValue(int v, vec3 coord) { return textureLod(voxels[v], voxelCoord(v, coord), 0.0).r; }

// Volume v's normalised value at texture coordinate `coord`.
float sampleValue(int v, vec3 coord) {
  vec4 cls = volumes[v].classify;
  return clamp(texelValue(v, coord) * cls.x + cls.y, 0.0, 1.0);
}

// Volume v's transfer entry for a normalised value: rgb colour, a extinction per unitDistance.
vec4 transferAt(int v, float value) {
  // The nearest of the 4096 entries: a filtered fetch costs more on llvmpipe than the
  // sub-entry difference is worth.
  return texelFetch(transfer[v], int(value * (TRANSFER_SIZE - 1.0) + 0.5), 0);
}

// `color` lit by the gradient at `coord` where the volume has a Material (SPEC §2), at the
// world point `world` seen along `view` (towards the eye).
vec3 shade(int v, vec3 coord, vec3 world, vec3 view, vec3 color) {
#if LIT
  vec4 cls = volumes[v].classify;
  if (cls.w <= 0.0) return color;
  // Central differences one voxel apart, within the sample's page when paged.
  vec3 c = voxelCoord(v, coord);
  vec3 h = 1.0 / volumes[v].texels.xyz;
  vec3 g = vec3(textureLod(voxels[v], c + vec3(h.x, 0, 0), 0.0).r - textureLod(voxels[v], c - vec3(h.x, 0, 0), 0.0).r,
                textureLod(voxels[v], c + vec3(0, h.y, 0), 0.0).r - textureLod(voxels[v], c - vec3(0, h.y, 0), 0.0).r,
                textureLod(voxels[v], c + vec3(0, 0, h.z), 0.0).r - textureLod(voxels[v], c - vec3(0, 0, h.z), 0.0).r);
  vec3 gw = mat3(volumes[v].gradientToWorld) * (g * cls.x);
  if (dot(gw, gw) <= 1e-12) return color;
  vec3 n = normalize(gw);
  if (dot(n, view) < 0.0) n = -n;
  return vrmlLighting(world, n, view, color, volumes[v].specular.rgb, volumes[v].specular.w,
                      volumes[v].material.x, volumes[v].material.yzw, volumes[v].lists.x,
                      volumes[v].lists.y);
#else
  return color;
#endif
}

#if PRE_INTEGRATED
// Engel et al.: colour (rgb) and extinction per world unit (a) of a slab along which the
// value runs from `front` to `back` (the table holds emission and extinction per unit).
vec4 preIntegratedSlab(int v, float front, float back) {
  vec4 e = PRE_INTEGRATION_TABLE(v, (vec2(front, back) * (TABLE_SIZE - 1.0) + 0.5) / TABLE_SIZE);
  return vec4(e.a > 0.0 ? e.rgb / e.a : vec3(0.0), e.a);
}

// A step `length` world units long from texture coordinate `front` to `back`, as two slabs
// that meet at its middle `middle`, the far one attenuated by the near: colour and mean
// extinction per world unit. One chord from front to back cut thin peaks in the data down
// (Shepp-Logan's skull, a voxel or two thick with hard edges: 8 dB below post-classification
// at step 1); through the middle sample, which post-classification takes too, a step
// misses no more of the data than post-classification does.
vec4 preIntegratedSample(int v, vec3 front, vec3 middle, vec3 back, float length) {
  float here = sampleValue(v, middle);
  vec4 near = preIntegratedSlab(v, sampleValue(v, front), here);
  vec4 far = preIntegratedSlab(v, here, sampleValue(v, back));
  float nearT = exp(-0.5 * length * near.a), farT = exp(-0.5 * length * far.a);
  vec3 premultiplied = (1.0 - nearT) * near.rgb + nearT * (1.0 - farT) * far.rgb;
  float opacity = 1.0 - nearT * farT;
  return vec4(opacity > 0.0 ? premultiplied / opacity : vec3(0.0), 0.5 * (near.a + far.a));
}
#endif

// SPEC §2 sorted MultiVolume, shared by ray casting and slicing: its members composite whole
// between the cuts the reference makes (render/cpu/reference.cpp renderPixel), the box faces
// and where a volume's line crosses the surface of a shape of its clip regions in its box.
// The cuts of one stretch of ray are taken one at a time from either end, at most SORTED_CUTS
// (the rest is one piece).
#define SORTED_CUTS 256

// c where it lies strictly between `from` and `best` (either way round), else best.
float nearerCut(float from, float best, float c) {
  return (c - from) * (best - c) > 0.0 ? c : best;
}

// Where o + t d crosses the plane at `at` along one axis.
float planeCut(float from, float best, float o, float d, float at) {
  return d != 0.0 ? nearerCut(from, best, (at - o) / d) : best;
}

// The real roots of a t² + b t + c = 0, found as render/cpu/clip.cpp finds them.
float rootCut(float from, float best, float a, float b, float c) {
  if (a == 0.0) return b != 0.0 ? nearerCut(from, best, -c / b) : best;
  float disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return best;
  float q = -0.5 * (b + (b >= 0.0 ? 1.0 : -1.0) * sqrt(disc));
  best = nearerCut(from, best, q / a);
  return q != 0.0 ? nearerCut(from, best, c / q) : best;
}

// A meshed shape is the mask insideShape reads: its first change from `from` towards `best`,
// marched in half cells over the mask's box and bisected (a feature thinner than half a cell
// may be missed, as sampling misses it).
float maskCut(ClipShapeData s, vec3 world, vec3 worldStep, vec3 o, vec3 d, float from,
              float best) {
  vec3 inverse = mix(1.0 / d, vec3(1e30), equal(d, vec3(0.0)));
  vec3 e0 = (-0.5 * s.size.xyz - o) * inverse, e1 = (0.5 * s.size.xyz - o) * inverse;
  vec3 lo = min(e0, e1), hi = max(e0, e1);
  float boxEnter = max(max(lo.x, lo.y), lo.z), boxExit = min(min(hi.x, hi.y), hi.z);
  float way = best > from ? 1.0 : -1.0;
  float start = way > 0.0 ? max(from, boxEnter) : min(from, boxExit);
  float end = way > 0.0 ? min(best, boxExit) : max(best, boxEnter);
  if (!((end - start) * way > 0.0)) return best;
  vec3 cells = vec3(textureSize(clipMaskAtlas, 0)) * vec3(s.plane.xy, s.plane.w);
  vec3 cell = s.size.xyz / max(cells, vec3(1.0));
  float h = way * max(0.5 * min(min(cell.x, cell.y), cell.z) / length(d),
                     abs(end - start) / 1024.0);
  bool before = insideShape(s, world + from * worldStep);
  float previous = start;
  for (int k = 1; k <= 1024; ++k) {
    float t = (start + float(k) * h - end) * way >= 0.0 ? end : start + float(k) * h;
    if (insideShape(s, world + t * worldStep) != before) {
      float near = previous, far = t;
      for (int i = 0; i < 12; ++i) {
        float middle = 0.5 * (near + far);
        if (insideShape(s, world + middle * worldStep) != before) far = middle;
        else near = middle;
      }
      return nearerCut(from, best, far);
    }
    if (t == end) break;
    previous = t;
  }
  return best;
}

// The crossing of shape s's surface by the line world + t worldStep nearest `from`, strictly
// between it and `best`; best where none is. Every plane of a box's faces and both roots of
// a quadric, as the reference lists them.
float shapeCut(ClipShapeData s, vec3 world, vec3 worldStep, float from, float best) {
  vec3 o = (s.worldToShape * vec4(world, 1.0)).xyz;
  vec3 d = (s.worldToShape * vec4(worldStep, 0.0)).xyz;
  int kind = int(s.size.w);
  float r = s.params.x, h = s.params.y;
  if (kind == 0) {
    for (int axis = 0; axis < 3; ++axis) {
      best = planeCut(from, best, o[axis], d[axis], -0.5 * s.size[axis]);
      best = planeCut(from, best, o[axis], d[axis], 0.5 * s.size[axis]);
    }
  } else if (kind == 1) {
    best = rootCut(from, best, dot(d, d), 2.0 * dot(o, d), dot(o, o) - r * r);
  } else if (kind == 2 || (kind == 3 && h > 0.0)) {
    // The cylinder, or the cone's double cone with its apex at y = h/2, and their caps.
    float k2 = kind == 3 ? (r / h) * (r / h) : 0.0, e = 0.5 * h - o.y;
    best = rootCut(from, best, dot(d.xz, d.xz) - k2 * d.y * d.y,
                   2.0 * (dot(o.xz, d.xz) + k2 * e * d.y),
                   dot(o.xz, o.xz) - (kind == 3 ? k2 * e * e : r * r));
    best = planeCut(from, best, o.y, d.y, -0.5 * h);
    best = planeCut(from, best, o.y, d.y, 0.5 * h);
  } else if (kind == 4) {
    best = maskCut(s, world, worldStep, o, d, from, best);
  } else if (kind == 5) {
    float dn = dot(s.plane.xyz, d);
    if (dn != 0.0) best = nearerCut(from, best, -(dot(s.plane.xyz, o) + s.plane.w) / dn);
  }
  return best;
}

// The cut nearest `from`, strictly between it and `to` (either way round); `to` where none is.
// Volume v's box is [enter, leave] on its line lineOrigin + t lineStep; meshed clip shapes
// cut only with `masks`.
float sortedCut(float from, float to, float enter[VOLUME_COUNT], float leave[VOLUME_COUNT],
                vec3 lineOrigin[VOLUME_COUNT], vec3 lineStep[VOLUME_COUNT], bool masks) {
  float best = to;
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    if (!(leave[v] > enter[v])) continue;
    best = nearerCut(from, best, enter[v]);
    best = nearerCut(from, best, leave[v]);
    // Clip crossings count inside the box only: between from and best, both clamped to it.
    float near = clamp(from, enter[v], leave[v]), far = clamp(best, enter[v], leave[v]);
    if (near == far) continue;
    float found = far;
    ivec4 lists = volumes[v].lists;
    for (int r = 0; r < lists.w; ++r) {
      ivec4 region = clipRegions[indexLists[lists.z + r]];
      for (int i = 0; i < region.y; ++i)
        if (masks || int(clipShapes[region.x + i].size.w) != 4)
          found = shapeCut(clipShapes[region.x + i], lineOrigin[v], lineStep[v], near, found);
    }
    if (found != far) best = found;
  }
  return best;
}

// How much of [a, b] on volume v's line world + t worldStep its clip regions keep: cut where
// the line crosses their analytic shapes, each piece kept or not at its middle (a meshed
// shape only there).
float keptLength(int v, vec3 world, vec3 worldStep, float a, float b) {
  ivec4 lists = volumes[v].lists;
  if (lists.w == 0) return b - a;
  float kept = 0.0, lo = a;
  for (int i = 0; i < SORTED_CUTS && lo < b; ++i) {
    float hi = b;
    for (int r = 0; r < lists.w; ++r) {
      ivec4 region = clipRegions[indexLists[lists.z + r]];
      for (int k = 0; k < region.y; ++k)
        if (int(clipShapes[region.x + k].size.w) != 4)
          hi = shapeCut(clipShapes[region.x + k], world, worldStep, lo, hi);
    }
    if (clipKeeps(world + 0.5 * (lo + hi) * worldStep, lists.z, lists.w)) kept += hi - lo;
    lo = hi;
  }
  return kept;
}

// In the piece around `middle`, the k-th nearest member of a group present there is layer
// k, composited whole behind layers 0 … k-1 (volumes of no group are layer 0); returns the
// number of layers.
int sortedLayers(float middle, float enter[VOLUME_COUNT], float leave[VOLUME_COUNT],
                 out int layer[VOLUME_COUNT]) {
  int layers = 1;
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    layer[v] = 0;
    int group = volumes[v].order.x;
    if (group < 0) continue;
    for (int w = 0; w < VOLUME_COUNT; ++w)
      if (volumes[w].order.x == group && volumes[w].order.y < volumes[v].order.y &&
          middle >= enter[w] && middle < leave[w])
        ++layer[v];
    layers = max(layers, layer[v] + 1);
  }
  return layers;
}
#endif
)glsl";

constexpr const char* raycastSource = R"glsl(
#define MAX_FRAGMENTS 32
#define MAX_LIST_LENGTH 1024
// Below this transmittance what lies behind changes a pixel by at most a quarter of an
// 8-bit step (stopping at 1/510 cost 0.5 dB against the reference on the blobs world).
#define EARLY_TERMINATION 0.001

#if FRAGMENTS
layout(binding = 0, r32ui) uniform readonly uimage2D headImage;
layout(std430, binding = 4) readonly buffer NodeBuffer { uvec4 nodes[]; };
#endif
layout(binding = 0) uniform sampler2D opaqueColor;
layout(binding = 1) uniform sampler2D opaqueDistance;
uniform mat4 inverseViewProjection;
uniform vec3 cameraPosition;
uniform vec3 cameraForward;
uniform float nearDistance;
uniform float farDistance;
uniform float stepLength;
uniform vec2 viewportSize;
uniform int skyCount;
uniform float skyAngle[8];
uniform vec3 skyColor[8];
uniform int groundCount;
uniform float groundAngle[8];
uniform vec3 groundColor[8];
layout(location = 0) out vec4 fragColor;

vec3 gradientColor(float angle, int count, float angles[8], vec3 colors[8]) {
  vec3 color = colors[max(count - 1, 0)];
  bool found = count <= 1 || angle <= 0.0;
  if (found) color = colors[0];
  for (int i = 1; i < count && !found; ++i) {
    float a0 = i == 1 ? 0.0 : angles[i - 2];
    float a1 = angles[i - 1];
    if (angle <= a1) {
      color = mix(colors[i - 1], colors[i], (angle - a0) / max(a1 - a0, 1e-6));
      found = true;
    }
  }
  return color;
}

// VRML97 Background: sky angles from the zenith, ground angles from the nadir.
vec3 background(vec3 dir) {
  if (groundCount > 1) {
    float fromNadir = acos(clamp(-dir.y, -1.0, 1.0));
    if (fromNadir <= groundAngle[groundCount - 2])
      return gradientColor(fromNadir, groundCount, groundAngle, groundColor);
  }
  return gradientColor(acos(clamp(dir.y, -1.0, 1.0)), skyCount, skyAngle, skyColor);
}

vec3 radiance = vec3(0.0);
float transmittance = 1.0;

#if VOLUME_COUNT > 0
// Per volume along this pixel's ray, t in world units from the eye: the world line it is
// sampled on (the pixel's ray, or for perspective FALSE the parallel ray through the same
// point at the box centre's depth, with t keeping its eye depth), the index point and
// texture coordinate at t = 0 and their change per unit t, and the box's [enter, exit].
vec3 worldOrigin[VOLUME_COUNT];
vec3 worldStep[VOLUME_COUNT];
vec3 rayOrigin[VOLUME_COUNT];
vec3 rayStep[VOLUME_COUNT];
vec3 rayInverse[VOLUME_COUNT];
vec3 coordOrigin[VOLUME_COUNT];
vec3 coordStep[VOLUME_COUNT];
vec4 classify[VOLUME_COUNT];
float pathScale[VOLUME_COUNT];  // world path per unit t
ivec3 lastBrick[VOLUME_COUNT];
ivec3 currentBrick[VOLUME_COUNT];  // the brick brickOccupied was fetched for
bool brickOccupied[VOLUME_COUNT];
float volumeEnter[VOLUME_COUNT];
float volumeExit[VOLUME_COUNT];
bool insideBox[VOLUME_COUNT];
float raysEnter = 1e30;
float raysExit = -1e30;

void setupVolumes(vec3 dir, float tNear, float tFar) {
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    vec3 dims = volumes[v].dims.xyz;
    worldOrigin[v] = cameraPosition;
    worldStep[v] = dir;
    classify[v] = volumes[v].classify;
    pathScale[v] = 1.0;
#if PARALLEL
    float cosine = dot(dir, cameraForward);
    float centreDepth = dot(volumes[v].centre.xyz - cameraPosition, cameraForward);
    if (volumes[v].centre.w == 0.0 && centreDepth > 0.0 && cosine > 0.0) {
      worldOrigin[v] = cameraPosition + dir * (centreDepth / cosine) - centreDepth * cameraForward;
      worldStep[v] = cosine * cameraForward;
      pathScale[v] = cosine;
      classify[v].z *= cosine;
    }
#endif
    rayOrigin[v] = (volumes[v].worldToIndex * vec4(worldOrigin[v], 1.0)).xyz;
    rayStep[v] = (volumes[v].worldToIndex * vec4(worldStep[v], 0.0)).xyz;
    // An axis the ray runs parallel to is never crossed.
    rayInverse[v] = mix(1.0 / rayStep[v], vec3(1e30), equal(rayStep[v], vec3(0.0)));
    coordOrigin[v] = (rayOrigin[v] + 0.5) / dims;
    coordStep[v] = rayStep[v] / dims;
    lastBrick[v] = textureSize(occupancy[v], 0) - 1;
    currentBrick[v] = ivec3(-1);
    vec3 t0 = (vec3(-0.5) - rayOrigin[v]) * rayInverse[v];
    vec3 t1 = (dims - 0.5 - rayOrigin[v]) * rayInverse[v];
    vec3 lo = min(t0, t1), hi = max(t0, t1);
    // A ray parallel to a slab gets both bounds at -1e30 or both at +1e30 outside it.
    volumeEnter[v] = max(max(max(lo.x, lo.y), lo.z), tNear);
    volumeExit[v] = min(min(min(hi.x, hi.y), hi.z), tFar);
    // A `slice k` volume is a fragment (sliceFragments), never integrated.
    if (volumes[v].order.z >= 0) volumeExit[v] = -1e30;
    if (volumeExit[v] > volumeEnter[v]) {
      raysEnter = min(raysEnter, volumeEnter[v]);
      raysExit = max(raysExit, volumeExit[v]);
    }
  }
}

ivec3 brickAt(int v, vec3 index) {
  return clamp(ivec3(floor((index + 0.5) / volumes[v].dims.w)), ivec3(0), lastBrick[v]);
}

// The volumes of `include` (a bit per volume) in which a sample at t may be non-empty: its
// brick (with the voxels trilinear filtering reads beyond it) reaches a transfer entry with
// opacity. The brick's occupancy is fetched only when the ray enters a new brick.
uint occupiedAt(float t, uint include) {
  uint occupied = 0u;
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    insideBox[v] = (include & (1u << v)) != 0u && t >= volumeEnter[v] && t < volumeExit[v];
    if (insideBox[v]) {
      ivec3 brick = brickAt(v, rayOrigin[v] + t * rayStep[v]);
      if (brick != currentBrick[v]) {
        currentBrick[v] = brick;
        brickOccupied[v] = texelFetch(occupancy[v], brick, 0).r > 0.0;
      }
      if (brickOccupied[v]) occupied |= 1u << v;
    }
  }
  return occupied;
}

// From an empty sample at t, how far the ray runs before it may meet a non-empty one:
// to the nearest exit from the current bricks or entry into a box.
float emptyDistance(float t, uint include) {
  float skip = 1e30;
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    if ((include & (1u << v)) == 0u) continue;
    if (t < volumeEnter[v]) {
      skip = min(skip, volumeEnter[v] - t);
    } else if (insideBox[v]) {
      vec3 index = rayOrigin[v] + t * rayStep[v];
      float brick = volumes[v].dims.w;
      vec3 bound = (floor((index + 0.5) / brick) + step(0.0, rayStep[v])) * brick - 0.5;
      vec3 exits = (bound - index) * rayInverse[v];
      skip = min(skip, max(min(min(min(exits.x, exits.y), exits.z), volumeExit[v] - t), 0.0));
    }
  }
  return skip;
}

// The classified sample of volume v at texture coordinate `coord` (world point `world`, seen
// along `view`, towards the eye): rgb the colour, lit where the volume has a Material, a the
// extinction per unitDistance.
vec4 classifySample(int v, vec3 coord, vec3 world, vec3 view) {
  vec4 c = transferAt(v, sampleValue(v, coord));
  if (c.a > 0.0) c.rgb = shade(v, coord, world, view, c.rgb);
  return c;
}

// Equal steps no longer than stepLength over (a, b).
int stepsOver(float a, float b) { return stepsAlong(a, b, stepLength); }

#if PROJECTED || ISO
// keptValueOnLine on volume v's line for this pixel.
bool keptValueAt(int v, float t, out float value) {
  return keptValueOnLine(v, worldOrigin[v], worldStep[v], coordOrigin[v], coordStep[v], t, value);
}
#endif

#if PROJECTED
// ProjectionVolumeStyle, as the reference: the MAX, MIN or AVERAGE of a volume's samples in
// front of the opaque surface is an opaque grey fragment at the extreme sample (the entry
// for AVERAGE); the nearest such fragment ends the ray. Projected volumes are not integrated.
bool projectVolumes(vec3 dir, inout float tEnd, out vec3 color) {
  bool found = false;
  float nearest = tEnd;
  color = vec3(0.0);
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    if (styleRanges[v].z == 0) continue;
    float a = volumeEnter[v], b = volumeExit[v];
    volumeEnter[v] = 1e30;
    volumeExit[v] = -1e30;
    float tBest, grey;
    if (!projectLine(v, worldOrigin[v], worldStep[v], coordOrigin[v], coordStep[v], a, b,
                     stepLength, tBest, grey) ||
        (found && tBest >= nearest))
      continue;
    nearest = tBest;
    color = fogged(vec3(grey), distance(worldOrigin[v] + tBest * worldStep[v], cameraPosition));
    found = true;
  }
  tEnd = nearest;
  return found;
}
#endif

// Emission-absorption of the volumes in `include` (a bit per volume) over (a, b): equal
// steps no longer than stepLength, one sample at each step's centre, whole empty bricks
// jumped.
void integrateVolumes(float a, float b, uint include) {
  a = max(a, raysEnter);
  b = min(b, raysExit);
  int n = stepsOver(a, b);
  float delta = (b - a) / float(n);
#if PRE_INTEGRATED
  // A pre-integrated step reads the values at its ends: it is jumped only when it lies
  // wholly in an empty brick, so its occupancy is looked up at its front.
  float reach = 0.5 * delta;
#else
  float reach = 0.0;
#endif
  int k = 0;
  while (k < n && transmittance >= EARLY_TERMINATION) {
    float t = a + (float(k) + 0.5) * delta;
    // One fetch per brick entered; the jump is worked out only where a brick is empty, so
    // that dense volumes pay little for the skipping.
    float probe = t - reach;
    uint occupied = occupiedAt(probe, include);
    if (occupied == 0u) {
      int next = int(min(ceil((probe + emptyDistance(probe, include) - reach - a) / delta - 0.5), float(n)));
      if (next > k || reach == 0.0) {
        k = max(next, k + 1);
        continue;
      }
    }
    // A volume's sample is taken only where its brick is occupied (a paged volume's empty
    // pages are not resident, their reads meaningless); a pre-integrated step's where one of
    // its reads is (the others then lie in a resident page's apron or its neighbour's).
#if PRE_INTEGRATED
    if (VOLUME_COUNT > 1 || occupied == 0u) occupied |= occupiedAt(t, include) | occupiedAt(t + reach, include);
    if (occupied == 0u) {
      ++k;
      continue;
    }
#endif
    float sigma = 0.0;
    vec3 emission = vec3(0.0);
    for (int v = 0; v < VOLUME_COUNT; ++v) {
      if ((occupied & (1u << v)) == 0u) continue;
#if VOLUME_COUNT > 1 || PRE_INTEGRATED
      if (t < volumeEnter[v] || t >= volumeExit[v]) continue;
#endif
      vec3 world = worldOrigin[v] + t * worldStep[v];
#if CLIPPED
      if (!clipKeeps(world, volumes[v].lists.z, volumes[v].lists.w)) continue;
#endif
      vec3 view = -normalize(worldStep[v]);
#if PRE_INTEGRATED
      // Three fetches a step (the tables are built for half steps): carrying the back value
      // to the next step's front cost more than the fetch it saved (llvmpipe).
      vec3 coord = coordOrigin[v] + t * coordStep[v], halfStep = 0.5 * delta * coordStep[v];
      vec4 c = preIntegratedSample(v, coord - halfStep, coord, coord + halfStep, delta * pathScale[v]);
      float s = c.a * pathScale[v];
      if (s > 0.0) c.rgb = shade(v, coord, world, view, c.rgb);
#else
      vec4 c = classifySample(v, coordOrigin[v] + t * coordStep[v], world, view);
      float s = c.a * classify[v].z;
#endif
#if STYLED && !PRE_INTEGRATED
      // Styles act on the post-classified sample: c.a is its extinction per unitDistance.
      styleVolumeSample(v, coordOrigin[v] + t * coordStep[v], world, view, classify[v], c, s);
#endif
      c.rgb = fogged(c.rgb, distance(world, cameraPosition));
      sigma += s;
      emission += s * c.rgb;
    }
    if (sigma > 0.0) {
      float stepTransmittance = exp(-sigma * delta);
      radiance += transmittance * (emission / sigma) * (1.0 - stepTransmittance);
      transmittance *= stepTransmittance;
    }
    ++k;
  }
}

// The volumes over (a, b), cut at every event inside it (sortedCut: a box's faces, the
// crossings of its analytic clip shapes), so that each piece is integrated over its exact
// length, as the reference does. Members of a `sorted` MultiVolume are composited whole,
// nearest first: the k-th nearest member present in a piece goes into layer k, integrated
// behind layers 0 … k-1 (volumes of no group mix into layer 0); only they cut at meshed
// clip shapes too (a marched search: elsewhere the samples find a mesh's boundary).
void integrate(float a, float b, vec3 dir) {
  float lo = a;
  for (int i = 0; i < SORTED_CUTS && lo < b && transmittance >= EARLY_TERMINATION; ++i) {
    float hi = i + 1 < SORTED_CUTS
                   ? sortedCut(lo, b, volumeEnter, volumeExit, worldOrigin, worldStep, SORTED != 0)
                   : b;
#if SORTED
    int layer[VOLUME_COUNT];
    int layers = sortedLayers(0.5 * (lo + hi), volumeEnter, volumeExit, layer);
    for (int l = 0; l < layers; ++l) {
      uint include = 0u;
      for (int v = 0; v < VOLUME_COUNT; ++v)
        if (layer[v] == l) include |= 1u << v;
      integrateVolumes(lo, hi, include);
    }
#else
    integrateVolumes(lo, hi, 0xffffffffu);
#endif
    lo = hi;
  }
}
#else
void setupVolumes(vec3 dir, float tNear, float tFar) {}
void integrate(float a, float b, vec3 dir) {}
#endif

#if FRAGMENTS || SLICES || ISO
// This pixel's fragments (captured surfaces and `slice k` rectangles), the nearest
// MAX_FRAGMENTS in order.
float fragT[MAX_FRAGMENTS];
vec4 fragC[MAX_FRAGMENTS];
int fragCount = 0;

void addFragment(float t, vec4 c) {
  if (fragCount < MAX_FRAGMENTS || t < fragT[MAX_FRAGMENTS - 1]) {
    int i = min(fragCount, MAX_FRAGMENTS - 1);
    for (; i > 0 && fragT[max(i - 1, 0)] > t; --i) {
      fragT[i] = fragT[i - 1];
      fragC[i] = fragC[i - 1];
    }
    fragT[i] = t;
    fragC[i] = c;
    fragCount = min(fragCount + 1, MAX_FRAGMENTS);
  }
}
#endif

#if ISO
// IsoSurfaceVolumeData, as the reference: along an iso volume's samples (stepLength apart, in
// front of tEnd) a fragment where consecutive values cross a surface value (placed linearly
// between them) and the gradient reaches surfaceTolerance, coloured by that surface's style
// from the transfer colour of the value, made opaque. Its first opaque crossing ends the
// ray: tEnd moves there and `color` takes its colour. Iso volumes are not integrated.
bool isoFragments(inout float tEnd, inout vec3 color) {
  bool ended = false;
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    ivec4 set = styleSets[v];
    if ((set.x & 15) != 2) continue;
    float a = volumeEnter[v], b = min(volumeExit[v], tEnd);
    volumeEnter[v] = 1e30;
    volumeExit[v] = -1e30;
    if (!(b > a)) continue;
    int n = stepsOver(a, b);
    float h = (b - a) / float(n);
    vec3 toViewer = -normalize(worldStep[v]);
    bool first = true;
    float tPrev = a, prev = 0.0;
    for (int k = 0; k <= n; ++k) {
      float t = a + float(k) * h;
      float value;
      if (!keptValueAt(v, t, value)) continue;
      float tHit;
      int surface;
      bool crossed = !first && isoCrossing(v, tPrev, prev, t, value, tHit, surface);
      first = false;
      tPrev = t;
      prev = value;
      if (!crossed) continue;
      vec3 world = worldOrigin[v] + tHit * worldStep[v];
      vec4 c;
      if (!isoSurfaceColor(v, surface, coordOrigin[v] + tHit * coordStep[v], world, toViewer, c))
        continue;
      c.rgb = fogged(c.rgb, distance(world, cameraPosition));
      if (c.a >= 1.0) {
        if (tHit < tEnd) {
          tEnd = tHit;
          color = c.rgb;
          ended = true;
        }
        break;
      }
      addFragment(tHit, vec4(c.rgb, clamp(c.a, 0.0, 1.0)));
    }
  }
  return ended;
}
#endif

#if PROJECTED || ISO
// The fragments volumes are drawn as: iso-surfaces first (they may end the ray), then the
// projections of what lies in front, as the reference orders them. True when they end the
// ray at the new tEnd, with `color` there.
bool volumeFragments(vec3 dir, inout float tEnd, out vec3 color) {
  bool ended = false;
  color = vec3(0.0);
#if ISO
  ended = isoFragments(tEnd, color);
#endif
#if PROJECTED
  vec3 projected;
  if (projectVolumes(dir, tEnd, projected)) {
    color = projected;
    ended = true;
  }
#endif
  return ended;
}
#endif

#if SLICES
// `slice k` (SPEC §2): the rectangle of voxel centres k along the slice axis, coloured and
// made translucent by classification, its opacity reached over one voxel.
void sliceFragments(vec3 dir, float tNear, float tEnd) {
  for (int v = 0; v < VOLUME_COUNT; ++v) {
    int k = volumes[v].order.z, axis = volumes[v].order.w;
    vec3 dims = volumes[v].dims.xyz;
    if (k < 0 || float(k) >= dims[axis] || rayStep[v][axis] == 0.0) continue;
    float t = (float(k) - rayOrigin[v][axis]) / rayStep[v][axis];
    if (!(t > tNear && t < tEnd)) continue;
    vec3 index = rayOrigin[v] + t * rayStep[v];
    index[axis] = float(k);
    if (any(lessThan(index, vec3(-0.5))) || any(greaterThan(index, dims - 0.5))) continue;
    vec3 world = cameraPosition + t * dir;
#if CLIPPED
    if (!clipKeeps(world, volumes[v].lists.z, volumes[v].lists.w)) continue;
#endif
    vec4 c = classifySample(v, (index + 0.5) / dims, world, -dir);
    c.rgb = fogged(c.rgb, t);
    addFragment(t, vec4(c.rgb, 1.0 - exp(-c.a * volumes[v].slab.x)));
  }
}
#endif

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec2 ndc = gl_FragCoord.xy / viewportSize * 2.0 - 1.0;
  vec4 farPoint = inverseViewProjection * vec4(ndc, 1.0, 1.0);
  vec3 dir = normalize(farPoint.xyz / farPoint.w - cameraPosition);
  float cosine = dot(dir, cameraForward);
  float tNear = nearDistance / cosine;
  float surface = texelFetch(opaqueDistance, pixel, 0).r;
  bool hit = surface >= 0.0;
  float tEnd = hit ? surface : farDistance / cosine;
  setupVolumes(dir, tNear, tEnd);
#if PROJECTED || ISO
  vec3 projectedColor;
  bool projected = volumeFragments(dir, tEnd, projectedColor);
  for (int v = 0; v < VOLUME_COUNT; ++v) volumeExit[v] = min(volumeExit[v], tEnd);
  raysExit = min(raysExit, tEnd);
#endif

#if FRAGMENTS || SLICES || ISO
#if FRAGMENTS
  uint node = imageLoad(headImage, pixel).r;
  // The list walk has a fixed bound: on llvmpipe (Mesa 22.3) an unbounded while loop over
  // the list makes the later sampling loops stop after one iteration.
  for (int j = 0; j < MAX_LIST_LENGTH && node != 0xffffffffu; ++j) {
    uvec4 f = nodes[node];
    node = f.w;
    addFragment(uintBitsToFloat(f.z), vec4(unpackHalf2x16(f.x), unpackHalf2x16(f.y)));
  }
#endif
#if SLICES
  sliceFragments(dir, tNear, tEnd);
#endif

#if PROJECTED || ISO
  while (fragCount > 0 && fragT[fragCount - 1] >= tEnd) --fragCount;
#endif
  // The segments between consecutive fragments, the last one ending at tEnd.
  float from = tNear;
  for (int i = 0; i <= fragCount && transmittance >= EARLY_TERMINATION; ++i) {
    float to = i < fragCount ? max(from, fragT[i]) : tEnd;
    integrate(from, to, dir);
    if (i < fragCount) {
      radiance += transmittance * fragC[i].a * fragC[i].rgb;
      transmittance *= 1.0 - fragC[i].a;
    }
    from = to;
  }
#else
  integrate(tNear, tEnd, dir);
#endif
  vec3 behind = hit ? texelFetch(opaqueColor, pixel, 0).rgb : background(dir);
#if PROJECTED || ISO
  if (projected) {
    behind = projectedColor;
    hit = true;
  }
#endif
  fragColor = vec4(radiance + transmittance * behind, hit ? 1.0 : 1.0 - transmittance);
}
)glsl";

constexpr const char* header = "#version 450 core\n";

/// The clip sources with the mask atlas's sampler declared on its unit.
std::string clipSource() {
  return "layout(binding = " + std::to_string(clipMaskUnit) +
         ") uniform sampler3D clipMaskAtlas;\n" + commonSource;
}

}  // namespace

std::string surfaceVertexShader() {
  return std::string(header) + surfaceVertexSource;
}

std::string surfaceFragmentShader(bool capture, bool fog) {
  return surfaceFragmentShaderWithMain(capture ? captureMainSource : opaqueMainSource, fog);
}

std::string surfaceFragmentShaderWithMain(std::string_view mainSource, bool fog) {
  return std::string(header) + fogShader(fog) + clipSource() + surfaceFragmentSource +
         std::string(mainSource);
}

std::string slabSurfaceVertexShader() {
  return std::string(header) + "#define SLAB_CLIP\n" + surfaceVertexSource;
}

std::string volumeShaderPrelude(int volumeCount) {
  return std::string(header) + "#define VOLUME_COUNT " + std::to_string(volumeCount) + "\n" +
         clipSource() + volumeBufferSource;
}

std::string volumeSamplingShader() {
  return volumeSamplingSource;
}

std::string volumeStyleShader() {
  return volumeStyleSource;
}

std::string styleDefines(int styleVolumes, bool styleMaps, int styleTables) {
  auto define = [](const char* name, int value) {
    return std::string("#define ") + name + " " + std::to_string(value) + "\n";
  };
  return define("STYLE_VOLUMES", styleVolumes) + define("STYLE_MAPS", styleMaps ? 1 : 0) +
         define("STYLE_TABLES", styleTables) +
         define("STYLE_TABLE_UNIT", static_cast<int>(styleTableUnit)) +
         define("STYLE_VOLUME_UNIT", static_cast<int>(styleVolumeUnit)) +
         define("STYLE_MAP_UNIT", static_cast<int>(styleMapUnit));
}

std::string fullscreenVertexShader() {
  return std::string(header) + fullscreenVertexSource;
}

std::string raycastFragmentShader(const RaycastVariant& variant) {
  auto define = [](const char* name, int value) {
    return std::string("#define ") + name + " " + std::to_string(value) + "\n";
  };
  // The variant's switches go right after the #version line the prelude starts with.
  std::string source = volumeShaderPrelude(variant.volumeCount) + fogShader(variant.fog) +
                       volumeSamplingSource + volumeStyleSource + raycastSource;
  source.insert(
      std::strlen(header),
      define("FRAGMENTS", variant.fragments ? 1 : 0) + define("SLICES", variant.slices ? 1 : 0) +
          define("SORTED", variant.sorted ? 1 : 0) + define("PARALLEL", variant.parallel ? 1 : 0) +
          define("PRE_INTEGRATED", variant.preIntegrated ? 1 : 0) +
          define("PRE_INTEGRATION_LAYERS", 1) + define("PAGED", variant.paged ? 1 : 0) +
          define("CLIPPED", variant.clipped ? 1 : 0) + define("LIT", variant.lit ? 1 : 0) +
          define("STYLED", variant.styled ? 1 : 0) +
          define("PROJECTED", variant.projected ? 1 : 0) + define("ISO", variant.iso ? 1 : 0) +
          styleDefines(variant.styleVolumes, variant.styleMaps, variant.styleTables));
  return source;
}

}  // namespace volscene::gl
