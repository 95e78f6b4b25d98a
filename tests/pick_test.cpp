// Picking through World: the nearest surface or the first volume sample whose classified
// opacity reaches the threshold, clip regions applied, and the pointing sensors it drives.
// Answers are worked out from the volumes' analytic definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

// 32 voxels across a box 2 wide: the reference's (and the pick's) step is 2/32/8.
constexpr int kDims = 32;
constexpr float kStep = 2.0f / kDims / 8.0f;

class PickTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // 1 - distance from the centre, as uint8 0..255: with valueRange 0 255 and the default
    // grey ramp a sample's opacity is 1 - r.
    ASSERT_EQ(writeNrrd((dir_ / "sphere.nrrd").string(),
                        *generateVolume(GeneratedVolume::sphereDistance, glm::ivec3(kDims)), false),
              "");
    VolumeData constant;
    constant.dims = glm::ivec3(kDims);
    constant.spacing = glm::dvec3(2.0 / kDims);
    constant.indexToPhysical = glm::dmat4(2.0 / kDims);
    constant.indexToPhysical[3] = glm::dvec4(0, 0, 0, 1);
    constant.voxels =
        makeOwnedVoxels(std::vector<std::byte>(constant.voxelCount(), std::byte{100}));
    ASSERT_EQ(writeNrrd((dir_ / "constant.nrrd").string(), constant, false), "");
  }
  std::unique_ptr<World> load(const std::string& body) {
    const std::string path = (dir_ / "world.wrl").string();
    std::ofstream(path) << "#VRML V2.0 utf8\nViewpoint { position 0 0 6 fieldOfView 0.5 }\n"
                        << body;
    auto world = World::load(path);
    EXPECT_TRUE(world->ok()) << world->diagnostics().str();
    world->renderList({});
    return world;
  }

  TestDir dir_;
};

// The centre pixel of a 9 x 9 image looks down -z through the origin.
std::optional<PickResult> centre(World& world) {
  return world.pick(4, 4, 9, 9);
}

const std::string sphereShape =
    "Shape { geometry Volume { url \"sphere.nrrd\" valueRange 0 255 } }\n";
const std::string constantShape =
    "Shape { geometry Volume { url \"constant.nrrd\" valueRange 0 255 } }\n";

TEST_F(PickTest, ASphereDistanceVolumeIsHitWhereItsOpacityReachesTheThreshold) {
  auto world = load("DEF Ball " + sphereShape);
  world->pickOptions().opacityThreshold = 0.5f;  // 1 - r >= 0.5: the sphere r = 0.5
  auto hit = centre(*world);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->hit.kind, PickHit::Kind::volume);
  EXPECT_EQ(hit->name, "Ball");
  ASSERT_NE(hit->geometry, nullptr);
  EXPECT_EQ(hit->geometry->type().name, "Volume");
  EXPECT_NEAR(hit->hit.distance, 6.0f - 0.5f, kStep);
  EXPECT_NEAR(hit->hit.point.z, 0.5f, kStep);
  // The negative gradient of 1 - r points out of the sphere.
  EXPECT_GT(hit->hit.normal.z, 0.99f);

  // Off the axis the ray meets the sphere r = 0.3 at z = sqrt(0.09 - x² - y²).
  world->pickOptions().opacityThreshold = 0.7f;
  RenderList list = world->renderList({});
  auto direct =
      RayPicker(list).pick({{0.2, 0.1, 6.0}, {0.0, 0.0, -1.0}}, 0.0, 100.0, world->pickOptions());
  ASSERT_TRUE(direct);
  EXPECT_NEAR(direct->point.z, std::sqrt(0.09f - 0.04f - 0.01f), kStep);
  const glm::vec3 outward = glm::normalize(direct->point);
  EXPECT_GT(glm::dot(direct->normal, outward), 0.99f);

  // Nothing reaches opacity 1.01; a threshold of 0 takes the box face.
  world->pickOptions().opacityThreshold = 1.01f;
  EXPECT_FALSE(centre(*world));
  world->pickOptions().opacityThreshold = 0.0f;
  hit = centre(*world);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->hit.distance, 5.0f, 1e-4f);
}

TEST_F(PickTest, AConstantBoxIsHitAtItsFaceUnlessItIsTooFaint) {
  // Value 100/255: opacity 0.39 everywhere in the box |x|, |y|, |z| <= 1.
  auto world = load(constantShape);
  auto hit = centre(*world);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->hit.distance, 5.0f, 1e-4f);
  // No gradient inside a constant volume: the normal faces back along the ray.
  EXPECT_NEAR(hit->hit.normal.z, 1.0f, 1e-5f);
  world->pickOptions().opacityThreshold = 0.4f;
  EXPECT_FALSE(centre(*world));
  // Beside the box there is nothing.
  world->pickOptions().opacityThreshold = 0.1f;
  EXPECT_FALSE(world->pick(0, 0, 9, 9));
}

TEST_F(PickTest, ClippedAwayPartsAreNotPicked) {
  // Inside a slab |z| <= 0.5 the constant box is kept: the hit moves from z = 1 to 0.5.
  auto slab = load("Clip { clipGeometry Shape { geometry Box { size 4 4 1 } } children " +
                   constantShape + "}");
  auto hit = centre(*slab);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->hit.distance, 5.5f, 1e-4f);
  EXPECT_NEAR(hit->hit.point.z, 0.5f, 1e-4f);

  // Outside a tunnel along z the centre ray finds nothing (the small box in the tunnel is
  // clipped away too); beside the tunnel, the face.
  auto tunnel = load(
      "Clip { mode \"outside\" clipGeometry Shape { geometry Box { size 0.5 0.5 4 } } children [" +
      constantShape + "Shape { geometry Box { size 0.2 0.2 0.2 } } ] }");
  EXPECT_FALSE(centre(*tunnel));
  RenderList list = tunnel->renderList({});
  auto beside = RayPicker(list).pick({{0.6, 0.0, 6.0}, {0.0, 0.0, -1.0}}, 0.0, 100.0);
  ASSERT_TRUE(beside);
  EXPECT_EQ(beside->kind, PickHit::Kind::volume);
  EXPECT_NEAR(beside->distance, 5.0f, 1e-4f);
}

TEST_F(PickTest, TheNearerOfATranslucentSurfaceAndAVolumeIsPicked) {
  const std::string glass =
      "DEF Glass Transform { translation 0 0 %Z children Shape {"
      " appearance Appearance { material Material { transparency 0.8 } }"
      " geometry Box { size 1 1 0.01 } } }\n";
  auto withGlassAt = [&](const std::string& z) {
    std::string text = glass;
    text.replace(text.find("%Z"), 2, z);
    return load(text + "DEF Fog " + constantShape);
  };
  // In front of the volume the translucent box is hit at its front face z = 2.005.
  auto front = withGlassAt("2");
  auto hit = centre(*front);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->hit.kind, PickHit::Kind::surface);
  ASSERT_NE(hit->node, nullptr);
  EXPECT_EQ(hit->node->type().name, "Shape");
  EXPECT_NEAR(hit->hit.distance, 6.0f - 2.005f, 1e-4f);
  EXPECT_NEAR(hit->hit.normal.z, 1.0f, 1e-5f);
  // Inside the volume it is behind the volume's first sample.
  auto inside = withGlassAt("0");
  hit = centre(*inside);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->hit.kind, PickHit::Kind::volume);
  EXPECT_EQ(hit->name, "Fog");
  EXPECT_NEAR(hit->hit.distance, 5.0f, 1e-4f);
}

TEST_F(PickTest, ATouchSensorOverAVolumeReportsTheHit) {
  auto world = load(R"(DEF Moved Transform {}
Transform { translation 1 0 0 children Group { children [
  DEF Touch TouchSensor {}
  DEF Drag PlaneSensor {}
  )" + constantShape +
                    R"(] } }
ROUTE Drag.translation_changed TO Moved.set_translation)");
  world->setTime(0.5);
  auto at = [](float x, float y, bool down) {
    return PointerInput{glm::vec3(x, y, 6), glm::vec3(0, 0, -1), down};
  };
  world->pointer(at(1.3f, 0.2f, false));
  FieldRead over = world->readField("Touch", "isOver");
  ASSERT_TRUE(over.ok()) << over.error;
  EXPECT_EQ(std::get<bool>(over.value), true);
  // In the sensor's frame, on the volume's face z = 1.
  const glm::vec3 point = std::get<glm::vec3>(world->readField("Touch", "hitPoint_changed").value);
  EXPECT_NEAR(point.x, 0.3f, 1e-5f);
  EXPECT_NEAR(point.y, 0.2f, 1e-5f);
  EXPECT_NEAR(point.z, 1.0f, 1e-4f);
  const glm::vec3 normal =
      std::get<glm::vec3>(world->readField("Touch", "hitNormal_changed").value);
  EXPECT_NEAR(normal.z, 1.0f, 1e-5f);
  // A press and drag over the volume: the PlaneSensor moves in the plane of the first hit.
  world->pointer(at(1.3f, 0.2f, true));
  world->pointer(at(1.8f, 0.7f, true));
  const glm::vec3 moved = std::get<glm::vec3>(world->readField("Moved", "translation").value);
  EXPECT_NEAR(moved.x, 0.5f, 1e-4f);
  EXPECT_NEAR(moved.y, 0.5f, 1e-4f);
  EXPECT_NEAR(moved.z, 0.0f, 1e-4f);
  world->pointer(at(1.3f, 0.2f, false));
  EXPECT_EQ(std::get<double>(world->readField("Touch", "touchTime").value), 0.5);
  // Off the volume the sensor is not over anything it enables.
  world->pointer(at(3.0f, 0.0f, false));
  EXPECT_EQ(std::get<bool>(world->readField("Touch", "isOver").value), false);
}

// One mesh USEd under two Transforms: each instance is hit at its own place through the one
// BVH the cache builds for the mesh, and a frame that no longer draws it drops the BVH.
TEST(MeshBvhCache, InstancesOfOneMeshShareItsBvhAndUnusedOnesAreDropped) {
  auto world = World::parse(
      "#VRML V2.0 utf8\nViewpoint { position 0 0 6 fieldOfView 0.5 }\n"
      "DEF Left Transform { translation -0.5 0 0 children DEF Quad Shape {\n"
      "  geometry IndexedFaceSet { coord Coordinate { point [ -0.25 -0.25 0, 0.25 -0.25 0,\n"
      "    0.25 0.25 0, -0.25 0.25 0 ] } coordIndex [ 0 1 2 3 -1 ] } } }\n"
      "DEF Right Transform { translation 0.5 0 1 children USE Quad }\n",
      "instances.wrl");
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  world->renderList({});
  auto left = world->pick({-0.5f, 0.1f, 6.0f}, {0.0f, 0.0f, -1.0f});
  auto right = world->pick({0.5f, -0.1f, 6.0f}, {0.0f, 0.0f, -1.0f});
  auto between = world->pick({0.0f, 0.0f, 6.0f}, {0.0f, 0.0f, -1.0f});
  ASSERT_TRUE(left && right);
  EXPECT_FLOAT_EQ(left->hit.distance, 6.0f);
  EXPECT_FLOAT_EQ(right->hit.distance, 5.0f);
  EXPECT_NEAR(right->hit.point.x, 0.5f, 1e-6f);
  EXPECT_NEAR(right->hit.point.y, -0.1f, 1e-6f);
  EXPECT_FALSE(between);

  MeshBvhCache cache;
  RenderList list = world->renderList({});
  ASSERT_EQ(list.surfaces.size(), 2u);
  ASSERT_EQ(list.surfaces[0].mesh, list.surfaces[1].mesh);
  RayPicker picker(list, &cache);
  EXPECT_TRUE(picker.pick({{0.5, 0.0, 6.0}, {0.0, 0.0, -1.0}}, 0.0, 100.0));
  EXPECT_TRUE(picker.pick({{-0.5, 0.0, 6.0}, {0.0, 0.0, -1.0}}, 0.0, 100.0));
  EXPECT_EQ(cache.size(), 1u);
  cache.keepOnly({list.surfaces[0].mesh.get()});
  EXPECT_EQ(cache.size(), 1u);
  cache.keepOnly({});
  EXPECT_EQ(cache.size(), 0u);
}

}  // namespace
}  // namespace volscene
