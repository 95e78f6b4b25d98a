#pragma once

// The X3D render styles the GL ray caster evaluates, flattened for its style buffer.

#include <optional>
#include <vector>

#include "runtime/render_list.h"

namespace volscene::gl {

/// A VolumeData's styles as ray caster operations, three vec4 each (see volumeStyleSource in
/// gl_shaders.cpp), Composed flattened in order and disabled styles left out; nullopt when
/// the styling needs what only `reference` draws (Projection, Blended, an opacity map after
/// the first operation, SegmentedVolumeData, IsoSurfaceVolumeData).
std::optional<std::vector<glm::vec4>> raycastStyleOps(const VolumeStyling& styling);

}  // namespace volscene::gl
