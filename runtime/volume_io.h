#pragma once

// Volume file readers (SPEC §4). One call reads any supported format, chosen by content
// and then by extension. Physical conventions of VolumeData::indexToPhysical differ by
// format family, exactly as each file states them:
//   NRRD       space directions / space origin in the file's own `space` (often LPS);
//              without them, `spacings` on the index axes
//   MetaImage  TransformMatrix columns (one per index axis) and Offset, ITK's LPS
//   NIfTI-1/2  sform (sform_code > 0) else qform (qform_code > 0), RAS+; neither: pixdim
//   Analyze    pixdim on the index axes, origin 0
//   raw        unit spacing on the index axes
// The renderer uses only VolumeData::indexToLocal(), which centres the box at the origin,
// so the conventions only matter when comparing files of one family.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "parser/diagnostics.h"
#include "runtime/volume_data.h"

namespace volscene {

/// Limits for reading one volume file.
struct VolumeReadOptions {
  /// The most voxel bytes (and decompressed bytes) one read may produce; a header that
  /// claims more is rejected before anything is allocated.
  uint64_t maxBytes = uint64_t{8} << 30;
  /// Called from the reading thread with the share of the read done (0..1): bytes read,
  /// decompressed or parsed over the bytes the volume needs; 1 when the volume is complete.
  /// Rising, and called at most about 500 times per read.
  std::function<void(double)> progress;
};

/// The volume read, or the error (naming the file, the field and the numbers) that
/// stopped it.
struct VolumeReadResult {
  std::shared_ptr<const VolumeData> volume;
  std::optional<Diagnostic> error;
  /// Problems that did not stop the read (a DICOM series with a missing slice, say).
  std::vector<Diagnostic> warnings;

  explicit operator bool() const { return volume != nullptr; }
};

/// Reads a NRRD, MetaImage, Analyze, NIfTI-1/2 or shape-named raw file.
VolumeReadResult readVolume(const std::string& path, const VolumeReadOptions& options = {});

/// Reads a headerless little-endian raw file of the given dims and type (the Volume node's
/// `size` case, or a raw file whose name does not carry its shape).
VolumeReadResult readRawVolume(const std::string& path, glm::ivec3 dims, VoxelType type,
                               const VolumeReadOptions& options = {});

/// Reads a volume from bytes in memory; `name` (its extension) helps choose the format.
/// Never touches the file system: a header naming a detached data file is an error after
/// its header has been checked. For tests and fuzzing.
VolumeReadResult readVolumeFromMemory(std::span<const std::byte> bytes, const std::string& name,
                                      const VolumeReadOptions& options = {});

/// Parses `name_XxYxZ_type.raw` (SPEC §4); false when the name does not have that form.
bool parseRawVolumeName(const std::string& path, glm::ivec3& dims, VoxelType& type);

/// One line for `volscene check`: format, dims, type, spacing and value range.
std::string describeVolume(const VolumeData& volume);

}  // namespace volscene
