#pragma once

// The X3D render styles the GL ray caster evaluates, flattened for its style buffer.

#include <optional>
#include <vector>

#include "runtime/render_list.h"

namespace volscene::gl {

/// A VolumeData's styles as the ray caster draws them.
struct RaycastStyle {
  /// Three vec4 per operation (see volumeStyleSource in gl_shaders.cpp), Composed flattened
  /// in order, disabled styles left out.
  std::vector<glm::vec4> ops;
  /// ProjectionVolumeStyle: 0 none, 1 MAX, 2 MIN, 3 AVERAGE.
  int projection = 0;
  float intensityThreshold = 0.0f;
};

/// The ray caster's form of a styling; nullopt when it needs what only `reference` draws
/// (Blended, an opacity map after the first operation, SegmentedVolumeData,
/// IsoSurfaceVolumeData).
std::optional<RaycastStyle> raycastStyle(const VolumeStyling& styling);

}  // namespace volscene::gl
