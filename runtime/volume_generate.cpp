#include "runtime/volume_generate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace volscene {
namespace {

constexpr double pi = std::numbers::pi;

// One ellipsoid of the 3D Shepp–Logan phantom: centre, semi-axes, rotation about z in
// degrees, and the density it adds.
struct Ellipsoid {
  glm::dvec3 centre, axes;
  double degrees, density;
};

// Kak & Slaney's ellipsoids with the densities of Toft's "modified" phantom, whose
// contrast is visible in 8 bits.
constexpr std::array<Ellipsoid, 10> sheppLoganEllipsoids = {{
    {{0.0, 0.0, 0.0}, {0.69, 0.92, 0.9}, 0.0, 1.0},
    {{0.0, 0.0, 0.0}, {0.6624, 0.874, 0.88}, 0.0, -0.8},
    {{-0.22, 0.0, -0.25}, {0.41, 0.16, 0.21}, 108.0, -0.2},
    {{0.22, 0.0, -0.25}, {0.31, 0.11, 0.22}, 72.0, -0.2},
    {{0.0, 0.35, -0.25}, {0.21, 0.25, 0.35}, 0.0, 0.1},
    {{0.0, 0.1, -0.25}, {0.046, 0.046, 0.046}, 0.0, 0.1},
    {{-0.08, -0.65, -0.25}, {0.046, 0.023, 0.02}, 0.0, 0.1},
    {{0.06, -0.65, -0.25}, {0.046, 0.023, 0.02}, 90.0, 0.1},
    {{0.06, -0.105, 0.625}, {0.056, 0.04, 0.1}, 90.0, 0.1},
    {{0.0, 0.1, 0.625}, {0.056, 0.056, 0.1}, 0.0, 0.1},
}};

double sheppLogan(glm::dvec3 p) {
  double sum = 0.0;
  for (const Ellipsoid& e : sheppLoganEllipsoids) {
    double a = e.degrees * pi / 180.0;
    glm::dvec3 d = p - e.centre;
    glm::dvec3 r(std::cos(a) * d.x + std::sin(a) * d.y, -std::sin(a) * d.x + std::cos(a) * d.y,
                 d.z);
    glm::dvec3 q = r / e.axes;
    if (glm::dot(q, q) <= 1.0) sum += e.density;
  }
  return std::clamp(sum, 0.0, 1.0);
}

double boxDistance(glm::dvec3 p, glm::dvec3 halfSize) {
  glm::dvec3 q = glm::abs(p) - halfSize;
  return glm::length(glm::max(q, 0.0)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
}

// A cylinder along y.
double cylinderDistance(glm::dvec3 p, double radius, double halfHeight) {
  glm::dvec2 d(glm::length(glm::dvec2(p.x, p.z)) - radius, std::abs(p.y) - halfHeight);
  return std::min(std::max(d.x, d.y), 0.0) + glm::length(glm::max(d, 0.0));
}

// Signed distance of the engine-block part: a block with three vertical bores, a boss on
// one side with its own bore, and a slot cut from the top.
double engineBlockDistance(glm::dvec3 p) {
  double block = boxDistance(p, {0.8, 0.45, 0.4});
  // The boss stands out of the front face (+z); swapping y and z lays the cylinder along z.
  double boss = cylinderDistance(glm::dvec3(p.x, p.z - 0.45, p.y), 0.2, 0.12);
  double part = std::min(block, boss);
  for (double x : {-0.45, 0.0, 0.45})
    part = std::max(part, -cylinderDistance(p - glm::dvec3(x, 0.0, 0.0), 0.17, 0.6));
  part = std::max(part, -cylinderDistance(glm::dvec3(p.x, p.z, p.y), 0.08, 0.7));
  part = std::max(part, -boxDistance(p - glm::dvec3(0.0, 0.45, 0.0), {0.7, 0.08, 0.05}));
  return part;
}

double marschnerLobb(glm::dvec3 p) {
  constexpr double fM = 6.0, alpha = 0.25;
  double r = std::sqrt(p.x * p.x + p.y * p.y);
  double rho = std::cos(2.0 * pi * fM * std::cos(pi * r / 2.0));
  return (1.0 - std::sin(pi * p.z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha));
}

double blobs(glm::dvec3 p) {
  constexpr std::array<glm::dvec4, 6> centres = {{
      {-0.5, -0.4, 0.3, 0.18},
      {0.45, 0.3, -0.2, 0.22},
      {0.1, -0.5, -0.5, 0.12},
      {-0.3, 0.5, -0.3, 0.15},
      {0.5, -0.35, 0.5, 0.1},
      {0.0, 0.05, 0.1, 0.25},
  }};
  double sum = 0.0;
  for (const glm::dvec4& c : centres) {
    glm::dvec3 d = p - glm::dvec3(c);
    sum += std::exp(-glm::dot(d, d) / (2.0 * c.w * c.w));
  }
  // Below a small threshold the field is exactly empty, so empty-space skipping has work.
  return sum < 0.02 ? 0.0 : std::min(sum, 1.0);
}

double sample(GeneratedVolume kind, glm::dvec3 p, double voxel) {
  switch (kind) {
    case GeneratedVolume::sheppLogan:
      return sheppLogan(p);
    case GeneratedVolume::engineBlock:
      // Anti-aliased over one voxel, so edges are smooth at any resolution.
      return std::clamp(0.5 - engineBlockDistance(p) / voxel, 0.0, 1.0);
    case GeneratedVolume::marschnerLobb:
      return marschnerLobb(p);
    case GeneratedVolume::blobs:
      return blobs(p);
    case GeneratedVolume::sphereDistance:
      return std::clamp(1.0 - glm::length(p), 0.0, 1.0);
  }
  return 0.0;
}

}  // namespace

const std::vector<std::pair<std::string_view, GeneratedVolume>>& generatedVolumeNames() {
  static const std::vector<std::pair<std::string_view, GeneratedVolume>> names = {
      {"shepp-logan", GeneratedVolume::sheppLogan},
      {"engine-block", GeneratedVolume::engineBlock},
      {"marschner-lobb", GeneratedVolume::marschnerLobb},
      {"blobs", GeneratedVolume::blobs},
      {"sphere-distance", GeneratedVolume::sphereDistance},
  };
  return names;
}

std::optional<GeneratedVolume> generatedVolumeFromName(std::string_view name) {
  for (const auto& [n, kind] : generatedVolumeNames())
    if (n == name) return kind;
  return std::nullopt;
}

std::shared_ptr<VolumeData> generateVolume(GeneratedVolume kind, glm::ivec3 dims) {
  auto volume = std::make_shared<VolumeData>();
  volume->dims = dims;
  volume->type = VoxelType::uint8;
  const double voxel = 2.0 / std::max({dims.x, dims.y, dims.z});
  volume->spacing = glm::dvec3(voxel);
  glm::dvec3 corner = -0.5 * voxel * glm::dvec3(dims);
  volume->indexToPhysical = glm::dmat4(voxel);
  volume->indexToPhysical[3] = glm::dvec4(corner + 0.5 * voxel, 1.0);
  volume->format = "generated";
  std::vector<std::byte> bytes(volume->voxelCount());
  uint8_t lo = 255, hi = 0;
  size_t at = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        glm::dvec3 p = corner + (glm::dvec3(i, j, k) + 0.5) * voxel;
        auto v = static_cast<uint8_t>(std::lround(255.0 * sample(kind, p, voxel)));
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        bytes[at++] = static_cast<std::byte>(v);
      }
  volume->valueRange = {lo, hi};
  volume->voxels = makeOwnedVoxels(std::move(bytes));
  return volume;
}

}  // namespace volscene
