#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace volscene {

/// The voxel types volscene keeps natively (no conversion to float on load).
enum class VoxelType : uint8_t { uint8, int8, uint16, int16, uint32, int32, float32, float64 };

/// Bytes per voxel.
size_t voxelSize(VoxelType type);

/// Returns `visit(T{})`, T the C++ type that stores `type`'s values: one switch for code
/// templated on the voxel type. Always inlined, with the visitor, so that a caller compiled
/// for wider vectors (the CPU ray caster's AVX2 clone) keeps them in its own registers.
template <class Visit>
inline __attribute__((always_inline)) decltype(auto) visitVoxelType(VoxelType type, Visit&& visit) {
  switch (type) {
    case VoxelType::uint8:
      return visit(uint8_t{});
    case VoxelType::int8:
      return visit(int8_t{});
    case VoxelType::uint16:
      return visit(uint16_t{});
    case VoxelType::int16:
      return visit(int16_t{});
    case VoxelType::uint32:
      return visit(uint32_t{});
    case VoxelType::int32:
      return visit(int32_t{});
    case VoxelType::float32:
      return visit(float{});
    case VoxelType::float64:
      return visit(double{});
  }
  return visit(uint8_t{});
}
/// "uint8", "int16", "float32", … as SPEC §4 names them.
std::string_view voxelTypeName(VoxelType type);

/// Read-only voxel bytes, either owned or memory-mapped from a file; immutable once made,
/// so volumes that share it (a url used twice, USEd nodes) never copy it.
class VoxelBuffer {
 public:
  virtual ~VoxelBuffer() = default;
  virtual const std::byte* data() const = 0;
  virtual size_t size() const = 0;
};

/// Voxel bytes held in memory (decompressed data, generated volumes, tests).
std::shared_ptr<const VoxelBuffer> makeOwnedVoxels(std::vector<std::byte> bytes);

/// One volume as read from a file: dims (x fastest), native voxel type and little-endian
/// host-order values, spacing, orientation and value range.
struct VolumeData {
  glm::ivec3 dims{0};
  VoxelType type = VoxelType::uint8;
  /// Distance between voxel centres along each index axis, positive.
  glm::dvec3 spacing{1.0};
  /// Maps a voxel index (i, j, k) to the file's physical space (NRRD space directions and
  /// origin, NIfTI sform/qform, MetaImage TransformMatrix/Offset); includes the spacing.
  glm::dmat4 indexToPhysical{1.0};
  /// value = stored * valueScale + valueOffset (NIfTI scl_slope/scl_inter); 1, 0 elsewhere.
  double valueScale = 1.0;
  double valueOffset = 0.0;
  /// Minimum and maximum of the scaled values.
  glm::dvec2 valueRange{0.0};
  /// "NRRD", "MetaImage", "Analyze", "NIfTI-1", "NIfTI-2", "raw".
  std::string format;
  /// The file the header was read from.
  std::string path;
  std::shared_ptr<const VoxelBuffer> voxels;

  size_t voxelCount() const {
    return static_cast<size_t>(dims.x) * static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  }
  /// The scaled value of voxel (i, j, k); indices must be inside dims.
  double value(int i, int j, int k) const;
  /// Maps a voxel index to volscene's local frame: the file's orientation and spacing,
  /// with the volume's box (voxel corners) centred at the origin (SPEC §4).
  glm::dmat4 indexToLocal() const;
};

}  // namespace volscene
