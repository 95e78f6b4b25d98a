// X3D volume render styles, segmented and iso-surface volume data, and ClipPlane, against
// closed-form answers on volumes made in memory.

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "render/cpu/reference.h"
#include "render/world.h"
#include "runtime/volume_generate.h"

namespace volscene {
namespace {

constexpr float kTolerance = 1.0f / 255.0f;
constexpr int kSize = 33;  // odd: the centre pixel's ray is the view axis
constexpr int kCentre = kSize / 2;
const glm::dvec3 kRed{0.9, 0.5, 0.2};
const glm::dvec3 kBlue{0.1, 0.3, 0.95};

enum class Ramp { none, x, z };

/// 4 × 4 × 8 uint8 voxels filling the box -3..3, -3..3, -1..1: constant 200, or rising by 20
/// a voxel along x or z (towards the viewer).
VolumeInstance box(Ramp ramp, glm::vec3 color = glm::vec3(kRed), float alpha = 0.3f) {
  const glm::ivec3 dims(4, 4, 8);
  std::vector<std::byte> bytes(static_cast<size_t>(dims.x * dims.y * dims.z));
  for (size_t i = 0; i < bytes.size(); ++i) {
    size_t x = i % 4, z = i / 16;
    bytes[i] = static_cast<std::byte>(ramp == Ramp::x   ? 20 + 20 * x
                                      : ramp == Ramp::z ? 20 * z
                                                        : 200);
  }
  auto data = std::make_shared<VolumeData>();
  data->dims = dims;
  data->type = VoxelType::uint8;
  data->valueRange = {0.0, 255.0};
  data->voxels = makeOwnedVoxels(std::move(bytes));
  VolumeInstance v;
  v.data = data;
  glm::vec3 voxel = glm::vec3(6.0f, 6.0f, 2.0f) / glm::vec3(dims);
  v.indexToWorld = glm::scale(
      glm::translate(glm::mat4(1.0f), glm::vec3(-3.0f, -3.0f, -1.0f) + 0.5f * voxel), voxel);
  v.valueRange = {0.0f, 255.0f};
  v.transfer.color = {color, color};
  v.transfer.opacity = {alpha, alpha};
  v.unitDistanceWorld = 0.5f;
  return v;
}

VolumeInstance styled(VolumeInstance v, VolumeStyle style) {
  v.styling = VolumeStyling{};
  v.styling->styles.push_back(std::move(style));
  return v;
}

VolumeStyle styleOf(VolumeStyle::Kind kind) {
  VolumeStyle style;
  style.kind = kind;
  return style;
}

RenderList scene(VolumeInstance v) {
  RenderList list;
  list.camera.fieldOfView = 0.5f;
  list.volumes.push_back(std::move(v));
  return list;
}

glm::vec3 centre(const RenderList& list, DepthImage* depth = nullptr) {
  ReferenceOptions options;
  options.depth = depth;
  return glm::vec3(renderReference(list, kSize, kSize, options).at(kCentre, kCentre));
}

/// Emission–absorption through the 2-unit box at opacity alpha per 0.5 units.
glm::dvec3 slab(glm::dvec3 color, double alpha, double thickness = 2.0) {
  return color * (1.0 - std::exp(std::log(1.0 - alpha) / 0.5 * thickness));
}

void expectColor(glm::vec3 actual, glm::dvec3 expected, float tolerance = kTolerance) {
  EXPECT_NEAR(actual.r, expected.r, tolerance);
  EXPECT_NEAR(actual.g, expected.g, tolerance);
  EXPECT_NEAR(actual.b, expected.b, tolerance);
}

/// Raw values along z (index 0 at the back) for projection tests.
VolumeInstance profileZ(const std::vector<uint8_t>& values) {
  VolumeInstance v = box(Ramp::none);
  std::vector<std::byte> bytes(4 * 4 * values.size());
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::byte>(values[i / 16]);
  auto data = std::make_shared<VolumeData>(*v.data);
  data->dims.z = static_cast<int>(values.size());
  data->voxels = makeOwnedVoxels(std::move(bytes));
  v.data = data;
  glm::vec3 voxel(1.5f, 1.5f, 2.0f / static_cast<float>(values.size()));
  v.indexToWorld = glm::scale(
      glm::translate(glm::mat4(1.0f), glm::vec3(-3.0f, -3.0f, -1.0f) + 0.5f * voxel), voxel);
  v.valueRange = {0.0f, 252.0f};
  return v;
}

VolumeStyle projection(VolumeStyle::Projection type, float threshold = 0.0f) {
  VolumeStyle style = styleOf(VolumeStyle::Kind::projection);
  style.type = type;
  style.intensityThreshold = threshold;
  return style;
}

TEST(VolumeStyles, ProjectionOfARampIsItsMaximumMinimumAndMean) {
  // 0, 1/7 … 1 from back to front; the clamped half voxels at both ends are symmetric, so
  // the mean along the ray is 1/2.
  const std::vector<uint8_t> ramp{0, 36, 72, 108, 144, 180, 216, 252};
  using P = VolumeStyle::Projection;
  expectColor(centre(scene(styled(profileZ(ramp), projection(P::max)))), glm::dvec3(1.0));
  expectColor(centre(scene(styled(profileZ(ramp), projection(P::min)))), glm::dvec3(0.0));
  expectColor(centre(scene(styled(profileZ(ramp), projection(P::average)))), glm::dvec3(0.5));
}

TEST(VolumeStyles, ProjectionThresholdStopsAtTheFirstLocalMaximumBeyondIt) {
  // Front to back: 0, 4/7, 0, 0, 1, 0 …
  const std::vector<uint8_t> peaks{0, 0, 0, 252, 0, 0, 144, 0};
  using P = VolumeStyle::Projection;
  expectColor(centre(scene(styled(profileZ(peaks), projection(P::max)))), glm::dvec3(1.0));
  expectColor(centre(scene(styled(profileZ(peaks), projection(P::max, 0.5f)))),
              glm::dvec3(144.0 / 252.0));
  expectColor(centre(scene(styled(profileZ(peaks), projection(P::max, 0.8f)))), glm::dvec3(1.0));
}

TEST(VolumeStyles, ProjectionSeesOnlyWhatLiesInFrontOfAnOpaqueSurface) {
  // The peak of 1 lies behind an opaque quad at z = -0.25; the 4/7 peak in front of it.
  const std::vector<uint8_t> peaks{0, 0, 252, 0, 0, 0, 144, 0};
  RenderList list = scene(styled(profileZ(peaks), projection(VolumeStyle::Projection::max)));
  auto mesh = std::make_shared<Mesh>();
  mesh->positions = {{-1, -1, -0.25f}, {1, -1, -0.25f}, {1, 1, -0.25f}, {-1, 1, -0.25f}};
  mesh->colors.assign(4, glm::vec4(0.2f, 0.9f, 0.1f, 1.0f));
  mesh->indices = {0, 1, 2, 0, 2, 3};
  SurfaceBatch quad;
  quad.mesh = mesh;
  quad.material.lit = false;
  list.surfaces.push_back(quad);
  expectColor(centre(list), glm::dvec3(144.0 / 252.0));
}

TEST(VolumeStyles, IsoSurfaceOfASphereDistanceFieldLiesAtItsRadius) {
  VolumeInstance v;
  v.data = generateVolume(GeneratedVolume::sphereDistance, glm::ivec3(32));
  ASSERT_NE(v.data, nullptr);
  const float voxel = 2.0f / 32.0f;  // spans -1 .. 1
  v.indexToWorld = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f + 0.5f * voxel)),
                              glm::vec3(voxel));
  v.valueRange = {0.0f, 255.0f};
  v.unitDistanceWorld = voxel;
  for (float value : {0.5f, 0.25f}) {
    v.styling = VolumeStyling{};
    v.styling->data = VolumeStyling::Data::isoSurface;
    v.styling->surfaceValues = {value};
    DepthImage depth;
    glm::vec3 color = centre(scene(v), &depth);
    // Value 1 − r: the surface of value s is the sphere of radius 1 − s, seen from z = 10.
    EXPECT_NEAR(depth.at(kCentre, kCentre), 10.0f - (1.0f - value), 0.01f) << value;
    // Unstyled: the default grey ramp at the surface value, opaque.
    expectColor(color, glm::dvec3(value), 2.0f * kTolerance);
  }
  // A tolerance above the field's gradient (1/16 a voxel) hides the surface.
  v.styling->surfaceTolerance = 0.1f;
  DepthImage depth;
  expectColor(centre(scene(v), &depth), glm::dvec3(0.0));
  EXPECT_TRUE(std::isinf(depth.at(kCentre, kCentre)));
}

TEST(VolumeStyles, DisabledSegmentVanishesAndEachSegmentHasItsStyle) {
  VolumeInstance v = box(Ramp::none);
  // Segment 1 in the back half (z < 0), segment 0 in the front half.
  auto ids = std::make_shared<VolumeData>(*v.data);
  std::vector<std::byte> bytes(4 * 4 * 8);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::byte>(i / 16 < 4 ? 1 : 0);
  ids->voxels = makeOwnedVoxels(std::move(bytes));
  v.styling = VolumeStyling{};
  v.styling->data = VolumeStyling::Data::segmented;
  v.styling->segmentIdentifiers = ids;
  VolumeStyle blue = styleOf(VolumeStyle::Kind::opacityMap);
  blue.transfer.color = {glm::vec3(kBlue), glm::vec3(kBlue)};
  blue.transfer.opacity = {0.3f, 0.3f};
  // Segment 0's style is disabled: it keeps the volume's own classification (red).
  v.styling->styles = {VolumeStyle{}, blue};
  v.styling->styles[0].enabled = false;

  v.styling->segmentEnabled = {true, false};
  expectColor(centre(scene(v)), slab(kRed, 0.3, 1.0));
  v.styling->segmentEnabled = {false, true};
  expectColor(centre(scene(v)), slab(kBlue, 0.3, 1.0));
  // Missing entries are enabled: red in front, blue behind it.
  v.styling->segmentEnabled = {};
  double frontTransmittance = std::exp(std::log(0.7) / 0.5 * 1.0);
  expectColor(centre(scene(v)), slab(kRed, 0.3, 1.0) + frontTransmittance * slab(kBlue, 0.3, 1.0));
}

TEST(VolumeStyles, EdgeEnhancementColoursWhereTheNormalIsAcrossTheView) {
  VolumeStyle edge = styleOf(VolumeStyle::Kind::edgeEnhancement);
  edge.edgeColor = {0.0f, 1.0f, 0.0f, 1.0f};
  // Normal along x, view along z: |n·V| = 0, all edge colour.
  expectColor(centre(scene(styled(box(Ramp::x), edge))), slab({0.0, 1.0, 0.0}, 0.3));
  // Normal along the view: |n·V| = 1 ≥ cos(gradientThreshold), unchanged.
  expectColor(centre(scene(styled(box(Ramp::z), edge))), slab(kRed, 0.3));
}

TEST(VolumeStyles, SilhouetteAndBoundaryEnhancementScaleOpacity) {
  VolumeStyle silhouette = styleOf(VolumeStyle::Kind::silhouetteEnhancement);
  silhouette.silhouetteRetainedOpacity = 0.5f;
  silhouette.silhouetteBoundaryOpacity = 0.25f;
  silhouette.silhouetteSharpness = 2.0f;
  // Os = Ov·(ksc + kss·(1 − |n·V|)^kse)
  expectColor(centre(scene(styled(box(Ramp::x), silhouette))), slab(kRed, 0.3 * 0.75));
  expectColor(centre(scene(styled(box(Ramp::z), silhouette))), slab(kRed, 0.3 * 0.5));

  VolumeStyle boundary = styleOf(VolumeStyle::Kind::boundaryEnhancement);
  boundary.opacityFactor = 1.0f;
  // Og = Ov·(kgc + kgs·|∇f|), |∇f| = 20/255 per voxel across the middle of the x ramp.
  expectColor(centre(scene(styled(box(Ramp::x), boundary))),
              slab(kRed, 0.3 * (0.2 + 0.9 * 20.0 / 255.0)));
}

TEST(VolumeStyles, CartoonBandsAndToneMappingFollowTheNormal) {
  VolumeStyle cartoon = styleOf(VolumeStyle::Kind::cartoon);
  cartoon.orthogonalColor = {0.9f, 0.8f, 0.1f, 1.0f};
  cartoon.parallelColor = {0.1f, 0.2f, 0.7f, 1.0f};
  expectColor(centre(scene(styled(box(Ramp::x), cartoon))), slab({0.9, 0.8, 0.1}, 0.3));
  expectColor(centre(scene(styled(box(Ramp::z), cartoon))), slab({0.1, 0.2, 0.7}, 0.3));

  VolumeStyle tone = styleOf(VolumeStyle::Kind::toneMapped);
  RenderList list = scene(styled(box(Ramp::z), tone));
  list.lights.push_back(Light{});  // travelling down -z: towards the light is the normal
  expectColor(centre(list), slab({1.0, 1.0, 0.0}, 0.3));
  list.volumes[0] = styled(box(Ramp::x), tone);  // L·n = 0: half warm, half cool
  expectColor(centre(list), slab({0.5, 0.5, 0.5}, 0.3));
}

TEST(VolumeStyles, ShadedLightsWithItsMaterialAndThinsByItsTransparency) {
  VolumeStyle shaded = styleOf(VolumeStyle::Kind::shaded);
  SurfaceMaterial material;
  material.specularColor = glm::vec3(0.3f);
  material.shininess = 0.5f;
  material.ambientIntensity = 0.2f;
  material.transparency = 0.25f;
  shaded.material = material;
  RenderList list = scene(styled(box(Ramp::z, {0.5f, 0.3f, 0.1f}), shaded));
  Light light;  // straight down the view axis: N.L = N.H = 1
  light.intensity = 0.8f;
  light.ambientIntensity = 0.5f;
  list.lights.push_back(light);
  glm::dvec3 c(0.5, 0.3, 0.1);
  glm::dvec3 lit = 0.5 * c * 0.2 + 0.8 * c + 0.8 * glm::dvec3(0.3);
  expectColor(centre(list), slab(lit, 1.0 - std::pow(0.7, 0.75)));
}

TEST(VolumeStyles, ComposedAppliesItsStylesInOrder) {
  VolumeStyle map = styleOf(VolumeStyle::Kind::opacityMap);
  map.transfer.color = {glm::vec3(kBlue), glm::vec3(kBlue)};
  map.transfer.opacity = {0.4f, 0.4f};
  VolumeStyle silhouette = styleOf(VolumeStyle::Kind::silhouetteEnhancement);
  silhouette.silhouetteRetainedOpacity = 0.5f;
  VolumeStyle composed = styleOf(VolumeStyle::Kind::composed);
  composed.styles = {map, silhouette};
  expectColor(centre(scene(styled(box(Ramp::z), composed))), slab(kBlue, 0.2));
  // A disabled style in the sequence is skipped.
  composed.styles[1].enabled = false;
  expectColor(centre(scene(styled(box(Ramp::z), composed))), slab(kBlue, 0.4));
}

TEST(VolumeStyles, BlendedWeighsBothVolumes) {
  auto second = std::make_shared<VolumeData>(*box(Ramp::none).data);
  second->voxels = makeOwnedVoxels(std::vector<std::byte>(4 * 4 * 8, std::byte{102}));
  VolumeStyle blended = styleOf(VolumeStyle::Kind::blended);
  blended.voxels = second;
  blended.voxelsRange = {0.0f, 255.0f};
  const double v2 = 102.0 / 255.0;  // the grey ramp: colour and opacity v2
  // CONSTANT 0.5, 0.5: the mean of the colours and of the opacities.
  expectColor(centre(scene(styled(box(Ramp::none), blended))),
              slab(0.5 * kRed + 0.5 * glm::dvec3(v2), 0.5 * 0.3 + 0.5 * v2));
  // ONE_MINUS_ALPHA2 and ALPHA2: C = Cv·(1 − α2) + C2·α2.
  blended.weightFunction1 = VolumeStyle::Weight::oneMinusAlpha2;
  blended.weightFunction2 = VolumeStyle::Weight::alpha2;
  expectColor(centre(scene(styled(box(Ramp::none), blended))),
              slab((1.0 - v2) * kRed + v2 * glm::dvec3(v2), (1.0 - v2) * 0.3 + v2 * v2));
}

TEST(VolumeStyles, ClipPlaneCutsExactlyAtItsPlaneAndOnlyItsSiblings) {
  // One voxel of value 200 in a 6 × 6 × 2 box: grey 200/255 at opacity 200/255 per voxel
  // thickness (2 units); the plane keeps z ≥ 0.25, a quarter-way slab of 0.75.
  const std::string world = R"(#X3D V3.3 utf8
PROFILE Full
Viewpoint { position 0 0 10 fieldOfView 0.5 }
NavigationInfo { headlight FALSE }
Transform { translation 0 0 0.25 children [
  Group { children [ ClipPlane { plane 0 0 1 0 } ] }
  Group { children [
    ClipPlane { plane 0 0 1 0 enabled TRUE }
    VolumeData { dimensions 6 6 2 voxels PixelTexture3D { image [ 1 1 1 1 200 ] } }
  ] }
] }
)";
  auto loaded = World::parse(world, "clip.x3dv");
  ASSERT_TRUE(loaded && loaded->ok()) << (loaded ? loaded->diagnostics().str() : "");
  RenderList list = loaded->renderList({});
  ASSERT_EQ(list.volumes.size(), 1u);
  ASSERT_EQ(list.volumes[0].clipRegions.size(), 1u);  // the sibling's plane, not the cousin's
  const double v = 200.0 / 255.0;
  auto kept = [&](double thickness) {
    return glm::dvec3(v) * (1.0 - std::exp(std::log(1.0 - v) / 2.0 * thickness));
  };
  // The Transform moves the volume (z -0.75 .. 1.25) and the plane (z = 0.25) alike.
  expectColor(centre(list), kept(1.0));
}

TEST(VolumeStyles, TraversalFillsSegmentsSurfacesAndNestedStyles) {
  const std::string world = R"(#X3D V3.3 utf8
PROFILE Full
SegmentedVolumeData {
  voxels PixelTexture3D { image [ 1 2 1 1 10 20 ] }
  segmentIdentifiers PixelTexture3D { image [ 1 2 1 1 0 1 ] }
  segmentEnabled [ TRUE FALSE ]
  renderStyle [ CartoonVolumeStyle { colorSteps 99 } EdgeEnhancementVolumeStyle { gradientThreshold 0.2 } ]
}
IsoSurfaceVolumeData {
  voxels PixelTexture3D { image [ 1 1 1 1 10 ] }
  surfaceValues 0.5 contourStepSize 0.2 surfaceTolerance 0.1
}
VolumeData {
  voxels PixelTexture3D { image [ 1 1 1 1 10 ] }
  renderStyle BlendedVolumeStyle {
    voxels PixelTexture3D { image [ 1 1 1 1 30 ] }
    weightFunction1 "ONE_MINUS_ALPHA2" weightConstant2 0.25
    renderStyle ComposedVolumeStyle { renderStyle [ ProjectionVolumeStyle { } ToneMappedVolumeStyle { } ] }
  }
}
)";
  auto loaded = World::parse(world, "styles.x3dv");
  ASSERT_TRUE(loaded && loaded->ok()) << (loaded ? loaded->diagnostics().str() : "");
  RenderList list = loaded->renderList({});
  ASSERT_EQ(list.volumes.size(), 3u);
  const VolumeStyling& segmented = *list.volumes[0].styling;
  EXPECT_EQ(segmented.data, VolumeStyling::Data::segmented);
  ASSERT_NE(segmented.segmentIdentifiers, nullptr);
  EXPECT_EQ(segmented.segmentIdentifiers->dims, glm::ivec3(2, 1, 1));
  EXPECT_EQ(segmented.segmentEnabled, (std::vector<bool>{true, false}));
  ASSERT_EQ(segmented.styles.size(), 2u);
  EXPECT_EQ(segmented.styles[0].kind, VolumeStyle::Kind::cartoon);
  EXPECT_EQ(segmented.styles[0].colorSteps, 64);  // clamped to [1, 64]
  EXPECT_FLOAT_EQ(segmented.styles[1].gradientThreshold, 0.2f);

  const VolumeStyling& iso = *list.volumes[1].styling;
  EXPECT_EQ(iso.data, VolumeStyling::Data::isoSurface);
  ASSERT_EQ(iso.surfaceValues.size(), 5u);  // 0.5 and its contours 0.1, 0.3, 0.7, 0.9
  for (size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(iso.surfaceValues[i], 0.1 + 0.2 * static_cast<double>(i), 1e-5);
  EXPECT_FLOAT_EQ(iso.surfaceTolerance, 0.1f);

  const VolumeStyle& blended = list.volumes[2].styling->styles.at(0);
  EXPECT_EQ(blended.kind, VolumeStyle::Kind::blended);
  EXPECT_EQ(blended.weightFunction1, VolumeStyle::Weight::oneMinusAlpha2);
  EXPECT_EQ(blended.weightFunction2, VolumeStyle::Weight::constant);
  EXPECT_FLOAT_EQ(blended.weightConstant2, 0.25f);
  ASSERT_NE(blended.voxels, nullptr);
  ASSERT_EQ(blended.styles.size(), 1u);
  // A projection is not composable: inside the sequence it is the default classification.
  ASSERT_EQ(blended.styles[0].styles.size(), 2u);
  EXPECT_EQ(blended.styles[0].styles[0].kind, VolumeStyle::Kind::opacityMap);
  EXPECT_EQ(blended.styles[0].styles[1].kind, VolumeStyle::Kind::toneMapped);
  EXPECT_NE(loaded->diagnostics().str().find("ProjectionVolumeStyle is drawn only as"),
            std::string::npos);
}

}  // namespace
}  // namespace volscene
