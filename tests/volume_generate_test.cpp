#include "runtime/volume_generate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace volscene {
namespace {

// With odd dims, the middle voxel's centre sits exactly at the origin of [-1, 1]³.
constexpr int odd = 33;
constexpr int middle = odd / 2;

uint8_t expected(double v) {
  return static_cast<uint8_t>(std::lround(255.0 * v));
}

TEST(GenerateVolume, SheppLoganCentreIsSkullMinusBrainPlusNothing) {
  auto volume = generateVolume(GeneratedVolume::sheppLogan, glm::ivec3(odd));
  // At the origin only the two outer ellipsoids overlap: 1 - 0.8.
  EXPECT_EQ(volume->value(middle, middle, middle), expected(0.2));
  EXPECT_EQ(volume->value(0, 0, 0), 0.0);  // a corner is outside the head
  EXPECT_EQ(volume->valueRange.x, 0.0);
}

TEST(GenerateVolume, MarschnerLobbMatchesItsFormulaAtTheOrigin) {
  auto volume = generateVolume(GeneratedVolume::marschnerLobb, glm::ivec3(odd));
  // r = 0 and z = 0: (1 - 0 + 0.25 (1 + cos(12π))) / 2.5 = 0.6.
  EXPECT_EQ(volume->value(middle, middle, middle), expected(0.6));
}

TEST(GenerateVolume, SphereDistanceFallsLinearly) {
  auto volume = generateVolume(GeneratedVolume::sphereDistance, glm::ivec3(odd));
  EXPECT_EQ(volume->value(middle, middle, middle), 255.0);
  double x = -1.0 + (middle + 8 + 0.5) * 2.0 / odd;
  EXPECT_EQ(volume->value(middle + 8, middle, middle), expected(1.0 - x));
}

TEST(GenerateVolume, EngineBlockHasSolidMaterialAndEmptyBores) {
  auto volume = generateVolume(GeneratedVolume::engineBlock, glm::ivec3(65, 65, 65));
  // The middle bore runs along y through the centre; material sits between the bores.
  EXPECT_EQ(volume->value(32, 32, 32), 0.0);
  int between = static_cast<int>((0.225 + 1.0) / (2.0 / 65));
  EXPECT_EQ(volume->value(between, 32, 32), 255.0);
  EXPECT_EQ(volume->valueRange, glm::dvec2(0.0, 255.0));
}

TEST(GenerateVolume, BoxIsCentredAndCubic) {
  auto volume = generateVolume(GeneratedVolume::blobs, glm::ivec3(40, 20, 10));
  EXPECT_DOUBLE_EQ(volume->spacing.x, 2.0 / 40);
  glm::dvec4 firstCorner = volume->indexToLocal() * glm::dvec4(-0.5, -0.5, -0.5, 1.0);
  EXPECT_NEAR(firstCorner.x, -1.0, 1e-12);
  EXPECT_NEAR(firstCorner.y, -0.5, 1e-12);
  EXPECT_NEAR(firstCorner.z, -0.25, 1e-12);
}

}  // namespace
}  // namespace volscene
