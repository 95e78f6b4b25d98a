// The GL methods against the CPU reference on small worlds: both evaluate the
// compositing rule of SPEC §5, so their images must agree to within a stated PSNR.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tests/gl_vs_reference.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

// The volume's classification, shared by most worlds: blue low values, orange high.
constexpr const char* blobsShape = R"(
Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.1 0.5 1] color [0 0 0, 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9] opacity [0 0.1 0.5 0.9]
      unitDistance 0.2
    }
  }
  geometry Volume { url "blobs.nrrd" }
})";

std::string world(const std::string& header, const std::string& body) {
  return "#VRML V2.0 utf8\n" + header + "\n" + body + "\n";
}

constexpr const char* unlitView = R"(NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 })";

TEST_F(GlVsReference, VolumeAlone) {
  expectAgreement(world(unlitView, blobsShape), 60.0);
}

TEST_F(GlVsReference, DenseVolumeOverASkyAndGroundGradient) {
  expectAgreement(world(R"(NavigationInfo { headlight FALSE }
Background {
  skyColor [0.1 0.1 0.4, 0.4 0.5 0.8, 0.9 0.9 1] skyAngle [1.2 1.57]
  groundColor [0.1 0.08 0.05, 0.3 0.25 0.2] groundAngle [1.4]
}
Viewpoint { position 0 0.8 3 orientation 1 0 0 -0.25 fieldOfView 1.0 })",
                        R"(Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.45 0.55 1] color [0 0 0, 0.1 0.3 0.9, 1 0.8 0.3, 1 1 1] opacity [0 0 0.6 0.2]
      unitDistance 0.2
    }
  }
  geometry Volume { url "lobb.nrrd" }
})"),
                  52.0);
}

TEST_F(GlVsReference, TranslucentSphereInsideAVolume) {
  expectAgreement(world(unlitView, std::string(blobsShape) + R"(
DirectionalLight { direction -0.3 -0.5 -1 }
Transform { translation 0.15 0.1 0 children Shape {
  appearance Appearance { material Material { diffuseColor 0.2 0.8 0.3 transparency 0.5 } }
  geometry Sphere { radius 0.45 } } })"),
                  60.0);
}

TEST_F(GlVsReference, IntersectingTranslucentPlanesThroughAVolume) {
  expectAgreement(world(unlitView, std::string(blobsShape) + R"(
Transform { rotation 0 1 0 0.5 children Shape {
  appearance Appearance { material Material { emissiveColor 0.9 0.2 0.2 diffuseColor 0 0 0 transparency 0.6 } }
  geometry IndexedFaceSet { solid FALSE coord Coordinate { point [-0.8 -0.8 0, 0.8 -0.8 0, 0.8 0.8 0, -0.8 0.8 0] }
                            coordIndex [0 1 2 3 -1] } } }
Transform { rotation 0 1 0 -0.5 children Shape {
  appearance Appearance { material Material { emissiveColor 0.2 0.3 0.9 diffuseColor 0 0 0 transparency 0.4 } }
  geometry IndexedFaceSet { solid FALSE coord Coordinate { point [-0.8 -0.8 0, 0.8 -0.8 0, 0.8 0.8 0, -0.8 0.8 0] }
                            coordIndex [0 1 2 3 -1] } } })"),
                  62.0);
}

TEST_F(GlVsReference, LinesAndPointsThroughAVolume) {
  // Opaque and translucent polylines crossing the volume, one with a colour per vertex, and
  // points in front of, inside and behind it: one-pixel footprints in both methods.
  expectAgreement(world(unlitView, std::string(blobsShape) + R"(
Shape {
  appearance Appearance { material Material { emissiveColor 0.9 0.9 0.2 } }
  geometry IndexedLineSet { coord Coordinate { point [-0.9 -0.63 0.37, 0.81 0.22 -0.29, -0.27 0.87 0.13, 0.31 -0.91 0.07] }
                            coordIndex [0 1 2 3 -1] } }
Shape {
  appearance Appearance { material Material { emissiveColor 0.2 0.9 0.9 transparency 0.5 } }
  geometry IndexedLineSet { coord Coordinate { point [-0.83 0.41 -0.4, 0.77 0.53 0.45, 0.13 -0.71 -0.2] }
                            color Color { color [1 0 0, 0 1 0, 0 0 1] } coordIndex [0 1 2 0 -1] } }
Shape {
  geometry PointSet { coord Coordinate { point [0.13 0.27 0.9, -0.33 -0.21 0.01, 0.52 -0.37 -0.6, -0.61 0.7 0.3] }
                      color Color { color [1 1 1, 1 0.3 0.3, 0.3 1 0.3, 0.3 0.3 1] } } })"),
                  44.0);
}

TEST_F(GlVsReference, TextInFrontOfAndInsideAVolume) {
  // Glyphs with holes, opaque in front and translucent through the middle of the volume.
  expectAgreement(world(unlitView, std::string(blobsShape) + R"(
Transform { translation 0 0.3 0.6 children Shape {
  appearance Appearance { material Material { emissiveColor 1 0.9 0.3 diffuseColor 0 0 0 } }
  geometry Text { string "Bog" fontStyle FontStyle { family "SANS" size 0.5 justify ["MIDDLE" "MIDDLE"] } } } }
Transform { translation 0 -0.3 0 children Shape {
  appearance Appearance { material Material { emissiveColor 0.3 1 0.6 diffuseColor 0 0 0 transparency 0.5 } }
  geometry Text { string "@8" fontStyle FontStyle { family "SERIF" style "BOLD" size 0.6 justify "MIDDLE" } } } })"),
                  62.0);
}

TEST_F(GlVsReference, OpaqueBoxInsideAVolume) {
  expectAgreement(world(R"(NavigationInfo { headlight TRUE }
Background { skyColor 0 0 0 }
Viewpoint { position 0 0.3 3.2 orientation 1 0 0 -0.1 })",
                        R"(Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.05 0.25 0.5 1] color [0 0 0, 0.3 0.3 0.4, 0.9 0.6 0.5, 1 0.9 0.8, 1 1 1]
      opacity [0 0.05 0.2 0.5 0.8] unitDistance 0.2
    }
  }
  geometry Volume { url "head.nrrd" }
}
Transform { translation -0.2 -0.15 0.1 rotation 0 1 0 0.6 children Shape {
  appearance Appearance { material Material { diffuseColor 0.9 0.2 0.2 } }
  geometry Box { size 0.4 0.4 0.4 } } })"),
                  50.0);
}

TEST_F(GlVsReference, TwoOverlappingVolumes) {
  expectAgreement(world(unlitView, std::string(blobsShape) + R"(
Transform { translation 0.6 0.3 -0.2 rotation 0 0 1 0.4 scale 0.8 0.8 0.8 children Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.3 1] color [0 0 0, 0.1 0.9 0.4, 0.9 1 0.9] opacity [0 0.3 0.6] unitDistance 0.2
    }
  }
  geometry Volume { url "head.nrrd" } } })"),
                  53.0);
}

TEST_F(GlVsReference, CameraInsideTheVolume) {
  expectAgreement(world(R"(NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.1 0.05 0.4 fieldOfView 1.2 })",
                        blobsShape),
                  58.0);
}

TEST_F(GlVsReference, VolumeClippedByARotatedBox) {
  expectAgreement(world(unlitView, std::string(R"(Clip {
  clipGeometry Transform { rotation 0 1 1 0.7 children Shape { geometry Box { size 1.1 1.1 1.1 } } }
  children [)") + blobsShape + "]\n}"),
                  48.0);
}

TEST_F(GlVsReference, LitVolumeWithAMaterial) {
  expectAgreement(world(R"(NavigationInfo { headlight TRUE }
Background { skyColor 0 0 0 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 }
PointLight { location 2 2 2 color 1 0.9 0.8 intensity 0.7 ambientIntensity 0.2 })",
                        R"(Shape {
  appearance Appearance {
    material Material { ambientIntensity 0.3 specularColor 0.6 0.6 0.6 shininess 0.2 }
    texture TransferFunction {
      key [0 0.1 0.5 1] color [0 0 0, 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9] opacity [0 0.1 0.5 0.9]
      unitDistance 0.2
    }
  }
  geometry Volume { url "blobs.nrrd" }
})"),
                  50.0);
}

TEST_F(GlVsReference, TexturedSurfaceBehindAVolume) {
  expectAgreement(world(R"(NavigationInfo { headlight TRUE }
Background { skyColor 0 0 0 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 })",
                        std::string(blobsShape) + R"(
Transform { translation 0 0 -1.3 rotation 1 0 0 0.3 children Shape {
  appearance Appearance {
    material Material { }
    texture PixelTexture { image 4 2 3 0xff0000 0x00ff00 0x0000ff 0xffffff
                                       0xffff00 0x00ffff 0xff00ff 0x808080 }
  }
  geometry Box { size 2.4 2.4 0.2 } } })"),
                  60.0);
}

TEST_F(GlVsReference, SortedMultiVolumeCompositesEachVolumeWhole) {
  // Where the boxes overlap the nearer volume is composited in front of the other, which
  // differs from interleaving by far more than the floor.
  expectMethods(world(unlitView, std::string("MultiVolume { composite \"sorted\" children [") +
                                     blobsShape + R"(
Transform { translation 0.5 0.3 -0.4 rotation 0 0 1 0.4 scale 0.8 0.8 0.8 children Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.3 1] color [0 0 0, 0.1 0.9 0.4, 0.9 1 0.9] opacity [0 0.3 0.6] unitDistance 0.2
    }
  }
  geometry Volume { url "head.nrrd" } } }
] })"),
                {{RenderMethod::raycast, 53.0},
                 {RenderMethod::slices3d, 55.0},
                 {RenderMethod::slices2d, 54.0}});
}

TEST_F(GlVsReference, PerspectiveFalseSamplesParallelRays) {
  expectMethods(world(R"(NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.6 0.5 2.2 orientation -0.6 1 0 0.3 fieldOfView 1.2 })",
                      R"(Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.1 0.5 1] color [0 0 0, 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9] opacity [0 0.1 0.5 0.9]
      unitDistance 0.2
    }
  }
  geometry Volume { url "blobs.nrrd" perspective FALSE }
})"),
                {{RenderMethod::raycast, 55.0},
                 {RenderMethod::slices3d, 64.0},
                 {RenderMethod::slices2d, 62.0}});
}

TEST_F(GlVsReference, SliceSortsWithATranslucentPlane) {
  // A lit slice across y and a translucent plane through it: each covers the other on one
  // side of their crossing.
  expectMethods(world(R"(NavigationInfo { headlight TRUE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.3 1.6 3.0 orientation -1 0.3 0 0.5 })",
                      R"(Shape {
  appearance Appearance {
    material Material { ambientIntensity 0.3 specularColor 0.4 0.4 0.4 }
    texture TransferFunction {
      key [0 0.1 0.5 1] color [0 0 0, 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9] opacity [0 0.3 0.6 0.9]
      unitDistance 0.05
    }
  }
  geometry Volume { url "blobs.nrrd" slice 13 sliceAxis 1 }
}
Transform { rotation 1 0 0 1.2 children Shape {
  appearance Appearance { material Material { emissiveColor 0.9 0.2 0.2 diffuseColor 0 0 0 transparency 0.5 } }
  geometry IndexedFaceSet { solid FALSE coord Coordinate { point [-0.8 -0.8 0, 0.8 -0.8 0, 0.8 0.8 0, -0.8 0.8 0] }
                            coordIndex [0 1 2 3 -1] } } })"),
                {{RenderMethod::raycast, 50.0},
                 {RenderMethod::slices3d, 48.0},
                 {RenderMethod::slices2d, 50.0}});
}

TEST(GlVsReferenceOrbit, NoFrameIsBlackOrNaN) {
  fs::path dir = fs::temp_directory_path() / "volscene-glref-orbit";
  fs::create_directories(dir);
  auto volume = generateVolume(GeneratedVolume::blobs, glm::ivec3(32));
  ASSERT_EQ(writeNrrd((dir / "blobs.nrrd").string(), *volume, false), "");
  std::string path = (dir / "world.wrl").string();
  std::ofstream(path) << world(R"(NavigationInfo { headlight FALSE }
Background { skyColor 0 0 0 }
Viewpoint { position 0 0 1.6 fieldOfView 1.0 })",
                               blobsShape);
  auto w = World::load(path);
  ASSERT_TRUE(w && w->ok()) << (w ? w->diagnostics().str() : "");
  // Angles that put the view axis along and across the box's faces, edges and corners.
  for (float degrees : {0.0f, 30.0f, 45.0f, 90.0f, 135.0f, 180.0f, 225.0f, 270.0f, 315.0f}) {
    RenderSettings settings;
    settings.width = settings.height = 48;
    settings.orbitDegrees = degrees;
    RenderResult result = w->render(settings);
    ASSERT_EQ(result.error, "");
    int nan = 0;
    float brightest = 0.0f;
    for (const glm::vec4& p : result.image.pixels) {
      if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b)) ++nan;
      brightest = std::max({brightest, p.r, p.g, p.b});
    }
    EXPECT_EQ(nan, 0) << degrees << " degrees";
    EXPECT_GT(brightest, 0.2f) << degrees << " degrees";
  }
  fs::remove_all(dir);
}

// X3D render styles the ray caster evaluates (render/gl/gl_styles.h) on the head phantom,
// lit by a light from the side so that every style's normal term varies across the image.
std::string styledHead(const std::string& styles) {
  return R"(#X3D V3.3 utf8
PROFILE Full
NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 }
DirectionalLight { direction -0.6 -0.3 -0.7 }
VolumeData {
  dimensions 2 2 2
  voxels ImageTexture3D { url "head.nrrd" }
  renderStyle ComposedVolumeStyle { renderStyle [
    OpacityMapVolumeStyle { transferFunction TransferFunction {
      key [0 0.1 0.3 1] color [0 0 0, 0.5 0.3 0.2, 0.9 0.7 0.5, 1 1 1] opacity [0 0.05 0.2 0.6]
    } }
)" + styles +
         R"(
  ] }
}
)";
}

// `styles` with each of its style nodes (each `node`) turned off (enabled FALSE).
std::string turnedOff(std::string styles, const std::string& node = "VolumeStyle {") {
  for (size_t at = styles.find(node); at != std::string::npos; at = styles.find(node, at))
    styles.insert(at += node.size(), " enabled FALSE");
  return styles;
}

// The style worlds below are drawn by raycast and the slicing methods (which share its style
// GLSL), each against the reference; with the style turned off each method scores at least
// 10 dB less (14 to 25 dB off against 41 to 63 dB on, on llvmpipe, Mesa 22.3). Floors are
// 5 dB under what each method reaches there. Where a style has opacity maps of its own, the
// slicing methods draw first, so that they see no style texture a ray casting frame left bound.
constexpr double styleMarginDb = 10.0;

TEST_F(GlVsReference, EnhancementStyles) {
  const std::string styles = R"(
    BoundaryEnhancementVolumeStyle { retainedOpacity 0.4 boundaryOpacity 3 opacityFactor 1 }
    SilhouetteEnhancementVolumeStyle { silhouetteRetainedOpacity 0.3 silhouetteBoundaryOpacity 0.9 silhouetteSharpness 1 }
    EdgeEnhancementVolumeStyle { edgeColor 0.1 0.3 0.9 1 gradientThreshold 0.5 })";
  expectStyleDrawn(styledHead(styles), styledHead(turnedOff(styles)), styleMarginDb,
                   {{RenderMethod::raycast, 37.0},
                    {RenderMethod::slices3d, 37.0},
                    {RenderMethod::slices2d, 35.0}});
}

TEST_F(GlVsReference, ToneMappedAndShadedStyles) {
  const std::string styles = R"(
    ToneMappedVolumeStyle { coolColor 0.1 0.2 0.8 0 warmColor 0.9 0.7 0.2 0 }
    ShadedVolumeStyle { lighting TRUE material Material { specularColor 0.3 0.3 0.3 shininess 0.4 transparency 0.3 } })";
  expectStyleDrawn(styledHead(styles), styledHead(turnedOff(styles)), styleMarginDb,
                   {{RenderMethod::raycast, 37.0},
                    {RenderMethod::slices3d, 37.0},
                    {RenderMethod::slices2d, 37.0}});
}

TEST_F(GlVsReference, CartoonStyle) {
  const std::string styles = R"(
    CartoonVolumeStyle { colorSteps 3 parallelColor 0.9 0.6 0.3 1 orthogonalColor 0.2 0.1 0.05 1 })";
  expectStyleDrawn(styledHead(styles), styledHead(turnedOff(styles)), styleMarginDb,
                   {{RenderMethod::raycast, 36.0},
                    {RenderMethod::slices3d, 36.0},
                    {RenderMethod::slices2d, 36.0}});
}

TEST_F(GlVsReference, ProjectionStylesBehindATranslucentSphere) {
  for (const char* type : {"MAX", "AVERAGE"}) {
    SCOPED_TRACE(type);
    std::string projected = std::string(R"(#X3D V3.3 utf8
PROFILE Full
NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 }
DirectionalLight { direction -0.3 -0.5 -1 }
VolumeData {
  dimensions 2 2 2
  voxels ImageTexture3D { url "blobs.nrrd" }
  renderStyle ProjectionVolumeStyle { type ")") +
                            type + R"(" }
}
Transform { translation 0.3 0.1 1.2 children Shape {
  appearance Appearance { material Material { diffuseColor 0.2 0.8 0.3 transparency 0.5 } }
  geometry Sphere { radius 0.3 } } }
)";
    expectStyleDrawn(projected, turnedOff(projected), styleMarginDb,
                     {{RenderMethod::raycast, 51.0},
                      {RenderMethod::slices3d, 51.0},
                      {RenderMethod::slices2d, 51.0}});
  }
}

// The view, light and background of the X3D volume data worlds below.
constexpr const char* x3dView = R"(#X3D V3.3 utf8
PROFILE Full
NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 }
DirectionalLight { direction -0.6 -0.3 -0.7 }
)";

TEST_F(GlVsReference, SegmentedVolumeDataStylesEachSegment) {
  // Identifiers on a 2×2×2 grid over the head: segment 0 mapped and boundary-enhanced,
  // segment 1 edge-enhanced on the grey ramp, segment 2 disabled, segment 3 without a style.
  const std::string segmented = std::string(x3dView) + R"(
SegmentedVolumeData {
  dimensions 2 2 2
  voxels ImageTexture3D { url "head.nrrd" }
  segmentIdentifiers PixelTexture3D { image [ 1 2 2 2  0 1 2 3  1 0 3 2 ] }
  segmentEnabled [ TRUE TRUE FALSE ]
  renderStyle [
    ComposedVolumeStyle { renderStyle [
      OpacityMapVolumeStyle { transferFunction TransferFunction {
        key [0 0.1 0.3 1] color [0 0 0, 0.5 0.3 0.2, 0.9 0.7 0.5, 1 1 1] opacity [0 0.05 0.2 0.6]
      } }
      BoundaryEnhancementVolumeStyle { retainedOpacity 0.4 boundaryOpacity 3 opacityFactor 1 }
    ] }
    EdgeEnhancementVolumeStyle { edgeColor 0.1 0.3 0.9 1 gradientThreshold 0.5 }
  ]
}
)";
  expectStyleDrawn(segmented, turnedOff(segmented), styleMarginDb,
                   {{RenderMethod::slices3d, 37.0},
                    {RenderMethod::slices2d, 36.0},
                    {RenderMethod::raycast, 37.0}});
}

TEST_F(GlVsReference, IsoSurfaceVolumeDataWithAStyleEachAndContours) {
  auto sphere = generateVolume(GeneratedVolume::sphereDistance, glm::ivec3(32));
  ASSERT_NE(sphere, nullptr);
  ASSERT_EQ(writeNrrd((dir_ / "sphere.nrrd").string(), *sphere, false), "");
  // Without its surfaces: the sphere classified by the default transfer function.
  const std::string plain =
      std::string(x3dView) +
      R"(VolumeData { dimensions 2 2 2 voxels ImageTexture3D { url "sphere.nrrd" } })";
  // A translucent shaded outer surface over an opaque cartoon one.
  expectStyleDrawn(std::string(x3dView) + R"(
IsoSurfaceVolumeData {
  dimensions 2 2 2
  voxels ImageTexture3D { url "sphere.nrrd" }
  surfaceValues [ 0.35 0.7 ]
  renderStyle [
    ComposedVolumeStyle { renderStyle [
      OpacityMapVolumeStyle { transferFunction TransferFunction { color [ 0.9 0.5 0.2, 0.9 0.5 0.2 ] opacity [ 1 1 ] } }
      ShadedVolumeStyle { lighting TRUE material Material { specularColor 0.4 0.4 0.4 shininess 0.3 transparency 0.6 } }
    ] }
    CartoonVolumeStyle { colorSteps 3 parallelColor 0.2 0.7 0.3 1 orthogonalColor 0 0.2 0 1 }
  ]
}
)",
                   plain, styleMarginDb,
                   {{RenderMethod::slices3d, 40.0},
                    {RenderMethod::slices2d, 40.0},
                    {RenderMethod::raycast, 40.0}});
  // One value and a contour step: surfaces every 0.2, the tolerance hiding none of them.
  expectStyleDrawn(std::string(x3dView) + R"(
IsoSurfaceVolumeData {
  dimensions 2 2 2
  voxels ImageTexture3D { url "sphere.nrrd" }
  surfaceValues [ 0.5 ] contourStepSize 0.2 surfaceTolerance 0.01
  renderStyle ShadedVolumeStyle { lighting TRUE material Material { diffuseColor 1 1 1 transparency 0.5 } }
}
)",
                   plain, styleMarginDb,
                   {{RenderMethod::slices3d, 45.0},
                    {RenderMethod::slices2d, 45.0},
                    {RenderMethod::raycast, 44.0}});
}

TEST_F(GlVsReference, BlendedVolumeStyleMixesASecondVolume) {
  // The second volume on a coarser grid than the head, edge-enhanced on the grey ramp; the
  // box kept small in the image, as the reference's dense samples of both are slow.
  auto blobs = generateVolume(GeneratedVolume::blobs, glm::ivec3(20));
  ASSERT_NE(blobs, nullptr);
  ASSERT_EQ(writeNrrd((dir_ / "blobs20.nrrd").string(), *blobs, false), "");
  // Four of the weight functions in two worlds: CONSTANT with ALPHA2, a TABLE with
  // ONE_MINUS_ALPHA1 (which gives the second volume's dense grey ramp full weight outside the
  // head, where the step tells most).
  struct Case {
    const char* weights;
    double raycastDb, slices3dDb, slices2dDb;
  };
  for (auto [weights, raycastDb, slices3dDb, slices2dDb] :
       {Case{"weightFunction1 \"CONSTANT\" weightFunction2 \"ALPHA2\"", 58.0, 58.0, 56.0},
        Case{"weightFunction1 \"TABLE\" weightFunction2 \"ONE_MINUS_ALPHA1\" "
             "weightTransferFunction1 PixelTexture { image 2 2 1 0x20 0xC0 0x80 0xFF }",
             43.0, 43.0, 42.0}}) {
    SCOPED_TRACE(weights);
    std::string blended = std::string(x3dView) + R"(
VolumeData {
  dimensions 1.3 1.3 1.3
  voxels ImageTexture3D { url "head.nrrd" }
  renderStyle ComposedVolumeStyle { renderStyle [
    OpacityMapVolumeStyle { transferFunction TransferFunction {
      key [0 0.1 0.3 1] color [0 0 0, 0.5 0.3 0.2, 0.9 0.7 0.5, 1 1 1] opacity [0 0.05 0.2 0.6]
    } }
    BlendedVolumeStyle {
      voxels ImageTexture3D { url "blobs20.nrrd" }
      weightConstant1 0.6 weightConstant2 0.3 )" +
                          weights + R"(
      renderStyle EdgeEnhancementVolumeStyle { edgeColor 0.9 0.2 0.1 1 gradientThreshold 0.4 }
    }
  ] }
}
)";
    expectStyleDrawn(blended, turnedOff(blended, "BlendedVolumeStyle {"), styleMarginDb,
                     {{RenderMethod::raycast, raycastDb},
                      {RenderMethod::slices3d, slices3dDb},
                      {RenderMethod::slices2d, slices2dDb}});
  }
}

}  // namespace
}  // namespace volscene
