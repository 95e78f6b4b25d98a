#pragma once

#include <string>

#include "runtime/volume_data.h"

namespace volscene {

/// Writes `volume` as an attached NRRD file (raw, or gzip when `compress`), with its
/// space directions and origin; returns an error message, empty on success.
std::string writeNrrd(const std::string& path, const VolumeData& volume, bool compress);

}  // namespace volscene
