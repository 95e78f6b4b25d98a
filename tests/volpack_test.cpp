// VolPack, where it is built, draws the same volume and classification as our methods.
#include <gtest/gtest.h>

#ifdef VOLSCENE_HAVE_VOLPACK

#include "render/cpu/reference.h"
#include "render/volpack/volpack_render.h"
#include "runtime/volume_data.h"
#include "runtime/volume_generate.h"

namespace volscene {
namespace {

RenderList blobList(glm::quat orientation) {
  RenderList list;
  VolumeInstance v;
  v.data = generateVolume(GeneratedVolume::blobs, glm::ivec3(48, 40, 32));
  v.indexToWorld = glm::mat4(v.data->indexToLocal());
  v.transfer.key = {0.0f, 0.1f, 0.5f, 1.0f};
  v.transfer.color = {glm::vec3(0), glm::vec3(0.2f, 0.4f, 1.0f), glm::vec3(1.0f, 0.6f, 0.2f),
                      glm::vec3(1.0f)};
  v.transfer.opacity = {0.0f, 0.05f, 0.4f, 0.9f};
  v.unitDistanceWorld = 0.1f;
  v.perspective = false;
  list.volumes.push_back(v);
  list.camera.position = orientation * glm::vec3(0.0f, 0.0f, 3.5f);
  list.camera.orientation = orientation;
  return list;
}

// The brightness-weighted mean pixel position.
glm::dvec2 centroid(const RgbaImage& image) {
  glm::dvec2 sum(0.0);
  double weight = 0.0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      double w = image.at(x, y).r + image.at(x, y).g + image.at(x, y).b;
      sum += w * glm::dvec2(x, y);
      weight += w;
    }
  return weight > 0 ? sum / weight : glm::dvec2(-1.0);
}

TEST(VolPack, DrawsTheVolumeWhereTheReferenceDoesAndCloseToIt) {
  for (glm::quat q : {glm::quat(1, 0, 0, 0),
                      glm::angleAxis(0.5f, glm::normalize(glm::vec3(-0.3f, 1.0f, 0.1f)))}) {
    RenderList list = blobList(q);
    VolpackRenderer volpack;
    VolpackImage image = volpack.render(list, 96, 80);
    ASSERT_EQ(image.error, "");
    RgbaImage reference = renderReference(list, 96, 80);
    glm::dvec2 a = centroid(image.image), b = centroid(reference);
    EXPECT_NEAR(a.x, b.x, 1.0);
    EXPECT_NEAR(a.y, b.y, 1.0);
    // Its base-plane image has the volume's resolution, warped up to the image's: edges
    // are softer than the reference's (measured 23.8 dB straight on, 25.4 dB turned).
    EXPECT_GT(psnr(image.image, reference), 20.0);
  }
}

// Two dense halves, blue nearer the eye (high k, +z) and red behind: the nearer one shows.
TEST(VolPack, CompositesTheSlicesNearestTheEyeFirst) {
  auto data = std::make_shared<VolumeData>();
  data->dims = glm::ivec3(16);
  data->spacing = glm::dvec3(0.125);
  data->indexToPhysical = glm::dmat4(0.125);
  data->indexToPhysical[3] = glm::dvec4(glm::dvec3(-0.9375), 1.0);
  std::vector<std::byte> bytes(data->voxelCount());
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::byte(i / (16 * 16) >= 8 ? 128 : 255);
  data->voxels = makeOwnedVoxels(std::move(bytes));
  data->valueRange = {128, 255};
  RenderList list = blobList(glm::quat(1, 0, 0, 0));
  VolumeInstance& v = list.volumes.front();
  v.data = data;
  v.indexToWorld = glm::mat4(data->indexToLocal());
  v.valueRange = {0.0f, 255.0f};
  v.transfer.key = {0.0f, 0.5f, 1.0f};
  v.transfer.color = {glm::vec3(0), glm::vec3(0, 0, 1), glm::vec3(1, 0, 0)};
  v.transfer.opacity = {0.0f, 0.9f, 0.9f};
  v.unitDistanceWorld = 0.125f;
  VolpackRenderer volpack;
  VolpackImage image = volpack.render(list, 32, 32);
  ASSERT_EQ(image.error, "");
  RgbaImage reference = renderReference(list, 32, 32);
  for (const RgbaImage* frame : {&image.image, &reference}) {
    glm::vec4 centre = frame->at(16, 16);
    EXPECT_GT(centre.b, 0.9f);
    EXPECT_LT(centre.r, 0.1f);
  }
}

TEST(VolPack, ReportsAListWithoutVolumes) {
  VolpackRenderer volpack;
  EXPECT_EQ(volpack.render(RenderList{}, 8, 8).error, "VolPack: the world has no volume");
}

}  // namespace
}  // namespace volscene

#endif
