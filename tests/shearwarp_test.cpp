#include "render/cpu/shearwarp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "render/cpu/reference.h"
#include "render/image.h"
#include "runtime/volume_generate.h"
#include "tests/analytic_scenes.h"

namespace volscene {
namespace {

constexpr int kSize = 96;
constexpr float kAnalyticTolerance = 3.0f / 255.0f;

/// Both renderers on two threads, as the image does not depend on the count.
RgbaImage reference(const RenderList& list, int size = kSize) {
  ReferenceOptions options;
  options.threads = 2;
  return renderReference(list, size, size, options);
}

RgbaImage shearWarp(const RenderList& list, int size = kSize, ShearWarpOptions options = {},
                    ShearWarpCache* cache = nullptr) {
  options.threads = 2;
  return renderShearWarp(list, size, size, options, cache);
}

void expectFinite(const RgbaImage& image) {
  ASSERT_FALSE(image.empty());
  size_t bad = 0;
  for (const glm::vec4& p : image.pixels)
    if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) || !std::isfinite(p.a))
      ++bad;
  EXPECT_EQ(bad, 0u) << "pixels with NaN or infinity";
}

/// A 64³ generated volume filling [-1, 1]³, classified by a colour and opacity ramp.
VolumeInstance generated(GeneratedVolume kind, int n = 64) {
  VolumeInstance v;
  v.id = 7;
  v.data = generateVolume(kind, glm::ivec3(n));
  v.indexToWorld = glm::mat4(v.data->indexToLocal());
  v.valueRange = {0.0f, 255.0f};
  v.transfer.key = {0.0f, 0.3f, 1.0f};
  v.transfer.color = {glm::vec3(0.0f), glm::vec3(1.0f, 0.5f, 0.1f), glm::vec3(0.9f, 0.95f, 1.0f)};
  v.transfer.opacity = {0.0f, 0.04f, 0.3f};
  v.unitDistanceWorld = 2.0f / static_cast<float>(n);
  return v;
}

/// The camera at `distance` from the origin, turned `degrees` about the y axis, looking at it.
Camera orbiting(float degrees, float distance = 4.5f, glm::vec3 axis = {0.0f, 1.0f, 0.0f}) {
  Camera camera;
  camera.orientation = glm::angleAxis(glm::radians(degrees), axis);
  camera.position = camera.orientation * glm::vec3(0.0f, 0.0f, distance);
  camera.fieldOfView = 0.75f;
  return camera;
}

RenderList scene(const VolumeInstance& volume, const Camera& camera) {
  RenderList list;
  list.camera = camera;
  list.volumes.push_back(volume);
  return list;
}

/// PSNR of shear-warp against the reference, with both images checked for NaN.
double accuracy(const RenderList& list, const std::string& what) {
  RgbaImage ref = reference(list), sw = shearWarp(list);
  expectFinite(sw);
  double db = psnr(sw, ref);
  std::cout << "[ shearwarp ] " << what << ": PSNR " << db << " dB\n";
  return db;
}

/// A closed axis-aligned box from lo to hi, outward counter-clockwise faces.
SurfaceBatch box(glm::vec3 lo, glm::vec3 hi, glm::vec4 color) {
  auto mesh = std::make_shared<Mesh>();
  for (int c = 0; c < 8; ++c)
    mesh->positions.push_back(
        {(c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z});
  mesh->indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                   2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  mesh->colors.assign(8, color);
  SurfaceBatch batch;
  batch.mesh = mesh;
  batch.material.lit = false;
  return batch;
}

TEST(ShearWarpAccuracy, AxisAlignedViewsMatchTheReference) {
  for (bool perspective : {false, true})
    for (float degrees : {0.0f, 90.0f, 180.0f}) {
      VolumeInstance v = generated(GeneratedVolume::blobs);
      v.perspective = perspective;
      double db = accuracy(scene(v, orbiting(degrees)),
                           std::string(perspective ? "perspective " : "parallel ") +
                               std::to_string(degrees) + " deg, blobs");
      EXPECT_GT(db, perspective ? 48.0 : 55.0);
    }
}

TEST(ShearWarpAccuracy, SharpEdgesShowThePreClassificationError) {
  // Shepp–Logan's skull is a one-voxel shell of value 1 around 0.2: shear-warp interpolates
  // classified voxels (white, opaque beside orange, faint), the reference classifies
  // interpolated values (orange in between), so the rim is whiter. About 22 dB at 96².
  for (bool perspective : {false, true}) {
    VolumeInstance v = generated(GeneratedVolume::sheppLogan);
    v.perspective = perspective;
    double db =
        accuracy(scene(v, orbiting(0.0f)),
                 std::string(perspective ? "perspective" : "parallel") + " 0 deg, shepp-logan");
    EXPECT_GT(db, 20.0);
  }
}

TEST(ShearWarpAccuracy, ObliqueViewsAcrossThePrincipalAxisSwitch) {
  // 44° and 46° straddle the switch from the z slices to the x slices.
  for (bool perspective : {false, true})
    for (float degrees : {20.0f, 44.0f, 46.0f, 70.0f}) {
      VolumeInstance v = generated(GeneratedVolume::blobs);
      v.perspective = perspective;
      double db = accuracy(scene(v, orbiting(degrees)),
                           std::string(perspective ? "perspective " : "parallel ") +
                               std::to_string(degrees) + " deg, blobs");
      EXPECT_GT(db, perspective ? 48.0 : 53.0);
    }
}

TEST(ShearWarpAccuracy, ObliqueAboutTwoAxesUnderPerspective) {
  VolumeInstance v = generated(GeneratedVolume::blobs);
  Camera camera = orbiting(50.0f, 3.5f, glm::normalize(glm::vec3(1.0f, 1.0f, 0.0f)));
  EXPECT_GT(accuracy(scene(v, camera), "perspective 50 deg about (1,1,0), blobs"), 45.0);
}

TEST(ShearWarpSurfaces, TranslucentQuadInsideTheVolume) {
  VolumeInstance v = generated(GeneratedVolume::blobs);
  RenderList list = scene(v, orbiting(30.0f));
  list.surfaces.push_back(quad(0.7f, 0.1f, glm::vec4(0.1f, 0.8f, 0.3f, 0.5f)));
  list.surfaces.back().modelMatrix = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(1, 0, 0));
  EXPECT_GT(accuracy(list, "translucent quad inside blobs, 30 deg"), 35.0);
}

TEST(ShearWarpSurfaces, OpaqueBoxInsideTheVolume) {
  VolumeInstance v = generated(GeneratedVolume::blobs);
  RenderList list = scene(v, orbiting(25.0f));
  list.surfaces.push_back(
      box(glm::vec3(-0.3f), glm::vec3(0.3f), glm::vec4(0.9f, 0.9f, 0.2f, 1.0f)));
  EXPECT_GT(accuracy(list, "opaque box inside blobs, 25 deg"), 35.0);
  // The box's centre pixel shows the box through the volume in front of it only.
  RgbaImage sw = shearWarp(list), ref = reference(list);
  glm::vec3 a(sw.at(kSize / 2, kSize / 2)), b(ref.at(kSize / 2, kSize / 2));
  EXPECT_NEAR(a.r, b.r, 0.03f);
  EXPECT_NEAR(a.g, b.g, 0.03f);
  EXPECT_NEAR(a.b, b.b, 0.03f);
}

TEST(ShearWarpSurfaces, LinesAndPointsOutsideAndInsideTheVolume) {
  VolumeInstance v = generated(GeneratedVolume::blobs);
  RenderList list = scene(v, orbiting(20.0f));
  auto mesh = std::make_shared<Mesh>();
  mesh->primitive = Primitive::lines;
  // One polyline from outside the box, through it and out again; the tracer draws its
  // outside parts at pixel rays and its inside parts in the base plane.
  mesh->positions = {{-1.6f, -1.2f, 0.4f}, {0.5f, 0.3f, -0.2f}, {1.5f, 1.3f, 0.1f}};
  mesh->indices = {0, 1, 1, 2};
  SurfaceBatch lines;
  lines.mesh = mesh;
  lines.material.emissiveColor = {0.2f, 1.0f, 0.4f};
  list.surfaces.push_back(lines);
  auto dots = std::make_shared<Mesh>();
  dots->primitive = Primitive::points;
  dots->positions = {{1.4f, -1.3f, 0.0f}, {-1.2f, 1.4f, 0.5f}};
  dots->indices = {0, 1};
  SurfaceBatch points = lines;
  points.mesh = dots;
  list.surfaces.push_back(points);
  EXPECT_GT(accuracy(list, "lines and points through blobs, 20 deg"), 30.0);
}

constexpr int kOdd = 33;  // the centre pixel's ray is the view axis

TEST(ShearWarpAnalytic, ConstantBoxGivesTheClosedFormIntegral) {
  glm::vec3 color(0.9f, 0.5f, 0.2f);
  double sigma = -std::log(1.0 - 0.3) / 0.5, d = 2.0;
  glm::dvec3 expected = glm::dvec3(color) * (1.0 - std::exp(-sigma * d));
  for (bool perspective : {true, false})
    for (float degrees : {0.0f, 10.0f}) {
      RenderList list;
      list.camera.fieldOfView = 0.5f;
      list.camera.orientation = glm::angleAxis(glm::radians(degrees), glm::vec3(0, 1, 0));
      list.camera.position = list.camera.orientation * glm::vec3(0, 0, 10);
      // The box is wide in x and y, 2 thick in z; at 10° the path is 2 / cos 10°.
      VolumeInstance v = constantBox({-3, -3, -1}, {3, 3, 1}, color, 0.3f, 0.5f, {6, 6, 8});
      v.perspective = perspective;
      list.volumes.push_back(v);
      RgbaImage image = shearWarp(list, kOdd);
      expectFinite(image);
      glm::dvec3 e = glm::dvec3(color) *
                     (1.0 - std::exp(-sigma * d / std::cos(glm::radians(double(degrees)))));
      glm::vec3 got(image.at(kOdd / 2, kOdd / 2));
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], e[c], kAnalyticTolerance) << degrees;
    }
  EXPECT_GT(expected.r, 0.5);
}

TEST(ShearWarpAnalytic, QuadInsideSplitsOrEndsTheIntegral) {
  for (float opacity : {0.5f, 1.0f}) {
    AnalyticCase scene = quadInsideConstantBox(opacity < 1.0f ? 0.1f : 0.3f, opacity);
    DepthImage depth;
    ShearWarpOptions options;
    options.depth = &depth;
    SCOPED_TRACE(opacity);
    expectCentre(shearWarp(scene.list, kOdd, options), depth, scene, kAnalyticTolerance);
  }
}

TEST(ShearWarpIntermediate, ShowsTheShearedBasePlane) {
  for (float degrees : {0.0f, 30.0f}) {
    VolumeInstance v = generated(GeneratedVolume::sheppLogan);
    v.perspective = false;
    RenderList list = scene(v, orbiting(degrees));
    RgbaImage base;
    ShearWarpOptions options;
    options.intermediate = &base;
    RgbaImage final = shearWarp(list, kSize, options);
    // One pixel per voxel of the 64² slices, sheared by tan θ per slice along x, and one
    // empty pixel around.
    double sheared = 64.0 * std::tan(glm::radians(double(degrees)));
    EXPECT_NEAR(base.width, 66.0 + sheared, 1.0) << degrees;
    EXPECT_EQ(base.height, 66) << degrees;
    list.volumes[0].intermediate = true;
    RgbaImage shown = shearWarp(list);
    expectFinite(shown);
    EXPECT_EQ(shown.width, kSize);
    EXPECT_LT(psnr(shown, final), 25.0) << "the intermediate image should differ from the final";
    // It is the base plane stretched over the output: its centre pixel is the base plane's.
    glm::vec4 mid = base.at(base.width / 2, base.height / 2);
    glm::vec4 out = shown.at(kSize / 2, kSize / 2);
    EXPECT_NEAR(out.r, mid.r, 0.1f);
  }
}

TEST(ShearWarpCache, ClassifiesOncePerVolumeClassificationAndAxis) {
  ShearWarpCache cache;
  VolumeInstance v = generated(GeneratedVolume::blobs, 32);
  RenderList list = scene(v, orbiting(20.0f));
  shearWarp(list, 32, {}, &cache);
  shearWarp(list, 32, {}, &cache);
  EXPECT_EQ(cache.builds(), 1u);
  list.camera = orbiting(30.0f);  // same principal axis
  shearWarp(list, 32, {}, &cache);
  EXPECT_EQ(cache.builds(), 1u);
  list.camera = orbiting(60.0f);  // the x slices
  shearWarp(list, 32, {}, &cache);
  EXPECT_EQ(cache.builds(), 2u);
  list.camera = orbiting(20.0f);  // back: the z slices are still held
  shearWarp(list, 32, {}, &cache);
  EXPECT_EQ(cache.builds(), 2u);
  list.volumes[0].transfer.opacity[2] = 0.5f;
  shearWarp(list, 32, {}, &cache);
  EXPECT_EQ(cache.builds(), 3u);
  // The old classification is dropped once no volume uses it.
  EXPECT_EQ(cache.size(), 1u);
  list.volumes[0].data = generateVolume(GeneratedVolume::blobs, glm::ivec3(32));
  shearWarp(list, 32, {}, &cache);
  EXPECT_EQ(cache.builds(), 4u);
}

TEST(ShearWarpVolumes, SideBySideVolumesAreExactOverlappingOnesMeasured) {
  // Two volumes whose boxes do not overlap on any ray are composited in entry order.
  VolumeInstance a = generated(GeneratedVolume::blobs, 32), b = a;
  a.indexToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(-1.05f, 0, 0)) * a.indexToWorld;
  b.indexToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(1.05f, 0, -0.5f)) * b.indexToWorld;
  b.id = 8;
  RenderList list = scene(a, orbiting(0.0f, 6.0f));
  list.volumes.push_back(b);
  EXPECT_GT(accuracy(list, "two volumes side by side"), 40.0);

  // Overlapping constant boxes: each is composited whole, the nearer first, where the rule
  // mixes their extinctions. The error at the centre is that of "sorted" compositing.
  RenderList overlap;
  overlap.camera.fieldOfView = 0.5f;
  overlap.volumes.push_back(
      constantBox({-3, -3, -1}, {3, 3, 1}, {0.9f, 0.2f, 0.1f}, 0.3f, 0.5f, {6, 6, 8}));
  overlap.volumes.push_back(
      constantBox({-3, -3, -1.5f}, {3, 3, 0.5f}, {0.1f, 0.3f, 0.9f}, 0.3f, 0.5f, {6, 6, 8}));
  overlap.volumes[1].id = 1;
  glm::vec3 sw(shearWarp(overlap, kOdd).at(kOdd / 2, kOdd / 2));
  glm::vec3 ref(reference(overlap, kOdd).at(kOdd / 2, kOdd / 2));
  float error = glm::length(sw - ref);
  std::cout << "[ shearwarp ] overlapping boxes: centre pixel error " << error << "\n";
  EXPECT_GT(error, kAnalyticTolerance);  // not the exact mix …
  EXPECT_LT(error, 0.3f);                // … but both volumes are there
}

TEST(ShearWarpPerSample, LitVolumeFogAndClipFollowTheReference) {
  VolumeInstance v = generated(GeneratedVolume::blobs, 48);
  v.material = SurfaceMaterial{};
  v.material->specularColor = glm::vec3(0.5f);
  v.material->shininess = 0.3f;
  RenderList lit = scene(v, orbiting(35.0f));
  Light headlight;
  headlight.headlight = true;
  lit.lights.push_back(headlight);
  EXPECT_GT(accuracy(lit, "lit blobs 48^3, headlight, 35 deg"), 42.0);

  RenderList fogged = scene(generated(GeneratedVolume::blobs, 48), orbiting(35.0f));
  fogged.fog.visibilityRange = 8.0f;
  fogged.fog.color = glm::vec3(0.2f, 0.3f, 0.6f);
  EXPECT_GT(accuracy(fogged, "fogged blobs 48^3, 35 deg"), 50.0);

  RenderList clipped = scene(generated(GeneratedVolume::blobs, 48), orbiting(35.0f));
  ClipRegion region;
  ClipShape shape;
  shape.size = glm::vec3(1.2f);  // a box of side 1.2 about the origin
  region.shapes.push_back(shape);
  clipped.clipRegions.push_back(region);
  clipped.volumes[0].clipRegions = {0};
  double db = accuracy(clipped, "blobs 48^3 clipped to a box, 35 deg");
  EXPECT_GT(db, 38.0);
  // The clip removes something: the unclipped image is another one.
  RgbaImage kept = shearWarp(clipped);
  clipped.volumes[0].clipRegions.clear();
  EXPECT_LT(psnr(kept, shearWarp(clipped)), 30.0);
}

TEST(ShearWarpRobustness, ViewerInsideAndDegenerateInputGiveFiniteImages) {
  VolumeInstance v = generated(GeneratedVolume::blobs, 32);
  expectFinite(shearWarp(scene(v, orbiting(30.0f, 0.3f)), 32));   // inside the box
  expectFinite(shearWarp(scene(v, orbiting(30.0f, 1.05f)), 32));  // just outside a face
  v.valueRange = {10.0f, 10.0f};
  expectFinite(shearWarp(scene(v, orbiting(10.0f)), 32));
  v.indexToWorld = glm::mat4(0.0f);  // singular: skipped
  RenderList list = scene(v, orbiting(10.0f));
  RgbaImage image = shearWarp(list, 32);
  expectFinite(image);
  EXPECT_EQ(image.at(16, 16), glm::vec4(0, 0, 0, 1));
  EXPECT_TRUE(renderShearWarp(list, 0, 10).empty());
}

}  // namespace
}  // namespace volscene
