#include "runtime/isosurface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>

namespace volscene {
namespace {

// value = 1 − |p| over [-1, 1]³ sampled at n³ voxel centres, as float32.
std::shared_ptr<VolumeData> distanceField(int n) {
  auto volume = std::make_shared<VolumeData>();
  volume->dims = glm::ivec3(n);
  volume->type = VoxelType::float32;
  volume->spacing = glm::dvec3(2.0 / n);
  volume->indexToPhysical = glm::dmat4(2.0 / n);
  std::vector<std::byte> bytes(volume->voxelCount() * sizeof(float));
  size_t at = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        glm::dvec3 p = (glm::dvec3(i, j, k) + 0.5) * (2.0 / n) - 1.0;
        float v = static_cast<float>(1.0 - glm::length(p));
        std::memcpy(&bytes[at], &v, sizeof v);
        at += sizeof v;
      }
  volume->voxels = makeOwnedVoxels(std::move(bytes));
  volume->valueRange = {-1.0, 1.0};
  return volume;
}

IsoSurfaceParameters sphereParameters(const VolumeData& volume, int step) {
  IsoSurfaceParameters p;
  p.valueRange = {0.0f, 1.0f};  // values used as they are: the iso-value is a distance
  p.value = 0.5f;
  p.step = step;
  p.indexToLocal = glm::mat4(volume.indexToLocal());
  return p;
}

double area(const Mesh& mesh) {
  double sum = 0.0;
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    glm::dvec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
               c = mesh.positions[mesh.indices[t + 2]];
    sum += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  return sum;
}

// Every directed edge appears once and its reverse once: closed, and consistently wound.
void expectWatertight(const Mesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < mesh.indices.size(); t += 3)
    for (int e = 0; e < 3; ++e) ++directed[{mesh.indices[t + e], mesh.indices[t + (e + 1) % 3]}];
  size_t bad = 0;
  for (const auto& [edge, count] : directed)
    if (count != 1 || !directed.count({edge.second, edge.first})) ++bad;
  EXPECT_EQ(bad, 0u) << "of " << directed.size() << " directed edges";
}

TEST(IsoSurface, SphereOfADistanceFieldIsWatertightWithTheRightArea) {
  auto volume = distanceField(64);
  Mesh mesh = extractIsoSurface(*volume, sphereParameters(*volume, 1));
  ASSERT_GT(mesh.indices.size(), 1000u);
  expectWatertight(mesh);
  const double expected = 4.0 * std::numbers::pi * 0.25;
  EXPECT_NEAR(area(mesh) / expected, 1.0, 0.01);
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    EXPECT_NEAR(glm::length(mesh.positions[v]), 0.5f, 0.01f);
    EXPECT_GT(glm::dot(mesh.normals[v], mesh.positions[v]), 0.0f);  // outward
  }
}

TEST(IsoSurface, FacesWindCounterClockwiseSeenFromOutside) {
  auto volume = distanceField(24);
  Mesh mesh = extractIsoSurface(*volume, sphereParameters(*volume, 1));
  size_t inward = 0;
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    glm::vec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
              c = mesh.positions[mesh.indices[t + 2]];
    if (glm::dot(glm::cross(b - a, c - a), a + b + c) <= 0.0f) ++inward;
  }
  EXPECT_EQ(inward, 0u);
}

TEST(IsoSurface, CoarserStepsStayClosedWithFewerTriangles) {
  auto volume = distanceField(64);
  Mesh fine = extractIsoSurface(*volume, sphereParameters(*volume, 1));
  Mesh coarse = extractIsoSurface(*volume, sphereParameters(*volume, 4));
  expectWatertight(coarse);
  EXPECT_LT(coarse.indices.size() * 8, fine.indices.size());
  EXPECT_NEAR(area(coarse) / (std::numbers::pi), 1.0, 0.05);
}

TEST(IsoSurface, NothingCrossesGivesAnEmptyMesh) {
  auto volume = distanceField(8);
  IsoSurfaceParameters p = sphereParameters(*volume, 1);
  p.value = 5.0f;
  EXPECT_TRUE(extractIsoSurface(*volume, p).indices.empty());
  VolumeData truncated = *volume;
  truncated.voxels = makeOwnedVoxels(std::vector<std::byte>(16));
  EXPECT_TRUE(extractIsoSurface(truncated, sphereParameters(*volume, 1)).indices.empty());
}

}  // namespace
}  // namespace volscene
