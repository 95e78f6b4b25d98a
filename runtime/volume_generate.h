#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/volume_data.h"

namespace volscene {

/// The procedural volumes volscene makes for its example worlds, benchmarks and tests.
enum class GeneratedVolume {
  sheppLogan,     ///< the 3D Shepp–Logan head phantom (Kak & Slaney ellipsoids, Toft's contrast)
  engineBlock,    ///< a block with bores and a boss: a CSG of boxes and cylinders, anti-aliased
  marschnerLobb,  ///< Marschner & Lobb's test signal (fM = 6, α = 0.25): dense, high frequency
  blobs,          ///< a few Gaussian blobs in empty space: sparse, for empty-space skipping
  sphereDistance, ///< 1 − distance from the centre (box half-width = 1): iso-surfaces are spheres
};

/// All generated volumes with their command-line names.
const std::vector<std::pair<std::string_view, GeneratedVolume>>& generatedVolumeNames();
std::optional<GeneratedVolume> generatedVolumeFromName(std::string_view name);

/// Samples `kind` at the voxel centres of a dims grid spanning [-1, 1] along its longest
/// axis (cubic voxels of spacing 2/max(dims)), as uint8 scaled to 0..255.
std::shared_ptr<VolumeData> generateVolume(GeneratedVolume kind, glm::ivec3 dims);

}  // namespace volscene
