// The slicing GL methods (slices3d, slices2d) against the CPU reference on small hand-built
// render lists, and against closed-form answers.

#include "render/gl/gl_slices.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "render/cpu/reference.h"
#include "render/gl/gl_clip_mask.h"
#include "render/gl/gl_renderer.h"
#include "runtime/tessellate.h"
#include "runtime/volume_generate.h"

namespace volscene {
namespace {

constexpr int imageSize = 96;
constexpr float pi = 3.14159265f;

const char* methodName(GlMethod method) {
  return method == GlMethod::slices3d   ? "slices3d"
         : method == GlMethod::slices2d ? "slices2d"
                                        : "raycast";
}

/// A camera `distance` from `target`, turned `yaw` about y then `pitch` about x (degrees).
Camera orbit(float yaw, float pitch, float distance, glm::vec3 target = glm::vec3(0.0f)) {
  Camera c;
  c.orientation = glm::angleAxis(glm::radians(yaw), glm::vec3(0, 1, 0)) *
                  glm::angleAxis(glm::radians(pitch), glm::vec3(1, 0, 0));
  c.position = target + c.orientation * glm::vec3(0.0f, 0.0f, distance);
  return c;
}

/// A generated n³ volume filling the world box [-1, 1]³ moved by `offset`, classified by a
/// colour ramp whose opacity (per voxel spacing) rises with the value.
VolumeInstance generated(uint64_t id, GeneratedVolume kind, int n,
                         glm::vec3 offset = glm::vec3(0.0f)) {
  VolumeInstance v;
  v.id = id;
  v.data = generateVolume(kind, glm::ivec3(n));
  v.indexToWorld = glm::translate(glm::mat4(1.0f), offset) * glm::mat4(v.data->indexToLocal());
  v.valueRange = {0.0f, 255.0f};
  v.transfer.key = {0.0f, 0.25f, 0.6f, 1.0f};
  v.transfer.color = {glm::vec3(0.0f), glm::vec3(0.9f, 0.3f, 0.1f), glm::vec3(0.2f, 0.8f, 0.4f),
                      glm::vec3(1.0f)};
  v.transfer.opacity = {0.0f, 0.04f, 0.12f, 0.3f};
  v.unitDistanceWorld = 2.0f / static_cast<float>(n);
  return v;
}

std::shared_ptr<Mesh> quadMesh(float half, glm::vec4 color) {
  auto m = std::make_shared<Mesh>();
  m->positions = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  m->colors.assign(4, color);
  m->indices = {0, 1, 2, 0, 2, 3};
  m->solid = false;
  return m;
}

/// An unlit translucent quad of side 2·half, placed by `model`.
SurfaceBatch quad(uint64_t id, float half, glm::vec4 color, glm::mat4 model) {
  SurfaceBatch b;
  b.id = id;
  b.mesh = quadMesh(half, color);
  b.modelMatrix = model;
  b.material.lit = false;
  return b;
}

SurfaceBatch litSphere(uint64_t id, float radius, float transparency, glm::vec3 centre) {
  SphereDesc desc;
  desc.radius = radius;
  desc.solid = false;
  SurfaceBatch b;
  b.id = id;
  b.mesh = std::make_shared<Mesh>(tessellate(desc, 24).mesh);
  b.modelMatrix = glm::translate(glm::mat4(1.0f), centre);
  b.material.diffuseColor = {0.9f, 0.8f, 0.2f};
  b.material.transparency = transparency;
  return b;
}

SurfaceBatch opaqueBox(uint64_t id, glm::vec3 size, glm::mat4 model) {
  BoxDesc desc;
  desc.size = size;
  SurfaceBatch b;
  b.id = id;
  b.mesh = std::make_shared<Mesh>(tessellate(desc).mesh);
  b.modelMatrix = model;
  b.material.diffuseColor = {0.3f, 0.5f, 0.9f};
  return b;
}

Light headlight(const Camera& camera) {
  Light l;
  l.headlight = true;
  l.direction = camera.orientation * glm::vec3(0, 0, -1);
  return l;
}

RenderList withCamera(Camera camera) {
  RenderList list;
  list.camera = camera;
  list.background.skyColor = {glm::vec3(0.1f, 0.1f, 0.15f)};
  list.lights.push_back(headlight(camera));
  return list;
}

class GlSlices : public ::testing::Test {
 protected:
  void SetUp() override {
    renderer = GlRenderer::createHeadless(imageSize, imageSize, diagnostics);
    ASSERT_NE(renderer, nullptr) << diagnostics.str();
  }

  GlImage render(const RenderList& list, GlMethod method, float step = 1.0f,
                 bool preIntegrated = false) {
    GlRenderOptions options;
    options.method = method;
    options.step = step;
    options.preIntegrated = preIntegrated;
    GlImage image = renderer->render(list, options, diagnostics);
    EXPECT_FALSE(diagnostics.hasErrors()) << diagnostics.str();
    return image;
  }

  /// One method at one step, with the PSNR it must reach against the reference.
  struct Check {
    GlMethod method;
    float step;
    double floor;
    bool preIntegrated = false;
  };

  /// Each check's PSNR against the reference, printed; the images are written to the test temporary
  /// directory when a check is below its floor.
  void expectPsnr(const std::string& name, const RenderList& list,
                  std::initializer_list<Check> checks) {
    RgbaImage reference = renderReference(list, imageSize, imageSize);
    for (const Check& check : checks) {
      RgbaImage actual = render(list, check.method, check.step, check.preIntegrated).opaque();
      double db = psnr(actual, reference);
      std::printf("GlSlices %-14s %s%s step %.1f: %5.1f dB (floor %.0f)\n", name.c_str(),
                  methodName(check.method), check.preIntegrated ? " pre-integrated" : "",
                  static_cast<double>(check.step), db, check.floor);
      EXPECT_GE(db, check.floor) << name << " " << methodName(check.method) << " step "
                                 << check.step;
      if (db >= check.floor) continue;
      std::string stem = (std::filesystem::path(::testing::TempDir()) /
                          ("GlSlices_" + name + "_" + methodName(check.method)))
                             .string();
      writeImage(actual, stem + "_actual.png");
      writeImage(reference, stem + "_reference.png");
      writeImage(differenceImage(actual, reference, 4.0f), stem + "_difference.png");
      std::printf("  images at %s_*.png\n", stem.c_str());
    }
  }

  /// Both methods at the default step and at half of it. Floors: slices3d samples as raycast
  /// does (both reach 40 dB at step 1 on these lists, 52 at 0.5); slices2d samples each slice on
  /// its voxel-centre plane only, which costs it about 10 dB at step 1 on Shepp–Logan's edges.
  void expectBothMethods(const std::string& name, const RenderList& list) {
    expectPsnr(name, list,
               {{GlMethod::slices3d, 1.0f, 39.0},
                {GlMethod::slices3d, 0.5f, 48.0},
                {GlMethod::slices2d, 1.0f, 29.0},
                {GlMethod::slices2d, 0.5f, 40.0}});
  }

  Diagnostics diagnostics;
  std::unique_ptr<GlRenderer> renderer;
};

TEST_F(GlSlices, ConstantBoxFollowsTheEmissionAbsorptionIntegral) {
  // A 2×2×2 box of constant colour and opacity α per unit: the centre ray crosses 2 units.
  glm::vec3 color(1.0f, 0.5f, 0.25f);
  float alpha = 0.5f;
  RenderList list = withCamera(orbit(0.0f, 0.0f, 5.0f));
  list.background.skyColor = {glm::vec3(0.0f)};
  VolumeInstance box = generated(1, GeneratedVolume::sphereDistance, 16);
  box.transfer.key = {0.0f, 1.0f};
  box.transfer.color = {color, color};
  box.transfer.opacity = {alpha, alpha};
  box.unitDistanceWorld = 1.0f;
  list.volumes.push_back(box);
  float opacity = 1.0f - std::exp(2.0f * std::log(1.0f - alpha));
  for (GlMethod method : {GlMethod::slices3d, GlMethod::slices2d})
    for (float step : {1.0f, 0.5f, 0.3f, 2.0f}) {
      GlImage image = render(list, method, step);
      glm::vec4 c = image.at(imageSize / 2, imageSize / 2);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(c[i], color[i] * opacity, 3.0f / 255.0f) << methodName(method) << " " << step;
      EXPECT_NEAR(c.a, opacity, 3.0f / 255.0f) << methodName(method) << " " << step;
    }
}

TEST_F(GlSlices, VolumeAlone) {
  RenderList list = withCamera(orbit(30.0f, -20.0f, 4.5f));
  list.volumes.push_back(generated(1, GeneratedVolume::sheppLogan, 48));
  expectBothMethods("volume", list);
}

TEST_F(GlSlices, TranslucentSphereInsideAVolume) {
  RenderList list = withCamera(orbit(20.0f, -15.0f, 4.5f));
  list.volumes.push_back(generated(1, GeneratedVolume::sheppLogan, 48));
  list.surfaces.push_back(litSphere(2, 0.45f, 0.6f, glm::vec3(0.1f, 0.0f, 0.0f)));
  expectBothMethods("sphere", list);
}

TEST_F(GlSlices, TwoIntersectingQuadsThroughAVolume) {
  RenderList list = withCamera(orbit(10.0f, -10.0f, 4.5f));
  list.volumes.push_back(generated(1, GeneratedVolume::blobs, 48));
  glm::mat4 a = glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(0, 1, 0));
  glm::mat4 b = glm::rotate(glm::mat4(1.0f), -0.6f, glm::vec3(0, 1, 0));
  list.surfaces.push_back(quad(2, 0.8f, glm::vec4(0.2f, 0.4f, 1.0f, 0.5f), a));
  list.surfaces.push_back(quad(3, 0.8f, glm::vec4(1.0f, 0.9f, 0.1f, 0.4f), b));
  expectBothMethods("quads", list);
}

TEST_F(GlSlices, OpaqueBoxInsideAVolume) {
  RenderList list = withCamera(orbit(35.0f, -25.0f, 4.5f));
  list.volumes.push_back(generated(1, GeneratedVolume::sheppLogan, 48));
  list.surfaces.push_back(
      opaqueBox(2, glm::vec3(0.7f), glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(1, 1, 0))));
  expectBothMethods("opaque box", list);
}

TEST_F(GlSlices, TwoOverlappingVolumes) {
  RenderList list = withCamera(orbit(25.0f, -10.0f, 5.5f));
  list.volumes.push_back(generated(1, GeneratedVolume::sheppLogan, 40));
  list.volumes.push_back(generated(2, GeneratedVolume::blobs, 32, glm::vec3(0.6f, 0.3f, 0.2f)));
  expectBothMethods("two volumes", list);
}

TEST_F(GlSlices, CameraInsideTheVolume) {
  Camera camera = orbit(15.0f, 0.0f, 0.4f, glm::vec3(0.05f, 0.1f, 0.0f));
  camera.nearDistance = 0.05f;
  RenderList list = withCamera(camera);
  list.volumes.push_back(generated(1, GeneratedVolume::sheppLogan, 48));
  list.surfaces.push_back(quad(2, 0.5f, glm::vec4(1.0f, 1.0f, 1.0f, 0.3f),
                               glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -0.5f))));
  expectBothMethods("camera inside", list);
}

TEST_F(GlSlices, ClipBoxCutsVolumeAndSurface) {
  RenderList list = withCamera(orbit(40.0f, -30.0f, 4.5f));
  ClipRegion cut;
  cut.mode = ClipRegion::Mode::outside;
  ClipShape box;
  box.size = glm::vec3(1.2f);
  box.worldToShape = glm::translate(glm::mat4(1.0f), glm::vec3(-0.6f, -0.6f, -0.5f));
  cut.shapes.push_back(box);
  list.clipRegions.push_back(cut);
  VolumeInstance v = generated(1, GeneratedVolume::sheppLogan, 48);
  v.clipRegions = {0};
  list.volumes.push_back(v);
  SurfaceBatch q = quad(2, 0.9f, glm::vec4(0.9f, 0.2f, 0.9f, 0.5f), glm::mat4(1.0f));
  q.clipRegions = {0};
  list.surfaces.push_back(q);
  expectBothMethods("clip box", list);
}

/// A closed octahedron with vertices at ±radius on each axis.
std::shared_ptr<Mesh> octahedron(float radius) {
  auto m = std::make_shared<Mesh>();
  m->positions = {{radius, 0, 0},  {-radius, 0, 0}, {0, radius, 0},
                  {0, -radius, 0}, {0, 0, radius},  {0, 0, -radius}};
  m->indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  return m;
}

TEST(GlClipMask, ParityVoxelisationOfAnOctahedron) {
  // Cell centres on a 20³ grid over [-1, 1]³; inside where |x| + |y| + |z| < 0.9.
  glm::ivec3 dims(20);
  std::vector<uint8_t> mask =
      gl::voxeliseMesh(*octahedron(0.9f), glm::vec3(-1.0f), glm::vec3(1.0f), dims);
  ASSERT_EQ(mask.size(), 8000u);
  int wrong = 0, inside = 0;
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) {
        glm::vec3 p = (glm::vec3(i, j, k) + 0.5f) * 0.1f - 1.0f;
        bool expected = std::abs(p.x) + std::abs(p.y) + std::abs(p.z) < 0.9f;
        uint8_t v = mask[static_cast<size_t>((k * 20 + j) * 20 + i)];
        wrong += (v == 255) != expected ? 1 : 0;
        inside += v == 255 ? 1 : 0;
      }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(inside, 500);
}

TEST_F(GlSlices, MeshClipCutsVolumeAndSurface) {
  // Every method against the reference's exact ray-mesh test; the bounding box of the
  // octahedron (what GL once used) gives 19.5 dB here.
  RenderList list = withCamera(orbit(35.0f, -25.0f, 4.5f));
  ClipRegion keep;
  ClipShape solid;
  solid.kind = ClipShape::Kind::mesh;
  solid.mesh = octahedron(1.1f);
  solid.worldToShape = glm::inverse(glm::rotate(
      glm::translate(glm::mat4(1.0f), glm::vec3(0.1f, 0.0f, 0.1f)), 0.6f, glm::vec3(1, 1, 0)));
  keep.shapes.push_back(solid);
  list.clipRegions.push_back(keep);
  VolumeInstance v = generated(1, GeneratedVolume::sheppLogan, 48);
  v.clipRegions = {0};
  list.volumes.push_back(v);
  SurfaceBatch q = quad(2, 0.9f, glm::vec4(0.9f, 0.2f, 0.9f, 0.5f), glm::mat4(1.0f));
  q.clipRegions = {0};
  list.surfaces.push_back(q);
  expectPsnr("mesh clip", list,
             {{GlMethod::raycast, 0.5f, 40.0},
              {GlMethod::slices3d, 0.5f, 40.0},
              {GlMethod::slices2d, 0.5f, 36.0}});
  // The mask is made once for the mesh and reused while it stays.
  uint64_t uploads = renderer->stats().clipMaskUploads;
  EXPECT_GE(uploads, 1u);
  render(list, GlMethod::raycast, 0.5f);
  EXPECT_EQ(renderer->stats().clipMaskUploads, uploads);
}

TEST_F(GlSlices, Slices2dAcrossTheStackSwitch) {
  // About the volume's y axis: the stack is z up to 45°, x beyond; the worst angle is near
  // the switch, where the path through a slice is longest (Δ = spacing / cos θ).
  for (float angle : {0.0f, 30.0f, 44.0f, 46.0f, 60.0f}) {
    RenderList list = withCamera(orbit(angle, 0.0f, 4.5f));
    list.volumes.push_back(generated(1, GeneratedVolume::sheppLogan, 48));
    list.surfaces.push_back(quad(2, 0.7f, glm::vec4(0.3f, 0.9f, 0.9f, 0.4f),
                                 glm::rotate(glm::mat4(1.0f), 0.5f * pi, glm::vec3(0, 1, 0))));
    expectPsnr("angle " + std::to_string(static_cast<int>(angle)), list,
               {{GlMethod::slices2d, 1.0f, 28.0}, {GlMethod::slices2d, 0.5f, 40.0}});
  }
}

TEST_F(GlSlices, SurfacesAloneAreSortedBackToFront) {
  RenderList list = withCamera(orbit(0.0f, 0.0f, 4.0f));
  list.surfaces.push_back(quad(1, 1.0f, glm::vec4(1, 0, 0, 0.5f), glm::mat4(1.0f)));
  list.surfaces.push_back(quad(2, 0.5f, glm::vec4(0, 1, 0, 0.5f),
                               glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 0.5f))));
  glm::vec4 c = render(list, GlMethod::slices3d).at(imageSize / 2, imageSize / 2);
  // The green quad is nearer: green over red over the sky.
  glm::vec3 sky(0.1f, 0.1f, 0.15f);
  glm::vec3 expected = 0.5f * glm::vec3(0, 1, 0) + 0.5f * (0.5f * glm::vec3(1, 0, 0) + 0.5f * sky);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c[i], expected[i], 1.5f / 255.0f);
  EXPECT_NEAR(c.a, 0.75f, 1.5f / 255.0f);
}

// A thin opaque shell (values 0.45..0.5 of the distance field) behind a translucent quad:
// samples a slab or step apart step over it in places; pre-integration sees every value
// between a slab's front and back.
RenderList thinShellWorld() {
  RenderList list = withCamera(orbit(20.0f, -10.0f, 4.5f));
  VolumeInstance v = generated(1, GeneratedVolume::sphereDistance, 48);
  v.transfer.key = {0.0f, 0.44f, 0.45f, 0.5f, 0.51f, 1.0f};
  v.transfer.color = {glm::vec3(0),
                      glm::vec3(1, 0.5f, 0),
                      glm::vec3(1, 0.8f, 0.2f),
                      glm::vec3(1, 0.8f, 0.2f),
                      glm::vec3(0.2f, 0.5f, 1),
                      glm::vec3(0)};
  v.transfer.opacity = {0.0f, 0.0f, 0.6f, 0.6f, 0.0f, 0.0f};
  list.volumes.push_back(v);
  list.surfaces.push_back(quad(2, 0.6f, glm::vec4(0.9f, 0.9f, 0.9f, 0.3f), glm::mat4(1.0f)));
  return list;
}

TEST_F(GlSlices, PreIntegrationResolvesAThinShellAtACoarseStep) {
  RenderList list = thinShellWorld();
  expectPsnr("thin shell", list,
             {{GlMethod::slices3d, 4.0f, 20.0},
              {GlMethod::slices3d, 4.0f, 30.0, true},
              {GlMethod::slices3d, 1.0f, 35.0, true}});
}

TEST_F(GlSlices, RaycastPreIntegrationBeatsPostClassificationAtStepTwo) {
  // At step 2 post-classified samples step over the shell in places.
  RenderList list = thinShellWorld();
  RgbaImage reference = renderReference(list, imageSize, imageSize);
  double post = psnr(render(list, GlMethod::raycast, 2.0f).opaque(), reference);
  double pre = psnr(render(list, GlMethod::raycast, 2.0f, true).opaque(), reference);
  double fine = psnr(render(list, GlMethod::raycast, 0.5f, true).opaque(), reference);
  std::printf(
      "GlSlices thin shell raycast step 2: %.1f dB post-classified, %.1f dB pre-integrated;"
      " step 0.5 pre-integrated %.1f dB\n",
      post, pre, fine);
  // Measured on llvmpipe (Mesa 22.3): 36, 56 and 57 dB (one chord a step: 36, 51 and 57).
  EXPECT_GE(pre, post + 10.0);
  EXPECT_GE(pre, 46.0);
  EXPECT_GE(fine, 52.0);
}

TEST_F(GlSlices, PagedVolumeUnderABudgetMatchesTheWholeTexture) {
  // A lit 64³ volume under a budget of 3/4 of its bytes is paged (16³ voxels a page, 24
  // slots of 20³ texels); only the pages where the classification has opacity are uploaded,
  // and the image is the one the whole texture gives.
  RenderList list = withCamera(orbit(30.0f, -20.0f, 4.0f));
  // A ball of radius 0.2 (6.4 voxels) about the centre: the 8 pages around it.
  VolumeInstance v = generated(1, GeneratedVolume::sphereDistance, 64);
  v.transfer.key = {0.0f, 0.8f, 0.9f, 1.0f};
  v.transfer.opacity = {0.0f, 0.0f, 0.3f, 0.6f};
  v.material = SurfaceMaterial{};
  list.volumes.push_back(v);
  list.surfaces.push_back(quad(2, 0.6f, glm::vec4(0.9f, 0.9f, 0.9f, 0.3f), glm::mat4(1.0f)));
  // A second volume, uploaded whole, overlapping its box: the slicing methods once took the
  // paged one's atlas extent from textureSize of the indexed sampler array, which gave the
  // other volume's on llvmpipe (43 to 56 dB), and ray casting sampled the paged one wherever
  // the other's brick was occupied, in pages that are not resident (44.5 dB).
  list.volumes.push_back(generated(2, GeneratedVolume::blobs, 16, {1.6f, 0.0f, 0.0f}));
  Diagnostics pagedDiagnostics;
  auto paged = GlRenderer::createHeadless(imageSize, imageSize, pagedDiagnostics);
  ASSERT_NE(paged, nullptr);
  // Every method draws the paged volume from the same atlas, uploaded once, and gives the
  // whole texture's image (to the bit on llvmpipe, Mesa 22.3).
  for (GlMethod method : {GlMethod::raycast, GlMethod::slices3d, GlMethod::slices2d}) {
    GlImage whole = render(list, method, 0.5f);
    uint64_t wholeBytes = renderer->stats().volumeBytes;
    EXPECT_EQ(wholeBytes, 64u * 64u * 64u + 16u * 16u * 16u);
    // The ball is drawn: the centre is far from the sky colour.
    glm::vec4 middle = whole.at(imageSize / 2, imageSize / 2);
    EXPECT_GT(glm::length(glm::vec3(middle) - glm::vec3(0.1f, 0.1f, 0.15f)), 0.2f)
        << methodName(method);

    GlRenderOptions options;
    options.method = method;
    options.step = 0.5f;
    options.textureBudget = 64u * 64u * 64u * 3 / 4;
    GlImage image = paged->render(list, options, pagedDiagnostics);
    EXPECT_FALSE(pagedDiagnostics.hasErrors()) << pagedDiagnostics.str();
    EXPECT_EQ(pagedDiagnostics.str(), "");
    uint64_t pagedBytes = paged->stats().volumeBytes;
    double db = psnr(image.opaque(), whole.opaque());
    std::printf("GlSlices paged volume %s: %llu bytes uploaded against %llu whole, %.1f dB\n",
                methodName(method), static_cast<unsigned long long>(pagedBytes),
                static_cast<unsigned long long>(wholeBytes), db);
    EXPECT_EQ(pagedBytes, 8u * 20u * 20u * 20u + 16u * 16u * 16u);
    EXPECT_GE(db, 60.0) << methodName(method);
  }
}

/// A constant box of `n`³ voxels, centre ± half, with colour `color` and opacity `alpha` per
/// world unit.
VolumeInstance constantBox(uint64_t id, int n, glm::vec3 centre, float half, glm::vec3 color,
                           float alpha) {
  VolumeInstance v = generated(id, GeneratedVolume::sphereDistance, n);
  v.indexToWorld = glm::translate(glm::mat4(1.0f), centre) *
                   glm::scale(glm::mat4(1.0f), glm::vec3(half)) * v.indexToWorld;
  v.transfer.key = {0.0f, 1.0f};
  v.transfer.color = {color, color};
  v.transfer.opacity = {alpha, alpha};
  v.unitDistanceWorld = 1.0f;
  return v;
}

/// Two overlapping constant boxes in one `sorted` MultiVolume, the smaller one in front of
/// the other's centre, and a translucent quad through both.
RenderList sortedBoxesWorld() {
  RenderList list = withCamera(orbit(25.0f, -15.0f, 4.5f));
  list.volumes.push_back(constantBox(1, 24, glm::vec3(0.0f), 1.0f, glm::vec3(1, 0.4f, 0.1f), 0.6f));
  list.volumes.push_back(
      constantBox(2, 16, glm::vec3(0.3f, 0.2f, 0.5f), 0.45f, glm::vec3(0.1f, 0.5f, 1), 0.8f));
  for (VolumeInstance& v : list.volumes) v.sortedGroup = 0;
  list.surfaces.push_back(quad(3, 0.7f, glm::vec4(1.0f, 1.0f, 1.0f, 0.3f),
                               glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 0))));
  return list;
}

TEST_F(GlSlices, SortedGroupCompositesEachMemberWholeBetweenCuts) {
  // Where the small box lies, it is composited in front of the large one's part beside it
  // (the part in front of the small box's entry face, and the quad, cut the ray first).
  // Floors: slices3d reaches 71 dB on llvmpipe (its slices share the cuts exactly); slices2d
  // 50, its two stacks being offset by part of a voxel, so that a cut falls inside a slice
  // of the other volume.
  RenderList list = sortedBoxesWorld();
  expectPsnr("sorted", list, {{GlMethod::slices3d, 1.0f, 60.0}, {GlMethod::slices2d, 1.0f, 44.0}});
  // Interleaved, the boxes mix where they overlap: far from the sorted reference.
  RgbaImage reference = renderReference(list, imageSize, imageSize);
  for (VolumeInstance& v : list.volumes) v.sortedGroup = -1;
  for (GlMethod method : {GlMethod::slices3d, GlMethod::slices2d}) {
    double db = psnr(render(list, method).opaque(), reference);
    std::printf("GlSlices sorted, drawn interleaved %s: %.1f dB\n", methodName(method), db);
    EXPECT_LT(db, 35.0);
  }
}

/// A clip shape of `kind` placed by `shapeToWorld`.
ClipShape clipShape(ClipShape::Kind kind, glm::mat4 shapeToWorld) {
  ClipShape shape;
  shape.kind = kind;
  shape.worldToShape = glm::inverse(shapeToWorld);
  return shape;
}

TEST_F(GlSlices, SortedGroupIsCutAtClipSurfaces) {
  // The nearer (small) box kept only inside a shape towards its back: where the ray runs
  // through its clipped-away front part, the large box there lies in front of the small box's
  // kept part, as the reference's clip crossings cut the ray. Cut at the box faces alone, every
  // method gave 30-32 dB with each shape. Floors: on llvmpipe (Mesa 22.3) raycast reaches
  // 104 dB with the analytic shapes (the cuts are the reference's, the boxes constant),
  // slices3d 69, slices2d 51 (its stacks offset as in the test above); with the mesh, whose GL
  // cuts are where its voxel mask changes, raycast 63 and slices3d 62.
  glm::mat4 back = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.25f, 0.15f, 0.25f)),
                               0.5f, glm::vec3(1, 0, 1));
  ClipShape box = clipShape(ClipShape::Kind::box, back);
  box.size = glm::vec3(0.8f);
  ClipShape sphere = clipShape(ClipShape::Kind::sphere, back);
  sphere.radius = 0.5f;
  ClipShape cylinder = clipShape(ClipShape::Kind::cylinder, back);
  cylinder.radius = 0.45f;
  cylinder.height = 0.9f;
  ClipShape cone = clipShape(ClipShape::Kind::cone, back);
  cone.radius = 0.7f;
  cone.height = 1.2f;
  ClipShape plane = clipShape(ClipShape::Kind::halfSpace, glm::mat4(1.0f));
  plane.plane = glm::vec4(glm::normalize(glm::vec3(-0.5f, -0.2f, -1.0f)), 0.45f);
  ClipShape mesh = clipShape(ClipShape::Kind::mesh, back);
  mesh.mesh = octahedron(0.7f);
  // Two shapes to a region (their union, both surfaces cutting the ray), so that fewer worlds
  // are rendered under the sanitizers.
  for (const auto& [name, shapes] :
       {std::pair<std::string, std::vector<ClipShape>>{"box+cylinder", {box, cylinder}},
        {"sphere+cone", {sphere, cone}},
        {"plane", {plane}},
        {"mesh", {mesh}}}) {
    RenderList list = sortedBoxesWorld();
    list.clipRegions.push_back({ClipRegion::Mode::inside, shapes});
    list.volumes[1].clipRegions = {0};
    bool masked = shapes[0].kind == ClipShape::Kind::mesh;
    expectPsnr("sorted " + name, list,
               {{GlMethod::raycast, 1.0f, masked ? 58.0 : 90.0},
                {GlMethod::slices3d, 1.0f, masked ? 57.0 : 64.0},
                {GlMethod::slices2d, 1.0f, 46.0}});
  }
}

TEST_F(GlSlices, PerspectiveFalseSamplesParallelLines) {
  // A wide field of view, the volume off the view axis: its parallel image differs from the
  // perspective one by far more than the floors.
  Camera camera = orbit(30.0f, -20.0f, 2.6f, glm::vec3(0.5f, 0.3f, 0.0f));
  camera.fieldOfView = 1.3f;
  RenderList list = withCamera(camera);
  VolumeInstance v = generated(1, GeneratedVolume::sheppLogan, 48);
  v.perspective = false;
  list.volumes.push_back(v);
  list.surfaces.push_back(litSphere(2, 0.4f, 0.5f, glm::vec3(0.2f, 0.1f, 0.3f)));
  expectBothMethods("parallel", list);
  RgbaImage reference = renderReference(list, imageSize, imageSize);
  list.volumes[0].perspective = true;
  for (GlMethod method : {GlMethod::slices3d, GlMethod::slices2d}) {
    double db = psnr(render(list, method).opaque(), reference);
    std::printf("GlSlices parallel, drawn in perspective %s: %.1f dB\n", methodName(method), db);
    EXPECT_LT(db, 29.0);
  }
}

TEST_F(GlSlices, SliceRectangleSortsWithVolumeAndQuad) {
  // A lit slice across y of one volume through another volume, and a translucent quad
  // crossing both: each covers the others on one side of their crossings.
  RenderList list = withCamera(orbit(20.0f, -35.0f, 4.5f));
  VolumeInstance slice = generated(1, GeneratedVolume::blobs, 32);
  slice.slice = 13;
  slice.sliceAxis = 1;
  slice.transfer.opacity = {0.0f, 0.3f, 0.6f, 0.9f};
  slice.material = SurfaceMaterial{};
  list.volumes.push_back(slice);
  list.volumes.push_back(generated(2, GeneratedVolume::sheppLogan, 40, glm::vec3(0.4f, 0.3f, 0)));
  list.surfaces.push_back(quad(3, 0.8f, glm::vec4(0.9f, 0.2f, 0.2f, 0.5f),
                               glm::rotate(glm::mat4(1.0f), 1.2f, glm::vec3(1, 0, 0))));
  expectBothMethods("slice", list);
  // The slice is a rectangle, not the integrated volume.
  RgbaImage reference = renderReference(list, imageSize, imageSize);
  list.volumes[0].slice = -1;
  double db = psnr(render(list, GlMethod::slices3d).opaque(), reference);
  std::printf("GlSlices slice, drawn whole: %.1f dB\n", db);
  EXPECT_LT(db, 35.0);
}

// Shepp–Logan's skull is a shell one or two voxels thick with hard edges: between two samples
// a voxel apart the data rises to its peak and falls again. Pre-integrating the chord between
// the samples cut the peak down (44 dB against post-classification's 52 on the hybrid bench
// world at step 1); two slabs through the step's middle sample keep it.
TEST_F(GlSlices, PreIntegrationKeepsTheHardEdgedShellThatPostClassificationSees) {
  RenderList list = withCamera(orbit(25.0f, -15.0f, 3.6f));
  VolumeInstance v = generated(1, GeneratedVolume::sheppLogan, 64);
  v.transfer.key = {0.0f, 0.05f, 0.25f, 0.5f, 1.0f};
  v.transfer.color = {glm::vec3(0.0f), glm::vec3(0.3f, 0.3f, 0.4f), glm::vec3(0.9f, 0.6f, 0.5f),
                      glm::vec3(1.0f, 0.9f, 0.8f), glm::vec3(1.0f)};
  v.transfer.opacity = {0.0f, 0.02f, 0.08f, 0.3f, 0.6f};
  v.unitDistanceWorld = 0.1f;
  list.volumes.push_back(v);
  RgbaImage reference = renderReference(list, imageSize, imageSize);
  for (GlMethod method : {GlMethod::raycast, GlMethod::slices3d}) {
    double post = psnr(render(list, method, 1.0f).opaque(), reference);
    double pre = psnr(render(list, method, 1.0f, true).opaque(), reference);
    std::printf(
        "GlSlices hard-edged shell %s step 1: %.1f dB post-classified, %.1f pre-integrated\n",
        methodName(method), post, pre);
    EXPECT_GE(pre, post + 1.0) << methodName(method);
  }
}

/// A table entry as the slab it stands for, `thickness` world units thick.
struct Slab {
  glm::vec3 color;  // premultiplied
  float opacity;
};

Slab slabOf(glm::vec4 entry, float thickness) {
  float opacity = 1.0f - std::exp(-entry.a * thickness);
  return {entry.a > 0.0f ? glm::vec3(entry) / entry.a * opacity : glm::vec3(0.0f), opacity};
}

/// Extinction per world unit of a transfer entry's opacity.
float extinctionOf(float opacity, float extinction) {
  return -std::log(1.0f - opacity) * extinction;
}

TEST(GlSlicesPreIntegration, EqualValuesGiveTheConstantSlab) {
  TransferFunction tf;
  tf.key = {0.0f, 0.5f, 1.0f};
  tf.color = {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
  tf.opacity = {0.0f, 0.5f, 0.9f};
  const int size = 64;
  const float extinction = 2.0f, thickness = 0.3f;
  std::vector<glm::vec4> table = gl::preIntegrationTable(tf, extinction, thickness, size);
  ASSERT_EQ(table.size(), static_cast<size_t>(size * size));
  for (int i : {0, 10, 31, 32, 50, 63}) {
    glm::vec4 c = tf.evaluate(static_cast<float>(i) / (size - 1));
    glm::vec4 entry = table[static_cast<size_t>(i * size + i)];
    float sigma = extinctionOf(c.a, extinction);
    EXPECT_NEAR(entry.a, sigma, 1e-4f * sigma + 1e-6f) << i;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(entry[k], c[k] * sigma, 1e-4f) << i;
  }
}

TEST(GlSlicesPreIntegration, ARampOfOpacityIntegratesInClosedForm) {
  // Opacity a·v with one colour: along a slab from value f to b the extinction per unit is
  // the mean of -ln(1 - a·v) over [f, b], ∫ -ln(1 - a·v) dv = ((1 - a·v)·ln(1 - a·v) + a·v) / a.
  const float a = 0.9f, extinction = 3.0f, thickness = 0.4f;
  TransferFunction tf;
  tf.key = {0.0f, 1.0f};
  tf.color = {glm::vec3(0.2f, 0.6f, 0.9f), glm::vec3(0.2f, 0.6f, 0.9f)};
  tf.opacity = {0.0f, a};
  const int size = 41;
  std::vector<glm::vec4> table = gl::preIntegrationTable(tf, extinction, thickness, size);
  auto primitive = [&](double v) { return ((1.0 - a * v) * std::log(1.0 - a * v) + a * v) / a; };
  for (auto [front, back] : {std::pair(0, 40), std::pair(40, 0), std::pair(10, 30),
                             std::pair(35, 5), std::pair(20, 21)}) {
    double f = front / 40.0, b = back / 40.0;
    auto sigma = static_cast<float>(extinction * (primitive(b) - primitive(f)) / (b - f));
    glm::vec4 entry = table[static_cast<size_t>(back * size + front)];
    EXPECT_NEAR(entry.a, sigma, 1e-3f * sigma) << front << " to " << back;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(entry[k] / entry.a, tf.color[0][k], 1e-5f) << front << " to " << back;
  }
}

TEST(GlSlicesPreIntegration, AStepInClassificationAttenuatesTheSlabsBackByItsFront) {
  // Red and thin below 0.5, blue and dense above: a slab crossing the step halfway is a red
  // half and a blue half, the nearer one dimming the farther (Engel's self-attenuation).
  TransferFunction tf;
  tf.key = {0.0f, 0.5f, 0.5f, 1.0f};
  tf.color = {glm::vec3(1, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, 1)};
  tf.opacity = {0.3f, 0.3f, 0.8f, 0.8f};
  const int size = 33;  // the step at entry 16
  const float thickness = 1.0f;
  std::vector<glm::vec4> table = gl::preIntegrationTable(tf, 1.0f, thickness, size);
  float red = std::exp(-0.5f * extinctionOf(0.3f, 1.0f) * thickness);
  float blue = std::exp(-0.5f * extinctionOf(0.8f, 1.0f) * thickness);
  for (auto [front, back] : {std::pair(0, 32), std::pair(8, 24)}) {
    Slab rising = slabOf(table[static_cast<size_t>(back * size + front)], thickness);
    Slab falling = slabOf(table[static_cast<size_t>(front * size + back)], thickness);
    EXPECT_NEAR(rising.opacity, 1.0f - red * blue, 2e-3f);
    EXPECT_NEAR(falling.opacity, rising.opacity, 1e-5f);
    EXPECT_NEAR(rising.color.r, 1.0f - red, 2e-3f);
    EXPECT_NEAR(rising.color.b, red * (1.0f - blue), 2e-3f);
    EXPECT_NEAR(falling.color.b, 1.0f - blue, 2e-3f);
    EXPECT_NEAR(falling.color.r, blue * (1.0f - red), 2e-3f);
  }
}

TEST(GlSlicesPreIntegration, MatchesABruteForceIntegrationOfTheSlab) {
  // The hybrid bench world's classification over slabs up to optical depth 3, against
  // 20000 post-classified sub-steps of the slab.
  TransferFunction tf;
  tf.key = {0.0f, 0.05f, 0.25f, 0.5f, 1.0f};
  tf.color = {glm::vec3(0.0f), glm::vec3(0.3f, 0.3f, 0.4f), glm::vec3(0.9f, 0.6f, 0.5f),
              glm::vec3(1.0f, 0.9f, 0.8f), glm::vec3(1.0f)};
  tf.opacity = {0.0f, 0.02f, 0.08f, 0.3f, 0.6f};
  const int size = 256;
  const float extinction = 10.0f, thickness = 0.33f;
  std::vector<glm::vec4> table = gl::preIntegrationTable(tf, extinction, thickness, size);
  for (auto [front, back] : {std::pair(0, 255), std::pair(255, 0), std::pair(3, 40),
                             std::pair(200, 60), std::pair(120, 130), std::pair(250, 251)}) {
    constexpr int steps = 20000;
    double length = static_cast<double>(thickness) / steps, transmittance = 1.0;
    glm::dvec3 color(0.0);
    for (int k = 0; k < steps; ++k) {
      double u = (k + 0.5) / steps;
      glm::vec4 c = tf.evaluate(static_cast<float>((front + (back - front) * u) / (size - 1)));
      double alpha = 1.0 - std::exp(-extinctionOf(c.a, extinction) * length);
      color += transmittance * alpha * glm::dvec3(c);
      transmittance *= 1.0 - alpha;
    }
    Slab slab = slabOf(table[static_cast<size_t>(back * size + front)], thickness);
    EXPECT_NEAR(slab.opacity, 1.0 - transmittance, 1e-4) << front << " to " << back;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(slab.color[k], color[k], 1e-3) << front << " to " << back;
  }
}

}  // namespace
}  // namespace volscene
