#pragma once

// The X3D render styles the GL ray caster evaluates, flattened for its style buffers.
//
// A style is a run of operations, three vec4 each (see volumeStyleSource in gl_shaders.cpp):
//
//   kind  p (x kind, yzw)                 a                         b
//   1     boundary   kgc kgs kge          -                         -
//   2     silhouette ksc kss kse          -                         -
//   3     edge       cos(threshold)       edgeColor                 -
//   4     toneMapped -                    coolColor                 warmColor
//   5     cartoon    colorSteps           orthogonalColor           parallelColor
//   6     shaded     ambient shininess 1-t specularColor            emissiveColor
//   7     blended    weightFunction1 2, n weightConstant1 2, volume weight tables 1 2 or -1
//                                                                       (n inner ops follow)
//   8     opacityMap map row              -                         -
//
// Indices inside operations (a blended op's volume and tables, an opacity map's row) and in entries
// are relative to one RaycastStyle; appendStyle() moves them to the frame's tables.

#include <memory>
#include <optional>
#include <vector>

#include "runtime/render_list.h"

namespace volscene::gl {

/// A volume a style samples besides the styled one: a Blended style's second volume, or a
/// SegmentedVolumeData's identifiers, with the value range mapped to [0, 1] (identifiers: 0 1,
/// their values themselves).
struct StyleVolume {
  std::shared_ptr<const VolumeData> data;
  glm::vec2 range{0.0f, 1.0f};
};

/// A volume data node's styles as the ray caster draws them.
struct RaycastStyle {
  /// The operations; Composed flattened in order, disabled styles left out.
  std::vector<glm::vec4> ops;
  /// ProjectionVolumeStyle: 0 none, 1 MAX, 2 MIN, 3 AVERAGE.
  int projection = 0;
  float intensityThreshold = 0.0f;
  /// The VolumeData's own style: its operations are all of `ops`.
  VolumeStyling::Data data = VolumeStyling::Data::volume;
  /// segmented: one per segment identifier (first op, op count, 1 when enabled, 0);
  /// isoSurface: one per surface value (first op, op count, 1, the value's float bits).
  std::vector<glm::ivec4> entries;
  /// isoSurface: the gradient magnitude below which a crossing is not drawn.
  float surfaceTolerance = 0.0f;
  /// segmented: the identifiers' index in `volumes`, -1 when every voxel is segment 0.
  int segmentVolume = -1;
  std::vector<StyleVolume> volumes;
  /// The opacity maps' transfer functions, one per opacityMap operation.
  std::vector<TransferFunction> maps;
  /// Blended TABLE weight functions' images, looked up at (opacity 1, opacity 2).
  std::vector<std::shared_ptr<const TextureImage>> tables;
  /// True where a sample the transfer function leaves empty may gain opacity (an opacity map
  /// or a Blended second volume), so no brick may be skipped as empty.
  bool opacityAnywhere = false;
};

/// The ray caster's form of a styling; nullopt when it needs what only `reference` draws (a
/// Blended style inside a Blended one, or a TABLE weight image short of its texels).
std::optional<RaycastStyle> raycastStyle(const VolumeStyling& styling);

/// The frame's style tables, as the ray caster's buffers and textures hold them.
struct FrameStyles {
  std::vector<glm::vec4> ops;
  std::vector<glm::ivec4> entries;
  std::vector<StyleVolume> volumes;
  std::vector<TransferFunction> maps;
  std::vector<std::shared_ptr<const TextureImage>> tables;
};

/// Where one volume's style lies in the frame's tables.
struct StylePlacement {
  /// First op, op count, projection, intensityThreshold's float bits.
  glm::ivec4 range{0};
  /// x data (0 one style, 1 segmented, 2 iso-surfaces) + 16 with opacityAnywhere; y, z its
  /// first entry and entry count; w segmented: its identifiers' frame volume (-1 none),
  /// iso-surfaces: surfaceTolerance's float bits.
  glm::ivec4 set{0};
};

/// Appends `style` to the frame's tables, its indices moved to theirs.
StylePlacement appendStyle(const RaycastStyle& style, FrameStyles& frame);

}  // namespace volscene::gl
