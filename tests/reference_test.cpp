#include "render/cpu/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "render/image.h"
#include "tests/analytic_scenes.h"

namespace volscene {
namespace {

constexpr float kTolerance = 1.0f / 255.0f;
constexpr int kSize = 33;  // odd: the centre pixel's ray is the view axis
constexpr int kCentre = kSize / 2;

/// A square facing +z at depth z, two triangles whose shared diagonal crosses the axis.
SurfaceBatch quad(glm::vec2 lo, glm::vec2 hi, float z, glm::vec4 color) {
  auto mesh = std::make_shared<Mesh>();
  mesh->positions = {{lo.x, lo.y, z}, {hi.x, lo.y, z}, {hi.x, hi.y, z}, {lo.x, hi.y, z}};
  mesh->colors.assign(4, color);
  mesh->indices = {0, 1, 2, 0, 2, 3};
  SurfaceBatch batch;
  batch.mesh = mesh;
  batch.material.lit = false;
  return batch;
}

RenderList baseScene() {
  RenderList list;
  list.camera.fieldOfView = 0.5f;
  return list;
}

double sigmaOf(double alpha, double unit) {
  return -std::log(1.0 - alpha) / unit;
}

glm::vec3 centre(const RgbaImage& image) {
  return glm::vec3(image.at(kCentre, kCentre));
}

void expectColor(glm::vec3 actual, glm::dvec3 expected, float tolerance = kTolerance) {
  EXPECT_NEAR(actual.r, expected.r, tolerance);
  EXPECT_NEAR(actual.g, expected.g, tolerance);
  EXPECT_NEAR(actual.b, expected.b, tolerance);
}

const glm::vec3 kRed{0.9f, 0.5f, 0.2f};
const glm::vec3 kBlue{0.1f, 0.3f, 0.95f};

TEST(ReferenceRender, ConstantBoxGivesTheClosedFormIntegral) {
  RenderList list = baseScene();
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f));
  RgbaImage image = renderReference(list, kSize, kSize);
  double sigma = sigmaOf(0.3, 0.5), d = 2.0;
  expectColor(centre(image), glm::dvec3(kRed) * (1.0 - std::exp(-sigma * d)));
  // Far from the box only the background shows.
  list.camera.position = {10.0f, 0.0f, 10.0f};
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.0));
}

TEST(ReferenceRender, TranslucentQuadSplitsTheIntegralAtItsDepth) {
  RenderList list = baseScene();
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f));
  glm::vec3 q(0.1f, 0.8f, 0.3f);
  double a = 0.5;
  list.surfaces.push_back(quad({-1, -1}, {1, 1}, 0.0f, glm::vec4(q, 0.5f)));
  glm::vec3 got = centre(renderReference(list, kSize, kSize));

  glm::dvec3 c(kRed), dq(q);
  double half = std::exp(-sigmaOf(0.3, 0.5) * 1.0), whole = half * half;
  glm::dvec3 exact = c * (1.0 - half) + half * (a * dq + (1.0 - a) * c * (1.0 - half));
  expectColor(got, exact);
  // Drawing the surface over the whole volume integral is a different, wrong answer.
  glm::dvec3 onTop = a * dq + (1.0 - a) * c * (1.0 - whole);
  EXPECT_GT(glm::length(glm::dvec3(got) - onTop), 10.0 * kTolerance);
  EXPECT_GT(std::abs(exact.r - onTop.r), kTolerance);
}

TEST(ReferenceRender, OverlappingBoxesMixExtinctionAndEmission) {
  RenderList list = baseScene();
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f));
  list.volumes.push_back(constantBox({-3, -3, 0}, {3, 3, 2}, kBlue, 0.6f, 1.0f));
  double sa = sigmaOf(0.3, 0.5), sb = sigmaOf(0.6, 1.0);
  glm::dvec3 ca(kRed), cb(kBlue);
  // From the viewer: z 2..1 blue alone, 1..0 both, 0..-1 red alone.
  glm::dvec3 mix = (sa * ca + sb * cb) / (sa + sb);
  double t1 = std::exp(-sb), t2 = std::exp(-(sa + sb));
  glm::dvec3 expected =
      cb * (1.0 - t1) + t1 * mix * (1.0 - t2) + t1 * t2 * ca * (1.0 - std::exp(-sa));
  expectColor(centre(renderReference(list, kSize, kSize)), expected);
}

TEST(ReferenceRender, SortedGroupCompositesEachVolumeWhole) {
  RenderList list = baseScene();
  // Two coincident boxes: mixed exactly they look alike whichever is nearer; sorted, the
  // nearer box centre (blue, shifted towards the viewer) goes over the other whole.
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f));
  list.volumes.push_back(constantBox({-3, -3, -0.999f}, {3, 3, 1.001f}, kBlue, 0.6f, 1.0f));
  for (VolumeInstance& v : list.volumes) v.sortedGroup = 0;
  double sa = sigmaOf(0.3, 0.5), sb = sigmaOf(0.6, 1.0);
  double ta = std::exp(-2.0 * sa), tb = std::exp(-2.0 * sb);
  glm::dvec3 sorted = glm::dvec3(kBlue) * (1.0 - tb) + tb * glm::dvec3(kRed) * (1.0 - ta);
  glm::vec3 got = centre(renderReference(list, kSize, kSize));
  expectColor(got, sorted, 2.0f * kTolerance);
  glm::dvec3 mixed = (sa * glm::dvec3(kRed) + sb * glm::dvec3(kBlue)) / (sa + sb) * (1.0 - ta * tb);
  EXPECT_GT(std::abs(got.b - mixed.b), 5.0f * kTolerance);
}

TEST(ReferenceRender, OpaqueQuadInsideVolumeEndsTheRay) {
  RenderList list = baseScene();
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f));
  glm::vec3 q(0.2f, 0.9f, 0.4f);
  list.surfaces.push_back(quad({-1, -1}, {1, 1}, 0.0f, glm::vec4(q, 1.0f)));
  DepthImage depth;
  ReferenceOptions options;
  options.depth = &depth;
  RgbaImage image = renderReference(list, kSize, kSize, options);
  double t = std::exp(-sigmaOf(0.3, 0.5));
  expectColor(centre(image), glm::dvec3(kRed) * (1.0 - t) + t * glm::dvec3(q));
  EXPECT_NEAR(depth.at(kCentre, kCentre), 10.0f, 1e-4f);
  EXPECT_TRUE(std::isinf(depth.at(0, 0)));  // beyond the quad's corner
}

TEST(ReferenceRender, CameraInsideVolumeIntegratesFromTheNearPlane) {
  RenderList list = baseScene();
  list.camera.position = {0.0f, 0.0f, 0.0f};
  list.camera.nearDistance = 0.1f;
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 3}, kBlue, 0.4f, 1.0f));
  double length = 1.0 - 0.1;
  expectColor(centre(renderReference(list, kSize, kSize)),
              glm::dvec3(kBlue) * (1.0 - std::exp(-sigmaOf(0.4, 1.0) * length)));
}

TEST(ReferenceRender, ClipBoxKeepsInsideOrOutside) {
  RenderList list = baseScene();
  list.volumes.push_back(constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f));
  // Clip box z 0 .. 0.5: not symmetric, so inside (0.5 thick) and outside (1.5) differ.
  ClipRegion region;
  ClipShape box;
  box.size = {10.0f, 10.0f, 0.5f};
  box.worldToShape = glm::inverse(glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 0.25f)));
  region.shapes.push_back(box);
  list.clipRegions.push_back(region);
  list.volumes[0].clipRegions = {0};
  // An opaque quad outside the clip box is clipped away too in inside mode.
  list.surfaces.push_back(quad({-1, -1}, {1, 1}, 0.75f, glm::vec4(1.0f)));
  list.surfaces[0].clipRegions = {0};
  double sigma = sigmaOf(0.3, 0.5);
  expectColor(centre(renderReference(list, kSize, kSize)),
              glm::dvec3(kRed) * (1.0 - std::exp(-sigma * 0.5)));

  list.clipRegions[0].mode = ClipRegion::Mode::outside;
  list.surfaces.clear();
  expectColor(centre(renderReference(list, kSize, kSize)),
              glm::dvec3(kRed) * (1.0 - std::exp(-sigma * 1.5)));
}

TEST(ReferenceRender, ParallelVolumeHasTheSameThicknessAtEveryPixel) {
  RenderList list = baseScene();
  list.camera.fieldOfView = 1.2f;
  list.volumes.push_back(constantBox({-30, -30, -1}, {30, 30, 1}, kRed, 0.3f, 0.5f));
  glm::dvec3 slab = glm::dvec3(kRed) * (1.0 - std::exp(-sigmaOf(0.3, 0.5) * 2.0));
  RgbaImage perspective = renderReference(list, kSize, kSize);
  list.volumes[0].perspective = false;
  RgbaImage parallel = renderReference(list, kSize, kSize);
  expectColor(glm::vec3(parallel.at(0, 0)), slab);
  expectColor(glm::vec3(parallel.at(kCentre, kCentre)), slab);
  // Perspective rays cross the slab obliquely at the corner: a longer path.
  EXPECT_GT(perspective.at(0, 0).r, parallel.at(0, 0).r + kTolerance);
}

/// A UV sphere of radius 1 with its poles on y and a vertex at (0, 0, 1); the seam at
/// phi = 0 shares its vertices, so the mesh is watertight.
std::shared_ptr<Mesh> sphereMesh(int rings, int segments) {
  auto mesh = std::make_shared<Mesh>();
  const double pi = 3.14159265358979323846;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      double theta = pi * i / rings, phi = 2.0 * pi * j / segments;
      glm::vec3 p(static_cast<float>(std::sin(theta) * std::sin(phi)),
                  static_cast<float>(std::cos(theta)),
                  static_cast<float>(std::sin(theta) * std::cos(phi)));
      mesh->positions.push_back(p);
      mesh->normals.push_back(p);
    }
  auto at = [&](int i, int j) { return static_cast<uint32_t>(i * segments + j % segments); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      mesh->indices.insert(mesh->indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh->indices.insert(mesh->indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return mesh;
}

TEST(ReferenceRender, LitSphereFollowsTheVrmlLightingEquation) {
  RenderList list = baseScene();
  SurfaceBatch sphere;
  sphere.mesh = sphereMesh(16, 32);
  sphere.material.diffuseColor = {0.8f, 0.4f, 0.2f};
  sphere.material.specularColor = {0.5f, 0.6f, 0.7f};
  sphere.material.emissiveColor = {0.05f, 0.0f, 0.1f};
  sphere.material.ambientIntensity = 0.3f;
  sphere.material.shininess = 0.1f;
  list.surfaces.push_back(sphere);
  Light light;
  light.direction = {-1.0f, 0.0f, -1.0f};  // from upper right, 45 degrees off the normal
  light.color = {1.0f, 0.9f, 0.8f};
  light.intensity = 0.9f;
  light.ambientIntensity = 0.4f;
  list.lights.push_back(light);
  RgbaImage image = renderReference(list, kSize, kSize);

  // The centre pixel sees (0, 0, 1): N = V = (0, 0, 1), L = (1, 0, 1)/√2.
  glm::dvec3 n(0, 0, 1), l = glm::normalize(glm::dvec3(1, 0, 1)), h = glm::normalize(l + n);
  const SurfaceMaterial& m = sphere.material;
  glm::dvec3 od(m.diffuseColor), os(m.specularColor), il(light.color);
  glm::dvec3 expected =
      glm::dvec3(m.emissiveColor) + il * (0.4 * od * 0.3 + 0.9 * od * glm::dot(n, l) +
                                          0.9 * os * std::pow(glm::dot(n, h), 0.1 * 128.0));
  expectColor(centre(image), glm::clamp(expected, 0.0, 1.0));
  // The unlit background beside it.
  expectColor(glm::vec3(image.at(0, 0)), glm::dvec3(0.0));
}

TEST(ReferenceRender, LitVolumeUsesTheGradientAsNormal) {
  RenderList list = baseScene();
  VolumeInstance v = constantBox({-3, -3, -1}, {3, 3, 1}, {0.5f, 0.3f, 0.1f}, 0.3f, 0.5f);
  // Values rise with z (towards the viewer): the normal is +z everywhere; colour and
  // opacity do not depend on the value.
  std::vector<std::byte> bytes(4 * 4 * 8);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::byte>(20 * (i / 16));
  auto data = std::make_shared<VolumeData>(*v.data);
  data->voxels = makeOwnedVoxels(std::move(bytes));
  v.data = data;
  SurfaceMaterial material;
  material.specularColor = glm::vec3(0.3f);
  material.shininess = 0.5f;
  material.ambientIntensity = 0.2f;
  material.transparency = 0.25f;
  v.material = material;
  list.volumes.push_back(v);
  Light light;  // straight down the view axis: N.L = N.H = 1
  light.intensity = 0.8f;
  light.ambientIntensity = 0.5f;
  list.lights.push_back(light);
  glm::dvec3 c(0.5, 0.3, 0.1);
  glm::dvec3 lit = 0.5 * c * 0.2 + 0.8 * c + 0.8 * glm::dvec3(0.3);
  double sigma = sigmaOf(0.3, 0.5) * (1.0 - 0.25);
  expectColor(centre(renderReference(list, kSize, kSize)), lit * (1.0 - std::exp(-2.0 * sigma)));
}

TEST(ReferenceRender, VolumesWithMissingVoxelsOrSingularPlacementAreSkipped) {
  RenderList list = baseScene();
  list.background.skyColor = {glm::vec3(0.25f)};
  VolumeInstance truncated = constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f);
  auto data = std::make_shared<VolumeData>(*truncated.data);
  data->voxels = makeOwnedVoxels(std::vector<std::byte>(10, std::byte{200}));
  truncated.data = data;
  VolumeInstance flat = constantBox({-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f);
  flat.indexToWorld[2] = glm::vec4(0.0f);
  list.volumes = {truncated, flat};
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.25));
}

TEST(ReferenceRender, TextureIsBilinearWithTransformAndWrap) {
  RenderList list = baseScene();
  SurfaceBatch batch = quad({-1, -1}, {1, 1}, 0.0f, glm::vec4(1.0f));
  auto mesh = std::make_shared<Mesh>(*batch.mesh);
  mesh->colors.clear();
  mesh->texCoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  batch.mesh = mesh;
  auto texture = std::make_shared<TextureImage>();
  texture->width = texture->height = 2;
  texture->components = 3;
  // Rows from the bottom: red, green / blue, white.
  texture->texels = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 1, 1}};
  batch.texture = texture;
  list.surfaces.push_back(batch);
  // The centre (s, t) = (0.5, 0.5) lies between all four texel centres.
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.5, 0.5, 0.5));
  // Shifted by 0.75 in s: s = 1.25 repeats onto the left column, or clamps to the right.
  list.surfaces[0].textureTransform[2] = glm::vec3(0.75f, 0.0f, 1.0f);
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.5, 0.0, 0.5));
  texture->repeatS = false;
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.5, 1.0, 0.5));
}

TEST(ReferenceRender, SameImageOnOneAndManyThreads) {
  RenderList list = baseScene();
  list.volumes.push_back(constantBox({-1, -1, -1}, {1, 1, 1}, kRed, 0.3f, 0.5f));
  list.volumes.push_back(constantBox({-0.5f, -2, 0}, {2, 0.5f, 2}, kBlue, 0.6f, 1.0f));
  list.surfaces.push_back(
      quad({-0.7f, -0.7f}, {0.9f, 0.4f}, 0.2f, glm::vec4(0.2f, 0.9f, 0.4f, 0.4f)));
  list.surfaces.push_back(quad({-1.5f, -0.2f}, {0.3f, 1.5f}, -0.3f, glm::vec4(1.0f)));
  list.camera.position = {1.0f, 2.0f, 6.0f};
  list.camera.orientation = glm::angleAxis(0.3f, glm::normalize(glm::vec3(-1.0f, 0.6f, 0.0f)));
  ReferenceOptions one, many;
  one.threads = 1;
  many.threads = 3;
  RgbaImage a = renderReference(list, 37, 29, one), b = renderReference(list, 37, 29, many);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)), 0);
  EXPECT_GT(maxAbsDifference(a, RgbaImage(37, 29, glm::vec4(0, 0, 0, 1))), 0.1f);  // not empty
}

TEST(ReferenceRender, FieldOfViewSpansTheSmallerSide) {
  // 90 degrees from z = 10: the smaller side covers 20 world units at z = 0, so one pixel
  // is 0.5 units either way. A white quad covers x >= 5 and y >= 0.
  RenderList list = baseScene();
  list.camera.fieldOfView = static_cast<float>(3.14159265358979323846 / 2.0);
  list.surfaces.push_back(quad({5, 0}, {100, 100}, 0.0f, glm::vec4(1.0f)));
  auto white = [](const RgbaImage& image, int x, int y) { return image.at(x, y).r > 0.5f; };

  RgbaImage wide = renderReference(list, 80, 40);  // centre column 40: x = 5 at column 50
  EXPECT_FALSE(white(wide, 49, 10));
  EXPECT_TRUE(white(wide, 50, 10));
  EXPECT_TRUE(white(wide, 79, 19));   // y = +0.25: above the edge, row 0 is the top
  EXPECT_FALSE(white(wide, 79, 20));  // y = -0.25

  RgbaImage tall = renderReference(list, 40, 80);  // centre column 20: x = 5 at column 30
  EXPECT_FALSE(white(tall, 29, 10));
  EXPECT_TRUE(white(tall, 30, 10));
  EXPECT_TRUE(white(tall, 39, 39));
  EXPECT_FALSE(white(tall, 39, 40));
}

TEST(ReferenceRender, SolidBackFacesAreCulled) {
  RenderList list = baseScene();
  SurfaceBatch back = quad({-1, -1}, {1, 1}, 0.0f, glm::vec4(1.0f));
  auto flipped = std::make_shared<Mesh>(*back.mesh);
  flipped->indices = {0, 2, 1, 0, 3, 2};  // now facing -z, away from the viewer
  back.mesh = flipped;
  list.surfaces.push_back(back);
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.0));
  flipped->solid = false;
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(1.0));
}

TEST(ReferenceRender, BackgroundAndFog) {
  RenderList list = baseScene();
  list.background.skyColor = {glm::vec3(0.2f, 0.3f, 0.4f)};
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.2, 0.3, 0.4));
  // Linear fog: at distance 10 of a visibility range of 40, f0 = 0.75.
  list.surfaces.push_back(quad({-1, -1}, {1, 1}, 0.0f, glm::vec4(1.0f, 0.0f, 0.0f, 1.0f)));
  list.fog.color = {0.0f, 0.0f, 1.0f};
  list.fog.visibilityRange = 40.0f;
  expectColor(centre(renderReference(list, kSize, kSize)), glm::dvec3(0.75, 0.0, 0.25));
}

}  // namespace
}  // namespace volscene
