#include "render/gl/gl_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <map>
#include <tuple>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

#include "render/gl/gl_clip_mask.h"
#include "render/gl/gl_fog.h"
#include "render/gl/gl_functions.h"
#include "render/gl/gl_shaders.h"
#include "render/gl/gl_slices.h"
#include "render/gl/gl_styles.h"

namespace volscene {
namespace {

// The ray caster's shader is specialised per volume count; more volumes than this in
// one frame are an error (the first ones are drawn).
constexpr int maxVolumes = 8;
constexpr int transferSize = 4096;
constexpr int tableSize = 256;  // TABLE_SIZE in gl_shaders.cpp
constexpr int brickSize = 8;
// Voxels a paged volume's pages carry beyond their own on each side: trilinear samples and
// the central differences of the gradient around them stay inside the page.
constexpr int pageApron = 2;
// Cache entries unused for this many frames are released.
constexpr uint64_t cacheLifetime = 120;
constexpr uint32_t noNode = 0xffffffffu;
// Opacity is clamped below 1 before σ = −ln(1 − α), as the reference clamps it.
constexpr double maxOpacity = 1.0 - 1.0 / 1048576.0;

// std430 mirrors of the shader's buffers (gl_shaders.cpp).
struct LightGpu {
  glm::vec4 color, position, direction, attenuation, spot;
};
struct ClipShapeGpu {
  glm::mat4 worldToShape;
  glm::vec4 size, params, plane;
};
struct VolumeGpu {
  glm::mat4 worldToIndex, gradientToWorld;
  glm::vec4 dims, classify, specular, material;
  glm::ivec4 lists;
  glm::vec4 centre;
  glm::ivec4 order;
  glm::vec4 slab;
  glm::vec4 paging;
  glm::vec4 texels;
};

struct MeshEntry {
  std::weak_ptr<const Mesh> mesh;
  GLuint vao = 0;
  std::array<GLuint, 5> buffers{};  // positions, normals, colours, texCoords, indices
  GLsizei count = 0;
  bool hasNormals = false, hasColors = false, hasTexCoords = false, valid = true;
  uint64_t bytes = 0;
  uint64_t lastFrame = 0;
};
struct TextureEntry {
  std::weak_ptr<const TextureImage> image;
  GLuint texture = 0;
  uint64_t bytes = 0;
  uint64_t lastFrame = 0;
};
/// The voxels of one VolumeData on the GPU, with per-brick ranges of stored values.
struct VoxelEntry {
  std::weak_ptr<const VoxelBuffer> voxels;
  GLuint texture = 0;
  /// stored value = texel * texelScale + texelOffset.
  double texelScale = 1.0, texelOffset = 0.0;
  glm::ivec3 dims{0};
  glm::ivec3 bricks{0};
  std::vector<glm::vec2> brickRange;  // min, max stored value its samples read (brickRanges)
  uint64_t budget = 0;                // the texture budget it was made under
  uint64_t serial = 0;                // tells this upload from an earlier one of the same buffer
  // Paged (over the 3D texture limit or the budget): `texture` is an atlas of `capacity`
  // slots of (pageSize + 2·pageApron)³ texels, at most the budget. Each frame the pages that
  // some instance may sample (non-empty under its classification, in the view frustum, not
  // clipped away) are made resident, nearest first, in free slots or in those of the least
  // recently needed pages, from the converted texels kept here. pageOrigin holds each page's
  // atlas origin (w = 1 when resident), uploaded into the frame's shared page table at
  // x = tableOffset; `residency` changes whenever a page comes or goes.
  int pageSize = 0;
  glm::ivec3 pages{0}, slots{0};
  int capacity = 0;
  uint64_t slotBytes = 0;
  GLenum format = GL_RED, type = GL_UNSIGNED_BYTE;
  size_t texelBytes = 1;
  std::vector<std::byte> texels;
  std::vector<glm::ivec4> pageOrigin;
  std::vector<int> slotPage;         // the page in each slot, -1 when free
  std::vector<uint64_t> pageNeeded;  // the last frame that needed each page
  std::vector<float> need;           // this frame: camera distance of each needed page, or ∞
  uint64_t needFrame = 0;
  uint64_t residency = 0;
  int tableOffset = 0;
  /// GL bytes held: the voxel texture or page atlas.
  uint64_t bytes = 0;
  uint64_t lastFrame = 0;
};
/// One VolumeInstance's classification: transfer table and brick occupancy.
struct ClassEntry {
  const VoxelBuffer* voxels = nullptr;
  TransferFunction transfer;
  glm::vec2 normalise{0.0f};  // stored value -> [0,1]: value * x + y
  bool everyBrick = false;    // styles may give opacity anywhere: no brick is empty
  GLuint transferTexture = 0;
  GLuint occupancyTexture = 0;
  uint64_t voxelSerial = 0;
  /// Per brick: 255 where the classification may give opacity; per page of a paged volume:
  /// 1 where one of its bricks is so. The texture holds `occupied` with the bricks of pages
  /// that are not resident cleared, as of the voxels' `residency` in `maskedFor`.
  std::vector<uint8_t> occupied, pageOccupied;
  uint64_t maskedFor = 0;
  /// Ray casting's pre-integration tables (gl_slices.h) and what each was built for: the
  /// last two thicknesses, so that a viewer switching between its coarse step while moving
  /// and its full one builds neither again.
  struct Table {
    std::vector<glm::vec4> values;
    TransferFunction transfer;
    float extinction = 0.0f, thickness = 0.0f;
    uint64_t serial = 0;
  };
  std::array<Table, 2> tables;
  /// GL bytes held: transfer table and occupancy.
  uint64_t bytes = 0;
  uint64_t lastFrame = 0;
};

/// A paged volume's instance in a frame: its voxels, classification and volume index.
struct PagedUse {
  VoxelEntry* voxels;
  ClassEntry* classification;
  size_t volume;
};

/// A surface batch with its light and clip lists (offset, count into the index buffer).
struct DrawItem {
  const SurfaceBatch* batch;
  glm::ivec4 lists;
};

/// Per brick, the range of the stored values a trilinear sample inside it reads: its own
/// voxels and one voxel beyond on each side (a sample between voxel centres 8b - 1 and 8b).
template <class T>
void brickRanges(const T* data, glm::ivec3 dims, glm::ivec3 bricks,
                 std::vector<glm::vec2>& ranges) {
  // The bricks whose samples read voxel i along an axis of n bricks: i's own and, on a
  // brick's first or last voxel, the neighbour's.
  auto readers = [](int i, int n) {
    return glm::ivec2(std::max((i - 1 + brickSize) / brickSize - 1, 0),
                      std::min((i + 1) / brickSize, n - 1));
  };
  std::vector<glm::ivec2> across(static_cast<size_t>(dims.x));
  for (int i = 0; i < dims.x; ++i) across[static_cast<size_t>(i)] = readers(i, bricks.x);
  for (int k = 0; k < dims.z; ++k) {
    glm::ivec2 bz = readers(k, bricks.z);
    for (int j = 0; j < dims.y; ++j) {
      glm::ivec2 by = readers(j, bricks.y);
      const T* row =
          data + (static_cast<size_t>(k) * static_cast<size_t>(dims.y) + static_cast<size_t>(j)) *
                     static_cast<size_t>(dims.x);
      for (int i = 0; i < dims.x; ++i) {
        float v = static_cast<float>(row[i]);
        glm::ivec2 bx = across[static_cast<size_t>(i)];
        for (int z = bz.x; z <= bz.y; ++z)
          for (int y = by.x; y <= by.y; ++y)
            for (int x = bx.x; x <= bx.y; ++x) {
              glm::vec2& r = ranges[(static_cast<size_t>(z) * static_cast<size_t>(bricks.y) +
                                     static_cast<size_t>(y)) *
                                        static_cast<size_t>(bricks.x) +
                                    static_cast<size_t>(x)];
              r.x = std::min(r.x, v);
              r.y = std::max(r.y, v);
            }
      }
    }
  }
}

using BoxCorners = std::array<glm::vec3, 8>;

/// The corners of the box [lo, hi] placed by `m`.
BoxCorners cornersOf(glm::vec3 lo, glm::vec3 hi, const glm::mat4& m) {
  BoxCorners c;
  for (int i = 0; i < 8; ++i)
    c[static_cast<size_t>(i)] =
        glm::vec3(m * glm::vec4(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z, 1));
  return c;
}

/// Whether the convex hull of `world` lies wholly beyond one plane of the view frustum
/// (near and far included): all its corners outside the same clip-space bound.
bool outsideFrustum(const BoxCorners& world, const glm::mat4& viewProjection) {
  std::array<glm::vec4, 8> c;
  for (size_t i = 0; i < 8; ++i) c[i] = viewProjection * glm::vec4(world[i], 1.0f);
  for (int axis = 0; axis < 3; ++axis) {
    bool below = true, above = true;
    for (const glm::vec4& p : c) {
      below = below && p[axis] < -p.w;
      above = above && p[axis] > p.w;
    }
    if (below || above) return true;
  }
  return false;
}

/// Whether the shape-frame point `p` lies in `shape` (a convex kind; as gl_shaders.cpp's
/// insideShape).
bool insideConvex(const ClipShape& shape, glm::vec3 p) {
  switch (shape.kind) {
    case ClipShape::Kind::box:
      return glm::all(glm::lessThanEqual(glm::abs(p), 0.5f * shape.size));
    case ClipShape::Kind::sphere:
      return glm::dot(p, p) <= shape.radius * shape.radius;
    case ClipShape::Kind::cylinder:
    case ClipShape::Kind::cone: {
      float r = shape.kind == ClipShape::Kind::cone ? shape.radius * (0.5f - p.y / shape.height)
                                                    : shape.radius;
      return std::abs(p.y) <= 0.5f * shape.height && p.x * p.x + p.z * p.z <= r * r;
    }
    case ClipShape::Kind::halfSpace:
      return glm::dot(glm::vec3(shape.plane), p) + shape.plane.w >= 0.0f;
    case ClipShape::Kind::mesh:
      return false;
  }
  return false;
}

/// Whether `shape` may hold a point of the convex box with corners `world`: its bounds meet
/// the box's bounds in the shape's frame (a half-space: some corner is kept).
bool mayMeet(const ClipShape& shape, const BoxCorners& world) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  bool kept = false;
  for (const glm::vec3& w : world) {
    glm::vec3 p(shape.worldToShape * glm::vec4(w, 1.0f));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    kept = kept || (shape.kind == ClipShape::Kind::halfSpace && insideConvex(shape, p));
  }
  glm::vec3 half;
  switch (shape.kind) {
    case ClipShape::Kind::halfSpace:
      return kept;
    case ClipShape::Kind::sphere: {
      glm::vec3 nearest = glm::clamp(glm::vec3(0.0f), lo, hi);
      return glm::dot(nearest, nearest) <= shape.radius * shape.radius;
    }
    case ClipShape::Kind::mesh: {
      if (!shape.mesh || shape.mesh->positions.empty()) return true;
      glm::vec3 mlo(std::numeric_limits<float>::max()), mhi(-std::numeric_limits<float>::max());
      for (const glm::vec3& p : shape.mesh->positions) {
        mlo = glm::min(mlo, p);
        mhi = glm::max(mhi, p);
      }
      return glm::all(glm::lessThanEqual(mlo, hi)) && glm::all(glm::lessThanEqual(lo, mhi));
    }
    case ClipShape::Kind::box:
      half = 0.5f * shape.size;
      break;
    case ClipShape::Kind::cylinder:
    case ClipShape::Kind::cone:
      half = glm::vec3(shape.radius, 0.5f * shape.height, shape.radius);
      break;
  }
  return glm::all(glm::lessThanEqual(-half, hi)) && glm::all(glm::lessThanEqual(lo, half));
}

/// Whether `region` removes every point of the convex box with corners `world`; false when
/// it may keep some (the test is conservative).
bool removesAll(const ClipRegion& region, const BoxCorners& world) {
  if (region.mode == ClipRegion::Mode::inside)
    return std::none_of(region.shapes.begin(), region.shapes.end(),
                        [&](const ClipShape& s) { return mayMeet(s, world); });
  // Kept outside: removed only where one convex shape holds all of it.
  return std::any_of(region.shapes.begin(), region.shapes.end(), [&](const ClipShape& s) {
    return s.kind != ClipShape::Kind::mesh &&
           std::all_of(world.begin(), world.end(), [&](const glm::vec3& w) {
             return insideConvex(s, glm::vec3(s.worldToShape * glm::vec4(w, 1.0f)));
           });
  });
}

}  // namespace

RgbaImage GlImage::opaque() const {
  RgbaImage image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image.at(x, y) = glm::vec4(glm::vec3(at(x, y)), 1.0f);
  return image;
}

struct GlRenderer::Impl {
  std::unique_ptr<gl::Platform> platform;
  gl::Functions gl;
  std::string version, renderer;
  GlStats stats;
  glm::ivec2 size{0};
  uint64_t frame = 0;
  /// Source of VoxelEntry::serial and ::residency values.
  uint64_t serials = 0;

  // Surface programs by [capture][fog]; the fogged ones compiled when a frame first has Fog.
  GLuint surfacePrograms[2][2] = {{0, 0}, {0, 0}};
  std::map<int, GLuint> raycastPrograms;  // by RaycastVariant::key()
  GLuint emptyVao = 0;
  // Frame targets: opaque colour and distance with depth, per-pixel list heads, output.
  GLuint opaqueFbo = 0, outputFbo = 0;
  GLuint opaqueColor = 0, opaqueDistance = 0, depth = 0, heads = 0, output = 0;
  GLuint nodeBuffer = 0, counterBuffer = 0;
  uint64_t nodeCapacity = 0;
  GLuint lightBuffer = 0, clipShapeBuffer = 0, clipRegionBuffer = 0, indexBuffer = 0,
         volumeBuffer = 0;
  /// X3D render styles (gl_styles.h): per volume its range and set, the ops, the segment
  /// and surface entries, the style volumes' texel maps; the opacity maps' table and the
  /// maps it holds.
  GLuint styleRangeBuffer = 0, styleOpBuffer = 0, styleSetBuffer = 0, styleEntryBuffer = 0,
         styleVolumeBuffer = 0;
  GLuint styleMapTexture = 0;
  std::vector<TransferFunction> styleMaps;
  GLint max3dTexture = 0;
  GLint64 maxStorageBlock = 0;

  std::unordered_map<const Mesh*, MeshEntry> meshes;
  std::unordered_map<const TextureImage*, TextureEntry> textures;
  std::unordered_map<const VoxelBuffer*, VoxelEntry> voxelTextures;
  std::unordered_map<uint64_t, ClassEntry> classes;
  /// The frame's paged volumes' page tables side by side along x (VoxelEntry::tableOffset),
  /// and the serial and residency of the volume whose table each x range holds.
  GLuint pageTables = 0;
  glm::ivec3 pageTablesExtent{0};
  std::vector<std::array<uint64_t, 3>> pageTablesHeld;
  /// Ray casting's pre-integration tables, volume v's in layer v, as many layers as the
  /// frames so far needed, and the classification id and table serial each layer holds.
  GLuint tableLayers = 0;
  int tableLayerCount = 0;
  std::array<std::pair<uint64_t, uint64_t>, maxVolumes> layerHeld{};
  gl::SliceRenderer slices;
  gl::ClipMaskAtlas clipMasks;

  ~Impl() {
    if (!platform || !platform->makeCurrent() || gl.DeleteProgram == nullptr) return;
    slices.release(gl);
    clipMasks.release(gl);
    for (auto& [key, e] : meshes) releaseMesh(e);
    for (auto& [key, e] : textures) gl.DeleteTextures(1, &e.texture);
    for (auto& [key, e] : voxelTextures) releaseVoxels(e);
    for (auto& [key, e] : classes) releaseClass(e);
    gl.DeleteTextures(1, &pageTables);
    gl.DeleteTextures(1, &tableLayers);
    for (auto& [key, p] : raycastPrograms) gl.DeleteProgram(p);
    for (auto& programs : surfacePrograms)
      for (GLuint p : programs) gl.DeleteProgram(p);
    gl.DeleteVertexArrays(1, &emptyVao);
    releaseTargets();
    GLuint buffers[] = {nodeBuffer,       counterBuffer, lightBuffer, clipShapeBuffer,
                        clipRegionBuffer, indexBuffer,   volumeBuffer};
    gl.DeleteBuffers(7, buffers);
    GLuint styleBuffers[] = {styleRangeBuffer, styleOpBuffer, styleSetBuffer, styleEntryBuffer,
                             styleVolumeBuffer};
    gl.DeleteBuffers(5, styleBuffers);
    gl.DeleteTextures(1, &styleMapTexture);
  }

  void releaseMesh(MeshEntry& e) {
    gl.DeleteVertexArrays(1, &e.vao);
    gl.DeleteBuffers(static_cast<GLsizei>(e.buffers.size()), e.buffers.data());
  }
  void releaseVoxels(VoxelEntry& e) { gl.DeleteTextures(1, &e.texture); }
  /// Makes this frame's needed pages of a paged volume resident, nearest first: into free
  /// slots, then into those of the pages no longer needed, least recently needed first. When
  /// more pages are needed than the atlas holds, the farthest are left out (a warning says so).
  void residePages(VoxelEntry& e, Diagnostics& diagnostics) {
    std::vector<size_t> needed;
    for (size_t p = 0; p < e.need.size(); ++p)
      if (e.needFrame == frame && std::isfinite(e.need[p])) needed.push_back(p);
    std::sort(needed.begin(), needed.end(), [&](size_t a, size_t b) {
      return e.need[a] < e.need[b] || (e.need[a] == e.need[b] && a < b);
    });
    if (needed.size() > static_cast<size_t>(e.capacity)) {
      diagnostics.warnOnce("gl-texture-budget", {},
                           "GL: a frame needs more pages of a paged volume than its texture "
                           "budget holds; the farthest are not drawn");
      needed.resize(static_cast<size_t>(e.capacity));
    }
    std::vector<uint8_t> wanted(e.pageOrigin.size(), 0);
    for (size_t p : needed) {
      wanted[p] = 1;
      e.pageNeeded[p] = frame;
    }
    // Free slots first, then by the frame their page was last needed.
    std::vector<int> spare;
    for (int s = 0; s < e.capacity; ++s) {
      int page = e.slotPage[static_cast<size_t>(s)];
      if (page < 0 || !wanted[static_cast<size_t>(page)]) spare.push_back(s);
    }
    auto age = [&](int s) {
      int page = e.slotPage[static_cast<size_t>(s)];
      return page < 0 ? 0 : e.pageNeeded[static_cast<size_t>(page)] + 1;
    };
    std::stable_sort(spare.begin(), spare.end(), [&](int a, int b) { return age(a) < age(b); });
    int side = e.pageSize + 2 * pageApron;
    std::vector<std::byte> block(static_cast<size_t>(e.slotBytes));
    size_t next = 0;
    bool changed = false;
    for (size_t p : needed) {
      if (e.pageOrigin[p].w != 0) continue;
      int slot = spare[next++];
      int& held = e.slotPage[static_cast<size_t>(slot)];
      if (held >= 0) {
        e.pageOrigin[static_cast<size_t>(held)] = glm::ivec4(0);
        ++stats.pageEvictions;
      }
      held = static_cast<int>(p);
      e.pageOrigin[p] = glm::ivec4(slot % e.slots.x, (slot / e.slots.x) % e.slots.y,
                                   slot / (e.slots.x * e.slots.y), 0) *
                            side +
                        glm::ivec4(0, 0, 0, 1);
      glm::ivec4 origin = e.pageOrigin[p];
      glm::ivec3 page(
          static_cast<int>(p % static_cast<size_t>(e.pages.x)),
          static_cast<int>(p / static_cast<size_t>(e.pages.x) % static_cast<size_t>(e.pages.y)),
          static_cast<int>(p / static_cast<size_t>(e.pages.x * e.pages.y)));
      // The page's voxels with an apron on each side, clamped to the volume's edge as the
      // whole texture would sample them.
      glm::ivec3 first = page * e.pageSize - pageApron;
      std::byte* out = block.data();
      for (int k = 0; k < side; ++k)
        for (int j = 0; j < side; ++j)
          for (int i = 0; i < side; ++i) {
            glm::ivec3 v = glm::clamp(first + glm::ivec3(i, j, k), glm::ivec3(0), e.dims - 1);
            size_t at = (static_cast<size_t>(v.z) * static_cast<size_t>(e.dims.y) +
                         static_cast<size_t>(v.y)) *
                            static_cast<size_t>(e.dims.x) +
                        static_cast<size_t>(v.x);
            std::memcpy(out, e.texels.data() + at * e.texelBytes, e.texelBytes);
            out += e.texelBytes;
          }
      gl.TextureSubImage3D(e.texture, 0, origin.x, origin.y, origin.z, side, side, side, e.format,
                           e.type, block.data());
      stats.volumeBytes += block.size();
      ++stats.pageUploads;
      changed = true;
    }
    if (changed) e.residency = ++serials;
  }
  /// Uploads `c`'s occupancy of paged `e` with the bricks of its pages that are not
  /// resident cleared, so that rays skip them, when the residency or the classification
  /// changed since the last upload.
  void maskOccupancy(const VoxelEntry& e, ClassEntry& c) {
    if (c.maskedFor == e.residency) return;
    int per = e.pageSize / brickSize;
    std::vector<uint8_t> masked = c.occupied;
    size_t b = 0;
    for (int z = 0; z < e.bricks.z; ++z)
      for (int y = 0; y < e.bricks.y; ++y)
        for (int x = 0; x < e.bricks.x; ++x, ++b) {
          glm::ivec3 p = glm::ivec3(x, y, z) / per;
          size_t page = (static_cast<size_t>(p.z) * static_cast<size_t>(e.pages.y) +
                         static_cast<size_t>(p.y)) *
                            static_cast<size_t>(e.pages.x) +
                        static_cast<size_t>(p.x);
          if (e.pageOrigin[page].w == 0) masked[b] = 0;
        }
    gl.TextureSubImage3D(c.occupancyTexture, 0, 0, 0, 0, e.bricks.x, e.bricks.y, e.bricks.z, GL_RED,
                         GL_UNSIGNED_BYTE, masked.data());
    c.maskedFor = e.residency;
    ++stats.occupancyUpdates;
  }
  /// Notes the pages of paged `e` that instance `v` (classified as `c`) may sample this
  /// frame: those with a non-empty brick, some of them in the view frustum (rays parallel to
  /// the view direction are not culled) and not wholly removed by the instance's clip
  /// regions; each gets its centre's distance from the camera.
  void notePages(VoxelEntry& e, const ClassEntry& c, const VolumeInstance& v,
                 const RenderList& list, const glm::mat4& viewProjection) {
    if (e.needFrame != frame) {
      std::fill(e.need.begin(), e.need.end(), std::numeric_limits<float>::infinity());
      e.needFrame = frame;
    }
    // Samples that float rounding puts just across a page boundary still count.
    constexpr float margin = 0.01f;
    bool culled = v.perspective || v.slice >= 0;
    size_t p = 0;
    for (int z = 0; z < e.pages.z; ++z)
      for (int y = 0; y < e.pages.y; ++y)
        for (int x = 0; x < e.pages.x; ++x, ++p) {
          if (c.pageOccupied[p] == 0) continue;
          glm::ivec3 first = glm::ivec3(x, y, z) * e.pageSize;
          glm::vec3 lo = glm::vec3(first) - 0.5f - margin;
          glm::vec3 hi = glm::vec3(glm::min(first + e.pageSize, e.dims)) - 0.5f + margin;
          BoxCorners world = cornersOf(lo, hi, v.indexToWorld);
          if (culled && outsideFrustum(world, viewProjection)) continue;
          if (std::any_of(v.clipRegions.begin(), v.clipRegions.end(), [&](uint32_t r) {
                return r < list.clipRegions.size() && removesAll(list.clipRegions[r], world);
              }))
            continue;
          glm::vec3 centre(v.indexToWorld * glm::vec4(0.5f * (lo + hi), 1.0f));
          e.need[p] = std::min(e.need[p], glm::distance(centre, list.camera.position));
        }
  }
  /// Lays the page tables of the frame's paged volumes side by side in one texture (grown
  /// when they do not fit), uploading those that changed; false with an error when they
  /// exceed the 3D texture limit.
  bool placePageTables(const std::vector<PagedUse>& paged, Diagnostics& diagnostics) {
    std::vector<VoxelEntry*> tabled;
    glm::ivec3 extent(0, 1, 1);
    for (const PagedUse& use : paged) {
      if (std::find(tabled.begin(), tabled.end(), use.voxels) != tabled.end()) continue;
      tabled.push_back(use.voxels);
      use.voxels->tableOffset = extent.x;
      extent = glm::ivec3(extent.x + use.voxels->pages.x,
                          glm::max(glm::ivec2(extent.y, extent.z),
                                   glm::ivec2(use.voxels->pages.y, use.voxels->pages.z)));
    }
    if (tabled.empty()) return true;
    if (glm::any(glm::greaterThan(extent, glm::ivec3(max3dTexture)))) {
      diagnostics.error({},
                        "GL: the page tables of the frame's paged volumes exceed "
                        "GL_MAX_3D_TEXTURE_SIZE; the volumes are not drawn");
      return false;
    }
    if (glm::any(glm::greaterThan(extent, pageTablesExtent))) {
      gl.DeleteTextures(1, &pageTables);
      pageTablesExtent = glm::max(extent, pageTablesExtent);
      gl.CreateTextures(GL_TEXTURE_3D, 1, &pageTables);
      gl.TextureStorage3D(pageTables, 1, GL_RGBA32I, pageTablesExtent.x, pageTablesExtent.y,
                          pageTablesExtent.z);
      // An integer texture is complete only with nearest filtering.
      gl.TextureParameteri(pageTables, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TextureParameteri(pageTables, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      pageTablesHeld.clear();
    }
    pageTablesHeld.resize(static_cast<size_t>(pageTablesExtent.x));
    for (VoxelEntry* e : tabled) {
      std::array<uint64_t, 3> held{e->serial, e->residency, static_cast<uint64_t>(e->pages.x)};
      if (pageTablesHeld[static_cast<size_t>(e->tableOffset)] == held) continue;
      std::fill_n(pageTablesHeld.begin() + e->tableOffset, e->pages.x, std::array<uint64_t, 3>{});
      pageTablesHeld[static_cast<size_t>(e->tableOffset)] = held;
      gl.TextureSubImage3D(pageTables, 0, e->tableOffset, 0, 0, e->pages.x, e->pages.y, e->pages.z,
                           GL_RGBA_INTEGER, GL_INT, e->pageOrigin.data());
    }
    return true;
  }
  /// Puts `c`'s pre-integration table for slabs `thickness` thick into layer `layer`,
  /// building it when its classification or the thickness changed.
  void layTable(size_t layer, ClassEntry& c, const VolumeInstance& v, float thickness) {
    glm::mat3 axes(v.indexToWorld);
    float spacing = std::min({glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2])});
    float unit = v.unitDistanceWorld > 0.0f ? v.unitDistanceWorld : spacing;
    float extinction = static_cast<float>(v.extinctionScale()) / unit;
    auto fits = [&](const ClassEntry::Table& t) {
      return !t.values.empty() && t.transfer == v.transfer && t.extinction == extinction &&
             t.thickness == thickness;
    };
    // The matching table, else the older one rebuilt.
    ClassEntry::Table& table = fits(c.tables[0])                          ? c.tables[0]
                               : fits(c.tables[1])                        ? c.tables[1]
                               : c.tables[0].serial <= c.tables[1].serial ? c.tables[0]
                                                                          : c.tables[1];
    if (!fits(table)) {
      table.values = gl::preIntegrationTable(v.transfer, extinction, thickness, tableSize);
      table.transfer = v.transfer;
      table.extinction = extinction;
      table.thickness = thickness;
      table.serial = ++serials;
      ++stats.preIntegrationTables;
    }
    if (static_cast<int>(layer) >= tableLayerCount) {
      // Grown to the frame's volumes (1 MiB a layer); the new texture's layers are all laid
      // afresh.
      gl.DeleteTextures(1, &tableLayers);
      tableLayerCount = static_cast<int>(layer) + 1;
      gl.CreateTextures(GL_TEXTURE_2D_ARRAY, 1, &tableLayers);
      gl.TextureStorage3D(tableLayers, 1, GL_RGBA32F, tableSize, tableSize, tableLayerCount);
      gl.TextureParameteri(tableLayers, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.TextureParameteri(tableLayers, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TextureParameteri(tableLayers, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.TextureParameteri(tableLayers, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      layerHeld.fill({});
    }
    std::pair<uint64_t, uint64_t> held(v.id, table.serial);
    if (layerHeld[layer] == held) return;
    gl.TextureSubImage3D(tableLayers, 0, 0, 0, static_cast<GLint>(layer), tableSize, tableSize, 1,
                         GL_RGBA, GL_FLOAT, table.values.data());
    layerHeld[layer] = held;
  }
  void releaseClass(ClassEntry& e) {
    gl.DeleteTextures(1, &e.transferTexture);
    gl.DeleteTextures(1, &e.occupancyTexture);
  }
  void releaseTargets() {
    gl.DeleteFramebuffers(1, &opaqueFbo);
    gl.DeleteFramebuffers(1, &outputFbo);
    GLuint targets[] = {opaqueColor, opaqueDistance, depth, heads, output};
    gl.DeleteTextures(5, targets);
  }

  GLuint compile(const std::string& vertex, const std::string& fragment, const char* what,
                 Diagnostics& diagnostics) {
    GLuint program = gl.CreateProgram();
    const std::string* sources[] = {&vertex, &fragment};
    GLenum kinds[] = {GL_VERTEX_SHADER, GL_FRAGMENT_SHADER};
    bool ok = true;
    for (int s = 0; s < 2; ++s) {
      GLuint shader = gl.CreateShader(kinds[s]);
      const char* text = sources[s]->c_str();
      gl.ShaderSource(shader, 1, &text, nullptr);
      gl.CompileShader(shader);
      GLint status = 0;
      gl.GetShaderiv(shader, GL_COMPILE_STATUS, &status);
      if (status != GL_TRUE) {
        char log[4096] = {};
        gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
        diagnostics.error({}, std::string("GL: the ") + what + " shader does not compile: " + log);
        ok = false;
      }
      gl.AttachShader(program, shader);
      gl.DeleteShader(shader);
    }
    gl.LinkProgram(program);
    GLint status = 0;
    gl.GetProgramiv(program, GL_LINK_STATUS, &status);
    if (ok && status != GL_TRUE) {
      char log[4096] = {};
      gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
      diagnostics.error({}, std::string("GL: the ") + what + " program does not link: " + log);
      ok = false;
    }
    if (!ok) {
      gl.DeleteProgram(program);
      return 0;
    }
    return program;
  }

  bool init(Diagnostics& diagnostics) {
    std::string missing = gl.load(platform->procAddress());
    if (!missing.empty()) {
      diagnostics.error({}, platform->name() + ": the GL entry point " + missing + " is missing");
      return false;
    }
    version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    GLint major = 0, minor = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45) {
      diagnostics.error({},
                        platform->name() + ": OpenGL 4.5 is needed, the context has " + version);
      return false;
    }
    gl.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3dTexture);
    gl.GetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxStorageBlock);
    if (surfaceProgram(false, false, diagnostics) == 0 ||
        surfaceProgram(true, false, diagnostics) == 0)
      return false;
    gl.CreateVertexArrays(1, &emptyVao);
    GLuint buffers[7];
    gl.CreateBuffers(7, buffers);
    nodeBuffer = buffers[0];
    counterBuffer = buffers[1];
    lightBuffer = buffers[2];
    clipShapeBuffer = buffers[3];
    clipRegionBuffer = buffers[4];
    indexBuffer = buffers[5];
    volumeBuffer = buffers[6];
    GLuint styleBuffers[5];
    gl.CreateBuffers(5, styleBuffers);
    styleRangeBuffer = styleBuffers[0];
    styleOpBuffer = styleBuffers[1];
    styleSetBuffer = styleBuffers[2];
    styleEntryBuffer = styleBuffers[3];
    styleVolumeBuffer = styleBuffers[4];
    gl.NamedBufferData(counterBuffer, sizeof(GLuint), nullptr, GL_DYNAMIC_DRAW);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    return makeTargets(platform->framebufferSize(), diagnostics);
  }

  GLuint texture2d(GLenum internal, glm::ivec2 s, GLenum filter) {
    GLuint t = 0;
    gl.CreateTextures(GL_TEXTURE_2D, 1, &t);
    gl.TextureStorage2D(t, 1, internal, s.x, s.y);
    gl.TextureParameteri(t, GL_TEXTURE_MIN_FILTER, static_cast<GLint>(filter));
    gl.TextureParameteri(t, GL_TEXTURE_MAG_FILTER, static_cast<GLint>(filter));
    return t;
  }

  bool makeTargets(glm::ivec2 s, Diagnostics& diagnostics) {
    releaseTargets();
    size = s;
    opaqueColor = texture2d(GL_RGBA32F, s, GL_NEAREST);
    opaqueDistance = texture2d(GL_R32F, s, GL_NEAREST);
    depth = texture2d(GL_DEPTH_COMPONENT32F, s, GL_NEAREST);
    heads = texture2d(GL_R32UI, s, GL_NEAREST);
    output = texture2d(GL_RGBA32F, s, GL_NEAREST);
    gl.CreateFramebuffers(1, &opaqueFbo);
    gl.NamedFramebufferTexture(opaqueFbo, GL_COLOR_ATTACHMENT0, opaqueColor, 0);
    gl.NamedFramebufferTexture(opaqueFbo, GL_COLOR_ATTACHMENT1, opaqueDistance, 0);
    gl.NamedFramebufferTexture(opaqueFbo, GL_DEPTH_ATTACHMENT, depth, 0);
    GLenum draws[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.NamedFramebufferDrawBuffers(opaqueFbo, 2, draws);
    gl.CreateFramebuffers(1, &outputFbo);
    gl.NamedFramebufferTexture(outputFbo, GL_COLOR_ATTACHMENT0, output, 0);
    gl.NamedFramebufferReadBuffer(outputFbo, GL_COLOR_ATTACHMENT0);
    for (GLuint fbo : {opaqueFbo, outputFbo})
      if (gl.CheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        diagnostics.error({}, "GL: the frame buffer is incomplete");
        return false;
      }
    // Four translucent layers per pixel to start with; grown when a frame needs more.
    reserveNodes(static_cast<uint64_t>(s.x) * static_cast<uint64_t>(s.y) * 4);
    return true;
  }

  void reserveNodes(uint64_t capacity) {
    capacity = std::min(capacity, static_cast<uint64_t>(maxStorageBlock) / 16);
    nodeCapacity = capacity;
    stats.fragmentCapacity = capacity;
    gl.NamedBufferData(nodeBuffer, static_cast<GLsizeiptr>(capacity * 16), nullptr,
                       GL_DYNAMIC_COPY);
  }

  template <class T>
  void upload(GLuint buffer, const std::vector<T>& data) {
    // Zero-length storage buffers are not bindable everywhere; keep one element.
    static const T zero{};
    const T* p = data.empty() ? &zero : data.data();
    gl.NamedBufferData(buffer,
                       static_cast<GLsizeiptr>(std::max<size_t>(data.size(), 1) * sizeof(T)), p,
                       GL_STREAM_DRAW);
  }

  MeshEntry* meshFor(const std::shared_ptr<const Mesh>& mesh, Diagnostics& diagnostics) {
    auto it = meshes.find(mesh.get());
    if (it != meshes.end() && it->second.mesh.lock() == mesh) {
      it->second.lastFrame = frame;
      return &it->second;
    }
    if (it != meshes.end()) {
      releaseMesh(it->second);
      meshes.erase(it);
    }
    MeshEntry e;
    e.mesh = mesh;
    e.lastFrame = frame;
    size_t n = mesh->positions.size();
    e.valid =
        std::all_of(mesh->indices.begin(), mesh->indices.end(), [n](uint32_t i) { return i < n; });
    if (!e.valid)
      diagnostics.warnOnce("gl-mesh-index", {},
                           "GL: a mesh index is out of range; the mesh is not drawn");
    e.hasNormals = mesh->normals.size() == n && n > 0;
    e.hasColors = mesh->colors.size() == n && n > 0;
    e.hasTexCoords = mesh->texCoords.size() == n && n > 0;
    e.count = static_cast<GLsizei>(mesh->indices.size());
    gl.CreateVertexArrays(1, &e.vao);
    gl.CreateBuffers(static_cast<GLsizei>(e.buffers.size()), e.buffers.data());
    auto attribute = [&](GLuint index, const void* data, size_t bytes, GLint components) {
      gl.NamedBufferData(e.buffers[index], static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
      gl.VertexArrayVertexBuffer(
          e.vao, index, e.buffers[index], 0,
          static_cast<GLsizei>(components * static_cast<GLint>(sizeof(float))));
      gl.VertexArrayAttribFormat(e.vao, index, components, GL_FLOAT, GL_FALSE, 0);
      gl.VertexArrayAttribBinding(e.vao, index, index);
      gl.EnableVertexArrayAttrib(e.vao, index);
    };
    attribute(0, mesh->positions.data(), n * sizeof(glm::vec3), 3);
    if (e.hasNormals) attribute(1, mesh->normals.data(), n * sizeof(glm::vec3), 3);
    if (e.hasColors) attribute(2, mesh->colors.data(), n * sizeof(glm::vec4), 4);
    if (e.hasTexCoords) attribute(3, mesh->texCoords.data(), n * sizeof(glm::vec2), 2);
    gl.NamedBufferData(e.buffers[4],
                       static_cast<GLsizeiptr>(mesh->indices.size() * sizeof(uint32_t)),
                       mesh->indices.data(), GL_STATIC_DRAW);
    gl.VertexArrayElementBuffer(e.vao, e.buffers[4]);
    e.bytes =
        n * (sizeof(glm::vec3) * (e.hasNormals ? 2 : 1) + (e.hasColors ? sizeof(glm::vec4) : 0) +
             (e.hasTexCoords ? sizeof(glm::vec2) : 0)) +
        mesh->indices.size() * sizeof(uint32_t);
    ++stats.meshUploads;
    return &meshes.emplace(mesh.get(), std::move(e)).first->second;
  }

  GLuint textureFor(const std::shared_ptr<const TextureImage>& image) {
    auto it = textures.find(image.get());
    if (it != textures.end() && it->second.image.lock() == image) {
      it->second.lastFrame = frame;
      return it->second.texture;
    }
    if (it != textures.end()) {
      gl.DeleteTextures(1, &it->second.texture);
      textures.erase(it);
    }
    TextureEntry e;
    e.image = image;
    e.lastFrame = frame;
    gl.CreateTextures(GL_TEXTURE_2D, 1, &e.texture);
    gl.TextureStorage2D(e.texture, 1, GL_RGBA32F, image->width, image->height);
    gl.TextureSubImage2D(e.texture, 0, 0, 0, image->width, image->height, GL_RGBA, GL_FLOAT,
                         image->texels.data());
    gl.TextureParameteri(e.texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(e.texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TextureParameteri(e.texture, GL_TEXTURE_WRAP_S,
                         image->repeatS ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    gl.TextureParameteri(e.texture, GL_TEXTURE_WRAP_T,
                         image->repeatT ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    e.bytes = static_cast<uint64_t>(image->width) * static_cast<uint64_t>(image->height) *
              sizeof(glm::vec4);
    ++stats.textureUploads;
    return textures.emplace(image.get(), e).first->second.texture;
  }

  VoxelEntry* voxelsFor(const VolumeData& data, uint64_t budget, Diagnostics& diagnostics) {
    const VoxelBuffer* key = data.voxels.get();
    auto it = voxelTextures.find(key);
    if (it != voxelTextures.end() && it->second.voxels.lock() == data.voxels &&
        it->second.budget == budget) {
      it->second.lastFrame = frame;
      return &it->second;
    }
    if (it != voxelTextures.end()) {
      releaseVoxels(it->second);
      voxelTextures.erase(it);
    }
    glm::ivec3 d = data.dims;
    if (glm::any(glm::lessThan(d, glm::ivec3(1)))) {
      diagnostics.error({}, "GL: volume " + data.path + " has no voxels");
      return nullptr;
    }
    size_t count = data.voxelCount();
    if (data.voxels->size() < count * voxelSize(data.type)) {
      diagnostics.error({}, "GL: volume " + data.path + " has " +
                                std::to_string(data.voxels->size()) + " bytes of voxels, " +
                                std::to_string(count * voxelSize(data.type)) + " expected");
      return nullptr;
    }
    VoxelEntry e;
    e.voxels = data.voxels;
    e.lastFrame = frame;
    e.dims = d;
    e.budget = budget;
    e.serial = ++serials;
    e.residency = e.serial;
    e.bricks = (d + brickSize - 1) / brickSize;
    e.texelBytes = data.type == VoxelType::uint8 || data.type == VoxelType::int8     ? 1
                   : data.type == VoxelType::uint16 || data.type == VoxelType::int16 ? 2
                                                                                     : 4;
    uint64_t bytes = static_cast<uint64_t>(count) * e.texelBytes;
    bool paged =
        glm::any(glm::greaterThan(d, glm::ivec3(max3dTexture))) || (budget > 0 && bytes > budget);
    if (paged) {
      // The largest page whose slot leaves room for 8 in the budget and fits the limit.
      uint64_t room = budget > 0 ? budget / 8 : bytes;
      e.pageSize = brickSize;
      for (int p = 128; p > brickSize; p /= 2) {
        uint64_t side = static_cast<uint64_t>(p + 2 * pageApron);
        if (side * side * side * e.texelBytes <= room && static_cast<int>(side) <= max3dTexture) {
          e.pageSize = p;
          break;
        }
      }
      e.pages = (d + e.pageSize - 1) / e.pageSize;
      int side = e.pageSize + 2 * pageApron;
      uint64_t slotBytes = static_cast<uint64_t>(side) * static_cast<uint64_t>(side) *
                           static_cast<uint64_t>(side) * e.texelBytes;
      uint64_t pageCount = static_cast<uint64_t>(e.pages.x) * static_cast<uint64_t>(e.pages.y) *
                           static_cast<uint64_t>(e.pages.z);
      uint64_t capacity =
          std::clamp<uint64_t>(budget > 0 ? budget / slotBytes : pageCount, 1, pageCount);
      // Whole rows and layers of slots only, so that the atlas stays within the budget: the
      // row length that leaves the most slots.
      uint64_t across = static_cast<uint64_t>(std::max(max3dTexture / side, 1));
      uint64_t sx = 1, sy = 1, sz = 1;
      for (uint64_t x = 1; x <= std::min(capacity, across); ++x) {
        uint64_t y = std::min(capacity / x, across);
        uint64_t z = std::min(capacity / (x * y), across);
        if (x * y * z > sx * sy * sz) std::tie(sx, sy, sz) = std::tie(x, y, z);
      }
      e.slots = glm::ivec3(static_cast<int>(sx), static_cast<int>(sy), static_cast<int>(sz));
      e.capacity = static_cast<int>(sx * sy * sz);
      e.slotBytes = slotBytes;
      e.slotPage.assign(static_cast<size_t>(e.capacity), -1);
      e.pageNeeded.assign(static_cast<size_t>(pageCount), 0);
      e.need.assign(static_cast<size_t>(pageCount), std::numeric_limits<float>::infinity());
      e.pageOrigin.assign(static_cast<size_t>(pageCount), glm::ivec4(0));
    }
    std::vector<glm::vec2> ranges(
        static_cast<size_t>(e.bricks.x) * static_cast<size_t>(e.bricks.y) *
            static_cast<size_t>(e.bricks.z),
        glm::vec2(std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()));
    gl.CreateTextures(GL_TEXTURE_3D, 1, &e.texture);
    const std::byte* raw = data.voxels->data();
    // Native 8- and 16-bit textures; signed ones shifted to unsigned (exact), the wide
    // types as 32-bit float.
    auto store = [&](GLenum internal, GLenum format, GLenum type, const void* pixels) {
      e.format = format;
      e.type = type;
      if (paged) {
        int side = e.pageSize + 2 * pageApron;
        gl.TextureStorage3D(e.texture, 1, internal, e.slots.x * side, e.slots.y * side,
                            e.slots.z * side);
        const std::byte* p = static_cast<const std::byte*>(pixels);
        e.texels.assign(p, p + bytes);
        return;
      }
      gl.TextureStorage3D(e.texture, 1, internal, d.x, d.y, d.z);
      gl.TextureSubImage3D(e.texture, 0, 0, 0, 0, d.x, d.y, d.z, format, type, pixels);
      stats.volumeBytes += bytes;
    };
    switch (data.type) {
      case VoxelType::uint8:
      case VoxelType::int8: {
        std::vector<uint8_t> shifted;
        const uint8_t* p = reinterpret_cast<const uint8_t*>(raw);
        if (data.type == VoxelType::int8) {
          shifted.assign(p, p + count);
          for (uint8_t& v : shifted) v ^= 0x80u;
          p = shifted.data();
        }
        store(GL_R8, GL_RED, GL_UNSIGNED_BYTE, p);
        brickRanges(p, d, e.bricks, ranges);
        e.texelScale = 255.0;
        e.texelOffset = data.type == VoxelType::int8 ? -128.0 : 0.0;
        break;
      }
      case VoxelType::uint16:
      case VoxelType::int16: {
        std::vector<uint16_t> values(count);
        std::memcpy(values.data(), raw, count * 2);
        if (data.type == VoxelType::int16)
          for (uint16_t& v : values) v ^= 0x8000u;
        store(GL_R16, GL_RED, GL_UNSIGNED_SHORT, values.data());
        brickRanges(values.data(), d, e.bricks, ranges);
        e.texelScale = 65535.0;
        e.texelOffset = data.type == VoxelType::int16 ? -32768.0 : 0.0;
        break;
      }
      default: {
        std::vector<float> values(count);
        auto convert = [&](auto sample) {
          using T = decltype(sample);
          for (size_t i = 0; i < count; ++i) {
            T v;
            std::memcpy(&v, raw + i * sizeof(T), sizeof(T));
            values[i] = static_cast<float>(v);
          }
        };
        if (data.type == VoxelType::float32) convert(float{});
        if (data.type == VoxelType::float64) convert(double{});
        if (data.type == VoxelType::uint32) convert(uint32_t{});
        if (data.type == VoxelType::int32) convert(int32_t{});
        store(GL_R32F, GL_RED, GL_FLOAT, values.data());
        brickRanges(values.data(), d, e.bricks, ranges);
        break;
      }
    }
    e.brickRange = std::move(ranges);
    for (GLenum p : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      gl.TextureParameteri(e.texture, p, GL_CLAMP_TO_EDGE);
    gl.TextureParameteri(e.texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(e.texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    e.bytes = paged ? static_cast<uint64_t>(e.capacity) * e.slotBytes : bytes;
    ++stats.volumeUploads;
    return &voxelTextures.emplace(key, std::move(e)).first->second;
  }

  ClassEntry& classFor(const VolumeInstance& volume, const VoxelEntry& voxels, glm::vec2 normalise,
                       bool everyBrick) {
    ClassEntry& e = classes[volume.id];
    e.lastFrame = frame;
    bool transferChanged = e.transferTexture == 0 || e.transfer != volume.transfer;
    bool rangeChanged = e.voxels != volume.data->voxels.get() || e.voxelSerial != voxels.serial ||
                        e.normalise != normalise || e.everyBrick != everyBrick;
    std::vector<float> opacity(transferSize);
    if (transferChanged || rangeChanged || e.occupancyTexture == 0) {
      // Colour and extinction per unitDistance, so that no sample takes a logarithm.
      std::vector<glm::vec4> table(transferSize);
      for (int i = 0; i < transferSize; ++i) {
        glm::vec4 c =
            volume.transfer.evaluate(static_cast<float>(i) / static_cast<float>(transferSize - 1));
        opacity[static_cast<size_t>(i)] = c.a;
        double alpha = std::clamp(static_cast<double>(c.a), 0.0, maxOpacity);
        table[static_cast<size_t>(i)] =
            glm::vec4(glm::vec3(c), static_cast<float>(-std::log1p(-alpha)));
      }
      if (transferChanged) {
        if (e.transferTexture == 0) {
          gl.CreateTextures(GL_TEXTURE_1D, 1, &e.transferTexture);
          gl.TextureStorage1D(e.transferTexture, 1, GL_RGBA32F, transferSize);
          gl.TextureParameteri(e.transferTexture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
          gl.TextureParameteri(e.transferTexture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
          gl.TextureParameteri(e.transferTexture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        }
        gl.TextureSubImage1D(e.transferTexture, 0, 0, transferSize, GL_RGBA, GL_FLOAT,
                             table.data());
        e.transfer = volume.transfer;
        ++stats.transferUploads;
      }
      // A brick is empty when no table entry its value range can reach has opacity.
      std::vector<int> nonZero(transferSize + 1, 0);
      for (int i = 0; i < transferSize; ++i)
        nonZero[static_cast<size_t>(i) + 1] =
            nonZero[static_cast<size_t>(i)] + (opacity[static_cast<size_t>(i)] > 0.0f ? 1 : 0);
      std::vector<uint8_t>& occupied = e.occupied;
      occupied.assign(voxels.brickRange.size(), 0);
      for (size_t b = 0; b < occupied.size(); ++b) {
        float v0 = voxels.brickRange[b].x * normalise.x + normalise.y;
        float v1 = voxels.brickRange[b].y * normalise.x + normalise.y;
        auto entry = [](float v) {
          return std::clamp(v, 0.0f, 1.0f) * static_cast<float>(transferSize - 1);
        };
        int lo = static_cast<int>(std::floor(entry(std::min(v0, v1))));
        int hi = std::min(static_cast<int>(std::ceil(entry(std::max(v0, v1)))), transferSize - 1);
        occupied[b] =
            everyBrick ||
                    nonZero[static_cast<size_t>(hi) + 1] - nonZero[static_cast<size_t>(lo)] > 0
                ? 255
                : 0;
      }
      if (e.occupancyTexture == 0 || rangeChanged) {
        gl.DeleteTextures(1, &e.occupancyTexture);
        gl.CreateTextures(GL_TEXTURE_3D, 1, &e.occupancyTexture);
        gl.TextureStorage3D(e.occupancyTexture, 1, GL_R8, voxels.bricks.x, voxels.bricks.y,
                            voxels.bricks.z);
        gl.TextureParameteri(e.occupancyTexture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TextureParameteri(e.occupancyTexture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      }
      e.pageOccupied.assign(voxels.pageOrigin.size(), 0);
      if (voxels.pageSize > 0) {
        // Uploaded by maskOccupancy once this frame's pages are resident.
        int per = voxels.pageSize / brickSize;
        size_t b = 0;
        for (int z = 0; z < voxels.bricks.z; ++z)
          for (int y = 0; y < voxels.bricks.y; ++y)
            for (int x = 0; x < voxels.bricks.x; ++x, ++b)
              if (occupied[b] != 0)
                e.pageOccupied[(static_cast<size_t>(z / per) * static_cast<size_t>(voxels.pages.y) +
                                static_cast<size_t>(y / per)) *
                                   static_cast<size_t>(voxels.pages.x) +
                               static_cast<size_t>(x / per)] = 1;
        e.maskedFor = 0;
      } else {
        gl.TextureSubImage3D(e.occupancyTexture, 0, 0, 0, 0, voxels.bricks.x, voxels.bricks.y,
                             voxels.bricks.z, GL_RED, GL_UNSIGNED_BYTE, occupied.data());
        ++stats.occupancyUpdates;
      }
      e.bytes = transferSize * sizeof(glm::vec4) + occupied.size();
      e.voxels = volume.data->voxels.get();
      e.voxelSerial = voxels.serial;
      e.normalise = normalise;
      e.everyBrick = everyBrick;
    }
    return e;
  }

  /// Releases the cache entries unused for cacheLifetime frames or whose data is gone; then,
  /// while the rest hold more than `budget` bytes (0: no limit), those the frame did not use,
  /// least recently used first. Counts what stays in stats.
  void sweepCache(uint64_t budget) {
    auto stale = [this](uint64_t last, bool expired) {
      return expired || frame - last > cacheLifetime;
    };
    // Entries the frame did not use, by the frame that last did: (last frame, map, key).
    std::vector<std::tuple<uint64_t, int, uintptr_t>> unused;
    uint64_t held = 0;
    auto keyOf = [](auto key) {
      if constexpr (std::is_pointer_v<decltype(key)>)
        return reinterpret_cast<uintptr_t>(key);
      else
        return static_cast<uintptr_t>(key);
    };
    auto sweep = [&](auto& map, int which, auto expired, auto release) {
      for (auto it = map.begin(); it != map.end();)
        if (stale(it->second.lastFrame, expired(it->second))) {
          release(it->second);
          it = map.erase(it);
        } else {
          held += it->second.bytes;
          if (it->second.lastFrame != frame)
            unused.emplace_back(it->second.lastFrame, which, keyOf(it->first));
          ++it;
        }
    };
    auto releaseTexture = [this](TextureEntry& e) { gl.DeleteTextures(1, &e.texture); };
    auto releaseMeshEntry = [this](MeshEntry& e) { releaseMesh(e); };
    auto releaseVoxelEntry = [this](VoxelEntry& e) { releaseVoxels(e); };
    auto releaseClassEntry = [this](ClassEntry& e) { releaseClass(e); };
    sweep(
        meshes, 0, [](const MeshEntry& e) { return e.mesh.expired(); }, releaseMeshEntry);
    sweep(
        textures, 1, [](const TextureEntry& e) { return e.image.expired(); }, releaseTexture);
    sweep(
        voxelTextures, 2, [](const VoxelEntry& e) { return e.voxels.expired(); },
        releaseVoxelEntry);
    sweep(
        classes, 3, [](const ClassEntry&) { return false; }, releaseClassEntry);
    std::sort(unused.begin(), unused.end());
    for (const auto& [last, which, key] : unused) {
      if (budget == 0 || held <= budget) break;
      auto evict = [&](auto& map, auto mapKey, auto release) {
        auto it = map.find(mapKey);
        held -= it->second.bytes;
        release(it->second);
        map.erase(it);
      };
      if (which == 0) evict(meshes, reinterpret_cast<const Mesh*>(key), releaseMeshEntry);
      if (which == 1) evict(textures, reinterpret_cast<const TextureImage*>(key), releaseTexture);
      if (which == 2)
        evict(voxelTextures, reinterpret_cast<const VoxelBuffer*>(key), releaseVoxelEntry);
      if (which == 3) evict(classes, static_cast<uint64_t>(key), releaseClassEntry);
    }
    stats.cacheBytes = held;
    stats.gpuBytesHeld = held +
                         static_cast<uint64_t>(pageTablesExtent.x) *
                             static_cast<uint64_t>(pageTablesExtent.y) *
                             static_cast<uint64_t>(pageTablesExtent.z) * sizeof(glm::ivec4) +
                         static_cast<uint64_t>(tableSize) * tableSize *
                             static_cast<uint64_t>(tableLayerCount) * sizeof(glm::vec4);
  }

  /// The opaque (or, with `capture`, the fragment capture) surface program.
  GLuint surfaceProgram(bool capture, bool fog, Diagnostics& diagnostics) {
    GLuint& p = surfacePrograms[capture ? 1 : 0][fog ? 1 : 0];
    if (p == 0)
      p = compile(gl::surfaceVertexShader(), gl::surfaceFragmentShader(capture, fog),
                  capture ? "fragment capture" : "surface", diagnostics);
    return p;
  }

  /// Uploads the style volumes `style` samples and appends their textures to `units` and
  /// their texel maps to `maps`;
  /// false, with a warning, when they cannot be sampled whole or there are too many.
  bool styleVolumesFor(const gl::RaycastStyle& style, uint64_t budget, std::vector<GLuint>& units,
                       std::vector<glm::vec4>& maps, Diagnostics& diagnostics) {
    if (units.size() + style.volumes.size() > static_cast<size_t>(gl::maxStyleVolumes)) {
      diagnostics.warnOnce("gl-style-volumes", {},
                           "GL: more than " + std::to_string(gl::maxStyleVolumes) +
                               " Blended volumes and segment identifiers in one frame; the "
                               "others' volumes are classified by their transfer function");
      return false;
    }
    size_t before = units.size();
    for (const gl::StyleVolume& sv : style.volumes) {
      VoxelEntry* e = voxelsFor(*sv.data, budget, diagnostics);
      if (e == nullptr || e->pageSize > 0) {
        diagnostics.warnOnce("gl-style-volume-paged", {},
                             "GL: a Blended volume or segment identifier volume is over the "
                             "texture limit or budget; its volume is classified by its "
                             "transfer function");
        units.resize(before);
        maps.resize(before);
        return false;
      }
      // texel -> stored -> data value -> [0, 1] over the range.
      double scale = sv.range.y > sv.range.x ? 1.0 / (sv.range.y - sv.range.x) : 0.0;
      double a = e->texelScale * sv.data->valueScale * scale;
      double b =
          ((e->texelOffset * sv.data->valueScale + sv.data->valueOffset) - sv.range.x) * scale;
      units.push_back(e->texture);
      maps.emplace_back(static_cast<float>(a), static_cast<float>(b), 0.0f, 0.0f);
    }
    return true;
  }

  /// The opacity maps' table, one transfer function per row (colour, opacity), uploaded when
  /// the maps change.
  GLuint styleMapTable(const std::vector<TransferFunction>& maps) {
    if (styleMapTexture != 0 && maps == styleMaps) return styleMapTexture;
    gl.DeleteTextures(1, &styleMapTexture);
    gl.CreateTextures(GL_TEXTURE_2D, 1, &styleMapTexture);
    GLsizei rows = static_cast<GLsizei>(maps.size());
    gl.TextureStorage2D(styleMapTexture, 1, GL_RGBA32F, transferSize, rows);
    for (GLenum p : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T})
      gl.TextureParameteri(styleMapTexture, p, GL_CLAMP_TO_EDGE);
    gl.TextureParameteri(styleMapTexture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(styleMapTexture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    std::vector<glm::vec4> table;
    table.reserve(static_cast<size_t>(transferSize) * maps.size());
    for (const TransferFunction& map : maps)
      for (int i = 0; i < transferSize; ++i)
        table.push_back(map.evaluate(static_cast<float>(i) / static_cast<float>(transferSize - 1)));
    gl.TextureSubImage2D(styleMapTexture, 0, 0, 0, transferSize, rows, GL_RGBA, GL_FLOAT,
                         table.data());
    styleMaps = maps;
    ++stats.transferUploads;
    return styleMapTexture;
  }

  GLuint raycastProgram(const gl::RaycastVariant& variant, Diagnostics& diagnostics) {
    auto it = raycastPrograms.find(variant.key());
    if (it != raycastPrograms.end()) return it->second;
    GLuint p = compile(gl::fullscreenVertexShader(), gl::raycastFragmentShader(variant),
                       "ray casting", diagnostics);
    raycastPrograms.emplace(variant.key(), p);
    return p;
  }

  GLint loc(GLuint program, const char* name) { return gl.GetUniformLocation(program, name); }

  void draw(const RenderList& list, const GlRenderOptions& options, Diagnostics& diagnostics);
  void drawSurfaces(const RenderList& list, const std::vector<DrawItem>& items, GLuint program,
                    const glm::mat4& viewProjection, Diagnostics& diagnostics);
  MeshEntry* useBatch(const DrawItem& item, GLuint program, Diagnostics& diagnostics);
};

void GlRenderer::Impl::drawSurfaces(const RenderList& list, const std::vector<DrawItem>& items,
                                    GLuint program, const glm::mat4& viewProjection,
                                    Diagnostics& diagnostics) {
  gl.UseProgram(program);
  gl.ProgramUniformMatrix4fv(program, loc(program, "viewProjection"), 1, GL_FALSE,
                             glm::value_ptr(viewProjection));
  gl.ProgramUniform3fv(program, loc(program, "cameraPosition"), 1,
                       glm::value_ptr(list.camera.position));
  if (gl::fogOn(list.fog)) gl::setFogUniforms(gl, program, list.fog);
  for (const DrawItem& item : items) {
    MeshEntry* mesh = useBatch(item, program, diagnostics);
    if (mesh == nullptr) continue;
    Primitive primitive = item.batch->mesh->primitive;
    GLenum mode = primitive == Primitive::triangles ? GL_TRIANGLES
                  : primitive == Primitive::lines   ? GL_LINES
                                                    : GL_POINTS;
    gl.DrawElements(mode, mesh->count, GL_UNSIGNED_INT, nullptr);
  }
  gl.Disable(GL_CULL_FACE);
}

/// Sets one batch's uniforms and culling on `program` and binds its vertex array; null when
/// it has nothing to draw.
MeshEntry* GlRenderer::Impl::useBatch(const DrawItem& item, GLuint program,
                                      Diagnostics& diagnostics) {
  const SurfaceBatch& batch = *item.batch;
  if (!batch.mesh || batch.mesh->positions.empty() || batch.mesh->indices.empty()) return nullptr;
  MeshEntry* mesh = meshFor(batch.mesh, diagnostics);
  if (!mesh->valid) return nullptr;
  const SurfaceMaterial& m = batch.material;
  glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(batch.modelMatrix)));
  gl.ProgramUniformMatrix4fv(program, loc(program, "model"), 1, GL_FALSE,
                             glm::value_ptr(batch.modelMatrix));
  gl.ProgramUniformMatrix3fv(program, loc(program, "normalMatrix"), 1, GL_FALSE,
                             glm::value_ptr(normalMatrix));
  gl.ProgramUniformMatrix3fv(program, loc(program, "textureTransform"), 1, GL_FALSE,
                             glm::value_ptr(batch.textureTransform));
  gl.ProgramUniform1i(program, loc(program, "lit"), m.lit ? 1 : 0);
  gl.ProgramUniform1i(program, loc(program, "triangles"),
                      batch.mesh->primitive == Primitive::triangles ? 1 : 0);
  gl.ProgramUniform1i(program, loc(program, "hasNormals"), mesh->hasNormals ? 1 : 0);
  gl.ProgramUniform1i(program, loc(program, "hasColors"), mesh->hasColors ? 1 : 0);
  bool textured = batch.texture && mesh->hasTexCoords && batch.texture->width > 0 &&
                  batch.texture->height > 0 &&
                  batch.texture->texels.size() == static_cast<size_t>(batch.texture->width) *
                                                      static_cast<size_t>(batch.texture->height);
  gl.ProgramUniform1i(program, loc(program, "textureComponents"),
                      textured ? batch.texture->components : 0);
  if (textured) gl.BindTextureUnit(0, textureFor(batch.texture));
  gl.ProgramUniform3fv(program, loc(program, "diffuseColor"), 1, glm::value_ptr(m.diffuseColor));
  gl.ProgramUniform3fv(program, loc(program, "emissiveColor"), 1, glm::value_ptr(m.emissiveColor));
  gl.ProgramUniform3fv(program, loc(program, "specularColor"), 1, glm::value_ptr(m.specularColor));
  gl.ProgramUniform1f(program, loc(program, "ambientIntensity"), m.ambientIntensity);
  gl.ProgramUniform1f(program, loc(program, "shininess"), m.shininess);
  gl.ProgramUniform1f(program, loc(program, "transparency"), m.lit ? m.transparency : 0.0f);
  glm::ivec4 l = item.lists;
  gl.ProgramUniform4i(program, loc(program, "lists"), l.x, l.y, l.z, l.w);
  if (batch.mesh->solid && batch.mesh->primitive == Primitive::triangles)
    gl.Enable(GL_CULL_FACE);
  else
    gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(mesh->vao);
  return mesh;
}

}  // namespace volscene

namespace volscene {

void GlRenderer::Impl::draw(const RenderList& list, const GlRenderOptions& options,
                            Diagnostics& diagnostics) {
  if (!platform->makeCurrent()) {
    diagnostics.error({}, platform->name() + ": the GL context could not be made current");
    return;
  }
  ++frame;
  ++stats.frames;
  // The slicing methods share the opaque pass and draw their volumes and translucent
  // surfaces over the background that a ray casting pass without either leaves.
  bool slicing = options.method != GlMethod::raycast;
  float step = options.step;
  if (!(step > 0.0f) || !std::isfinite(step)) {
    diagnostics.warnOnce("gl-step", {}, "GL: the sample step must be positive; 1 is used");
    step = 1.0f;
  }
  const Camera& camera = list.camera;
  glm::vec3 forward = camera.orientation * glm::vec3(0.0f, 0.0f, -1.0f);
  glm::mat4 viewProjection = camera.projectionMatrix(size.x, size.y) * camera.viewMatrix();

  // Global lights light everything; scoped ones only the objects that list them.
  std::vector<bool> scoped(list.lights.size(), false);
  for (size_t i = 0; i < list.lights.size(); ++i) scoped[i] = !list.lights[i].global;
  std::vector<LightGpu> lightData;
  for (const Light& l : list.lights) {
    // The headlight points where the viewer looks, whatever the traversal stored.
    glm::vec3 direction = l.headlight ? forward : l.direction;
    float length = glm::length(direction);
    direction = length > 0.0f ? direction / length : glm::vec3(0.0f, 0.0f, -1.0f);
    lightData.push_back(
        {glm::vec4(l.color, l.intensity), glm::vec4(l.position, static_cast<float>(l.kind)),
         glm::vec4(direction, l.ambientIntensity), glm::vec4(l.attenuation, l.radius),
         glm::vec4(l.beamWidth, l.cutOffAngle, 0.0f, 0.0f)});
  }
  std::vector<ClipShapeGpu> shapes;
  std::vector<glm::ivec4> regions;
  // Meshed shapes are masked at cells no larger than the frame's smallest voxel.
  float voxelSize = 0.0f;
  for (const VolumeInstance& v : list.volumes)
    if (v.data && v.data->voxels) {
      glm::mat3 axes(v.indexToWorld);
      float s = std::min({glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2])});
      voxelSize = voxelSize > 0.0f ? std::min(voxelSize, s) : s;
    }
  std::vector<gl::ClipMaskRequest> maskRequests;
  std::vector<size_t> maskShapes;
  for (const ClipRegion& region : list.clipRegions) {
    regions.emplace_back(static_cast<int>(shapes.size()), static_cast<int>(region.shapes.size()),
                         region.mode == ClipRegion::Mode::inside ? 0 : 1, 0);
    for (const ClipShape& shape : region.shapes) {
      if (shape.kind == ClipShape::Kind::mesh) {
        // A shape-frame cell c spans up to c times the largest axis scale in the world
        // (shapeToWorld's column lengths, for a rotation-and-scale transform).
        glm::mat3 toWorld = glm::inverse(glm::mat3(shape.worldToShape));
        float scale =
            std::max({glm::length(toWorld[0]), glm::length(toWorld[1]), glm::length(toWorld[2])});
        maskRequests.push_back({shape.mesh, scale > 0.0f ? voxelSize / scale : 0.0f});
        maskShapes.push_back(shapes.size());
      }
      shapes.push_back({shape.worldToShape, glm::vec4(shape.size, static_cast<float>(shape.kind)),
                        glm::vec4(shape.radius, shape.height, 0.0f, 0.0f), shape.plane});
    }
  }
  if (!maskRequests.empty()) {
    std::vector<gl::ClipMaskPlacement> placed = clipMasks.prepare(gl, maskRequests, max3dTexture);
    for (size_t m = 0; m < placed.size(); ++m) {
      ClipShapeGpu& g = shapes[maskShapes[m]];
      glm::mat4 centre(1.0f);
      centre[3] = glm::vec4(-placed[m].centre, 1.0f);
      g.worldToShape = centre * g.worldToShape;
      g.plane = placed[m].atlas;
      // A mesh without triangles holds nothing (but its centre): an empty box.
      g.size = placed[m].valid ? glm::vec4(placed[m].size, g.size.w) : glm::vec4(0.0f);
    }
    stats.clipMaskUploads = clipMasks.uploads();
  }
  gl.BindTextureUnit(gl::clipMaskUnit, clipMasks.texture());
  std::vector<int> indices;
  auto makeLists = [&](const std::vector<uint32_t>& scopedLights,
                       const std::vector<uint32_t>& clips) {
    glm::ivec4 l(static_cast<int>(indices.size()), 0, 0, 0);
    for (size_t i = 0; i < scoped.size(); ++i)
      if (!scoped[i]) indices.push_back(static_cast<int>(i));
    for (uint32_t i : scopedLights)
      if (i < lightData.size()) indices.push_back(static_cast<int>(i));
    l.y = static_cast<int>(indices.size()) - l.x;
    l.z = static_cast<int>(indices.size());
    for (uint32_t c : clips)
      if (c < regions.size()) indices.push_back(static_cast<int>(c));
    l.w = static_cast<int>(indices.size()) - l.z;
    return l;
  };
  std::vector<DrawItem> opaque, translucent;
  for (const SurfaceBatch& b : list.surfaces)
    (b.translucent() ? translucent : opaque)
        .push_back({&b, makeLists(b.scopedLights, b.clipRegions)});

  // Volumes: one entry each in the volume buffer, their textures on consecutive units.
  std::vector<VolumeGpu> volumeData;
  std::vector<std::array<GLuint, 3>> volumeTextures;
  std::vector<const VolumeInstance*> volumeInstances;
  std::vector<std::optional<gl::RaycastStyle>> volumeStyles;
  std::vector<ClassEntry*> volumeClasses;
  std::vector<PagedUse> paged;
  float smallestSpacing = std::numeric_limits<float>::max();
  for (const VolumeInstance& v : list.volumes) {
    if (!v.data || !v.data->voxels) continue;
    if (volumeData.size() == static_cast<size_t>(maxVolumes)) {
      diagnostics.error({}, "GL: more than " + std::to_string(maxVolumes) +
                                " volumes in one frame; the others are not drawn");
      break;
    }
    if (v.intermediate)
      diagnostics.warnOnce("gl-intermediate", {},
                           "GL: the GL methods have no intermediate image; the final one is shown");
    VoxelEntry* voxels = voxelsFor(*v.data, options.textureBudget, diagnostics);
    if (voxels == nullptr) continue;
    glm::vec2 range = v.valueRange;
    if (!(range.y > range.x)) range = glm::vec2(v.data->valueRange);
    glm::vec2 normalise(0.0f);  // stored value -> [0,1]
    if (range.y > range.x) {
      float span = range.y - range.x;
      normalise = {static_cast<float>(v.data->valueScale) / span,
                   (static_cast<float>(v.data->valueOffset) - range.x) / span};
    }
    float texelScale = static_cast<float>(voxels->texelScale);
    glm::vec2 texelToValue(normalise.x * texelScale,
                           normalise.x * static_cast<float>(voxels->texelOffset) + normalise.y);
    // Slicing styles post-classified samples only.
    std::optional<gl::RaycastStyle> style = v.styling && !(slicing && options.preIntegrated)
                                                ? gl::raycastStyle(*v.styling)
                                                : std::nullopt;
    // Brick ranges are in texel × texelScale units.
    ClassEntry& cls = classFor(v, *voxels, glm::vec2(texelToValue.x / texelScale, texelToValue.y),
                               style && style->opacityAnywhere);
    glm::mat3 axes(v.indexToWorld);
    float spacing = std::min({glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2])});
    smallestSpacing = std::min(smallestSpacing, spacing);
    float unit = v.unitDistanceWorld > 0.0f ? v.unitDistanceWorld : spacing;
    float extinction = static_cast<float>(v.extinctionScale()) / unit;
    glm::mat4 worldToIndex = glm::inverse(v.indexToWorld);
    VolumeGpu g{};
    g.worldToIndex = worldToIndex;
    g.gradientToWorld = glm::mat4(glm::transpose(glm::mat3(worldToIndex)));
    g.dims = glm::vec4(glm::vec3(v.data->dims), static_cast<float>(brickSize));
    g.classify = glm::vec4(texelToValue, extinction, v.material ? 1.0f : 0.0f);
    if (v.material) {
      g.specular = glm::vec4(v.material->specularColor, v.material->shininess);
      g.material = glm::vec4(v.material->ambientIntensity, v.material->emissiveColor);
    }
    g.lists = makeLists(v.scopedLights, v.clipRegions);
    glm::vec3 dims(v.data->dims);
    g.centre = glm::vec4(glm::vec3(v.indexToWorld * glm::vec4(0.5f * dims - 0.5f, 1.0f)),
                         v.perspective || v.slice >= 0 ? 1.0f : 0.0f);
    int axis = std::clamp(v.sliceAxis, 0, 2);
    g.order = glm::ivec4(v.slice >= 0 ? -1 : v.sortedGroup, 0, v.slice, axis);
    g.slab = glm::vec4(glm::length(axes[axis]) / unit, 0.0f, 0.0f, 0.0f);
    g.paging =
        glm::vec4(static_cast<float>(voxels->pageSize), static_cast<float>(pageApron), 0.0f, 0.0f);
    g.texels = glm::vec4(
        glm::vec3(voxels->pageSize > 0 ? voxels->slots * (voxels->pageSize + 2 * pageApron)
                                       : v.data->dims),
        0.0f);
    if (voxels->pageSize > 0) {
      notePages(*voxels, cls, v, list, viewProjection);
      paged.push_back({voxels, &cls, volumeData.size()});
    }
    volumeData.push_back(g);
    volumeTextures.push_back({voxels->texture, cls.transferTexture, cls.occupancyTexture});
    volumeInstances.push_back(&v);
    volumeStyles.push_back(std::move(style));
    volumeClasses.push_back(&cls);
  }
  // Each paged volume's pages once all its instances have said what they need, then the
  // occupancy of each instance as far as its pages are resident.
  for (const PagedUse& use : paged)
    if (use.voxels->needFrame == frame) {
      residePages(*use.voxels, diagnostics);
      use.voxels->needFrame = 0;
    }
  for (const PagedUse& use : paged) maskOccupancy(*use.voxels, *use.classification);
  if (!placePageTables(paged, diagnostics)) return;
  for (const PagedUse& use : paged)
    volumeData[use.volume].paging.z = static_cast<float>(use.voxels->tableOffset);
  stats.residentPageBytes = 0;
  for (const auto& [key, e] : voxelTextures)
    stats.residentPageBytes +=
        e.slotBytes * static_cast<uint64_t>(std::count_if(e.slotPage.begin(), e.slotPage.end(),
                                                          [](int page) { return page >= 0; }));
  int volumeCount = slicing ? 0 : static_cast<int>(volumeData.size());
  gl::RaycastVariant variant;
  variant.volumeCount = volumeCount;
  variant.fragments = !translucent.empty() && !slicing;
  variant.preIntegrated = options.preIntegrated && volumeCount > 0;
  bool fog = gl::fogOn(list.fog);
  variant.fog = fog && volumeCount > 0;
  for (VolumeGpu& g : volumeData) {
    variant.clipped = variant.clipped || g.lists.w > 0;
    variant.lit = variant.lit || g.classify.w > 0.0f;
    variant.slices = !slicing && (variant.slices || g.order.z >= 0);
    variant.sorted = !slicing && (variant.sorted || g.order.x >= 0);
    variant.parallel = !slicing && (variant.parallel || g.centre.w == 0.0f);
    variant.paged = variant.paged || g.paging.x > 0.0f;
    if (g.order.x < 0) continue;
    // Rank in a sorted group: nearest box centre first, ties by list order.
    float distance = glm::distance(glm::vec3(g.centre), camera.position);
    for (const VolumeGpu& other : volumeData) {
      float d = glm::distance(glm::vec3(other.centre), camera.position);
      if (&other != &g && other.order.x == g.order.x &&
          (d < distance || (d == distance && &other < &g)))
        ++g.order.y;
    }
  }
  std::vector<glm::ivec4> styleRanges(volumeInstances.size(), glm::ivec4(0));
  std::vector<glm::ivec4> styleSets(volumeInstances.size(), glm::ivec4(0, 0, 0, -1));
  gl::FrameStyles frameStyles;
  std::vector<GLuint> styleTextures;
  std::vector<glm::vec4> styleVolumeMaps;
  for (size_t i = 0; i < volumeInstances.size(); ++i) {
    const std::optional<gl::RaycastStyle>& style = volumeStyles[i];
    if (!style || (style->data == VolumeStyling::Data::volume && style->ops.empty() &&
                   style->projection == 0))
      continue;
    if (frameStyles.tables.size() + style->tables.size() >
        static_cast<size_t>(gl::maxStyleTables)) {
      diagnostics.warnOnce("gl-style-tables", {},
                           "GL: more than " + std::to_string(gl::maxStyleTables) +
                               " Blended weight tables in one frame; the others' volumes are "
                               "classified by their transfer function");
      continue;
    }
    if (!styleVolumesFor(*style, options.textureBudget, styleTextures, styleVolumeMaps,
                         diagnostics))
      continue;
    gl::StylePlacement placed = gl::appendStyle(*style, frameStyles);
    styleRanges[i] = placed.range;
    styleSets[i] = placed.set;
    variant.styled = true;
    variant.projected = variant.projected || style->projection > 0;
    variant.iso = variant.iso || style->data == VolumeStyling::Data::isoSurface;
  }
  variant.styleVolumes = static_cast<int>(styleTextures.size());
  variant.styleMaps = !frameStyles.maps.empty();
  variant.styleTables = static_cast<int>(frameStyles.tables.size());
  // The frame's styles; slicing draws them in its own pass, its ray casting pass has no
  // volumes.
  gl::SliceStyles styleSwitches{variant.styled,       variant.iso,       variant.projected,
                                variant.styleVolumes, variant.styleMaps, variant.styleTables};
  if (slicing) {
    variant.styled = variant.projected = variant.iso = variant.styleMaps = false;
    variant.styleVolumes = variant.styleTables = 0;
  }
  GLuint raycast = raycastProgram(variant, diagnostics);
  GLuint opaqueProgram = surfaceProgram(false, fog, diagnostics);
  GLuint captureProgram = surfaceProgram(true, fog, diagnostics);
  if (raycast == 0 || opaqueProgram == 0 || captureProgram == 0) return;

  upload(lightBuffer, lightData);
  upload(clipShapeBuffer, shapes);
  upload(clipRegionBuffer, regions);
  upload(indexBuffer, indices);
  upload(volumeBuffer, volumeData);
  GLuint storage[] = {lightBuffer, clipShapeBuffer, clipRegionBuffer,
                      indexBuffer, nodeBuffer,      volumeBuffer};
  for (GLuint i = 0; i < 6; ++i) gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, i, storage[i]);
  if (styleSwitches.styled) {
    upload(styleRangeBuffer, styleRanges);
    upload(styleOpBuffer, frameStyles.ops);
    upload(styleSetBuffer, styleSets);
    upload(styleEntryBuffer, frameStyles.entries);
    upload(styleVolumeBuffer, styleVolumeMaps);
    GLuint styleBuffers[] = {styleRangeBuffer, styleOpBuffer, styleSetBuffer, styleEntryBuffer,
                             styleVolumeBuffer};
    for (GLuint i = 0; i < 5; ++i)
      gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 8 + i, styleBuffers[i]);
    for (size_t i = 0; i < styleTextures.size(); ++i)
      gl.BindTextureUnit(gl::styleVolumeUnit + static_cast<GLuint>(i), styleTextures[i]);
    if (styleSwitches.maps) gl.BindTextureUnit(gl::styleMapUnit, styleMapTable(frameStyles.maps));
    for (size_t i = 0; i < frameStyles.tables.size(); ++i)
      gl.BindTextureUnit(gl::styleTableUnit + static_cast<GLuint>(i),
                         textureFor(frameStyles.tables[i]));
  }
  gl.BindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, counterBuffer);
  gl.Viewport(0, 0, size.x, size.y);

  // Opaque surfaces: colour and ray distance, with depth.
  gl.BindFramebuffer(GL_FRAMEBUFFER, opaqueFbo);
  const float clearColor[] = {0.0f, 0.0f, 0.0f, 0.0f};
  const float noSurface[] = {-1.0f, 0.0f, 0.0f, 0.0f};
  const float farDepth = 1.0f;
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.DepthMask(GL_TRUE);
  gl.ClearNamedFramebufferfv(opaqueFbo, GL_COLOR, 0, clearColor);
  gl.ClearNamedFramebufferfv(opaqueFbo, GL_COLOR, 1, noSurface);
  gl.ClearNamedFramebufferfv(opaqueFbo, GL_DEPTH, 0, &farDepth);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  drawSurfaces(list, opaque, opaqueProgram, viewProjection, diagnostics);

  // Translucent fragments into per-pixel lists, behind-the-opaque ones rejected early.
  gl.DepthMask(GL_FALSE);
  gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  gl.BindImageTexture(0, heads, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
  stats.fragments = 0;
  for (int attempt = 0; attempt < 2 && variant.fragments; ++attempt) {
    const GLuint zero = 0;
    gl.ClearTexImage(heads, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &noNode);
    gl.ClearNamedBufferData(counterBuffer, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    gl.ProgramUniform1ui(captureProgram, loc(captureProgram, "nodeCapacity"),
                         static_cast<GLuint>(nodeCapacity));
    drawSurfaces(list, translucent, captureProgram, viewProjection, diagnostics);
    gl.MemoryBarrier(GL_ATOMIC_COUNTER_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    GLuint captured = 0;
    gl.GetNamedBufferSubData(counterBuffer, 0, sizeof captured, &captured);
    stats.fragments = captured;
    if (captured <= nodeCapacity) break;
    uint64_t before = nodeCapacity;
    reserveNodes(static_cast<uint64_t>(captured) + captured / 4);
    if (attempt == 1 || nodeCapacity == before) {
      diagnostics.warnOnce("gl-fragments", {},
                           "GL: too many translucent fragments; some are dropped");
      break;
    }
    ++stats.fragmentRetries;
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, nodeBuffer);
  }
  gl.MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT |
                   GL_TEXTURE_FETCH_BARRIER_BIT);

  // One ray casting pass per pixel.
  gl.Disable(GL_DEPTH_TEST);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.BindFramebuffer(GL_FRAMEBUFFER, outputFbo);
  gl.BindImageTexture(0, heads, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32UI);
  gl.BindTextureUnit(0, opaqueColor);
  gl.BindTextureUnit(1, opaqueDistance);
  for (int v = 0; v < volumeCount; ++v)
    for (int t = 0; t < 3; ++t)
      gl.BindTextureUnit(static_cast<GLuint>(2 + t * volumeCount + v),
                         volumeTextures[static_cast<size_t>(v)][static_cast<size_t>(t)]);
  float stepLength = step * (volumeCount > 0 ? smallestSpacing : 1.0f);
  if (variant.paged) gl.BindTextureUnit(static_cast<GLuint>(3 + 3 * volumeCount), pageTables);
  if (variant.preIntegrated) {
    // A step is two slabs (preIntegratedSample). Laid from the last layer, so that a
    // texture grown for it is grown once.
    for (size_t v = volumeInstances.size(); v-- > 0;)
      layTable(v, *volumeClasses[v], *volumeInstances[v], 0.5f * stepLength);
    gl.BindTextureUnit(static_cast<GLuint>(2 + 3 * volumeCount), tableLayers);
  }
  gl.UseProgram(raycast);
  glm::mat4 inverseViewProjection = glm::inverse(viewProjection);
  gl.ProgramUniformMatrix4fv(raycast, loc(raycast, "inverseViewProjection"), 1, GL_FALSE,
                             glm::value_ptr(inverseViewProjection));
  gl.ProgramUniform3fv(raycast, loc(raycast, "cameraPosition"), 1, glm::value_ptr(camera.position));
  gl.ProgramUniform3fv(raycast, loc(raycast, "cameraForward"), 1, glm::value_ptr(forward));
  gl.ProgramUniform1f(raycast, loc(raycast, "nearDistance"), camera.nearDistance);
  gl.ProgramUniform1f(raycast, loc(raycast, "farDistance"), camera.farDistance);
  gl.ProgramUniform1f(raycast, loc(raycast, "stepLength"), stepLength);
  gl.ProgramUniform2f(raycast, loc(raycast, "viewportSize"), static_cast<float>(size.x),
                      static_cast<float>(size.y));
  const Background& bg = list.background;
  auto gradient = [&](const char* countName, const char* angleName, const char* colorName,
                      const std::vector<float>& angles, const std::vector<glm::vec3>& colors,
                      size_t minimum) {
    std::vector<glm::vec3> c(
        colors.begin(), colors.begin() + static_cast<long>(std::min<size_t>(colors.size(), 8)));
    if (c.size() < minimum) c.assign(minimum, glm::vec3(0.0f));
    std::vector<float> a(8, 3.14159265f);
    std::copy_n(angles.begin(), std::min<size_t>(angles.size(), 8), a.begin());
    size_t count = std::min(c.size(), std::min<size_t>(angles.size(), 7) + 1);
    gl.ProgramUniform1i(raycast, loc(raycast, countName), static_cast<GLint>(count));
    gl.ProgramUniform1fv(raycast, loc(raycast, angleName), 8, a.data());
    if (!c.empty())
      gl.ProgramUniform3fv(raycast, loc(raycast, colorName), static_cast<GLsizei>(c.size()),
                           glm::value_ptr(c[0]));
  };
  gradient("skyCount", "skyAngle", "skyColor", bg.skyAngle, bg.skyColor, 1);
  gradient("groundCount", "groundAngle", "groundColor", bg.groundAngle, bg.groundColor, 0);
  if (variant.fog) gl::setFogUniforms(gl, raycast, list.fog);
  gl.BindVertexArray(emptyVao);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  if (slicing) {
    gl::SliceFrame f;
    f.method = options.method;
    f.step = step;
    f.preIntegrated = options.preIntegrated;
    f.list = &list;
    f.size = size;
    f.viewProjection = viewProjection;
    f.output = output;
    f.depth = depth;
    f.opaqueDistance = opaqueDistance;
    for (size_t v = 0; v < volumeInstances.size(); ++v)
      f.volumes.push_back({volumeInstances[v], volumeTextures[v][0], volumeTextures[v][1],
                           volumeTextures[v][2], volumeData[v].paging.x > 0.0f});
    f.pageTables = pageTables;
    f.styles = styleSwitches;
    for (const DrawItem& item : translucent) f.translucent.push_back(item.batch);
    f.bindSurface = [&](GLuint program, size_t i) {
      MeshEntry* mesh = useBatch(translucent[i], program, diagnostics);
      return mesh ? gl::SurfaceBinding{mesh->vao, mesh->buffers[4]} : gl::SurfaceBinding{};
    };
    f.heads = heads;
    f.nodes = nodeBuffer;
    f.counter = counterBuffer;
    f.reserveNodes = [&](uint64_t count) {
      if (count > nodeCapacity) reserveNodes(count);
      return nodeCapacity;
    };
    f.compile = [&](const std::string& vertex, const std::string& fragment, const char* what) {
      return compile(vertex, fragment, what, diagnostics);
    };
    uint64_t tablesBefore = slices.tablesBuilt();
    slices.draw(gl, f, diagnostics);
    stats.preIntegrationTables += slices.tablesBuilt() - tablesBefore;
  }
  sweepCache(options.cacheBudget);
}

GlRenderer::GlRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GlRenderer::~GlRenderer() = default;

std::unique_ptr<GlRenderer> GlRenderer::createHeadless(int width, int height,
                                                       Diagnostics& diagnostics,
                                                       gl::HeadlessPlatform platform) {
  auto impl = std::make_unique<Impl>();
  impl->platform = gl::createHeadlessPlatform(platform, width, height, diagnostics);
  if (!impl->platform || !impl->init(diagnostics)) return nullptr;
  return std::unique_ptr<GlRenderer>(new GlRenderer(std::move(impl)));
}

std::unique_ptr<GlRenderer> GlRenderer::createWindow(int width, int height, bool visible,
                                                     const std::string& title,
                                                     Diagnostics& diagnostics) {
  auto impl = std::make_unique<Impl>();
  impl->platform = gl::createGlfwPlatform(width, height, visible, title, diagnostics);
  if (!impl->platform || !impl->init(diagnostics)) return nullptr;
  return std::unique_ptr<GlRenderer>(new GlRenderer(std::move(impl)));
}

GlImage GlRenderer::render(const RenderList& list, const GlRenderOptions& options,
                           Diagnostics& diagnostics) {
  draw(list, options, diagnostics);
  return readBack();
}

void GlRenderer::draw(const RenderList& list, const GlRenderOptions& options,
                      Diagnostics& diagnostics) {
  impl_->draw(list, options, diagnostics);
}

GlImage GlRenderer::readBack() {
  Impl& m = *impl_;
  GlImage image;
  if (!m.platform->makeCurrent()) return image;
  image.width = m.size.x;
  image.height = m.size.y;
  size_t row = static_cast<size_t>(m.size.x) * 4;
  std::vector<float> pixels(row * static_cast<size_t>(m.size.y));
  m.gl.BindFramebuffer(GL_READ_FRAMEBUFFER, m.outputFbo);
  m.gl.ReadPixels(0, 0, m.size.x, m.size.y, GL_RGBA, GL_FLOAT, pixels.data());
  // GL rows run bottom to top; images top to bottom.
  image.rgba.resize(pixels.size());
  for (int y = 0; y < m.size.y; ++y)
    std::copy_n(pixels.begin() + static_cast<long>(row * static_cast<size_t>(m.size.y - 1 - y)),
                row, image.rgba.begin() + static_cast<long>(row * static_cast<size_t>(y)));
  return image;
}

void GlRenderer::present() {
  Impl& m = *impl_;
  if (!m.platform->makeCurrent()) return;
  glm::ivec2 target = m.platform->framebufferSize();
  m.gl.BlitNamedFramebuffer(m.outputFbo, 0, 0, 0, m.size.x, m.size.y, 0, 0, target.x, target.y,
                            GL_COLOR_BUFFER_BIT, GL_NEAREST);
  m.platform->swapBuffers();
}

bool GlRenderer::resize(int width, int height) {
  Impl& m = *impl_;
  if (width <= 0 || height <= 0 || !m.platform->resize(width, height) || !m.platform->makeCurrent())
    return false;
  Diagnostics ignored;
  return m.makeTargets({width, height}, ignored);
}

bool GlRenderer::resizeFrame(int width, int height) {
  Impl& m = *impl_;
  if (width <= 0 || height <= 0 || !m.platform->makeCurrent()) return false;
  if (m.size == glm::ivec2(width, height)) return true;
  Diagnostics ignored;
  return m.makeTargets({width, height}, ignored);
}

void GlRenderer::blitInto(glm::ivec4 from, glm::ivec4 to, uint32_t target) {
  Impl& m = *impl_;
  if (!m.platform->makeCurrent()) return;
  m.gl.BlitNamedFramebuffer(m.outputFbo, target, from.x, from.y, from.x + from.z, from.y + from.w,
                            to.x, to.y, to.x + to.z, to.y + to.w, GL_COLOR_BUFFER_BIT,
                            from.z == to.z && from.w == to.w ? GL_NEAREST : GL_LINEAR);
}

void GlRenderer::finish() {
  if (impl_->platform->makeCurrent()) impl_->gl.Finish();
}

int GlRenderer::width() const {
  return impl_->size.x;
}
int GlRenderer::height() const {
  return impl_->size.y;
}
const GlStats& GlRenderer::stats() const {
  return impl_->stats;
}
std::string GlRenderer::glVersion() const {
  return impl_->version;
}
std::string GlRenderer::glRenderer() const {
  return impl_->renderer;
}
gl::Platform& GlRenderer::platform() {
  return *impl_->platform;
}

}  // namespace volscene
