// Paged volumes in the GL renderer (raycast): pages culled by the view and the clip regions,
// evicted least recently needed first under a budget, and the images they give against the
// same volume uploaded whole.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <string>
#include <vector>

#include "render/gl/gl_renderer.h"
#include "render/image.h"
#include "runtime/volume_generate.h"

namespace volscene {
namespace {

constexpr int imageSize = 64;
// A 64³ uint8 volume: 262,144 bytes whole; under a smaller budget it is paged in pages of
// 16³ voxels, slots of 20³ = 8,000 texels with the apron, 4³ = 64 pages.
constexpr int volumeSide = 64;
constexpr uint64_t wholeBytes = 64u * 64u * 64u;
constexpr uint64_t slotBytes = 20u * 20u * 20u;
// Paged and whole images agree within 1e-5 on llvmpipe (Mesa 22.3: over 100 dB, often to the
// bit); the atlas coordinates round differently from the whole texture's.
constexpr double samePsnr = 60.0;
// A pre-integration table: 256² RGBA floats.
constexpr uint64_t tableLayerBytes = 256u * 256u * 16u;

/// A camera at `position` looking at `target`, y up.
Camera lookAt(glm::vec3 position, glm::vec3 target, float fieldOfView = 0.785398f) {
  Camera c;
  c.position = position;
  c.orientation = glm::quatLookAt(glm::normalize(target - position), glm::vec3(0, 1, 0));
  c.fieldOfView = fieldOfView;
  return c;
}

/// `kind` generated at 64³ over the world box [-1, 1]³ with a colour ramp whose opacity rises
/// with the value from `threshold` on.
VolumeInstance volume(GeneratedVolume kind, float threshold = 0.0f) {
  VolumeInstance v;
  v.id = 1;
  v.data = generateVolume(kind, glm::ivec3(volumeSide));
  v.indexToWorld = glm::mat4(v.data->indexToLocal());
  v.valueRange = {0.0f, 255.0f};
  v.transfer.key = {0.0f, threshold, std::min(threshold + 0.1f, 1.0f), 1.0f};
  v.transfer.color = {glm::vec3(0.0f), glm::vec3(0.9f, 0.3f, 0.1f), glm::vec3(0.2f, 0.8f, 0.4f),
                      glm::vec3(1.0f)};
  v.transfer.opacity = {0.0f, 0.0f, 0.1f, 0.4f};
  v.unitDistanceWorld = 2.0f / static_cast<float>(volumeSide);
  return v;
}

RenderList listOf(const Camera& camera, const VolumeInstance& v) {
  RenderList list;
  list.camera = camera;
  list.background.skyColor = {glm::vec3(0.1f, 0.1f, 0.15f)};
  list.volumes.push_back(v);
  return list;
}

/// How far the image's farthest pixel lies from the sky colour.
float largestChange(const RgbaImage& image) {
  float most = 0.0f;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      most = std::max(most, glm::length(glm::vec3(image.at(x, y)) - glm::vec3(0.1f, 0.1f, 0.15f)));
  return most;
}

/// A renderer for the whole texture and one that pages under `budget`.
class GlPaging : public ::testing::Test {
 protected:
  void SetUp() override {
    whole = GlRenderer::createHeadless(imageSize, imageSize, wholeDiagnostics);
    ASSERT_NE(whole, nullptr) << wholeDiagnostics.str();
    paged = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
    ASSERT_NE(paged, nullptr) << diagnostics.str();
  }

  RgbaImage renderWhole(const RenderList& list) {
    GlImage image = whole->render(list, {}, wholeDiagnostics);
    EXPECT_EQ(wholeDiagnostics.str(), "");
    return image.opaque();
  }
  RgbaImage renderPaged(const RenderList& list, uint64_t budget) {
    GlRenderOptions options;
    options.textureBudget = budget;
    GlImage image = paged->render(list, options, diagnostics);
    EXPECT_FALSE(diagnostics.hasErrors()) << diagnostics.str();
    return image.opaque();
  }

  Diagnostics wholeDiagnostics, diagnostics;
  std::unique_ptr<GlRenderer> whole, paged;
};

TEST_F(GlPaging, AViewOfOneCornerUploadsOnlyThePagesInTheFrustum) {
  // Marschner–Lobb has opacity in every page; a narrow view down -z past the x = y = 1 edge
  // sees only the column of pages at the largest x and y: 4 pages of the 64.
  VolumeInstance v = volume(GeneratedVolume::marschnerLobb);
  RenderList list = listOf(lookAt({1.2f, 1.2f, 3.5f}, {1.2f, 1.2f, 0.0f}, 0.3f), v);
  RgbaImage reference = renderWhole(list);
  EXPECT_EQ(whole->stats().volumeBytes, wholeBytes);
  EXPECT_GT(largestChange(reference), 0.2f);
  RgbaImage image = renderPaged(list, wholeBytes / 2);
  EXPECT_EQ(diagnostics.str(), "");
  const GlStats& s = paged->stats();
  double db = psnr(image, reference);
  std::printf("GlPaging corner view: %llu pages, %llu bytes uploaded against %llu whole, %.1f dB\n",
              static_cast<unsigned long long>(s.pageUploads),
              static_cast<unsigned long long>(s.volumeBytes),
              static_cast<unsigned long long>(wholeBytes), db);
  EXPECT_EQ(s.pageUploads, 4u);
  EXPECT_EQ(s.volumeBytes, 4 * slotBytes);
  EXPECT_GE(db, samePsnr);
}

TEST_F(GlPaging, ClipRegionsThatRemovePagesKeepThemFromResidence) {
  // A ball of radius 0.2 about the centre is non-empty in the 8 pages around it; each clip
  // region removes some of them, and those are never uploaded.
  VolumeInstance v = volume(GeneratedVolume::sphereDistance, 0.8f);
  v.clipRegions = {0};
  RenderList list = listOf(lookAt({1.5f, 2.0f, 3.0f}, glm::vec3(0.0f)), v);
  auto shape = [](ClipShape::Kind kind, glm::vec3 centre) {
    ClipShape s;
    s.kind = kind;
    s.worldToShape = glm::translate(glm::mat4(1.0f), -centre);
    return s;
  };
  struct Case {
    const char* name;
    ClipRegion region;
    uint64_t pages;
  };
  std::vector<Case> cases;
  // Kept for x > 0.05: the 4 pages at x > 0.
  ClipShape box = shape(ClipShape::Kind::box, {0.8f, 0.0f, 0.0f});
  box.size = {1.5f, 4.0f, 4.0f};
  cases.push_back({"inside box", {ClipRegion::Mode::inside, {box}}, 4});
  // Kept for y >= 0.05.
  ClipShape plane = shape(ClipShape::Kind::halfSpace, {0.0f, 0.05f, 0.0f});
  cases.push_back({"half-space", {ClipRegion::Mode::inside, {plane}}, 4});
  // Removed for z <= 0.05: the pages at z < 0 lie wholly inside.
  ClipShape slab = shape(ClipShape::Kind::box, {0.0f, 0.0f, -1.0f});
  slab.size = {4.0f, 4.0f, 2.1f};
  cases.push_back({"outside box", {ClipRegion::Mode::outside, {slab}}, 4});
  // A sphere inside the page at x, y, z > 0.
  ClipShape sphere = shape(ClipShape::Kind::sphere, glm::vec3(0.15f));
  sphere.radius = 0.1f;
  cases.push_back({"inside sphere", {ClipRegion::Mode::inside, {sphere}}, 1});
  // A cylinder and a cone along y through the pages at x, z > 0: two pages each.
  for (ClipShape::Kind kind : {ClipShape::Kind::cylinder, ClipShape::Kind::cone}) {
    ClipShape s = shape(kind, {0.15f, 0.0f, 0.15f});
    s.radius = 0.1f;
    s.height = 1.0f;
    cases.push_back({kind == ClipShape::Kind::cone ? "inside cone" : "inside cylinder",
                     {ClipRegion::Mode::inside, {s}},
                     2});
  }
  list.clipRegions = {ClipRegion{}};
  RgbaImage unclipped =
      renderWhole(listOf(list.camera, volume(GeneratedVolume::sphereDistance, 0.8f)));
  for (const Case& c : cases) {
    list.clipRegions[0] = c.region;
    RgbaImage reference = renderWhole(list);
    auto renderer = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
    ASSERT_NE(renderer, nullptr);
    GlRenderOptions options;
    options.textureBudget = wholeBytes / 2;
    RgbaImage image = renderer->render(list, options, diagnostics).opaque();
    double db = psnr(image, reference);
    std::printf("GlPaging %-15s: %llu of 8 pages resident, %.1f dB\n", c.name,
                static_cast<unsigned long long>(renderer->stats().pageUploads), db);
    EXPECT_EQ(renderer->stats().pageUploads, c.pages) << c.name;
    EXPECT_EQ(renderer->stats().residentPageBytes, c.pages * slotBytes) << c.name;
    EXPECT_GE(db, samePsnr) << c.name;
    // The clip regions do remove something visible.
    EXPECT_LT(psnr(reference, unclipped), 40.0) << c.name;
  }
  EXPECT_EQ(diagnostics.str(), "");
}

TEST_F(GlPaging, AnOrbitInsideTheVolumeEvictsPagesAndMatchesEveryFrame) {
  // From the volume's centre each view sees a wedge of its 64 pages; the budget holds 24.
  VolumeInstance v = volume(GeneratedVolume::marschnerLobb);
  constexpr uint64_t budget = 24 * slotBytes;
  for (int frame = 0; frame < 8; ++frame) {
    float yaw = glm::radians(50.0f * static_cast<float>(frame));
    glm::vec3 eye(0.05f, 0.02f, 0.03f);
    RenderList list = listOf(lookAt(eye, eye + glm::vec3(std::sin(yaw), -0.2f, std::cos(yaw))), v);
    RgbaImage reference = renderWhole(list);
    RgbaImage image = renderPaged(list, budget);
    double db = psnr(image, reference);
    const GlStats& s = paged->stats();
    std::printf(
        "GlPaging orbit frame %d: %llu pages uploaded, %llu evicted, %llu bytes resident, "
        "%.1f dB\n",
        frame, static_cast<unsigned long long>(s.pageUploads),
        static_cast<unsigned long long>(s.pageEvictions),
        static_cast<unsigned long long>(s.residentPageBytes), db);
    EXPECT_GE(db, samePsnr) << "frame " << frame;
    EXPECT_LE(s.residentPageBytes, budget);
  }
  EXPECT_GT(paged->stats().pageEvictions, 0u);
  EXPECT_EQ(diagnostics.str(), "");
}

TEST_F(GlPaging, AFrameThatNeedsMoreThanTheBudgetDrawsTheNearestPagesOnce) {
  // All 64 pages are in view; the budget holds 8 of them: the 8 nearest the camera, the same
  // ones every frame, with one warning.
  VolumeInstance v = volume(GeneratedVolume::marschnerLobb);
  RenderList list = listOf(lookAt({2.5f, 2.0f, 3.0f}, glm::vec3(0.0f)), v);
  RgbaImage reference = renderWhole(list);
  RgbaImage first = renderPaged(list, 8 * slotBytes);
  RgbaImage second = renderPaged(list, 8 * slotBytes);
  EXPECT_EQ(paged->stats().pageUploads, 8u);
  EXPECT_EQ(paged->stats().residentPageBytes, 8 * slotBytes);
  EXPECT_EQ(psnr(first, second), std::numeric_limits<double>::infinity());
  EXPECT_LT(psnr(first, reference), 40.0);
  ASSERT_EQ(diagnostics.warningCount(), 1u);
  EXPECT_NE(diagnostics.str().find("more pages of a paged volume than its texture budget"),
            std::string::npos);
}

TEST_F(GlPaging, PreIntegratedStepsReadingIntoEmptyPagesReadTheirResidentNeighbours) {
  // Voxels of 200 up to x = 14, 0 beyond: only the 16 pages at x < 16 are non-empty and
  // resident. Seen from +x, each ray's first step into them starts in an empty page (its front
  // at x > 15.5), which a pre-integrated step reads: in the neighbouring page's apron, as the
  // whole texture has it, and not in whatever slot the page table's empty entry points at.
  VolumeInstance v = volume(GeneratedVolume::marschnerLobb, 0.5f);
  auto data = std::make_shared<VolumeData>(*v.data);
  std::vector<std::byte> bytes(wholeBytes);
  for (size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = std::byte{i % volumeSide <= 14 ? uint8_t{200} : uint8_t{0}};
  data->voxels = makeOwnedVoxels(std::move(bytes));
  v.data = data;
  RenderList list = listOf(lookAt({3.5f, 0.6f, 0.8f}, glm::vec3(0.0f)), v);
  GlRenderOptions options;
  options.preIntegrated = true;
  RgbaImage reference = whole->render(list, options, wholeDiagnostics).opaque();
  EXPECT_EQ(wholeDiagnostics.str(), "");
  EXPECT_GT(largestChange(reference), 0.2f);
  options.textureBudget = wholeBytes / 2;
  RgbaImage image = paged->render(list, options, diagnostics).opaque();
  EXPECT_EQ(diagnostics.str(), "");
  EXPECT_EQ(paged->stats().pageUploads, 16u);
  double db = psnr(image, reference);
  std::printf("GlPaging pre-integrated into empty pages: %.1f dB\n", db);
  EXPECT_GE(db, samePsnr);
}

TEST_F(GlPaging, EightVolumesWithOnePagedRenderPreIntegratedAndClipped) {
  // The renderer's most volumes in one frame, one of them paged, pre-integrated, lit and
  // clipped: the frame binds 3 samplers per volume, one for all pre-integration tables,
  // one for all page tables, the opaque targets and the clip mask atlas (29 of the 32 a
  // fragment shader may have), and gives the image the whole textures give.
  RenderList list = listOf(lookAt({0.5f, 2.5f, 5.0f}, glm::vec3(0.0f)),
                           volume(GeneratedVolume::sphereDistance, 0.8f));
  list.volumes[0].material = SurfaceMaterial{};
  list.volumes[0].clipRegions = {0};
  Light light;
  light.direction = glm::normalize(glm::vec3(-1.0f, -1.0f, -2.0f));
  list.lights.push_back(light);
  // Kept for x > -0.1: the ball's 4 pages at x > 0 and the rims of the other 4.
  ClipShape box;
  box.worldToShape = glm::translate(glm::mat4(1.0f), {-0.9f, 0.0f, 0.0f});
  box.size = {2.0f, 4.0f, 4.0f};
  list.clipRegions.push_back({ClipRegion::Mode::inside, {box}});
  for (int i = 1; i < 8; ++i) {
    VolumeInstance small = volume(GeneratedVolume::blobs, 0.2f);
    small.id = static_cast<uint64_t>(i + 1);
    small.data = generateVolume(GeneratedVolume::blobs, glm::ivec3(16));
    float angle = glm::radians(360.0f / 7.0f * static_cast<float>(i));
    small.indexToWorld =
        glm::translate(glm::mat4(1.0f), {2.0f * std::cos(angle), 0.0f, 2.0f * std::sin(angle)}) *
        glm::scale(glm::mat4(1.0f), glm::vec3(0.4f)) * glm::mat4(small.data->indexToLocal());
    list.volumes.push_back(small);
  }
  GlRenderOptions options;
  options.preIntegrated = true;
  RgbaImage reference = whole->render(list, options, wholeDiagnostics).opaque();
  EXPECT_EQ(wholeDiagnostics.str(), "");
  options.textureBudget = wholeBytes * 3 / 4;
  RgbaImage image = paged->render(list, options, diagnostics).opaque();
  EXPECT_EQ(diagnostics.str(), "");
  EXPECT_EQ(paged->stats().pageUploads, 8u);
  // Only the big volume is paged: the small ones are uploaded whole.
  EXPECT_EQ(paged->stats().volumeUploads, 8u);
  EXPECT_GT(largestChange(reference), 0.2f);
  double db = psnr(image, reference);
  std::printf("GlPaging eight volumes, one paged: %.1f dB\n", db);
  // Once 46.5 dB: a pre-integrated step reaching out of an empty brick into another was
  // taken, reading pages that are not resident, and the atlas's size came from textureSize
  // of the sampler array, which gave another volume's on llvmpipe (Mesa 22.3).
  EXPECT_GE(db, samePsnr);
}

TEST(GlCache, HeldBytesStayWithinTheBudgetAcrossManyVolumes) {
  // 40 frames, each with a volume and classification of its own (all kept alive, as a world
  // switching between volumes keeps them): under a budget the renderer keeps only the most
  // recent ones; without one it keeps all 40 until they go unused for 120 frames.
  auto base = generateVolume(GeneratedVolume::blobs, glm::ivec3(32));
  std::vector<VolumeInstance> volumes;
  for (int i = 0; i < 40; ++i) {
    VolumeInstance v = volume(GeneratedVolume::blobs, 0.1f);
    v.id = static_cast<uint64_t>(i + 1);
    auto data = std::make_shared<VolumeData>(*base);
    data->voxels = makeOwnedVoxels(
        std::vector<std::byte>(base->voxels->data(), base->voxels->data() + base->voxels->size()));
    v.data = data;
    v.indexToWorld = glm::mat4(data->indexToLocal());
    v.transfer.opacity[3] = 0.2f + 0.01f * static_cast<float>(i);
    volumes.push_back(v);
  }
  // A volume's entries: 32 KiB of voxels, 64 KiB of transfer table, 64 bytes of occupancy.
  constexpr uint64_t perVolume = 32768 + 65536 + 64;
  for (uint64_t budget : {uint64_t{4} * perVolume, uint64_t{0}}) {
    Diagnostics diagnostics;
    auto renderer = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
    ASSERT_NE(renderer, nullptr);
    GlRenderOptions options;
    options.preIntegrated = true;
    options.cacheBudget = budget;
    for (const VolumeInstance& v : volumes) {
      renderer->render(listOf(lookAt({0.0f, 0.0f, 4.0f}, glm::vec3(0.0f)), v), options,
                       diagnostics);
      if (budget > 0) {
        EXPECT_LE(renderer->stats().cacheBytes, budget) << "volume " << v.id;
      }
    }
    EXPECT_EQ(diagnostics.str(), "");
    const GlStats& s = renderer->stats();
    std::printf("GlCache budget %llu: %llu bytes cached, %llu held on the GL\n",
                static_cast<unsigned long long>(budget),
                static_cast<unsigned long long>(s.cacheBytes),
                static_cast<unsigned long long>(s.gpuBytesHeld));
    EXPECT_EQ(s.cacheBytes, budget > 0 ? 4 * perVolume : 40 * perVolume);
    // Besides the cache, one pre-integration layer of 256² RGBA floats (one volume a frame).
    EXPECT_EQ(s.gpuBytesHeld, s.cacheBytes + tableLayerBytes);
  }
}

TEST(GlCache, PreIntegrationLayersGrowWithTheVolumesOfAFrame) {
  // Ray casting's pre-integration tables lie in one layered texture, a layer per volume of
  // the frame: held for as many as a frame has needed (not for the 8 a frame may have), and
  // laid afresh when grown.
  auto scene = [](int count) {
    RenderList list =
        listOf(lookAt({0.0f, 1.0f, 4.0f}, glm::vec3(0.0f)), volume(GeneratedVolume::blobs, 0.2f));
    list.volumes[0].data = generateVolume(GeneratedVolume::blobs, glm::ivec3(16));
    list.volumes[0].indexToWorld = glm::mat4(list.volumes[0].data->indexToLocal());
    for (int i = 1; i < count; ++i) {
      VolumeInstance v = list.volumes[0];
      v.id = static_cast<uint64_t>(i + 1);
      v.transfer.color[2] = glm::vec3(0.1f * static_cast<float>(i), 0.2f, 0.9f);
      v.indexToWorld = glm::translate(glm::mat4(1.0f), {1.5f * static_cast<float>(i), 0.0f, 0.0f}) *
                       v.indexToWorld;
      list.volumes.push_back(v);
    }
    return list;
  };
  Diagnostics diagnostics;
  auto renderer = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
  ASSERT_NE(renderer, nullptr);
  GlRenderOptions options;
  options.preIntegrated = true;
  auto tableBytes = [&] { return renderer->stats().gpuBytesHeld - renderer->stats().cacheBytes; };
  RgbaImage one = renderer->render(scene(1), options, diagnostics).opaque();
  EXPECT_EQ(tableBytes(), tableLayerBytes);
  RgbaImage three = renderer->render(scene(3), options, diagnostics).opaque();
  EXPECT_EQ(tableBytes(), 3 * tableLayerBytes);
  RgbaImage oneAgain = renderer->render(scene(1), options, diagnostics).opaque();
  EXPECT_EQ(tableBytes(), 3 * tableLayerBytes);
  EXPECT_EQ(diagnostics.str(), "");
  // The grown texture holds every volume's table: the images are those of a fresh renderer.
  auto fresh = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
  ASSERT_NE(fresh, nullptr);
  RgbaImage freshThree = fresh->render(scene(3), options, diagnostics).opaque();
  EXPECT_GT(largestChange(freshThree), 0.2f);
  EXPECT_EQ(psnr(three, freshThree), std::numeric_limits<double>::infinity());
  EXPECT_EQ(psnr(oneAgain, one), std::numeric_limits<double>::infinity());
}

TEST(GlCache, SwitchingBetweenTwoStepsBuildsEachPreIntegrationTableOnce) {
  // A viewer coarsens the step while the user moves and restores it after: ray casting and
  // slices3d keep a volume's tables for both steps instead of building one again at every switch.
  RenderList list =
      listOf(lookAt({0.0f, 1.0f, 4.0f}, glm::vec3(0.0f)), volume(GeneratedVolume::blobs, 0.2f));
  for (GlMethod method : {GlMethod::raycast, GlMethod::slices3d}) {
    Diagnostics diagnostics;
    auto renderer = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
    ASSERT_NE(renderer, nullptr);
    GlRenderOptions options;
    options.method = method;
    options.preIntegrated = true;
    std::vector<RgbaImage> images;
    for (float step : {1.0f, 2.0f, 1.0f, 2.0f, 1.0f}) {
      options.step = step;
      images.push_back(renderer->render(list, options, diagnostics).opaque());
    }
    EXPECT_EQ(diagnostics.str(), "");
    EXPECT_EQ(renderer->stats().preIntegrationTables, 2u) << static_cast<int>(method);
    // The kept tables are those of their steps: each image is the first of its step's.
    EXPECT_LT(psnr(images[0], images[1]), 100.0) << static_cast<int>(method);
    for (size_t i = 2; i < images.size(); ++i)
      EXPECT_EQ(psnr(images[i], images[i % 2]), std::numeric_limits<double>::infinity())
          << static_cast<int>(method) << " frame " << i;
  }
}

}  // namespace
}  // namespace volscene
