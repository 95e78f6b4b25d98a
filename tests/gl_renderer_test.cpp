// The GL renderer against closed-form answers, headless through OSMesa.

#include "render/gl/gl_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <glm/gtc/matrix_transform.hpp>

#include "tests/test_display.h"

namespace volscene {
namespace {

constexpr int imageSize = 33;  // odd: the centre pixel's ray is the view axis
constexpr float tolerance = 1.0f / 255.0f;

/// A volume of `n`³ uint8 voxels filling the world box centre ± half, each `value(i,j,k)`.
template <class F>
VolumeInstance makeVolume(uint64_t id, int n, glm::vec3 centre, glm::vec3 half, F value) {
  auto data = std::make_shared<VolumeData>();
  data->dims = glm::ivec3(n);
  data->type = VoxelType::uint8;
  data->valueRange = {0.0, 255.0};
  std::vector<std::byte> bytes(static_cast<size_t>(n) * static_cast<size_t>(n) *
                               static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        bytes[(static_cast<size_t>(k) * static_cast<size_t>(n) + static_cast<size_t>(j)) *
                  static_cast<size_t>(n) +
              static_cast<size_t>(i)] = static_cast<std::byte>(value(i, j, k));
  data->voxels = makeOwnedVoxels(std::move(bytes));
  VolumeInstance v;
  v.id = id;
  v.data = data;
  glm::vec3 spacing = 2.0f * half / static_cast<float>(n);
  // Index -0.5 lands on the box's lower corner.
  v.indexToWorld = glm::translate(glm::mat4(1.0f), centre - half + 0.5f * spacing) *
                   glm::scale(glm::mat4(1.0f), spacing);
  v.valueRange = {0.0f, 255.0f};
  return v;
}

/// A constant box with colour `color` and opacity `alpha` per world unit.
VolumeInstance constantBox(uint64_t id, glm::vec3 centre, glm::vec3 half, glm::vec3 color,
                           float alpha) {
  VolumeInstance v = makeVolume(id, 16, centre, half, [](int, int, int) { return 255; });
  v.transfer.color = {color, color};
  v.transfer.opacity = {alpha, alpha};
  v.unitDistanceWorld = 1.0f;
  return v;
}

float sigmaOf(float alpha) {
  return -std::log(1.0f - alpha);
}

std::shared_ptr<Mesh> quad(float halfSize, glm::vec4 color) {
  auto m = std::make_shared<Mesh>();
  m->positions = {{-halfSize, -halfSize, 0},
                  {halfSize, -halfSize, 0},
                  {halfSize, halfSize, 0},
                  {-halfSize, halfSize, 0}};
  m->colors.assign(4, color);
  m->indices = {0, 1, 2, 0, 2, 3};
  m->solid = false;
  return m;
}

SurfaceBatch unlitQuad(uint64_t id, float z, glm::vec4 color) {
  SurfaceBatch b;
  b.id = id;
  b.mesh = quad(10.0f, color);
  b.modelMatrix = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, z));
  b.material.lit = false;
  return b;
}

std::shared_ptr<Mesh> sphere(int rings, int segments) {
  // Poles on the z axis, so the view axis meets a vertex with normal (0, 0, 1).
  auto m = std::make_shared<Mesh>();
  for (int r = 0; r <= rings; ++r) {
    float theta = 3.14159265f * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s <= segments; ++s) {
      float phi = 6.2831853f * static_cast<float>(s) / static_cast<float>(segments);
      glm::vec3 p(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                  std::cos(theta));
      m->positions.push_back(p);
      m->normals.push_back(p);
    }
  }
  auto at = [&](int r, int s) { return static_cast<uint32_t>(r * (segments + 1) + s); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      m->indices.insert(m->indices.end(), {at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      m->indices.insert(m->indices.end(), {at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  m->solid = false;
  return m;
}

class GlRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    renderer = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
    ASSERT_NE(renderer, nullptr) << diagnostics.str();
  }
  glm::vec4 centre(const RenderList& list, float step = 1.0f, GlMethod method = GlMethod::raycast) {
    GlRenderOptions options;
    options.step = step;
    options.method = method;
    GlImage image = renderer->render(list, options, diagnostics);
    EXPECT_FALSE(diagnostics.hasErrors()) << diagnostics.str();
    EXPECT_EQ(image.width, imageSize);
    return image.at(imageSize / 2, imageSize / 2);
  }
  Diagnostics diagnostics;
  std::unique_ptr<GlRenderer> renderer;
};

void expectColor(glm::vec4 actual, glm::vec3 expected, float tol = tolerance) {
  EXPECT_NEAR(actual.r, expected.r, tol);
  EXPECT_NEAR(actual.g, expected.g, tol);
  EXPECT_NEAR(actual.b, expected.b, tol);
}

TEST_F(GlRendererTest, ContextIsOpenGl45CoreOnOsMesa) {
  int major = 0, minor = 0;
  ASSERT_EQ(std::sscanf(renderer->glVersion().c_str(), "%d.%d", &major, &minor), 2);
  EXPECT_GE(major * 10 + minor, 45) << renderer->glVersion();
  EXPECT_NE(renderer->glVersion().find("Core"), std::string::npos) << renderer->glVersion();
  EXPECT_EQ(renderer->platform().name(), "OSMesa");
  std::printf("GL_VERSION %s\nGL_RENDERER %s\n", renderer->glVersion().c_str(),
              renderer->glRenderer().c_str());
}

TEST(GlPlatform, RefusesABadSizeWithAnError) {
  Diagnostics diagnostics;
  EXPECT_EQ(GlRenderer::createHeadless(0, 10, diagnostics), nullptr);
  ASSERT_TRUE(diagnostics.hasErrors());
  EXPECT_NE(diagnostics.str().find("0x10"), std::string::npos) << diagnostics.str();
}

TEST_F(GlRendererTest, BackgroundSkyColour) {
  RenderList list;
  list.background.skyColor = {glm::vec3(0.2f, 0.3f, 0.4f)};
  glm::vec4 c = centre(list);
  expectColor(c, {0.2f, 0.3f, 0.4f});
  EXPECT_NEAR(c.a, 0.0f, 1e-6f);
}

TEST_F(GlRendererTest, ConstantBoxFollowsTheEmissionAbsorptionIntegral) {
  glm::vec3 color(1.0f, 0.5f, 0.25f);
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), color, 0.5f));
  float thickness = 2.0f;
  float opacity = 1.0f - std::exp(-sigmaOf(0.5f) * thickness);
  for (float step : {1.0f, 0.5f, 0.3f}) {
    glm::vec4 c = centre(list, step);
    expectColor(c, color * opacity);
    EXPECT_NEAR(c.a, opacity, tolerance);
  }
}

TEST_F(GlRendererTest, UnitDistanceScalesExtinction) {
  glm::vec3 color(0.2f, 1.0f, 0.6f);
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f, 1.0f, 0.75f), color, 0.3f));
  list.volumes[0].unitDistanceWorld = 0.5f;
  float opacity = 1.0f - std::exp(-sigmaOf(0.3f) / 0.5f * 1.5f);
  expectColor(centre(list), color * opacity);
}

TEST_F(GlRendererTest, TranslucentQuadSplitsTheIntegral) {
  glm::vec3 color(1.0f, 0.0f, 0.0f);
  glm::vec4 quadColor(0.0f, 1.0f, 0.0f, 0.6f);
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), color, 0.5f));
  list.surfaces.push_back(unlitQuad(2, 0.0f, quadColor));
  float half = std::exp(-sigmaOf(0.5f) * 1.0f);  // transmittance of one half
  glm::vec3 expected = color * (1.0f - half);
  float t = half;
  expected += t * quadColor.a * glm::vec3(quadColor);
  t *= 1.0f - quadColor.a;
  expected += t * color * (1.0f - half);
  t *= half;
  glm::vec4 c = centre(list);
  expectColor(c, expected);
  EXPECT_NEAR(c.a, 1.0f - t, tolerance);
  EXPECT_EQ(renderer->stats().fragments, static_cast<uint64_t>(imageSize * imageSize));
}

TEST_F(GlRendererTest, TranslucentQuadsCompositeInDepthOrder) {
  // Drawn far first, near last: the lists must be sorted, not taken in draw order.
  RenderList list;
  list.surfaces.push_back(unlitQuad(1, -1.0f, {0.0f, 0.0f, 1.0f, 0.5f}));
  list.surfaces.push_back(unlitQuad(2, 1.0f, {1.0f, 0.0f, 0.0f, 0.5f}));
  list.surfaces.push_back(unlitQuad(3, 0.0f, {0.0f, 1.0f, 0.0f, 0.5f}));
  expectColor(centre(list), {0.5f, 0.25f, 0.125f}, 2e-3f);
}

/// The closed form of constant segments composited front to back.
struct Segments {
  glm::vec3 color{0.0f};
  float transmittance = 1.0f;
  void add(float sigma, glm::vec3 c, float length) {
    float tr = std::exp(-sigma * length);
    color += transmittance * c * (1.0f - tr);
    transmittance *= tr;
  }
};

// A spans z in [-1, 1], B spans z in [0, 2]: the centre ray meets B alone, both, then A
// alone.
const glm::vec3 colorA(1.0f, 0.2f, 0.0f), colorB(0.0f, 0.4f, 1.0f);
constexpr float opacityA = 0.4f, opacityB = 0.7f;
RenderList overlappingBoxes() {
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), colorA, opacityA));
  list.volumes.push_back(constantBox(2, glm::vec3(0, 0, 1), glm::vec3(1.0f), colorB, opacityB));
  return list;
}

TEST_F(GlRendererTest, OverlappingVolumesAddExtinctionAndEmission) {
  float sa = sigmaOf(opacityA), sb = sigmaOf(opacityB);
  Segments expected;
  expected.add(sb, colorB, 1.0f);
  expected.add(sa + sb, (sa * colorA + sb * colorB) / (sa + sb), 1.0f);
  expected.add(sa, colorA, 1.0f);
  glm::vec4 c = centre(overlappingBoxes(), 0.5f);
  expectColor(c, expected.color);
  EXPECT_NEAR(c.a, 1.0f - expected.transmittance, tolerance);
}

TEST_F(GlRendererTest, SortedGroupCompositesTheNearerVolumeWhole) {
  // The same boxes in one `sorted` MultiVolume: where they overlap, B (the nearer centre) is
  // integrated first and A behind it, by every method.
  RenderList list = overlappingBoxes();
  for (VolumeInstance& v : list.volumes) v.sortedGroup = 0;
  Segments expected;
  expected.add(sigmaOf(opacityB), colorB, 2.0f);
  expected.add(sigmaOf(opacityA), colorA, 2.0f);
  for (GlMethod method : {GlMethod::raycast, GlMethod::slices3d, GlMethod::slices2d}) {
    SCOPED_TRACE(static_cast<int>(method));
    glm::vec4 c = centre(list, 0.5f, method);
    expectColor(c, expected.color);
    EXPECT_NEAR(c.a, 1.0f - expected.transmittance, tolerance);
  }
}

TEST_F(GlRendererTest, OpaqueQuadEndsTheIntegral) {
  glm::vec3 color(0.3f, 0.9f, 0.1f);
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), color, 0.5f));
  list.surfaces.push_back(unlitQuad(2, 0.0f, {0.0f, 0.0f, 1.0f, 1.0f}));
  float half = std::exp(-sigmaOf(0.5f));
  glm::vec4 c = centre(list);
  expectColor(c, color * (1.0f - half) + half * glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(c.a, 1.0f);
}

TEST_F(GlRendererTest, CameraInsideTheVolumeStartsAtTheNearPlane) {
  glm::vec3 color(1.0f, 1.0f, 1.0f);
  RenderList list;
  list.camera.position = glm::vec3(0.0f);
  list.camera.nearDistance = 0.1f;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), color, 0.5f));
  float opacity = 1.0f - std::exp(-sigmaOf(0.5f) * 0.9f);
  expectColor(centre(list), color * opacity);
}

TEST_F(GlRendererTest, ClipBoxKeepsInsideOrOutside) {
  glm::vec3 color(0.8f, 0.6f, 0.4f);
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), color, 0.5f));
  ClipShape box;
  box.kind = ClipShape::Kind::box;
  box.size = glm::vec3(2.0f, 2.0f, 0.5f);
  box.worldToShape = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -0.25f));  // shape at z = 0.25
  list.clipRegions.push_back({ClipRegion::Mode::inside, {box}});
  list.volumes[0].clipRegions = {0};
  expectColor(centre(list, 0.25f), color * (1.0f - std::exp(-sigmaOf(0.5f) * 0.5f)));
  list.clipRegions[0].mode = ClipRegion::Mode::outside;
  expectColor(centre(list, 0.25f), color * (1.0f - std::exp(-sigmaOf(0.5f) * 1.5f)));
}

TEST_F(GlRendererTest, ClipRegionRemovesSurfaceFragments) {
  RenderList list;
  list.surfaces.push_back(unlitQuad(1, 0.0f, {1.0f, 1.0f, 0.0f, 1.0f}));
  ClipShape half;
  half.kind = ClipShape::Kind::halfSpace;
  half.plane = {1.0f, 0.0f, 0.0f, -0.5f};  // keeps x >= 0.5
  list.clipRegions.push_back({ClipRegion::Mode::inside, {half}});
  list.surfaces[0].clipRegions = {0};
  GlImage image = renderer->render(list, {}, diagnostics);
  expectColor(image.at(imageSize / 2, imageSize / 2), glm::vec3(0.0f));
  expectColor(image.at(imageSize - 1, imageSize / 2), {1.0f, 1.0f, 0.0f});
}

TEST_F(GlRendererTest, LitSphereCentreFollowsVrmlLighting) {
  RenderList list;
  SurfaceBatch s;
  s.id = 1;
  s.mesh = sphere(32, 48);
  s.material.diffuseColor = {0.6f, 0.4f, 0.2f};
  s.material.specularColor = {0.3f, 0.3f, 0.3f};
  s.material.emissiveColor = {0.05f, 0.0f, 0.1f};
  s.material.ambientIntensity = 0.4f;
  s.material.shininess = 0.1f;
  list.surfaces.push_back(s);
  Light head;
  head.headlight = true;
  head.intensity = 0.7f;
  head.direction = {1.0f, 0.0f, 0.0f};  // the renderer points it along the view
  Light point;
  point.kind = Light::Kind::point;
  point.position = {0.0f, 0.0f, 5.0f};
  point.color = {1.0f, 0.5f, 0.5f};
  point.intensity = 0.5f;
  point.ambientIntensity = 0.3f;
  point.attenuation = {1.0f, 0.0f, 0.1f};
  list.lights = {head, point};
  // At the pole (0,0,1): N = L = V, so N·L = N·H = 1; the point light is 4 away.
  glm::vec3 d = s.material.diffuseColor, sp = s.material.specularColor;
  glm::vec3 expected = s.material.emissiveColor + 0.7f * (d + sp);
  float attenuation = 1.0f / (1.0f + 0.1f * 16.0f);
  expected +=
      point.color * attenuation * (0.3f * s.material.ambientIntensity * d + 0.5f * d + 0.5f * sp);
  expectColor(centre(list), expected, 2.0f * tolerance);
}

TEST_F(GlRendererTest, SpotLightOutsideItsCutOffGivesNoLight) {
  RenderList list;
  SurfaceBatch q = unlitQuad(1, 0.0f, glm::vec4(1.0f));
  q.mesh = std::make_shared<Mesh>(*q.mesh);
  std::const_pointer_cast<Mesh>(q.mesh)->colors.clear();
  q.material = SurfaceMaterial{};
  list.surfaces.push_back(q);
  Light spot;
  spot.kind = Light::Kind::spot;
  spot.position = {0.0f, 0.0f, 1.0f};
  spot.direction = {0.0f, 1.0f, 0.0f};  // 90° from the quad's centre
  list.lights = {spot};
  expectColor(centre(list), glm::vec3(0.0f));
  list.lights[0].direction = {0.0f, 0.0f, -1.0f};
  expectColor(centre(list), glm::vec3(0.8f));
}

TEST_F(GlRendererTest, SameListTwiceReusesCachedObjects) {
  RenderList list;
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), glm::vec3(1.0f), 0.5f));
  list.surfaces.push_back(unlitQuad(2, 0.0f, {0.0f, 1.0f, 0.0f, 0.5f}));
  glm::vec4 first = centre(list);
  glm::vec4 second = centre(list);
  EXPECT_EQ(first, second);
  const GlStats& stats = renderer->stats();
  EXPECT_EQ(stats.frames, 2u);
  EXPECT_EQ(stats.volumeUploads, 1u);
  EXPECT_EQ(stats.transferUploads, 1u);
  EXPECT_EQ(stats.occupancyUpdates, 1u);
  EXPECT_EQ(stats.meshUploads, 1u);
  // A new classification re-uploads the table and occupancy, not the voxels.
  list.volumes[0].transfer.opacity = {0.2f, 0.2f};
  centre(list);
  EXPECT_EQ(stats.volumeUploads, 1u);
  EXPECT_EQ(stats.transferUploads, 2u);
  EXPECT_EQ(stats.occupancyUpdates, 2u);
}

TEST_F(GlRendererTest, EmptyBricksAreSkippedWithoutChangingTheImage) {
  // A thin opaque-ish slab of voxels in an otherwise empty 64³ volume: the slab's
  // neighbourhood bricks are the only occupied ones.
  RenderList list;
  VolumeInstance v = makeVolume(1, 64, glm::vec3(0), glm::vec3(1.0f),
                                [](int, int, int k) { return k >= 20 && k < 44 ? 255 : 0; });
  v.transfer.key = {0.0f, 0.999f, 1.0f};
  v.transfer.color = {glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(1.0f, 0.5f, 0.0f)};
  v.transfer.opacity = {0.0f, 0.0f, 0.5f};
  v.unitDistanceWorld = 1.0f;
  list.volumes.push_back(v);
  // Between the centres of voxels 20 and 43 every sample reads exactly 255 (23 voxels of
  // 2/64); the ramps either side stay below the 0.999 key, so they add nothing.
  glm::vec4 c = centre(list, 0.25f);
  float inner = 23.0f * 2.0f / 64.0f;
  float opacityInner = 1.0f - std::exp(-sigmaOf(0.5f) * inner);
  expectColor(c, glm::vec3(1.0f, 0.5f, 0.0f) * opacityInner, 2.0f * tolerance);
}

TEST(GlWindow, RendersTheConstantBoxInAHiddenGlfwWindow) {
  if (!gl::glfwAvailable()) GTEST_SKIP() << "built without GLFW";
  [[maybe_unused]] GlxLeakCheckOff mesaGlxLeaks;
  std::unique_ptr<Xvfb> server;
  const char* existing = std::getenv("DISPLAY");
  if (existing == nullptr || *existing == '\0') {
    server = std::make_unique<Xvfb>();
    if (server->display().empty()) GTEST_SKIP() << "no X display and Xvfb did not start";
    setenv("DISPLAY", server->display().c_str(), 1);
  }
  Diagnostics diagnostics;
  auto renderer =
      GlRenderer::createWindow(imageSize, imageSize, false, "volscene test", diagnostics);
  if (server) unsetenv("DISPLAY");
  if (!renderer) GTEST_SKIP() << diagnostics.str();
  EXPECT_EQ(renderer->platform().name(), "GLFW");
  std::printf("GLFW GL_VERSION %s GL_RENDERER %s\n", renderer->glVersion().c_str(),
              renderer->glRenderer().c_str());
  RenderList list;
  glm::vec3 color(0.5f, 1.0f, 0.0f);
  list.volumes.push_back(constantBox(1, glm::vec3(0), glm::vec3(1.0f), color, 0.5f));
  GlImage image = renderer->render(list, {}, diagnostics);
  renderer->present();
  EXPECT_FALSE(diagnostics.hasErrors()) << diagnostics.str();
  expectColor(image.at(imageSize / 2, imageSize / 2), color * 0.75f);
}

}  // namespace
}  // namespace volscene
