// Lines and points in the reference renderer: the footprint rule of render/cpu/lines.h at
// pixel centres, unlit colours, and compositing in depth order with volumes and clips.

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "render/cpu/reference.h"
#include "render/world.h"

namespace volscene {
namespace {

constexpr float kTolerance = 1.0f / 255.0f;
// 90 degrees from z = 10 onto a 40 × 40 image: at z = 0 a pixel is 0.5 units, and the
// image position of (x, y, 0) is (20 + 2x, 20 − 2y) pixels.
constexpr int kSize = 40;

RenderList scene() {
  RenderList list;
  list.camera.fieldOfView = static_cast<float>(3.14159265358979323846 / 2.0);
  return list;
}

SurfaceBatch lines(std::vector<glm::vec3> positions, std::vector<uint32_t> indices,
                   Primitive primitive = Primitive::lines) {
  auto mesh = std::make_shared<Mesh>();
  mesh->primitive = primitive;
  mesh->positions = std::move(positions);
  mesh->indices = std::move(indices);
  SurfaceBatch batch;
  batch.mesh = mesh;
  batch.material.emissiveColor = {0.2f, 0.7f, 0.1f};
  batch.material.diffuseColor = {0.9f, 0.9f, 0.9f};
  return batch;
}

bool lit(const RgbaImage& image, int x, int y) {
  return glm::length(glm::vec3(image.at(x, y))) > 0.01f;
}

void expectColor(glm::vec4 actual, glm::dvec3 expected) {
  EXPECT_NEAR(actual.r, expected.r, kTolerance);
  EXPECT_NEAR(actual.g, expected.g, kTolerance);
  EXPECT_NEAR(actual.b, expected.b, kTolerance);
}

TEST(ReferenceLines, HorizontalLineCoversOneRowBetweenItsEnds) {
  RenderList list = scene();
  // y = 0.1: image row position 19.8, so row 19 (centre 19.5) is within half a pixel; x from
  // −3.1 to 3.1: image columns 13.8 … 26.2, so centres 14.5 … 25.5.
  list.surfaces.push_back(lines({{-3.1f, 0.1f, 0.0f}, {3.1f, 0.1f, 0.0f}}, {0, 1}));
  RgbaImage image = renderReference(list, kSize, kSize);
  for (int x = 0; x < kSize; ++x)
    for (int y = 0; y < kSize; ++y) {
      bool expected = y == 19 && x >= 14 && x <= 25;
      EXPECT_EQ(lit(image, x, y), expected) << x << ", " << y;
    }
  // Unlit: the Material's emissiveColor, whatever its diffuseColor.
  expectColor(image.at(20, 19), {0.2, 0.7, 0.1});
  // Without a Material a line is white.
  list.surfaces[0].material = SurfaceMaterial{};
  list.surfaces[0].material.lit = false;
  list.surfaces[0].material.diffuseColor = glm::vec3(1.0f);
  expectColor(renderReference(list, kSize, kSize).at(20, 19), {1.0, 1.0, 1.0});
}

TEST(ReferenceLines, SteepPolylineCoversOnePixelPerRowAndSharedVerticesOnce) {
  RenderList list = scene();
  // Two segments running mostly down the image (y major), meeting on row 19's centre line
  // (image position 19.5); translucent, so a pixel covered twice would be brighter.
  // Each segment spans several of the renderer's 16-pixel tiles.
  SurfaceBatch batch =
      lines({{-1.05f, 9.05f, 0.0f}, {0.05f, 0.25f, 0.0f}, {1.15f, -9.05f, 0.0f}}, {0, 1, 1, 2});
  batch.material.transparency = 0.5f;
  list.surfaces.push_back(batch);
  RgbaImage image = renderReference(list, kSize, kSize);
  int covered = 0;
  for (int y = 0; y < kSize; ++y) {
    int inRow = 0;
    for (int x = 0; x < kSize; ++x)
      if (lit(image, x, y)) {
        ++inRow;
        expectColor(image.at(x, y), glm::dvec3(0.1, 0.35, 0.05));
      }
    EXPECT_LE(inRow, 1) << "row " << y;
    covered += inRow;
  }
  // Rows whose centres lie in [1.9, 38.1): 2 … 37.
  EXPECT_EQ(covered, 36);
}

TEST(ReferenceLines, PointCoversThePixelItsProjectionFallsIn) {
  RenderList list = scene();
  // (1.3, −2.2, 0) projects to (22.6, 24.4): pixel (22, 24).
  SurfaceBatch batch = lines({{1.3f, -2.2f, 0.0f}}, {0}, Primitive::points);
  auto mesh = std::make_shared<Mesh>(*batch.mesh);
  mesh->colors = {glm::vec4(0.3f, 0.6f, 0.9f, 1.0f)};
  batch.mesh = mesh;
  list.surfaces.push_back(batch);
  RgbaImage image = renderReference(list, kSize, kSize);
  for (int x = 0; x < kSize; ++x)
    for (int y = 0; y < kSize; ++y) EXPECT_EQ(lit(image, x, y), x == 22 && y == 24);
  // A colour per vertex replaces the emissive colour.
  expectColor(image.at(22, 24), {0.3, 0.6, 0.9});
}

TEST(ReferenceLines, ColourPerVertexIsInterpolatedAlongTheLine) {
  RenderList list = scene();
  SurfaceBatch batch = lines({{-3.1f, 0.1f, 0.0f}, {3.1f, 0.1f, 0.0f}}, {0, 1});
  auto mesh = std::make_shared<Mesh>(*batch.mesh);
  mesh->colors = {glm::vec4(1, 0, 0, 1), glm::vec4(0, 0, 1, 1)};
  batch.mesh = mesh;
  list.surfaces.push_back(batch);
  RgbaImage image = renderReference(list, kSize, kSize);
  for (int x = 14; x <= 25; ++x) {
    double s = (x + 0.5 - 13.8) / 12.4;  // constant depth: image and line parameters agree
    expectColor(image.at(x, 19), {1.0 - s, 0.0, s});
  }
}

TEST(ReferenceLines, TranslucentLineSplitsAVolumeIntegralAtItsDepth) {
  RenderList list = scene();
  VolumeInstance v;
  auto data = std::make_shared<VolumeData>();
  data->dims = {4, 4, 4};
  data->type = VoxelType::uint8;
  data->valueRange = glm::dvec2(200.0);
  data->voxels = makeOwnedVoxels(std::vector<std::byte>(64, std::byte{200}));
  v.data = data;
  // Box −3 … 3 in x and y, −1 … 1 in z.
  v.indexToWorld = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(-2.25f, -2.25f, -0.75f)),
                              glm::vec3(1.5f, 1.5f, 0.5f));
  v.valueRange = {0.0f, 255.0f};
  glm::vec3 red(0.9f, 0.5f, 0.2f);
  v.transfer.color = {red, red};
  v.transfer.opacity = {0.3f, 0.3f};
  v.unitDistanceWorld = 0.5f;
  list.volumes.push_back(v);
  // Through the centre pixels' rays (x = ±0.25 at z = 0), 0.1 above row 19's centre line.
  SurfaceBatch batch = lines({{-0.5f, 0.15f, 0.0f}, {0.5f, 0.15f, 0.0f}}, {0, 1});
  batch.material.transparency = 0.5f;
  list.surfaces.push_back(batch);
  RgbaImage image = renderReference(list, kSize, kSize);
  // Pixel (20, 19): its ray is nearly the axis (cos θ ≈ 0.9997), so its path through each
  // half of the slab is 1/cos θ.
  glm::dvec3 dir = glm::normalize(glm::dvec3(0.25, 0.25, -10.0));
  double path = 1.0 / -dir.z;
  double half = std::exp(-(-std::log(0.7) / 0.5) * path);
  glm::dvec3 c(red), line(0.2, 0.7, 0.1);
  glm::dvec3 exact = c * (1.0 - half) + half * (0.5 * line + 0.5 * c * (1.0 - half));
  expectColor(image.at(20, 19), exact);
  // Beside the line only the volume shows.
  expectColor(image.at(20, 21), c * (1.0 - half * half));
}

TEST(ReferenceLines, OpaqueLineEndsTheRayAndClipsApply) {
  RenderList list = scene();
  auto quadMesh = std::make_shared<Mesh>();
  quadMesh->positions = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
  quadMesh->indices = {0, 1, 2, 0, 2, 3};
  SurfaceBatch quad;
  quad.mesh = quadMesh;
  quad.material.lit = false;
  list.surfaces.push_back(quad);
  // In front of the white quad at z = 2: one pixel there is 0.4 units, image position
  // (20 + 2.5x, 20 − 2.5y); y = 0.12 gives row position 19.7, row 19.
  list.surfaces.push_back(lines({{-3.0f, 0.12f, 2.0f}, {3.0f, 0.12f, 2.0f}}, {0, 1}));
  DepthImage depth;
  ReferenceOptions options;
  options.depth = &depth;
  RgbaImage image = renderReference(list, kSize, kSize, options);
  expectColor(image.at(15, 19), {0.2, 0.7, 0.1});
  expectColor(image.at(15, 18), {1.0, 1.0, 1.0});
  EXPECT_NEAR(depth.at(15, 19), 8.0f, 1e-4f);
  EXPECT_NEAR(depth.at(15, 18), 10.0f, 1e-4f);

  // A clip region keeping x < 0 removes the line's right half, revealing the quad.
  ClipRegion region;
  ClipShape box;
  box.size = {10.0f, 10.0f, 10.0f};
  box.worldToShape = glm::inverse(glm::translate(glm::mat4(1.0f), glm::vec3(-5.0f, 0.0f, 0.0f)));
  region.shapes.push_back(box);
  list.clipRegions.push_back(region);
  list.surfaces[1].clipRegions = {0};
  image = renderReference(list, kSize, kSize);
  expectColor(image.at(15, 19), {0.2, 0.7, 0.1});
  expectColor(image.at(25, 19), {1.0, 1.0, 1.0});
}

TEST(ReferenceLines, LineCrossingTheNearPlaneIsCutThere) {
  RenderList list = scene();
  // From behind the camera to in front of it, along the view axis offset in y: the part
  // in front of the near plane draws, nothing behind the viewer folds into the image.
  list.surfaces.push_back(lines({{0.3f, 0.3f, 20.0f}, {0.3f, 0.3f, 0.0f}}, {0, 1}));
  RgbaImage image = renderReference(list, kSize, kSize);
  int covered = 0;
  for (int x = 0; x < kSize; ++x)
    for (int y = 0; y < kSize; ++y) covered += lit(image, x, y) ? 1 : 0;
  EXPECT_GT(covered, 10);
  // The far end projects to (20.6, 19.4) and the line runs from there up and right.
  for (int x = 0; x < kSize; ++x)
    for (int y = 0; y < kSize; ++y)
      if (lit(image, x, y)) {
        EXPECT_TRUE(x >= 20 && y <= 19) << x << ", " << y;
      }
}

TEST(ReferenceLines, X3dLineSetAndPointSetFromAWorld) {
  // The same camera as scene(); a LineSet with a ColorRGBA per vertex (half transparent at
  // its right end) and an IndexedLineSet with a colour per polyline.
  auto world = World::parse(R"(#X3D V3.3 utf8
PROFILE Full
NavigationInfo { headlight FALSE }
Viewpoint { position 0 0 10 fieldOfView 1.5707963 }
Shape { geometry LineSet { vertexCount [2]
  coord Coordinate { point [-3.1 0.1 0, 3.1 0.1 0] }
  color ColorRGBA { color [1 0 0 1, 0 0 1 0] } } }
Shape { geometry IndexedLineSet { colorPerVertex FALSE coordIndex [0 1 -1]
  coord Coordinate { point [-3.1 -2.1 0, 3.1 -2.1 0] } color Color { color [0.2 0.9 0.3] } } }
Shape { geometry PointSet { coord Coordinate { point [1.3 -5.2 0] } color Color { color [1 1 0] } } })",
                            "lines.x3dv");
  ASSERT_TRUE(world && world->ok()) << world->diagnostics().str();
  RenderSettings settings;
  settings.width = settings.height = kSize;
  settings.method = RenderMethod::reference;
  RenderResult result = world->render(settings);
  ASSERT_EQ(result.error, "");
  // Row 19 at column 20: s = (20.5 − 13.8)/12.4 of the way, colour and alpha interpolated.
  double s = (20.5 - 13.8) / 12.4, alpha = 1.0 - s;
  expectColor(result.image.at(20, 19), glm::dvec3(1.0 - s, 0.0, s) * alpha);
  // y = −2.1: row position 24.2, row 24; one colour for the whole polyline.
  expectColor(result.image.at(15, 24), {0.2, 0.9, 0.3});
  expectColor(result.image.at(25, 24), {0.2, 0.9, 0.3});
  // (1.3, −5.2) projects to (22.6, 30.4).
  expectColor(result.image.at(22, 30), {1.0, 1.0, 0.0});
  EXPECT_FALSE(lit(result.image, 22, 29));
}

TEST(ReferenceLines, HugeCoordinatesGiveAFiniteImage) {
  RenderList list = scene();
  // Far beyond the image on both sides: the part on the image is still drawn.
  list.surfaces.push_back(lines({{-1e30f, 0.1f, 0.0f}, {1e30f, 0.1f, 0.0f}}, {0, 1}));
  list.surfaces.push_back(lines({{-3e38f, 2.1f, 0.0f}, {0.5f, 2.1f, 0.0f}}, {0, 1}));
  list.surfaces.push_back(lines({{-3e38f, 3e38f, 9.95f}, {3e38f, -3e38f, 9.95f}}, {0, 1}));
  RgbaImage image = renderReference(list, kSize, kSize);
  for (const glm::vec4& p : image.pixels) ASSERT_TRUE(std::isfinite(p.r));
  EXPECT_TRUE(lit(image, 5, 19));
  EXPECT_TRUE(lit(image, 35, 19));
  EXPECT_TRUE(lit(image, 5, 15));  // y = 2.1: row position 15.8
  EXPECT_FALSE(lit(image, 35, 15));
}

}  // namespace
}  // namespace volscene
