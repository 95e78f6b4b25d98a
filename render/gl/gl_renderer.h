#pragma once

// The OpenGL 4.5 core renderer: surfaces with VRML97 lighting and volumes by ray casting
// between depth-sorted translucent fragments (SPEC §5, §6 `raycast`), headless through
// OSMesa or EGL or in a GLFW window.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "parser/diagnostics.h"
#include "render/gl/gl_platform.h"
#include "render/image.h"
#include "runtime/render_list.h"

namespace volscene {

/// The GL rendering methods of SPEC §6.
enum class GlMethod : uint8_t { raycast, slices3d, slices2d };

/// How a frame is rendered.
struct GlRenderOptions {
  GlMethod method = GlMethod::raycast;
  /// Sample step in units of the smallest voxel spacing of the frame's volumes.
  float step = 1.0f;
  /// Pre-integrated classification (Engel et al.) instead of post-classification.
  bool preIntegrated = false;
  /// Bytes of voxel texture one volume may take (0: no limit but GL_MAX_3D_TEXTURE_SIZE);
  /// a volume over it is paged and only its pages that are non-empty under the current
  /// classification are uploaded.
  uint64_t textureBudget = 0;
  /// Bytes of GL objects the renderer's caches keep between frames (meshes, images, volume
  /// textures and page atlases, transfer and occupancy textures): after each frame the
  /// entries it did not use are released, least recently used first, until the rest fit
  /// (0: no limit). Entries unused for 120 frames are released whatever the budget.
  uint64_t cacheBudget = uint64_t{1} << 30;
};

/// A rendered frame: linear RGBA floats, rows from the top, composited over the
/// background; alpha is 1 where an opaque surface was hit, else 1 - the transmittance
/// that reaches the background.
struct GlImage {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;

  /// The pixel at column x, row y (0 = top).
  glm::vec4 at(int x, int y) const {
    const float* p =
        rgba.data() +
        (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 4;
    return {p[0], p[1], p[2], p[3]};
  }

  /// The colour as an opaque image, as the reference's is (it is already composited over
  /// the background).
  RgbaImage opaque() const;
};

/// Counts of GL uploads and of the per-pixel fragment storage, for tests and reports.
struct GlStats {
  uint64_t frames = 0;
  uint64_t meshUploads = 0;
  uint64_t textureUploads = 0;
  uint64_t volumeUploads = 0;
  /// Bytes of voxels uploaded, in whole volumes or pages.
  uint64_t volumeBytes = 0;
  /// Pages of paged volumes uploaded, and pages evicted to make room for others.
  uint64_t pageUploads = 0;
  uint64_t pageEvictions = 0;
  /// Bytes of the pages resident after the last frame, over all paged volumes (slots of
  /// (page + apron)³ texels).
  uint64_t residentPageBytes = 0;
  /// Bytes of GL objects the caches hold after the last frame (what cacheBudget bounds), and
  /// those together with the shared page-table and pre-integration textures.
  uint64_t cacheBytes = 0;
  uint64_t gpuBytesHeld = 0;
  uint64_t transferUploads = 0;
  /// Pre-integration tables built (ray casting's and the slicing methods').
  uint64_t preIntegrationTables = 0;
  uint64_t occupancyUpdates = 0;
  /// Uploads of the meshed clip shapes' mask atlas.
  uint64_t clipMaskUploads = 0;
  /// Translucent fragments captured in the last frame, and the node pool's capacity.
  uint64_t fragments = 0;
  uint64_t fragmentCapacity = 0;
  /// Frames whose fragment pool overflowed and was grown (the capture pass re-ran).
  uint64_t fragmentRetries = 0;
};

/// Renders render lists with one GL context; not thread-safe.
class GlRenderer {
 public:
  /// An off-screen renderer on a 4.5 core context of `platform` (OSMesa unless told);
  /// null with an error if refused.
  static std::unique_ptr<GlRenderer> createHeadless(
      int width, int height, Diagnostics& diagnostics,
      gl::HeadlessPlatform platform = gl::HeadlessPlatform::osmesa);
  /// A renderer in a GLFW window (shown or hidden); null with an error if no display.
  static std::unique_ptr<GlRenderer> createWindow(int width, int height, bool visible,
                                                  const std::string& title,
                                                  Diagnostics& diagnostics);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  /// Draws one frame and reads it back.
  GlImage render(const RenderList& list, const GlRenderOptions& options, Diagnostics& diagnostics);
  /// Draws one frame into the renderer's framebuffer without reading it back.
  void draw(const RenderList& list, const GlRenderOptions& options, Diagnostics& diagnostics);
  /// The last frame drawn.
  GlImage readBack();
  /// Copies the last frame to the platform's default framebuffer and swaps.
  void present();
  /// Changes the image size (and the window's or off-screen buffer's).
  bool resize(int width, int height);
  /// Changes the image size only, the window keeping its own: for viewers that show the
  /// frame in part of a window.
  bool resizeFrame(int width, int height);
  /// Copies the rectangle `from` (x, y from the bottom left, width, height) of the last
  /// frame into the rectangle `to` of framebuffer `target` (0: the window's), scaling
  /// linearly, without swapping: for viewers with several viewports.
  void blitInto(glm::ivec4 from, glm::ivec4 to, uint32_t target = 0);
  /// Blocks until the GL has finished the submitted work (for timing).
  void finish();

  int width() const;
  int height() const;
  const GlStats& stats() const;
  /// GL_VERSION and GL_RENDERER of the context.
  std::string glVersion() const;
  std::string glRenderer() const;
  gl::Platform& platform();

 private:
  struct Impl;
  explicit GlRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace volscene
