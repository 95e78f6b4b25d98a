#include "render/cpu/cpu_raycast.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <utility>

#include "render/cpu/reference.h"
#include "render/image.h"
#include "runtime/volume_generate.h"
#include "tests/analytic_scenes.h"

namespace volscene {
namespace {

// As GL raycast: 1/255, from the transfer table's 4096 entries and float arithmetic.
constexpr float kTolerance = 1.0f / 255.0f;
constexpr int kOdd = 33;  // the centre pixel's ray is the view axis

RgbaImage cast(const RenderList& list, int size, CpuRaycastOptions options = {},
               CpuRaycastCache* cache = nullptr) {
  if (options.threads == 0) options.threads = 2;
  return renderCpuRaycast(list, size, size, options, cache);
}

RenderList constantBoxScene(float degrees) {
  RenderList list;
  list.camera.fieldOfView = 0.5f;
  list.camera.orientation = glm::angleAxis(glm::radians(degrees), glm::vec3(0, 1, 0));
  list.camera.position = list.camera.orientation * glm::vec3(0, 0, 10);
  // Wide in x and y, 2 thick in z: at `degrees` the path is 2 / cos.
  list.volumes.push_back(
      constantBox({-3, -3, -1}, {3, 3, 1}, {0.9f, 0.5f, 0.2f}, 0.3f, 0.5f, {6, 6, 8}));
  return list;
}

TEST(CpuRaycastAnalytic, ConstantBoxGivesTheClosedFormIntegral) {
  glm::dvec3 color(0.9, 0.5, 0.2);
  double sigma = -std::log(1.0 - 0.3) / 0.5;
  for (bool perspective : {true, false})
    for (float degrees : {0.0f, 10.0f, 35.0f}) {
      RenderList list = constantBoxScene(degrees);
      list.volumes[0].perspective = perspective;
      glm::vec3 got(cast(list, kOdd).at(kOdd / 2, kOdd / 2));
      glm::dvec3 exact =
          color * (1.0 - std::exp(-sigma * 2.0 / std::cos(glm::radians(double(degrees)))));
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], exact[c], kTolerance) << degrees;
    }
}

TEST(CpuRaycastAnalytic, QuadInsideSplitsOrEndsTheIntegral) {
  for (float opacity : {0.5f, 1.0f}) {
    AnalyticCase scene = quadInsideConstantBox(opacity < 1.0f ? 0.1f : 0.3f, opacity);
    DepthImage depth;
    CpuRaycastOptions options;
    options.depth = &depth;
    SCOPED_TRACE(opacity);
    expectCentre(cast(scene.list, kOdd, options), depth, scene, kTolerance);
  }
}

/// A generated 64³ volume seen obliquely, its transfer function `below` opaque under
/// `edge` (0: most bricks are empty) and ramping up above it.
RenderList sparseScene(GeneratedVolume kind, float edge, float degrees, float below = 0.0f) {
  RenderList list;
  auto data = std::shared_ptr<const VolumeData>(generateVolume(kind, glm::ivec3(64)));
  VolumeInstance v;
  v.id = 1;
  v.data = data;
  v.indexToWorld = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f + 1.0f / 64)),
                              glm::vec3(2.0f / 64));
  v.valueRange = glm::vec2(data->valueRange);
  v.transfer.key = {0.0f, edge, std::min(edge + 0.05f, 1.0f), 1.0f};
  v.transfer.color = {glm::vec3(0.2f, 0.3f, 1.0f), glm::vec3(0.2f, 0.3f, 1.0f),
                      glm::vec3(1.0f, 0.6f, 0.2f), glm::vec3(1.0f)};
  v.transfer.opacity = {below, below, 0.4f, 0.9f};
  v.unitDistanceWorld = 0.1f;
  list.volumes.push_back(v);
  glm::quat turn = glm::angleAxis(glm::radians(degrees), glm::normalize(glm::vec3(0.3f, 1, 0.1f)));
  list.camera.orientation = turn;
  list.camera.position = turn * glm::vec3(0, 0, 4);
  return list;
}

// The brick walk and the lanes must not change which samples are taken: the reference's
// rule at the same step (1/8 of its own: one voxel) differs only by the table's entries,
// float arithmetic and the end of the ray below transmittance 1/1000.
TEST(CpuRaycastSampling, EmptyBricksAreJumpedWithoutLosingASample) {
  for (auto [kind, edge] :
       {std::pair{GeneratedVolume::blobs, 0.35f}, std::pair{GeneratedVolume::sheppLogan, 0.6f},
        std::pair{GeneratedVolume::marschnerLobb, 0.7f}})
    for (float degrees : {0.0f, 27.0f, 90.0f, 141.0f}) {
      RenderList list = sparseScene(kind, edge, degrees);
      ReferenceOptions sameStep;
      sameStep.step = 8.0f;
      sameStep.threads = 2;
      RgbaImage reference = renderReference(list, 80, 80, sameStep);
      double db = psnr(cast(list, 80), reference);
      // The same view with no empty space to jump.
      RenderList dense = sparseScene(kind, edge, degrees, 0.02f);
      double denseDb = psnr(cast(dense, 80), renderReference(dense, 80, 80, sameStep));
      std::printf("  volume %d at %.0f°: sparse %.1f dB, dense %.1f dB\n", static_cast<int>(kind),
                  static_cast<double>(degrees), db, denseDb);
      // Measured 68.7 to 88.9 dB; a sample lost at a brick face costs far more.
      EXPECT_GE(db, 64.0) << static_cast<int>(kind) << " at " << degrees << "°";
      EXPECT_GE(denseDb, 64.0) << static_cast<int>(kind) << " at " << degrees << "°";
    }
}

TEST(CpuRaycastSampling, SameImageOnOneAndManyThreads) {
  RenderList list = sparseScene(GeneratedVolume::blobs, 0.35f, 27.0f);
  list.surfaces.push_back(quad(0.6f, 0.1f, glm::vec4(0.1f, 0.8f, 0.3f, 0.5f)));
  CpuRaycastOptions one, many;
  one.threads = 1;
  many.threads = 5;
  RgbaImage a = cast(list, 64, one), b = cast(list, 64, many);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST(CpuRaycastCache, BrickRangesAreMadeOncePerVoxelBuffer) {
  RenderList list = sparseScene(GeneratedVolume::blobs, 0.35f, 27.0f);
  // A second instance of the same voxels (a USEd volume) elsewhere, with its own transfer
  // function: one set of ranges serves both.
  VolumeInstance used = list.volumes[0];
  used.id = 2;
  used.indexToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0, 0)) * used.indexToWorld;
  used.transfer.opacity = {0.0f, 0.0f, 0.2f, 0.5f};
  list.volumes.push_back(used);
  CpuRaycastCache cache;
  RgbaImage first = cast(list, 48, {}, &cache);
  EXPECT_EQ(cache.builds(), 1u);
  list.camera.position += glm::vec3(0.1f, 0, 0);
  cast(list, 48, {}, &cache);
  EXPECT_EQ(cache.builds(), 1u);
  // New voxels: their ranges are made, the old buffer's dropped with it.
  list.volumes[0].data = std::shared_ptr<const VolumeData>(
      generateVolume(GeneratedVolume::sheppLogan, glm::ivec3(64)));
  list.volumes.pop_back();
  cast(list, 48, {}, &cache);
  EXPECT_EQ(cache.builds(), 2u);
  EXPECT_FALSE(first.empty());
}

}  // namespace
}  // namespace volscene
