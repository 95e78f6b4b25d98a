#include "runtime/volume_data.h"

#include <cstring>

namespace volscene {

size_t voxelSize(VoxelType type) {
  switch (type) {
    case VoxelType::uint8:
    case VoxelType::int8: return 1;
    case VoxelType::uint16:
    case VoxelType::int16: return 2;
    case VoxelType::uint32:
    case VoxelType::int32:
    case VoxelType::float32: return 4;
    case VoxelType::float64: return 8;
  }
  return 1;
}

std::string_view voxelTypeName(VoxelType type) {
  switch (type) {
    case VoxelType::uint8: return "uint8";
    case VoxelType::int8: return "int8";
    case VoxelType::uint16: return "uint16";
    case VoxelType::int16: return "int16";
    case VoxelType::uint32: return "uint32";
    case VoxelType::int32: return "int32";
    case VoxelType::float32: return "float32";
    case VoxelType::float64: return "float64";
  }
  return "uint8";
}

namespace {

class OwnedVoxels final : public VoxelBuffer {
public:
  explicit OwnedVoxels(std::vector<std::byte> bytes) : bytes_(std::move(bytes)) {}
  const std::byte* data() const override { return bytes_.data(); }
  size_t size() const override { return bytes_.size(); }

private:
  std::vector<std::byte> bytes_;
};

template <class T>
double load(const std::byte* at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  return static_cast<double>(v);
}
}  // namespace

std::shared_ptr<const VoxelBuffer> makeOwnedVoxels(std::vector<std::byte> bytes) {
  return std::make_shared<OwnedVoxels>(std::move(bytes));
}

double VolumeData::value(int i, int j, int k) const {
  size_t index = (static_cast<size_t>(k) * static_cast<size_t>(dims.y) + static_cast<size_t>(j)) *
                     static_cast<size_t>(dims.x) +
                 static_cast<size_t>(i);
  const std::byte* at = voxels->data() + index * voxelSize(type);
  double stored = 0.0;
  switch (type) {
    case VoxelType::uint8: stored = load<uint8_t>(at); break;
    case VoxelType::int8: stored = load<int8_t>(at); break;
    case VoxelType::uint16: stored = load<uint16_t>(at); break;
    case VoxelType::int16: stored = load<int16_t>(at); break;
    case VoxelType::uint32: stored = load<uint32_t>(at); break;
    case VoxelType::int32: stored = load<int32_t>(at); break;
    case VoxelType::float32: stored = load<float>(at); break;
    case VoxelType::float64: stored = load<double>(at); break;
  }
  return stored * valueScale + valueOffset;
}

glm::dmat4 VolumeData::indexToLocal() const {
  // The box spans voxel corners -0.5 .. dims-0.5 in index space; its centre goes to 0.
  glm::dvec3 centreIndex = glm::dvec3(dims) * 0.5 - 0.5;
  glm::dmat4 local = indexToPhysical;
  local[3] = glm::dvec4(0.0, 0.0, 0.0, 1.0);
  glm::dvec4 centre = local * glm::dvec4(centreIndex, 1.0);
  local[3] = glm::dvec4(-glm::dvec3(centre), 1.0);
  return local;
}

}  // namespace volscene
