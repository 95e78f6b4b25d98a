#pragma once

// The world built around a volume file opened directly (`volscene view scan.nii.gz`).

#include <glm/glm.hpp>
#include <string>

#include "parser/parser.h"
#include "runtime/volume_cache.h"
#include "runtime/volume_data.h"

namespace volscene {

/// True when `path` names a volume rather than a world: a folder (a DICOM series), or a
/// file whose extension is a volume format's (.nrrd .nhdr .mha .mhd .nii .nii.gz .hdr .img
/// .raw .vti .vtk .dcm, DICOMDIR).
bool isVolumePath(const std::string& path);

/// The default classification range of a volume opened directly: its 1st and 99.5th
/// percentiles (of at most 2^20 voxels sampled evenly), so that a few outliers (metal in
/// a CT, a hot spot) do not flatten the ramp; min..max where those two coincide.
glm::dvec2 robustValueRange(const VolumeData& volume);

/// The VRML97 world that shows `volume` as a user opening its file would want it: the
/// Volume (url `url`) in its physical size and orientation, centred at the origin;
/// classified by a grey ramp from transparent black at the 1st percentile to half
/// opacity white at the 99.5th (reached over a quarter of the box's thinnest side); EXAMINE
/// navigation with a headlight; a Viewpoint on +z whose view holds the box's bounding sphere.
std::string volumeWorldText(const VolumeData& volume, const std::string& url,
                            const std::string& title);

/// Reads the volume at `path` through `cache` and parses its world (volumeWorldText) as if
/// it were the file `worldPath` (empty: `path` with `.wrl` added), so the Volume's url is
/// relative to that file's folder. A volume that cannot be read gives an empty world with
/// the read's error in its diagnostics.
ParseResult openVolumeAsWorld(const std::string& path, VolumeCache& cache,
                              const std::string& worldPath = {}, const ParseOptions& options = {});

}  // namespace volscene
