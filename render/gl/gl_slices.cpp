#include "render/gl/gl_slices.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/type_ptr.hpp>
#include <optional>

#include "render/gl/gl_fog.h"
#include "render/gl/gl_shaders.h"

namespace volscene::gl {
namespace {

// More slices than this in one frame are spread wider (a tiny step on a large volume).
constexpr size_t maxSlices = size_t{1} << 15;
// Stands for an unbounded slab side; finite, as GLSL uniforms and clip distances need.
constexpr float unbounded = 1e30f;
constexpr int tableSize = 256;  // TABLE_SIZE in gl_slice_shaders.cpp
// Tables unused for this many frames are released.
constexpr uint64_t tableLifetime = 120;

/// One slice: its interval along the stack axis, as distances from the camera; the centre
/// that bounds the slabs of translucent pieces (and, for object-aligned slices, the plane
/// the samples lie on); and the volumes it samples.
struct Slice {
  float lo = 0.0f, hi = 0.0f, centre = 0.0f;
  uint32_t mask = 0;
  bool atCentre = false;
};

struct Stack {
  glm::vec3 axis{0.0f, 0.0f, -1.0f};
  std::vector<Slice> slices;
  float spacing = 0.0f;  // view-aligned: the distance between slices
};

using Box = std::array<glm::vec3, 8>;

Box boxOf(const VolumeInstance& v) {
  glm::vec3 d = glm::vec3(v.data->dims) - 0.5f;
  Box box;
  for (size_t c = 0; c < 8; ++c) {
    glm::vec3 index((c & 1) ? d.x : -0.5f, (c & 2) ? d.y : -0.5f, (c & 4) ? d.z : -0.5f);
    box[c] = glm::vec3(v.indexToWorld * glm::vec4(index, 1.0f));
  }
  return box;
}

/// A `slice k` volume: drawn as its rectangle, never integrated.
bool isSlice(const VolumeInstance& v) {
  return v.slice >= 0;
}

/// For a `perspective FALSE` volume in front of the camera, the eye depth of its box centre,
/// where its parallel lines cross the pixel rays (SPEC §2).
std::optional<float> parallelDepth(const Camera& camera, const VolumeInstance& v) {
  if (v.perspective || isSlice(v)) return std::nullopt;
  glm::vec3 centre(v.indexToWorld * glm::vec4(0.5f * glm::vec3(v.data->dims) - 0.5f, 1.0f));
  float depth =
      glm::dot(camera.orientation * glm::vec3(0.0f, 0.0f, -1.0f), centre - camera.position);
  if (!(depth > 0.0f)) return std::nullopt;
  return depth;
}

float smallestSpacing(const VolumeInstance& v) {
  glm::mat3 axes(v.indexToWorld);
  return std::min({glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2])});
}

/// The vertices of `box` ∩ {lo <= dot(axis, p - origin) <= hi}, appended to `out`.
void slabBoxVertices(const Box& box, glm::vec3 axis, glm::vec3 origin, float lo, float hi,
                     std::vector<glm::vec3>& out) {
  std::array<float, 8> along{};
  for (size_t c = 0; c < 8; ++c) {
    along[c] = glm::dot(axis, box[c] - origin);
    if (along[c] >= lo && along[c] <= hi) out.push_back(box[c]);
  }
  for (size_t c = 0; c < 8; ++c)
    for (size_t bit : {size_t{1}, size_t{2}, size_t{4}}) {
      if (c & bit) continue;
      size_t e = c | bit;
      if (along[c] == along[e]) continue;
      for (float bound : {lo, hi}) {
        float s = (bound - along[c]) / (along[e] - along[c]);
        if (s > 0.0f && s < 1.0f) out.push_back(glm::mix(box[c], box[e], s));
      }
    }
}

float cross2(glm::vec2 o, glm::vec2 a, glm::vec2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
std::vector<glm::vec2> convexHull(std::vector<glm::vec2> points) {
  std::sort(points.begin(), points.end(),
            [](glm::vec2 a, glm::vec2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  if (points.size() < 3) return points;
  std::vector<glm::vec2> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], points[i]) <= 0.0f) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(hull[k - 2], hull[k - 1], points[i]) <= 0.0f) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

/// slices3d: planes perpendicular to the view direction, `spacing` apart in eye depth from
/// the camera, through the union of the boxes in front of the near plane. The slices through
/// `slice k` volumes sample nothing of them: they only bound slabs, so that the rectangles
/// sort with the translucent surfaces they cross to within a slab.
Stack viewAlignedStack(const Camera& camera, const std::vector<SliceVolume>& volumes,
                       const std::vector<Box>& boxes, float spacing, Diagnostics& diagnostics) {
  Stack stack;
  stack.axis = camera.orientation * glm::vec3(0.0f, 0.0f, -1.0f);
  std::vector<glm::vec2> ranges;
  glm::vec2 all(unbounded, -unbounded);
  for (size_t v = 0; v < boxes.size(); ++v) {
    glm::vec2 r(unbounded, -unbounded);
    for (const glm::vec3& p : boxes[v]) {
      float depth = glm::dot(stack.axis, p - camera.position);
      r = {std::min(r.x, depth), std::max(r.y, depth)};
    }
    ranges.push_back(r);
    all = {std::min(all.x, r.x), std::max(all.y, r.y)};
  }
  all.x = std::max(all.x, camera.nearDistance);
  all.y = std::min(all.y, camera.farDistance);
  if (!(all.y > all.x)) return stack;
  double first = std::floor(all.x / spacing), last = std::ceil(all.y / spacing);
  if (last - first > static_cast<double>(maxSlices)) {
    diagnostics.warnOnce("gl-slice-count", {},
                         "GL: more than " + std::to_string(maxSlices) +
                             " slices in one frame; the slices are spread wider");
    spacing = (all.y - all.x) / static_cast<float>(maxSlices);
    first = std::floor(all.x / spacing);
    last = first + static_cast<double>(maxSlices) + 1.0;
  }
  stack.spacing = spacing;
  for (double k = first; k < last; ++k) {
    Slice s;
    s.lo = std::max(static_cast<float>(k * spacing), all.x);
    s.hi = std::min(static_cast<float>((k + 1.0) * spacing), all.y);
    if (!(s.hi > s.lo)) continue;
    bool crossed = false;
    for (size_t v = 0; v < ranges.size(); ++v)
      if (ranges[v].x < s.hi && ranges[v].y > s.lo) {
        crossed = true;
        if (!isSlice(*volumes[v].instance)) s.mask |= 1u << v;
      }
    s.centre = 0.5f * (s.lo + s.hi);
    if (crossed) stack.slices.push_back(s);
  }
  return stack;
}

/// slices2d: per volume, the stack of slices perpendicular to the index axis most aligned
/// with the view direction (the first volume's choice is the frame's stack axis), centred on
/// the voxel centres along it (`step` > 1 merges slices, < 1 adds slices between them). A
/// `slice k` volume's slices sample nothing, as in viewAlignedStack.
Stack objectAlignedStack(const Camera& camera, const std::vector<SliceVolume>& volumes,
                         const std::vector<Box>& boxes, float step, Diagnostics& diagnostics) {
  Stack stack;
  glm::vec3 forward = camera.orientation * glm::vec3(0.0f, 0.0f, -1.0f);
  size_t budget = maxSlices;
  for (size_t v = 0; v < volumes.size(); ++v) {
    const VolumeInstance& volume = *volumes[v].instance;
    glm::mat4 worldToIndex = glm::inverse(volume.indexToWorld);
    // Index i as a function of world position: dot(gradient[i], p) + offset[i].
    std::array<glm::vec3, 3> gradient;
    for (int i = 0; i < 3; ++i)
      gradient[static_cast<size_t>(i)] =
          glm::vec3(worldToIndex[0][i], worldToIndex[1][i], worldToIndex[2][i]);
    if (v == 0) {
      size_t best = 0;
      float bestCos = -1.0f;
      for (size_t i = 0; i < 3; ++i) {
        float c = std::abs(glm::dot(glm::normalize(gradient[i]), forward));
        if (c > bestCos) {
          bestCos = c;
          best = i;
        }
      }
      stack.axis = glm::normalize(gradient[best]);
      if (glm::dot(stack.axis, forward) < 0.0f) stack.axis = -stack.axis;
    }
    int aligned = -1;
    for (int i = 0; i < 3; ++i)
      if (std::abs(glm::dot(glm::normalize(gradient[static_cast<size_t>(i)]), stack.axis)) >
          1.0f - 1e-4f)
        aligned = i;
    size_t count = 0;
    float first = 0.0f, width = 0.0f;
    std::function<float(float)> toAlong;  // stack coordinate → distance along the axis
    if (aligned >= 0) {
      glm::vec3 g = gradient[static_cast<size_t>(aligned)];
      float length = glm::length(g);
      float sign = glm::dot(g, stack.axis) > 0.0f ? 1.0f : -1.0f;
      float cameraIndex = glm::dot(g, camera.position) + worldToIndex[3][aligned];
      float dims = static_cast<float>(volume.data->dims[aligned]);
      count = static_cast<size_t>(std::max(1.0f, std::round(dims / step)));
      first = -0.5f;
      width = dims / static_cast<float>(count);
      toAlong = [=](float index) { return sign * (index - cameraIndex) / length; };
    } else {
      diagnostics.warnOnce("gl-slices2d-aligned", {},
                           "GL: slices2d: a volume whose axes are not parallel to the first "
                           "volume's is sliced along the first volume's axis, trilinearly");
      float lo = unbounded, hi = -unbounded;
      for (const glm::vec3& p : boxes[v]) {
        lo = std::min(lo, glm::dot(stack.axis, p - camera.position));
        hi = std::max(hi, glm::dot(stack.axis, p - camera.position));
      }
      float spacing = step * smallestSpacing(volume);
      count = static_cast<size_t>(std::max(1.0f, std::ceil((hi - lo) / spacing)));
      first = lo;
      width = (hi - lo) / static_cast<float>(count);
      toAlong = [](float along) { return along; };
    }
    if (count > budget) {
      diagnostics.warnOnce("gl-slice-count", {},
                           "GL: more than " + std::to_string(maxSlices) +
                               " slices in one frame; the slices are spread wider");
      width *= static_cast<float>(count) / static_cast<float>(std::max<size_t>(budget, 1));
      count = budget;
    }
    budget -= count;
    for (size_t m = 0; m < count; ++m) {
      float a = toAlong(first + static_cast<float>(m) * width);
      float b = toAlong(first + static_cast<float>(m + 1) * width);
      Slice s;
      s.lo = std::min(a, b);
      s.hi = std::max(a, b);
      s.centre = toAlong(first + (static_cast<float>(m) + 0.5f) * width);
      s.mask = isSlice(volume) ? 0u : 1u << v;
      s.atCentre = aligned >= 0;
      stack.slices.push_back(s);
    }
  }
  return stack;
}

/// A translucent primitive's piece in one slab.
struct Piece {
  uint32_t slab;
  float key;  // distance along the axis of the piece's middle; larger is drawn first
  uint32_t item;
  uint32_t primitive;
  bool clipped;  // it crosses a slab bound
};

/// Consecutive pieces of one batch in one slab, drawn with one call.
struct Run {
  uint32_t item;
  bool clipped;
  size_t offset;  // into the frame's index buffer, in indices
  GLsizei count;
};

GLenum drawMode(Primitive primitive) {
  return primitive == Primitive::triangles ? GL_TRIANGLES
         : primitive == Primitive::lines   ? GL_LINES
                                           : GL_POINTS;
}

uint32_t primitiveSize(Primitive primitive) {
  return primitive == Primitive::triangles ? 3u : primitive == Primitive::lines ? 2u : 1u;
}

float extinctionScale(const VolumeInstance& v) {
  float unit = v.unitDistanceWorld > 0.0f ? v.unitDistanceWorld : smallestSpacing(v);
  return static_cast<float>(v.extinctionScale()) / unit;
}

}  // namespace

std::vector<glm::vec4> preIntegrationTable(const TransferFunction& transfer, float extinction,
                                           float thickness, int size) {
  // Extinction σ and emission σC sampled `fine` times finer than the table (the transfer
  // function's kinks need not fall on an entry), linear between the samples, and their
  // integrals over the value (in fine samples) from the first; in double, as an entry is the
  // difference of two such integrals.
  constexpr int fine = 16;
  size_t n = static_cast<size_t>(std::max(size, 2)), m = (n - 1) * fine + 1;
  std::vector<double> sigma(m), sigmaIntegral(m, 0.0);
  std::vector<glm::dvec3> emission(m), emissionIntegral(m, glm::dvec3(0.0));
  for (size_t i = 0; i < m; ++i) {
    glm::vec4 c = transfer.evaluate(static_cast<float>(i) / static_cast<float>(m - 1));
    sigma[i] = -std::log(1.0 - std::min(static_cast<double>(c.a), 0.999999)) * extinction;
    emission[i] = sigma[i] * glm::dvec3(c);
    if (i > 0) {
      sigmaIntegral[i] = sigmaIntegral[i - 1] + 0.5 * (sigma[i - 1] + sigma[i]);
      emissionIntegral[i] = emissionIntegral[i - 1] + 0.5 * (emission[i - 1] + emission[i]);
    }
  }
  auto integral = [&](const auto& f, const auto& F, double x) {
    size_t i = std::min(static_cast<size_t>(x), m - 2);
    double u = x - static_cast<double>(i);
    return F[i] + f[i] * u + (f[i + 1] - f[i]) * (0.5 * u * u);
  };
  auto at = [&](const auto& f, double x) {
    size_t i = std::min(static_cast<size_t>(x), m - 2);
    double u = x - static_cast<double>(i);
    return f[i] * (1.0 - u) + f[i + 1] * u;
  };
  // Engel's integral with the attenuation inside the slab: the slab is cut into `pieces`
  // along which the value runs linearly from a to b (in fine samples); each piece has its
  // mean extinction and emission (the integrals over the value divided by b - a) and is
  // composited behind the pieces in front of it.
  constexpr int pieces = 8;
  const double length = static_cast<double>(thickness) / pieces;
  std::vector<glm::vec4> table(n * n);
  for (size_t back = 0; back < n; ++back)
    for (size_t front = 0; front < n; ++front) {
      double a = static_cast<double>(front * fine), b = static_cast<double>(back * fine);
      glm::dvec3 color(0.0);
      double transmittance = 1.0;
      for (int j = 0; j < pieces; ++j) {
        double x0 = a + (b - a) * j / pieces, x1 = a + (b - a) * (j + 1) / pieces;
        double meanSigma =
            std::abs(x1 - x0) < 1e-6
                ? at(sigma, x0)
                : (integral(sigma, sigmaIntegral, x1) - integral(sigma, sigmaIntegral, x0)) /
                      (x1 - x0);
        glm::dvec3 meanEmission = std::abs(x1 - x0) < 1e-6
                                      ? at(emission, x0)
                                      : (integral(emission, emissionIntegral, x1) -
                                         integral(emission, emissionIntegral, x0)) /
                                            (x1 - x0);
        if (meanSigma <= 0.0) continue;
        double pieceTransmittance = std::exp(-meanSigma * length);
        color += transmittance * (1.0 - pieceTransmittance) * (meanEmission / meanSigma);
        transmittance *= pieceTransmittance;
      }
      // Per unit length, so that a step of any length scales the slab's optical depth, and
      // so that the lookup interpolates extinction, and emission weighted by it.
      double opacity = std::min(1.0 - transmittance, 0.999999);
      double sigmaSlab = -std::log(1.0 - opacity) / static_cast<double>(thickness);
      table[back * n + front] = opacity > 0.0
                                    ? glm::vec4(glm::dvec4(color / opacity * sigmaSlab, sigmaSlab))
                                    : glm::vec4(0.0f);
    }
  return table;
}

const SliceRenderer::Programs& SliceRenderer::programsFor(const SliceFrame& frame,
                                                          const SliceVariant& variant,
                                                          bool rectangles) {
  auto [it, added] = programs_.try_emplace(variant.key());
  Programs& p = it->second;
  if (added) {
    p.slices = frame.compile(sliceVertexShader(), sliceFragmentShader(variant), "slice");
    if (variant.styles.projected)
      p.projections = frame.compile(fullscreenVertexShader(),
                                    sliceProjectionFragmentShader(variant), "slice projection");
  }
  if (rectangles && !p.rectanglesTried) {
    p.rectanglesTried = true;
    p.rectangles = frame.compile(sliceRectangleVertexShader(),
                                 sliceRectangleFragmentShader(variant, false), "slice rectangle");
    if (variant.layers > 1)
      p.rectangleMarks = frame.compile(sliceRectangleVertexShader(),
                                       sliceRectangleFragmentShader(variant, true), "slice mark");
  }
  return p;
}

void SliceRenderer::prepareLayers(Functions& gl, glm::ivec2 size, int layers) {
  glm::ivec3 wanted(size, layers - 1);
  if (layerSize_ != wanted) {
    gl.DeleteTextures(1, &layerImage_);
    gl.DeleteTextures(1, &markTexture_);
    gl.CreateTextures(GL_TEXTURE_2D_ARRAY, 1, &layerImage_);
    gl.TextureStorage3D(layerImage_, 1, GL_RGBA32F, size.x, size.y, wanted.z);
    gl.CreateTextures(GL_TEXTURE_2D, 1, &markTexture_);
    gl.TextureStorage2D(markTexture_, 1, GL_R8, size.x, size.y);
    for (GLenum p : {GL_TEXTURE_MIN_FILTER, GL_TEXTURE_MAG_FILTER})
      gl.TextureParameteri(markTexture_, p, GL_NEAREST);
    if (markFramebuffer_ == 0) gl.CreateFramebuffers(1, &markFramebuffer_);
    gl.NamedFramebufferTexture(markFramebuffer_, GL_COLOR_ATTACHMENT0, markTexture_, 0);
    layerSize_ = wanted;
  }
  const float clear[] = {0.0f, 0.0f, 0.0f, 0.0f};
  gl.ClearTexImage(layerImage_, 0, GL_RGBA, GL_FLOAT, clear);
}

void SliceRenderer::drawProjections(Functions& gl, const SliceFrame& frame, GLuint program) {
  if (distanceSize_ != frame.size) {
    gl.DeleteTextures(1, &distanceCopy_);
    gl.CreateTextures(GL_TEXTURE_2D, 1, &distanceCopy_);
    gl.TextureStorage2D(distanceCopy_, 1, GL_R32F, frame.size.x, frame.size.y);
    distanceSize_ = frame.size;
  }
  gl.CopyImageSubData(frame.opaqueDistance, GL_TEXTURE_2D, 0, 0, 0, 0, distanceCopy_, GL_TEXTURE_2D,
                      0, 0, 0, 0, frame.size.x, frame.size.y, 1);
  if (projectionFramebuffer_ == 0) {
    gl.CreateFramebuffers(1, &projectionFramebuffer_);
    const GLenum draws[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.NamedFramebufferDrawBuffers(projectionFramebuffer_, 2, draws);
  }
  gl.NamedFramebufferTexture(projectionFramebuffer_, GL_COLOR_ATTACHMENT0, frame.output, 0);
  gl.NamedFramebufferTexture(projectionFramebuffer_, GL_COLOR_ATTACHMENT1, frame.opaqueDistance, 0);
  gl.NamedFramebufferTexture(projectionFramebuffer_, GL_DEPTH_ATTACHMENT, frame.depth, 0);
  gl.BindFramebuffer(GL_FRAMEBUFFER, projectionFramebuffer_);
  // Depth is written (which needs the test on): the translucent surfaces behind a projection
  // are hidden as behind an opaque surface.
  gl.Disable(GL_BLEND);
  gl.Disable(GL_CULL_FACE);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_ALWAYS);
  gl.DepthMask(GL_TRUE);
  gl.UseProgram(program);
  gl.BindTextureUnit(1, distanceCopy_);
  gl.BindVertexArray(emptyArray_);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gl.BindTextureUnit(1, frame.opaqueDistance);
  gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  gl.Enable(GL_BLEND);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_FALSE);
  gl.Disable(GL_DEPTH_TEST);
}

GLuint SliceRenderer::tableFor(Functions& gl, const VolumeInstance& volume, float thickness) {
  std::array<Table, 2>& pair = tables_[volume.id];
  float extinction = extinctionScale(volume);
  auto fits = [&](const Table& t) {
    return t.texture != 0 && t.transfer == volume.transfer && t.extinction == extinction &&
           t.thickness == thickness;
  };
  Table& t = fits(pair[0])                            ? pair[0]
             : fits(pair[1])                          ? pair[1]
             : pair[0].lastFrame <= pair[1].lastFrame ? pair[0]
                                                      : pair[1];
  t.lastFrame = frame_;
  if (fits(t)) return t.texture;
  if (t.texture == 0) {
    gl.CreateTextures(GL_TEXTURE_2D, 1, &t.texture);
    gl.TextureStorage2D(t.texture, 1, GL_RGBA32F, tableSize, tableSize);
    gl.TextureParameteri(t.texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(t.texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TextureParameteri(t.texture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TextureParameteri(t.texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  std::vector<glm::vec4> table =
      preIntegrationTable(volume.transfer, extinction, thickness, tableSize);
  gl.TextureSubImage2D(t.texture, 0, 0, 0, tableSize, tableSize, GL_RGBA, GL_FLOAT, table.data());
  ++tablesBuilt_;
  t.transfer = volume.transfer;
  t.extinction = extinction;
  t.thickness = thickness;
  return t.texture;
}

void SliceRenderer::release(Functions& gl) {
  for (auto& [key, p] : programs_)
    for (GLuint program : {p.slices, p.rectangles, p.rectangleMarks, p.projections})
      gl.DeleteProgram(program);
  programs_.clear();
  for (auto& [id, pair] : tables_)
    for (Table& t : pair) gl.DeleteTextures(1, &t.texture);
  tables_.clear();
  for (GLuint program :
       {surfacePrograms_[0], surfacePrograms_[1], surfaceMarkProgram_, flushProgram_,
        flushAllProgram_, capturePrograms_[0], capturePrograms_[1], sortProgram_})
    gl.DeleteProgram(program);
  GLuint framebuffers[] = {framebuffer_, markFramebuffer_, projectionFramebuffer_};
  gl.DeleteFramebuffers(3, framebuffers);
  GLuint arrays[] = {vertexArray_, rectangleArray_, emptyArray_};
  gl.DeleteVertexArrays(3, arrays);
  GLuint buffers[] = {vertexBuffer_, indexBuffer_, rectangleBuffer_};
  gl.DeleteBuffers(3, buffers);
  GLuint textures[] = {layerImage_, markTexture_, distanceCopy_};
  gl.DeleteTextures(3, textures);
  surfacePrograms_[0] = surfacePrograms_[1] = capturePrograms_[0] = capturePrograms_[1] = 0;
  sortProgram_ = 0;
  surfaceMarkProgram_ = flushProgram_ = flushAllProgram_ = 0;
  framebuffer_ = markFramebuffer_ = vertexArray_ = rectangleArray_ = emptyArray_ = 0;
  vertexBuffer_ = indexBuffer_ = rectangleBuffer_ = layerImage_ = markTexture_ = 0;
  layerSize_ = glm::ivec3(0);
  distanceCopy_ = projectionFramebuffer_ = 0;
  distanceSize_ = glm::ivec2(0);
}

void SliceRenderer::draw(Functions& gl, const SliceFrame& frame, Diagnostics& diagnostics) {
  const Camera& camera = frame.list->camera;
  glm::vec3 forward = camera.orientation * glm::vec3(0.0f, 0.0f, -1.0f);
  int volumeCount = static_cast<int>(frame.volumes.size());
  ++frame_;
  bool preIntegrated = frame.preIntegrated && frame.method == GlMethod::slices3d;
  if (frame.preIntegrated && !preIntegrated)
    diagnostics.warnOnce("gl-slices2d-preintegrated", {},
                         "GL: slices2d has no pre-integration; post-classification is used");
  if (framebuffer_ == 0) {
    gl.CreateFramebuffers(1, &framebuffer_);
    GLuint arrays[3];
    gl.CreateVertexArrays(3, arrays);
    vertexArray_ = arrays[0];
    rectangleArray_ = arrays[1];
    emptyArray_ = arrays[2];
    GLuint buffers[3];
    gl.CreateBuffers(3, buffers);
    vertexBuffer_ = buffers[0];
    indexBuffer_ = buffers[1];
    rectangleBuffer_ = buffers[2];
    gl.VertexArrayVertexBuffer(vertexArray_, 0, vertexBuffer_, 0, 7 * sizeof(float));
    gl.VertexArrayAttribFormat(vertexArray_, 0, 3, GL_FLOAT, GL_FALSE, 0);
    gl.VertexArrayAttribFormat(vertexArray_, 1, 4, GL_FLOAT, GL_FALSE, 3 * sizeof(float));
    gl.VertexArrayVertexBuffer(rectangleArray_, 0, rectangleBuffer_, 0, 4 * sizeof(float));
    gl.VertexArrayAttribFormat(rectangleArray_, 0, 3, GL_FLOAT, GL_FALSE, 0);
    gl.VertexArrayAttribFormat(rectangleArray_, 1, 1, GL_FLOAT, GL_FALSE, 3 * sizeof(float));
    for (GLuint array : {vertexArray_, rectangleArray_})
      for (GLuint a : {0u, 1u}) {
        gl.VertexArrayAttribBinding(array, a, 0);
        gl.EnableVertexArrayAttrib(array, a);
      }
    gl.VertexArrayElementBuffer(rectangleArray_, indexBuffer_);
  }

  // What the shaders are specialised for; a sorted group's members are layered.
  SliceVariant variant;
  variant.volumeCount = volumeCount;
  variant.preIntegrated = preIntegrated;
  std::map<int32_t, int> groupSizes;
  for (const SliceVolume& v : frame.volumes) {
    const VolumeInstance& volume = *v.instance;
    variant.paged = variant.paged || v.paged;
    variant.parallel = variant.parallel || (!volume.perspective && !isSlice(volume));
    if (volume.sortedGroup >= 0 && !isSlice(volume))
      variant.layers = std::max(variant.layers, ++groupSizes[volume.sortedGroup]);
  }
  if (variant.layers < 2) variant.layers = 0;
  bool fog = fogOn(frame.list->fog);
  variant.fog = fog;
  variant.styles = frame.styles;
  bool layered = variant.layers > 1;

  // The stack of slices, in ascending order along its axis.
  std::vector<Box> boxes;
  float spacing = unbounded;
  for (const SliceVolume& v : frame.volumes) {
    boxes.push_back(boxOf(*v.instance));
    spacing = std::min(spacing, smallestSpacing(*v.instance));
  }
  Stack stack;
  stack.axis = forward;
  if (volumeCount > 0)
    stack = frame.method == GlMethod::slices2d
                ? objectAlignedStack(camera, frame.volumes, boxes, frame.step, diagnostics)
                : viewAlignedStack(camera, frame.volumes, boxes, frame.step * spacing, diagnostics);
  std::stable_sort(stack.slices.begin(), stack.slices.end(),
                   [](const Slice& a, const Slice& b) { return a.centre < b.centre; });
  std::vector<float> bounds;
  for (const Slice& s : stack.slices) bounds.push_back(s.centre);
  size_t slabCount = bounds.size() + 1;
  auto slabLo = [&](size_t j) { return j == 0 ? -unbounded : bounds[j - 1]; };
  auto slabHi = [&](size_t j) { return j == bounds.size() ? unbounded : bounds[j]; };

  // The `slice k` rectangles (the voxel centres k along the slice axis, to the box faces
  // across it) as one batch of translucent triangles, each vertex with its volume's index.
  auto rectangleMesh = std::make_shared<Mesh>();
  std::vector<float> rectangleVertices;
  for (size_t v = 0; v < frame.volumes.size(); ++v) {
    const VolumeInstance& volume = *frame.volumes[v].instance;
    int axis = std::clamp(volume.sliceAxis, 0, 2);
    if (!isSlice(volume) || volume.slice >= volume.data->dims[axis]) continue;
    auto base = static_cast<uint32_t>(rectangleMesh->positions.size());
    glm::vec3 far = glm::vec3(volume.data->dims) - 0.5f;
    int u = (axis + 1) % 3, w = (axis + 2) % 3;
    for (int corner : {0, 1, 3, 2}) {
      glm::vec3 index(static_cast<float>(volume.slice));
      index[u] = (corner & 1) ? far[u] : -0.5f;
      index[w] = (corner & 2) ? far[w] : -0.5f;
      glm::vec3 p(volume.indexToWorld * glm::vec4(index, 1.0f));
      rectangleMesh->positions.push_back(p);
      rectangleVertices.insert(rectangleVertices.end(), {p.x, p.y, p.z, static_cast<float>(v)});
    }
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) rectangleMesh->indices.push_back(base + i);
  }
  rectangleMesh->solid = false;
  SurfaceBatch rectangles;
  rectangles.mesh = rectangleMesh;
  std::vector<const SurfaceBatch*> items = frame.translucent;
  const size_t rectangleItem = items.size();
  if (!rectangleMesh->indices.empty()) items.push_back(&rectangles);

  // Back to front: every slice and slab by its distance from the camera along the axis. A
  // ray meets parallel planes in the order of that distance on its side of the camera, and
  // sees nothing on the other side; the slab around the camera comes last.
  struct Event {
    float key;
    bool slab;
    size_t index;
  };
  std::vector<Event> events;
  for (size_t s = 0; s < stack.slices.size(); ++s)
    events.push_back({std::abs(stack.slices[s].centre), false, s});
  for (size_t j = 0; j < slabCount; ++j) {
    float lo = slabLo(j), hi = slabHi(j);
    float key = lo >= 0.0f ? 0.5f * (lo + hi) : hi <= 0.0f ? -0.5f * (lo + hi) : 0.0f;
    events.push_back({key, true, j});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.key > b.key; });

  // Translucent primitives into the slabs their extent along the axis crosses.
  std::vector<Piece> pieces;
  for (size_t i = 0; i < items.size(); ++i) {
    const SurfaceBatch& batch = *items[i];
    if (!batch.mesh) continue;
    const Mesh& mesh = *batch.mesh;
    std::vector<float> along(mesh.positions.size());
    for (size_t p = 0; p < mesh.positions.size(); ++p)
      along[p] =
          glm::dot(stack.axis, glm::vec3(batch.modelMatrix * glm::vec4(mesh.positions[p], 1.0f)) -
                                   camera.position);
    uint32_t per = primitiveSize(mesh.primitive);
    size_t primitives = mesh.indices.size() / per;
    for (size_t p = 0; p < primitives; ++p) {
      float lo = unbounded, hi = -unbounded;
      bool valid = true;
      for (uint32_t k = 0; k < per; ++k) {
        uint32_t index = mesh.indices[p * per + k];
        valid = valid && index < along.size();
        if (valid) {
          lo = std::min(lo, along[index]);
          hi = std::max(hi, along[index]);
        }
      }
      if (!valid) continue;
      size_t j0 =
          static_cast<size_t>(std::upper_bound(bounds.begin(), bounds.end(), lo) - bounds.begin());
      size_t j1 =
          static_cast<size_t>(std::lower_bound(bounds.begin(), bounds.end(), hi) - bounds.begin());
      j1 = std::max(j1, j0);  // lying in a slab bound: the slab behind it
      for (size_t j = j0; j <= j1; ++j) {
        float middle = 0.5f * (std::max(lo, slabLo(j)) + std::min(hi, slabHi(j)));
        pieces.push_back({static_cast<uint32_t>(j), std::abs(middle), static_cast<uint32_t>(i),
                          static_cast<uint32_t>(p), j0 != j1});
      }
    }
  }
  std::sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) {
    if (a.slab != b.slab) return a.slab < b.slab;
    if (a.key != b.key) return a.key > b.key;
    return std::pair(a.item, a.primitive) < std::pair(b.item, b.primitive);
  });
  std::vector<uint32_t> indices;
  std::vector<Run> runs;
  std::vector<std::pair<size_t, size_t>> slabRuns(slabCount, {0, 0});
  // Slabs of two or more surface primitives (no `slice k` rectangle) sort their fragments
  // per pixel: primitives that cross inside a slab have no one order.
  std::vector<bool> sortSlab(slabCount, false);
  for (size_t k = 0; k < pieces.size();) {
    uint32_t slab = pieces[k].slab;
    slabRuns[slab].first = runs.size();
    size_t first = k;
    bool hasRectangle = false;
    for (; k < pieces.size() && pieces[k].slab == slab; ++k) {
      const Piece& piece = pieces[k];
      hasRectangle = hasRectangle || piece.item == rectangleItem;
      const Mesh& mesh = *items[piece.item]->mesh;
      uint32_t per = primitiveSize(mesh.primitive);
      if (runs.size() == slabRuns[slab].first || runs.back().item != piece.item ||
          runs.back().clipped != piece.clipped)
        runs.push_back({piece.item, piece.clipped, indices.size(), 0});
      const uint32_t* source = mesh.indices.data() + size_t{piece.primitive} * per;
      indices.insert(indices.end(), source, source + per);
      runs.back().count += static_cast<GLsizei>(per);
    }
    slabRuns[slab].second = runs.size();
    sortSlab[slab] = !hasRectangle && k - first > 1;
  }

  // Each slice's proxy: the convex hull on screen of its slab ∩ the boxes it samples (moved
  // along the view direction to the box centre's depth for a parallel volume, where its
  // lines cross the pixel rays), or the whole screen where that reaches behind the camera.
  // Laid out in event order, so consecutive slices draw with one call (blending follows
  // primitive order).
  std::vector<std::optional<float>> parallel;
  for (const SliceVolume& v : frame.volumes) parallel.push_back(parallelDepth(camera, *v.instance));
  std::vector<float> vertices;
  std::vector<std::pair<GLint, GLsizei>> sliceVertices(stack.slices.size(), {0, 0});
  std::vector<glm::vec3> points;
  std::vector<glm::vec2> screen;
  const std::vector<glm::vec2> wholeScreen = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (const Event& e : events) {
    if (e.slab) continue;
    const Slice& s = stack.slices[e.index];
    points.clear();
    for (size_t v = 0; v < boxes.size(); ++v) {
      if (!(s.mask & (1u << v))) continue;
      size_t first = points.size();
      slabBoxVertices(boxes[v], stack.axis, camera.position, s.lo, s.hi, points);
      if (parallel[v])
        for (size_t p = first; p < points.size(); ++p)
          points[p] -= (glm::dot(forward, points[p] - camera.position) - *parallel[v]) * forward;
    }
    screen.clear();
    bool whole = false;
    for (const glm::vec3& p : points) {
      glm::vec4 clip = frame.viewProjection * glm::vec4(p, 1.0f);
      whole = whole || clip.w < 1e-3f * camera.nearDistance;
      if (!whole) screen.push_back(glm::vec2(clip) / clip.w);
    }
    std::vector<glm::vec2> hull = whole ? wholeScreen : convexHull(screen);
    if (hull.size() < 3) continue;
    sliceVertices[e.index] = {static_cast<GLint>(vertices.size() / 7),
                              static_cast<GLsizei>(3 * (hull.size() - 2))};
    float flags = static_cast<float>(s.mask) + (s.atCentre ? 256.0f : 0.0f);
    for (size_t t = 1; t + 1 < hull.size(); ++t)
      for (glm::vec2 corner : {hull[0], hull[t], hull[t + 1]})
        vertices.insert(vertices.end(), {corner.x, corner.y, 0.0f, s.lo, s.hi, s.centre, flags});
  }
  if (vertices.empty() && pieces.empty()) return;

  // The programs this frame needs, compiled once each (a failure is reported and the frame's
  // volumes and translucent surfaces are not drawn).
  auto program = [&](GLuint& p, const std::string& vertex, const std::string& fragment,
                     const char* what) {
    if (p == 0) p = frame.compile(vertex, fragment, what);
    return p != 0;
  };
  bool hasRectangles = items.size() > frame.translucent.size();
  const Programs* volumePrograms =
      volumeCount > 0 ? &programsFor(frame, variant, hasRectangles) : nullptr;
  bool ready = volumePrograms == nullptr ||
               (volumePrograms->slices != 0 &&
                (!variant.styles.projected || volumePrograms->projections != 0) &&
                (!hasRectangles || (volumePrograms->rectangles != 0 &&
                                    (!layered || volumePrograms->rectangleMarks != 0))));
  GLuint& surfaceProgram = surfacePrograms_[fog ? 1 : 0];
  GLuint& captureProgram = capturePrograms_[fog ? 1 : 0];
  bool sorting = std::find(sortSlab.begin(), sortSlab.end(), true) != sortSlab.end();
  if (!frame.translucent.empty()) {
    ready = ready && program(surfaceProgram, slabSurfaceVertexShader(),
                             slabSurfaceFragmentShader(false, fog), "slab surface");
    if (sorting)
      ready = ready &&
              program(captureProgram, slabSurfaceVertexShader(), surfaceFragmentShader(true, fog),
                      "slab fragment capture") &&
              program(sortProgram_, fullscreenVertexShader(), slabSortFragmentShader(),
                      "slab fragment sort");
    if (layered)
      ready = ready && program(surfaceMarkProgram_, slabSurfaceVertexShader(),
                               slabSurfaceFragmentShader(true, false), "slab surface mark");
  }
  if (layered)
    ready = ready &&
            program(flushProgram_, fullscreenVertexShader(), layerFlushFragmentShader(false),
                    "layer flush") &&
            program(flushAllProgram_, fullscreenVertexShader(), layerFlushFragmentShader(true),
                    "layer flush");
  if (!ready) return;
  GLuint slices = volumePrograms ? volumePrograms->slices : 0;
  GLuint projections = volumePrograms ? volumePrograms->projections : 0;
  auto bytes = [](const auto& v) {
    return static_cast<GLsizeiptr>(std::max<size_t>(v.size(), 1) * sizeof(v[0]));
  };
  gl.NamedBufferData(vertexBuffer_, bytes(vertices), vertices.empty() ? nullptr : vertices.data(),
                     GL_STREAM_DRAW);
  gl.NamedBufferData(indexBuffer_, bytes(indices), indices.empty() ? nullptr : indices.data(),
                     GL_STREAM_DRAW);
  gl.NamedBufferData(rectangleBuffer_, bytes(rectangleVertices),
                     rectangleVertices.empty() ? nullptr : rectangleVertices.data(),
                     GL_STREAM_DRAW);

  gl.NamedFramebufferTexture(framebuffer_, GL_COLOR_ATTACHMENT0, frame.output, 0);
  gl.NamedFramebufferTexture(framebuffer_, GL_DEPTH_ATTACHMENT, frame.depth, 0);
  gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  gl.Viewport(0, 0, frame.size.x, frame.size.y);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied "over", back to front
  gl.DepthMask(GL_FALSE);
  gl.DepthFunc(GL_LESS);
  if (layered) {
    prepareLayers(gl, frame.size, variant.layers);
    gl.NamedFramebufferTexture(markFramebuffer_, GL_DEPTH_ATTACHMENT, frame.depth, 0);
    gl.BindImageTexture(1, layerImage_, 0, GL_TRUE, 0, GL_READ_WRITE, GL_RGBA32F);
  }

  if (slices != 0) {
    glm::mat4 inverseViewProjection = glm::inverse(frame.viewProjection);
    for (GLuint p : {slices, projections}) {
      if (p == 0) continue;
      auto loc = [&](const char* name) { return gl.GetUniformLocation(p, name); };
      gl.ProgramUniformMatrix4fv(p, loc("inverseViewProjection"), 1, GL_FALSE,
                                 glm::value_ptr(inverseViewProjection));
      gl.ProgramUniform3fv(p, loc("stackAxis"), 1, glm::value_ptr(stack.axis));
      gl.ProgramUniform1f(p, loc("nearDistance"), camera.nearDistance);
      gl.ProgramUniform1f(p, loc("farDistance"), camera.farDistance);
      gl.ProgramUniform2f(p, loc("viewportSize"), static_cast<float>(frame.size.x),
                          static_cast<float>(frame.size.y));
      // Projections sample as raycast does, `step` voxel spacings apart.
      gl.ProgramUniform1f(p, loc("stepLength"), frame.step * spacing);
    }
    gl.BindTextureUnit(1, frame.opaqueDistance);
    for (int v = 0; v < volumeCount; ++v) {
      const SliceVolume& volume = frame.volumes[static_cast<size_t>(v)];
      gl.BindTextureUnit(static_cast<GLuint>(2 + v), volume.voxels);
      gl.BindTextureUnit(static_cast<GLuint>(2 + volumeCount + v), volume.transfer);
      gl.BindTextureUnit(static_cast<GLuint>(2 + 2 * volumeCount + v), volume.occupancy);
      if (preIntegrated)  // a slab's segment is two table slabs (preIntegratedSample)
        gl.BindTextureUnit(static_cast<GLuint>(2 + 3 * volumeCount + v),
                           tableFor(gl, *volume.instance, 0.5f * stack.spacing));
    }
    // After the per-volume pre-integration tables, as the sampling shader declares it.
    if (variant.paged)
      gl.BindTextureUnit(
          static_cast<GLuint>(preIntegrated ? 2 + 4 * volumeCount : 3 + 3 * volumeCount),
          frame.pageTables);
  }
  // The uniforms the slice, rectangle and surface programs share.
  std::vector<GLuint> slabPrograms = {slices, projections, surfaceProgram, surfaceMarkProgram_,
                                      sorting ? captureProgram : 0};
  if (volumePrograms) {
    slabPrograms.push_back(volumePrograms->rectangles);
    slabPrograms.push_back(volumePrograms->rectangleMarks);
  }
  for (GLuint p : slabPrograms) {
    if (p == 0) continue;
    auto loc = [&](const char* name) { return gl.GetUniformLocation(p, name); };
    gl.ProgramUniformMatrix4fv(p, loc("viewProjection"), 1, GL_FALSE,
                               glm::value_ptr(frame.viewProjection));
    gl.ProgramUniform3fv(p, loc("cameraPosition"), 1, glm::value_ptr(camera.position));
    gl.ProgramUniform3fv(p, loc("cameraForward"), 1, glm::value_ptr(forward));
    gl.ProgramUniform3fv(p, loc("slabOrigin"), 1, glm::value_ptr(camera.position));
    gl.ProgramUniform3fv(p, loc("slabAxis"), 1, glm::value_ptr(stack.axis));
    if (fog) setFogUniforms(gl, p, frame.list->fog);
  }

  if (projections != 0) drawProjections(gl, frame, projections);

  // Slices are drawn without the depth test: each sample's interval already ends at the
  // opaque surface, and the slice straddling it keeps its front part. With sorted layers
  // each slice is drawn on its own, after the previous one's layer image stores.
  std::vector<std::pair<GLint, GLsizei>> pending;
  auto flushSlices = [&] {
    if (pending.empty()) return;
    gl.UseProgram(slices);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.BindVertexArray(vertexArray_);
    if (!layered) {
      gl.DrawArrays(GL_TRIANGLES, pending.front().first,
                    pending.back().first + pending.back().second - pending.front().first);
    } else {
      for (auto [first, count] : pending) {
        gl.DrawArrays(GL_TRIANGLES, first, count);
        gl.MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
      }
    }
    pending.clear();
  };
  // The layers held for the current piece of ray, composited over the output and cleared:
  // where the mark texture is set, or everywhere.
  auto flushLayers = [&](bool everywhere) {
    gl.UseProgram(everywhere ? flushAllProgram_ : flushProgram_);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_CLIP_DISTANCE0);
    gl.Disable(GL_CLIP_DISTANCE1);
    gl.BindTextureUnit(0, markTexture_);
    gl.BindVertexArray(emptyArray_);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  };
  std::vector<SurfaceBinding> borrowed(frame.translucent.size());
  // One slab's translucent runs, as colour or (`mark`) as the mark of where they lie; their
  // surfaces with `surface`.
  auto drawRuns = [&](size_t slab, bool mark, GLuint surface) {
    gl.Enable(GL_DEPTH_TEST);
    for (size_t r = slabRuns[slab].first; r < slabRuns[slab].second; ++r) {
      const Run& run = runs[r];
      bool rectangle = run.item == rectangleItem;
      GLuint p = rectangle ? (mark ? volumePrograms->rectangleMarks : volumePrograms->rectangles)
                           : surface;
      gl.UseProgram(p);
      if (rectangle) {
        gl.Disable(GL_CULL_FACE);
        gl.BindVertexArray(rectangleArray_);
      } else {
        SurfaceBinding binding = frame.bindSurface(p, run.item);
        if (binding.vertexArray == 0) continue;
        borrowed[run.item] = binding;
        gl.VertexArrayElementBuffer(binding.vertexArray, indexBuffer_);
      }
      float lo = run.clipped ? slabLo(slab) : -unbounded;
      float hi = run.clipped ? slabHi(slab) : unbounded;
      gl.ProgramUniform2f(p, gl.GetUniformLocation(p, "slabBounds"), lo, hi);
      for (GLenum plane : {GL_CLIP_DISTANCE0, GL_CLIP_DISTANCE1})
        run.clipped ? gl.Enable(plane) : gl.Disable(plane);
      gl.DrawElements(drawMode(items[run.item]->mesh->primitive), run.count, GL_UNSIGNED_INT,
                      reinterpret_cast<const void*>(run.offset * sizeof(uint32_t)));
    }
  };
  // A slab's surfaces sorted per pixel: their fragments captured into the per-pixel lists
  // (behind the opaque surfaces rejected early), then composited nearest first over what lies
  // behind. The pool grows once when a slab overflows it.
  auto drawSorted = [&](size_t slab) {
    uint64_t capacity = frame.reserveNodes(0);
    gl.BindImageTexture(0, frame.heads, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, frame.nodes);
    gl.BindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, frame.counter);
    for (int attempt = 0; attempt < 2; ++attempt) {
      const GLuint zero = 0, noNode = 0xffffffffu;
      gl.ClearTexImage(frame.heads, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &noNode);
      gl.ClearNamedBufferData(frame.counter, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
      gl.ProgramUniform1ui(captureProgram, gl.GetUniformLocation(captureProgram, "nodeCapacity"),
                           static_cast<GLuint>(capacity));
      gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      drawRuns(slab, false, captureProgram);
      gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      gl.MemoryBarrier(GL_ATOMIC_COUNTER_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT |
                       GL_SHADER_STORAGE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
      GLuint captured = 0;
      gl.GetNamedBufferSubData(frame.counter, 0, sizeof captured, &captured);
      if (captured <= capacity) break;
      uint64_t grown = frame.reserveNodes(uint64_t{captured} + captured / 4);
      if (attempt == 1 || grown == capacity) {
        diagnostics.warnOnce("gl-slab-fragments", {},
                             "GL: too many translucent fragments in a slab; some are dropped");
        break;
      }
      capacity = grown;
      gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, frame.nodes);
    }
    gl.UseProgram(sortProgram_);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_CLIP_DISTANCE0);
    gl.Disable(GL_CLIP_DISTANCE1);
    gl.BindVertexArray(emptyArray_);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
  };
  for (const Event& e : events) {
    if (!e.slab) {
      if (sliceVertices[e.index].second > 0) pending.push_back(sliceVertices[e.index]);
      continue;
    }
    if (slabRuns[e.index].first == slabRuns[e.index].second) continue;
    flushSlices();
    if (layered) {
      // The slab's fragments cut the ray where they lie: the layers held behind them are
      // flushed there first.
      const float zero[] = {0.0f, 0.0f, 0.0f, 0.0f};
      gl.ClearTexImage(markTexture_, 0, GL_RGBA, GL_FLOAT, zero);
      gl.BindFramebuffer(GL_FRAMEBUFFER, markFramebuffer_);
      gl.Disable(GL_BLEND);
      drawRuns(e.index, true, surfaceMarkProgram_);
      gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
      gl.Enable(GL_BLEND);
      flushLayers(false);
    }
    if (sortSlab[e.index])
      drawSorted(e.index);
    else
      drawRuns(e.index, false, surfaceProgram);
  }
  flushSlices();
  if (layered) flushLayers(true);

  for (size_t i = 0; i < borrowed.size(); ++i)
    if (borrowed[i].vertexArray != 0)
      gl.VertexArrayElementBuffer(borrowed[i].vertexArray, borrowed[i].elementBuffer);
  gl.Disable(GL_CLIP_DISTANCE0);
  gl.Disable(GL_CLIP_DISTANCE1);
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_DEPTH_TEST);
  gl.Disable(GL_BLEND);
  gl.BindVertexArray(0);
  for (auto it = tables_.begin(); it != tables_.end();) {
    for (Table& t : it->second)
      if (t.texture != 0 && frame_ - t.lastFrame > tableLifetime) {
        gl.DeleteTextures(1, &t.texture);
        t = Table{};
      }
    if (it->second[0].texture == 0 && it->second[1].texture == 0)
      it = tables_.erase(it);
    else
      ++it;
  }
}

}  // namespace volscene::gl
