// Every method against worlds whose image is known in closed form (AnalyticScene): constant
// volumes, so sampling cannot excuse an error, only how a method integrates between events
// (volume faces, overlaps, clip boundaries, surfaces) and where it puts them.

#include <gtest/gtest.h>

#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <string>

#include "render/cpu/cpu_raycast.h"
#include "render/cpu/reference.h"
#include "render/cpu/shearwarp.h"
#include "render/gl/gl_renderer.h"
#include "render/world.h"
#include "runtime/volume_write.h"
#include "tests/analytic_scenes.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

constexpr int kSize = 33;  // odd: the centre pixel's ray is the view axis

/// A method and how close it must come to the closed form: raycast and cpuraycast integrate
/// each interval exactly (1/255: the 4096-entry transfer table and float arithmetic);
/// slicing composites slabs (3/255); shear-warp (6/255) resamples its base-plane image, which
/// blurs the volumes' own edges (box faces, clip boundaries) over a pixel: those pixels are
/// left out for it (expectClosedForm).
struct MethodBound {
  RenderMethod method;
  float tolerance;
  bool resampled;
};

std::string nameOf(const ::testing::TestParamInfo<MethodBound>& info) {
  return std::string(renderMethodName(info.param.method));
}

class ClosedForm : public ::testing::TestWithParam<MethodBound> {
 protected:
  static void SetUpTestSuite() {
    Diagnostics diagnostics;
    gl_ = GlRenderer::createHeadless(kSize, kSize, diagnostics);
  }
  static void TearDownTestSuite() { gl_.reset(); }

  /// `list` by the method under test.
  RgbaImage render(const RenderList& list) {
    switch (GetParam().method) {
      case RenderMethod::reference: {
        ReferenceOptions options;
        options.threads = 2;
        return renderReference(list, kSize, kSize, options);
      }
      case RenderMethod::cpuraycast: {
        CpuRaycastOptions options;
        options.threads = 2;
        return renderCpuRaycast(list, kSize, kSize, options);
      }
      case RenderMethod::shearwarp: {
        ShearWarpOptions options;
        options.threads = 2;
        return renderShearWarp(list, kSize, kSize, options);
      }
      default:
        break;
    }
    EXPECT_NE(gl_, nullptr) << "no OSMesa context";
    if (!gl_) return {};
    GlRenderOptions options;
    options.method = GetParam().method == RenderMethod::raycast    ? GlMethod::raycast
                     : GetParam().method == RenderMethod::slices3d ? GlMethod::slices3d
                                                                   : GlMethod::slices2d;
    Diagnostics diagnostics;
    GlImage image = gl_->render(list, options, diagnostics);
    EXPECT_FALSE(diagnostics.hasErrors()) << diagnostics.str();
    return image.opaque();
  }

  /// The scene by the method under test against its closed form.
  void expectExact(const AnalyticScene& scene) { expectExact(scene.list(), scene); }
  void expectExact(const RenderList& list, const AnalyticScene& scene) {
    RgbaImage image = render(list);
    ASSERT_EQ(image.width, kSize);
    expectClosedForm(image, scene, GetParam().tolerance, GetParam().resampled);
  }

  /// A world in the test's folder, with `box.nrrd` beside it: `dims` voxels of value 200.
  std::unique_ptr<World> load(const std::string& text, glm::ivec3 dims) {
    VolumeInstance box =
        constantBox(glm::vec3(-1.0f), glm::vec3(1.0f), glm::vec3(1.0f), 0.5f, 1.0f, dims);
    EXPECT_EQ(writeNrrd((dir_.path() / "box.nrrd").string(), *box.data, false), "");
    std::ofstream((dir_.path() / "world.wrl").string()) << text;
    auto world = World::load((dir_.path() / "world.wrl").string());
    EXPECT_TRUE(world && world->ok()) << (world ? world->diagnostics().str() : "no world");
    return world;
  }

  static inline std::unique_ptr<GlRenderer> gl_;
  TestDir dir_{true};
};

const glm::vec3 kRed{0.9f, 0.5f, 0.2f};
const glm::vec3 kBlue{0.1f, 0.3f, 0.95f};

/// The camera at z = 10 looking down −z; a box 6 wide (wider than the view) and 2 deep.
AnalyticScene slabScene() {
  AnalyticScene scene;
  scene.camera.fieldOfView = 0.5f;
  scene.boxes.push_back({{-3, -3, -1}, {3, 3, 1}, kRed, 0.3f, 0.5f, {}});
  return scene;
}

/// A square of half side `half` at depth z facing +z.
AnalyticQuad flatQuad(float half, float z, glm::vec4 color) {
  return {{-half, -half, z}, {2.0f * half, 0, 0}, {0, 2.0f * half, 0}, color, {}};
}

/// An analytic clip region of one shape.
ClipRegion region(ClipRegion::Mode mode, ClipShape shape) {
  ClipRegion out;
  out.mode = mode;
  out.shapes.push_back(shape);
  return out;
}

ClipShape boxShape(glm::vec3 centre, glm::vec3 size) {
  ClipShape shape;
  shape.kind = ClipShape::Kind::box;
  shape.size = size;
  shape.worldToShape = glm::translate(glm::mat4(1.0f), -centre);
  return shape;
}

TEST_P(ClosedForm, TwoOverlappingConstantVolumes) {
  if (GetParam().method == RenderMethod::shearwarp)
    GTEST_SKIP() << "shear-warp composites each volume's base plane whole, in the order the "
                    "rays enter them (ShearWarpVolumes measures overlapping ones)";
  AnalyticScene scene = slabScene();
  // From the viewer: z 2 .. 1 blue alone, 1 .. 0 both mixed, 0 .. −1 red alone.
  scene.boxes.push_back({{-3, -3, 0}, {3, 3, 2}, kBlue, 0.6f, 1.0f, {}});
  expectExact(scene);
}

TEST_P(ClosedForm, VolumeClippedByABoxOutside) {
  AnalyticScene scene = slabScene();
  // Off centre and shallower than the volume: its sides and both faces are in view.
  scene.clipRegions.push_back(
      region(ClipRegion::Mode::outside, boxShape({0.3f, -0.2f, 0.25f}, {1.7f, 1.3f, 0.9f})));
  scene.boxes[0].clipRegions = {0};
  expectExact(scene);
}

TEST_P(ClosedForm, VolumeClippedByACylinderInside) {
  AnalyticScene scene = slabScene();
  ClipShape cylinder;
  cylinder.kind = ClipShape::Kind::cylinder;
  cylinder.radius = 1.3f;
  cylinder.height = 2.6f;
  // The axis along z, through (0.2, 0.1): the ray crosses its curved side.
  cylinder.worldToShape = glm::rotate(glm::mat4(1.0f), glm::radians(-90.0f), glm::vec3(1, 0, 0)) *
                          glm::translate(glm::mat4(1.0f), glm::vec3(-0.2f, -0.1f, -0.4f));
  scene.clipRegions.push_back(region(ClipRegion::Mode::inside, cylinder));
  scene.boxes[0].clipRegions = {0};
  expectExact(scene);
}

TEST_P(ClosedForm, ClipCutsSurfacesWithTheVolume) {
  AnalyticScene scene = slabScene();
  // Keeps x < 0.35 and z < 0.6: the opaque quad's right part and the translucent quad's
  // (in front of z = 0.6) go with the volume's.
  scene.clipRegions.push_back(
      region(ClipRegion::Mode::inside, boxShape({-4.65f, 0, -4.4f}, {10, 10, 10})));
  scene.boxes[0].clipRegions = {0};
  scene.quads.push_back(flatQuad(1.1f, -0.4f, glm::vec4(0.2f, 0.9f, 0.4f, 1.0f)));
  scene.quads.push_back(
      {{-0.7f, -1.3f, 0.3f}, {1.4f, 0, 0}, {0, 1.6f, 0.5f}, glm::vec4(kBlue, 0.5f), {}});
  for (AnalyticQuad& q : scene.quads) q.clipRegions = {0};
  expectExact(scene);
}

TEST_P(ClosedForm, TwoTranslucentQuadsCrossingInsideAVolume) {
  AnalyticScene scene = slabScene();
  // z = (x − 0.08)/2 and z = −(x − 0.08)/2: they cross on the line x = 0.08 (between two
  // pixel columns), inside one slab of any slicing.
  scene.quads.push_back(
      {{-1.12f, -1.1f, -0.6f}, {2.4f, 0, 1.2f}, {0, 2.2f, 0}, {0.1f, 0.8f, 0.3f, 0.6f}, {}});
  scene.quads.push_back(
      {{-1.12f, -1.1f, 0.6f}, {2.4f, 0, -1.2f}, {0, 2.2f, 0}, {0.95f, 0.2f, 0.7f, 0.5f}, {}});
  expectExact(scene);
}

TEST_P(ClosedForm, OpaqueAndTranslucentQuadsInsideAVolume) {
  AnalyticScene scene = slabScene();
  scene.quads.push_back(flatQuad(1.2f, -0.3f, glm::vec4(0.2f, 0.9f, 0.4f, 1.0f)));
  scene.quads.push_back(flatQuad(0.8f, 0.4f, glm::vec4(kBlue, 0.4f)));
  expectExact(scene);
}

// Every method scales extinction by the same clamped 1 − transparency: 0.6 here, and 1 (not
// 1.5) for a transparency below 0; a method that did not read it would draw the box unscaled.
TEST_P(ClosedForm, MaterialTransparencyScalesTheExtinctionClamped) {
  for (float transparency : {0.4f, -0.5f}) {
    SCOPED_TRACE(transparency);
    AnalyticScene scene = slabScene();
    scene.boxes[0].transparency = transparency;
    // Unlit: the volume is constant, so it has no gradient to light it by.
    expectExact(scene);
  }
}

TEST_P(ClosedForm, CameraInsideAVolumeFromTheAvatarsNearPlane) {
  auto world = load(R"(#VRML V2.0 utf8
NavigationInfo { avatarSize [ 0.6 1.6 0.75 ] }
Viewpoint { position 0.1 0 0.5 }
Transform { translation 0 0 1 children Shape {
  appearance Appearance { texture TransferFunction {
    color [ 0.1 0.3 0.95, 0.1 0.3 0.95 ] opacity [ 0.4 0.4 ] unitDistance 1 } }
  geometry Volume { url "box.nrrd" size 6 6 4 valueRange 0 255 }
} }
)",
                    {60, 60, 40});
  ASSERT_TRUE(world && world->ok());
  RenderList list = world->renderList(TraversalOptions{}, kSize, kSize);
  // VRML97 §6.29: the near plane at half the avatar's width.
  EXPECT_FLOAT_EQ(list.camera.nearDistance, 0.3f);
  AnalyticScene scene;
  scene.camera.position = {0.1f, 0.0f, 0.5f};
  scene.camera.nearDistance = 0.3f;
  scene.camera.farDistance = list.camera.farDistance;
  scene.boxes.push_back({{-3, -3, -1}, {3, 3, 3}, kBlue, 0.4f, 1.0f, {}});
  expectExact(list, scene);
}

TEST_P(ClosedForm, SegmentalReplacerShowsTheVolumeInsideAndTheSurfaceOutside) {
  // The region keeps x < 0.07 (between two pixel columns) and |y| < 0.8: the volume there,
  // the opaque square elsewhere.
  auto world = load(R"(#VRML V2.0 utf8
Viewpoint { position 0 0 10 fieldOfView 0.5 }
NavigationInfo { avatarSize [ 0.2 1.6 0.75 ] }
SegmentalReplacer {
  volume Shape {
    appearance Appearance { texture TransferFunction {
      color [ 0.9 0.5 0.2, 0.9 0.5 0.2 ] opacity [ 0.3 0.3 ] unitDistance 0.5 } }
    geometry Volume { url "box.nrrd" size 6 6 2 valueRange 0 255 }
  }
  surface Shape {
    geometry IndexedFaceSet {
      solid FALSE
      coord Coordinate { point [ -1.1 -1.1 0.3, 1.1 -1.1 0.3, 1.1 1.1 0.3, -1.1 1.1 0.3 ] }
      color Color { color [ 0.2 0.9 0.4 ] }
      colorPerVertex FALSE
      coordIndex [ 0 1 2 3 -1 ]
      colorIndex [ 0 ]
    }
  }
  region Transform { translation -2.43 0 0 children Shape { geometry Box { size 5 1.6 10 } } }
}
)",
                    {60, 60, 20});
  ASSERT_TRUE(world && world->ok());
  RenderList list = world->renderList(TraversalOptions{}, kSize, kSize);
  AnalyticScene scene = slabScene();
  scene.camera.nearDistance = list.camera.nearDistance;
  scene.camera.farDistance = list.camera.farDistance;
  ClipShape shape = boxShape({-2.43f, 0, 0}, {5, 1.6f, 10});
  scene.clipRegions = {region(ClipRegion::Mode::inside, shape),
                       region(ClipRegion::Mode::outside, shape)};
  scene.boxes[0].clipRegions = {0};
  scene.quads.push_back(flatQuad(1.1f, 0.3f, glm::vec4(0.2f, 0.9f, 0.4f, 1.0f)));
  scene.quads[0].clipRegions = {1};
  expectExact(list, scene);
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, ClosedForm,
                         ::testing::Values(MethodBound{RenderMethod::reference, 1.0f / 255, false},
                                           MethodBound{RenderMethod::cpuraycast, 1.0f / 255, false},
                                           MethodBound{RenderMethod::raycast, 1.0f / 255, false},
                                           MethodBound{RenderMethod::slices3d, 3.0f / 255, false},
                                           MethodBound{RenderMethod::slices2d, 3.0f / 255, false},
                                           MethodBound{RenderMethod::shearwarp, 6.0f / 255, true}),
                         nameOf);

}  // namespace
}  // namespace volscene
