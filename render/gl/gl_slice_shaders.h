#pragma once

// GLSL sources of the slicing methods (gl_slices.cpp).

#include <string>

namespace volscene::gl {

/// The X3D render styles (gl_styles.h) a frame's slices apply, as RaycastVariant has them:
/// whether some volume is styled, is an IsoSurfaceVolumeData, has a ProjectionVolumeStyle,
/// and the frame's style volumes, opacity maps and Blended weight tables.
struct SliceStyles {
  bool styled = false;
  bool iso = false;
  bool projected = false;
  int volumes = 0;
  bool maps = false;
  int tables = 0;
};

/// What a slice shader is specialised for: the frame's volume count, pre-integration, paged
/// volumes, `perspective FALSE` volumes, fog, `layers`: the most members of one `sorted`
/// MultiVolume group (0: none), which composite whole, nearest first (SPEC §2), and styles.
struct SliceVariant {
  int volumeCount = 0;
  bool preIntegrated = false;
  bool paged = false;
  bool parallel = false;
  int layers = 0;
  /// Samples fogged by their distance (gl_fog.h).
  bool fog = false;
  SliceStyles styles;

  /// A key that tells variants apart.
  int key() const {
    return volumeCount | (preIntegrated ? 256 : 0) | (paged ? 512 : 0) | (parallel ? 1024 : 0) |
           (fog ? 2048 : 0) | (styles.styled ? 4096 : 0) | (styles.iso ? 8192 : 0) |
           (styles.maps ? 16384 : 0) | (styles.projected ? 32768 : 0) | (layers << 16) |
           (styles.volumes << 20) | (styles.tables << 24);
  }
};

/// Slice proxy vertex shader: positions in NDC, each vertex carrying its slice's interval.
std::string sliceVertexShader();
/// One slice: per volume, one classified sample with the path length of the line it is
/// sampled along (the pixel's ray, or the parallel one of a `perspective FALSE` volume)
/// through the slice's interval, composited as premultiplied colour and opacity;
/// pre-integrated, the segment is looked up by its front and back values in a table per
/// volume. Texture units from 2: voxels, transfer functions, brick occupancy,
/// pre-integration tables, page tables, one per volume each. With sorted layers, the layers
/// of the current interval between box faces are kept in the layer image (image unit 1) and
/// flushed behind what lies in front at each face. With fog, each sample is fogged by its
/// distance (gl_fog.h). Styled, each post-classified sample takes its volume's X3D styles and
/// an iso-surface crossed in the slice's interval is a fragment in front of it, with ray
/// casting's GLSL (volumeStyleShader) on the same style buffers and units.
std::string sliceFragmentShader(const SliceVariant& variant);
/// ProjectionVolumeStyle before the slices, as raycast draws it: per pixel, the nearest
/// projection of a projected volume in front of the opaque surface (its ray distance on
/// unit 1) is an opaque fragment: its colour, ray distance and depth (outputs 0, 1 and the
/// depth buffer) replace the opaque surface's, so that the slices and translucent surfaces
/// end there. Projected volumes are not sliced. The texture units of sliceFragmentShader.
std::string sliceProjectionFragmentShader(const SliceVariant& variant);
/// Vertex shader of the `slice k` rectangles: world positions with their volume's index,
/// clipped to the slab uniforms slabAxis, slabBounds, slabOrigin.
std::string sliceRectangleVertexShader();
/// A `slice k` rectangle's fragments: classified at the fragment, opacity over one voxel, as
/// premultiplied colour (fogged with the variant's fog); `mark` writes 1 where a fragment lies
/// instead (for the flushes of sorted layers).
std::string sliceRectangleFragmentShader(const SliceVariant& variant, bool mark);
/// Translucent surface fragments as premultiplied colour, for "over" blending; `mark` writes
/// 1 where a fragment lies instead; `fog`: fogged.
std::string slabSurfaceFragmentShader(bool mark, bool fog);
/// Full-screen pass that composites the sorted layers of the current interval over the
/// output and clears them, where the mark texture (unit 1) is set, or everywhere when
/// `everywhere`.
std::string layerFlushFragmentShader(bool everywhere);
/// The full-screen pass that composites a slab's captured translucent fragments per pixel,
/// nearest first (over the fullscreen vertex shader).
std::string slabSortFragmentShader();

}  // namespace volscene::gl
