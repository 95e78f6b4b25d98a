#pragma once

// The texture-slicing GL methods of SPEC §6: `slices3d` (view-aligned slabs through the
// union of the volume boxes) and `slices2d` (object-aligned stacks at voxel centres), with
// translucent surfaces drawn in the slab between consecutive slices (Kreeger & Kaufman).
//
// Both methods are one slab model: a stack of slices along one axis, each slice an interval
// [lo, hi] of distance along the axis from the camera, composited back to front as one
// sample per ray and volume with the ray's own path length through the interval (so the
// opacity is corrected for the slab thickness and for the oblique path under perspective).
// Translucent primitives, and the rectangles of `slice k` volumes, are binned by their extent
// along the axis into the slabs between consecutive slice centres, clipped to each slab with
// gl_ClipDistance and drawn between the slices that bound it, back to front.
//
// A `perspective FALSE` volume is sampled along lines parallel to the view direction, as
// raycast and the reference sample it. Members of a `sorted` MultiVolume composite whole, in
// rank order, between the box faces, clip surfaces and fragments that cut a ray: each slice
// keeps the layers of the piece of ray it is in in a per-pixel layer image, flushed at each cut.
//
// X3D render styles (gl_styles.h) are drawn with ray casting's GLSL on the same buffers: each
// post-classified slice sample takes its volume's styles (segments, opacity maps, Blended
// second volumes, enhancement, tone, cartoon, shaded); an IsoSurfaceVolumeData's crossings
// are fragments found between the ends of each slice's segment, as between ray casting's
// consecutive samples; a ProjectionVolumeStyle, which needs the whole ray's samples, is a
// full-screen pass before the slices that replaces the opaque surface with the projection
// (colour, ray distance, depth), so the slices and translucent surfaces end there.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "parser/diagnostics.h"
#include "render/gl/gl_functions.h"
#include "render/gl/gl_renderer.h"
#include "render/gl/gl_slice_shaders.h"
#include "runtime/render_list.h"

namespace volscene::gl {

/// A volume as the slicing pass sees it; its position in SliceFrame::volumes is its index in
/// the bound volume storage buffer.
struct SliceVolume {
  const VolumeInstance* instance = nullptr;
  GLuint voxels = 0;
  GLuint transfer = 0;
  /// Per brick of VolumeData::dims.w voxels: non-zero where a sample may have opacity.
  GLuint occupancy = 0;
  /// Paged: its page table lies in SliceFrame::pageTables (else one whole texture).
  bool paged = false;
};

/// A translucent batch bound for drawing: the renderer's vertex array for its mesh and that
/// mesh's own element buffer (the slab draws borrow the vertex array and restore it).
struct SurfaceBinding {
  GLuint vertexArray = 0;
  GLuint elementBuffer = 0;
};

/// One frame to slice. The renderer has drawn the opaque surfaces (colour, ray distance,
/// depth) and the background into `output` and bound the light, clip, index and volume
/// storage buffers.
struct SliceFrame {
  GlMethod method = GlMethod::slices3d;
  float step = 1.0f;
  bool preIntegrated = false;
  const RenderList* list = nullptr;
  glm::ivec2 size{0};
  glm::mat4 viewProjection{1.0f};
  GLuint output = 0, depth = 0, opaqueDistance = 0;
  /// The paged volumes' page tables side by side (VolumeGpu::paging.z their offsets).
  GLuint pageTables = 0;
  /// The volumes' X3D render styles, whose buffers and textures the renderer has bound as
  /// for ray casting (gl_styles.h).
  SliceStyles styles;
  std::vector<SliceVolume> volumes;
  std::vector<const SurfaceBatch*> translucent;
  /// Sets translucent[i]'s uniforms on `program` and binds its vertex array; a zero vertex
  /// array when it has nothing to draw.
  std::function<SurfaceBinding(GLuint program, size_t i)> bindSurface;
  /// The per-pixel fragment lists (a head image of node indices, r32ui; the node pool and its
  /// atomic counter) in which a slab's translucent fragments are sorted per pixel;
  /// reserveNodes(n) grows the pool to at least n nodes where it can and returns its capacity.
  GLuint heads = 0, nodes = 0, counter = 0;
  std::function<uint64_t(uint64_t)> reserveNodes;
  /// Compiles and links a program, reporting failures; 0 on failure.
  std::function<GLuint(const std::string& vertex, const std::string& fragment, const char* what)>
      compile;
};

/// Pre-integrated classification (Engel et al.) for slabs of `thickness` world units: entry
/// (front, back) of the size × size table, row `back`, describes a slab along which the
/// normalised value runs linearly from front/(size-1) to back/(size-1), for extinction
/// -ln(1 - opacity) · `extinction` per world unit: rgb its emission and a its extinction,
/// both per world unit (the slab's opacity is 1 - exp(-a · thickness), its colour rgb / a).
/// The colour integral attenuates the slab's back by its front.
std::vector<glm::vec4> preIntegrationTable(const TransferFunction& transfer, float extinction,
                                           float thickness, int size);

/// Draws the slicing methods' volumes and translucent surfaces over a prepared frame.
class SliceRenderer {
 public:
  /// Composites `frame`'s volumes and translucent surfaces into its output texture.
  void draw(Functions& gl, const SliceFrame& frame, Diagnostics& diagnostics);
  /// Deletes the GL objects (the context must be current).
  void release(Functions& gl);
  /// `volume`'s pre-integration table for slabs `thickness` world units thick: one of the
  /// last two it was built for (a viewer's coarse step while moving and its full one), else
  /// the older of them rebuilt.
  GLuint tableFor(Functions& gl, const VolumeInstance& volume, float thickness);
  /// Pre-integration tables built so far.
  uint64_t tablesBuilt() const { return tablesBuilt_; }

 private:
  /// One volume's pre-integration table and what it was built for.
  struct Table {
    TransferFunction transfer;
    float extinction = 0.0f, thickness = 0.0f;
    GLuint texture = 0;
    uint64_t lastFrame = 0;
  };

  /// The programs of one variant: slices, `slice k` rectangles and their marks, projections.
  struct Programs {
    GLuint slices = 0, rectangles = 0, rectangleMarks = 0, projections = 0;
    bool rectanglesTried = false;
  };

  /// `variant`'s programs, compiled once (0 where that failed), the rectangles' once a frame
  /// has `rectangles`.
  const Programs& programsFor(const SliceFrame& frame, const SliceVariant& variant,
                              bool rectangles);
  /// The layer image and mark texture of sorted groups, made for the frame's size.
  void prepareLayers(Functions& gl, glm::ivec2 size, int layers);
  /// Draws the frame's ProjectionVolumeStyle fragments over its opaque surfaces with
  /// `program` (sliceProjectionFragmentShader), its textures and uniforms set.
  void drawProjections(Functions& gl, const SliceFrame& frame, GLuint program);

  std::map<int, Programs> programs_;  // by SliceVariant::key()
  std::unordered_map<uint64_t, std::array<Table, 2>> tables_;
  uint64_t tablesBuilt_ = 0;
  uint64_t frame_ = 0;
  GLuint surfacePrograms_[2] = {0, 0};  // unfogged, fogged
  GLuint capturePrograms_[2] = {0, 0};  // a slab's fragments into per-pixel lists
  GLuint sortProgram_ = 0;              // and composited from them nearest first
  GLuint surfaceMarkProgram_ = 0;
  GLuint flushProgram_ = 0, flushAllProgram_ = 0;
  GLuint framebuffer_ = 0, vertexArray_ = 0, vertexBuffer_ = 0, indexBuffer_ = 0;
  GLuint rectangleArray_ = 0, rectangleBuffer_ = 0, emptyArray_ = 0;
  GLuint layerImage_ = 0, markTexture_ = 0, markFramebuffer_ = 0;
  glm::ivec3 layerSize_{0};
  // The opaque surfaces' ray distances, read while projections overwrite them.
  GLuint distanceCopy_ = 0, projectionFramebuffer_ = 0;
  glm::ivec2 distanceSize_{0};
};

}  // namespace volscene::gl
