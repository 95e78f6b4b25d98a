// World files through the whole pipeline: parse, traverse into a render list, read
// volumes lazily, render with the reference method.
#include "render/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

class WorldTest : public ::testing::Test {
 protected:
  // A dims³ uint8 volume of one value, with unit spacing scaled so the box is 2 wide.
  std::string writeConstantVolume(const std::string& name, uint8_t value, int dims = 8) {
    VolumeData volume;
    volume.dims = glm::ivec3(dims);
    volume.spacing = glm::dvec3(2.0 / dims);
    volume.indexToPhysical = glm::dmat4(2.0 / dims);
    volume.indexToPhysical[3] = glm::dvec4(0, 0, 0, 1);
    volume.voxels = makeOwnedVoxels(std::vector<std::byte>(volume.voxelCount(), std::byte{value}));
    std::string path = (dir_ / name).string();
    EXPECT_EQ(writeNrrd(path, volume, false), "");
    return path;
  }

  std::string writeWorld(const std::string& text) {
    std::string path = (dir_ / "world.wrl").string();
    std::ofstream(path) << text;
    return path;
  }

  TestDir dir_;
};

TEST_F(WorldTest, CameraFollowsTheBoundViewpointUnderItsTransform) {
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
Transform { translation 1 2 3 children DEF Near Viewpoint { position 0 0 5 fieldOfView 0.5 } }
DEF Far Viewpoint { position 0 0 50 description "far away" })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList first = world->renderList({});
  EXPECT_EQ(first.camera.position, glm::vec3(1, 2, 8));
  EXPECT_FLOAT_EQ(first.camera.fieldOfView, 0.5f);
  EXPECT_EQ(world->renderList({"Far"}).camera.position, glm::vec3(0, 0, 50));
  EXPECT_EQ(world->renderList({"far away"}).camera.position, glm::vec3(0, 0, 50));
  EXPECT_EQ(world->renderList({"1"}).camera.position, glm::vec3(0, 0, 50));
}

TEST_F(WorldTest, TransformsComposeInTheStandardsOrder) {
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
Transform { translation 10 0 0 rotation 0 0 1 1.5707963 scale 2 2 2
  children Shape { geometry Box { size 1 1 1 } } })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.surfaces.size(), 1u);
  // Local +x scaled by 2, turned to +y, then moved by 10 along x.
  glm::vec4 p = list.surfaces[0].modelMatrix * glm::vec4(1, 0, 0, 1);
  EXPECT_NEAR(p.x, 10.0f, 1e-5f);
  EXPECT_NEAR(p.y, 2.0f, 1e-5f);
}

TEST_F(WorldTest, DirectionalLightsLightOnlyTheirSiblings) {
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
NavigationInfo { headlight FALSE }
Group { children [ DirectionalLight { direction 0 -1 0 } Shape { geometry Box {} } ] }
Shape { geometry Sphere {} }
PointLight { location 0 5 0 })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.lights.size(), 2u);
  ASSERT_EQ(list.surfaces.size(), 2u);
  EXPECT_FALSE(list.lights[0].global);
  EXPECT_TRUE(list.lights[1].global);
  EXPECT_EQ(list.surfaces[0].scopedLights, std::vector<uint32_t>{0});
  EXPECT_TRUE(list.surfaces[1].scopedLights.empty());
}

TEST_F(WorldTest, SwitchAndLodShowOneChoice) {
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
Viewpoint { position 0 0 10 }
Switch { whichChoice 1 choice [ Shape { geometry Box {} } Shape { geometry Sphere {} } ] }
LOD { range [ 5 20 ] level [ Shape { geometry Box {} } Shape { geometry Cone {} } Shape { geometry Sphere {} } ] })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.surfaces.size(), 2u);
  // The Switch shows the sphere; at distance 10 the LOD shows its middle level, the cone.
  auto bottomOf = [](const SurfaceBatch& batch) {
    float lowest = 1e9f;
    for (const glm::vec3& p : batch.mesh->positions) lowest = std::min(lowest, p.y);
    return lowest;
  };
  EXPECT_NEAR(bottomOf(list.surfaces[0]), -1.0f, 1e-5f);
  size_t sphereVertices = list.surfaces[0].mesh->positions.size();
  EXPECT_NE(list.surfaces[1].mesh->positions.size(), sphereVertices);
}

TEST_F(WorldTest, VolumesAreReadOnlyWhenAFrameShowsThem) {
  writeConstantVolume("shown.nrrd", 100);
  writeConstantVolume("hidden.nrrd", 200);
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
DEF Shown Shape { geometry Volume { url "shown.nrrd" } }
Transform { translation 3 0 0 children USE Shown }
Switch { whichChoice -1 choice Shape { geometry Volume { url "hidden.nrrd" } } }
LOD { range [ 1 ] level [ Shape { geometry Volume { url "hidden.nrrd" } } Group {} ] })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  EXPECT_EQ(world->volumeReads(), 0u);  // loading the world reads no volume
  RenderList list = world->renderList({});
  ASSERT_EQ(list.volumes.size(), 2u);
  EXPECT_EQ(world->volumeReads(), 1u);  // the USEd one, once; never the hidden ones
  EXPECT_EQ(list.volumes[0].data, list.volumes[1].data);
  EXPECT_NE(list.volumes[0].id, list.volumes[1].id);
  world->renderList({});
  EXPECT_EQ(world->volumeReads(), 1u);
}

TEST_F(WorldTest, ConstantVolumeRendersTheAbsorptionIntegral) {
  // Box 2 wide, value 100/255 everywhere; the transfer function gives colour C and
  // opacity a over unitDistance u, so the centre pixel is C (1 − e^(−σ·2)), σ = −ln(1 − a)/u.
  writeConstantVolume("constant.nrrd", 100);
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
NavigationInfo { headlight FALSE }
Viewpoint { position 0 0 6 fieldOfView 0.3 }
Shape {
  appearance Appearance {
    texture TransferFunction { key [0 1] color [0.2 0.6 1, 0.2 0.6 1] opacity [0.3 0.3] unitDistance 0.5 }
  }
  geometry Volume { url "constant.nrrd" valueRange 0 255 }
})"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  const double sigma = -std::log(1.0 - 0.3) / 0.5;
  const double alpha = 1.0 - std::exp(-sigma * 2.0);
  for (RenderMethod method : {RenderMethod::reference, RenderMethod::raycast,
                              RenderMethod::slices3d, RenderMethod::slices2d}) {
    RenderSettings settings;
    settings.width = settings.height = 9;
    settings.method = method;
    RenderResult result = world->render(settings);
    ASSERT_EQ(result.error, "") << renderMethodName(method);
    glm::vec4 centre = result.image.at(4, 4);
    EXPECT_NEAR(centre.r, 0.2 * alpha, 1.0 / 255) << renderMethodName(method);
    EXPECT_NEAR(centre.g, 0.6 * alpha, 1.0 / 255) << renderMethodName(method);
    EXPECT_NEAR(centre.b, 1.0 * alpha, 1.0 / 255) << renderMethodName(method);
  }
}

TEST(WorldMethod, AutoChoosesByGlRenderer) {
  for (const char* software : {"llvmpipe (LLVM 15.0.6, 256 bits)", "softpipe", "Mesa X11 swrast"})
    EXPECT_EQ(chooseMethod(software).method, RenderMethod::cpuraycast) << software;
  MethodChoice gpu = chooseMethod("NVIDIA H100 PCIe/PCIe/SSE2");
  EXPECT_EQ(gpu.method, RenderMethod::raycast);
  EXPECT_EQ(gpu.reason, "GL_RENDERER is NVIDIA H100 PCIe/PCIe/SSE2, a GPU");
  MethodChoice none = chooseMethod("", "EGL: no display");
  EXPECT_EQ(none.method, RenderMethod::cpuraycast);
  EXPECT_EQ(none.reason, "no OpenGL 4.5 context (EGL: no display)");
  EXPECT_EQ(renderMethodFromName("auto"), RenderMethod::automatic);
  EXPECT_EQ(RenderSettings{}.method, RenderMethod::automatic);
}

// OSMesa is llvmpipe: `auto` draws with cpuraycast, and says so.
TEST_F(WorldTest, AutoDrawsWithCpuraycastOnOsMesa) {
  writeConstantVolume("constant.nrrd", 200);
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
Viewpoint { position 0 0 6 fieldOfView 0.3 }
Shape {
  appearance Appearance {
    texture TransferFunction { key [0 1] color [0.2 0.6 1, 0.2 0.6 1] opacity [0.3 0.3] unitDistance 0.5 }
  }
  geometry Volume { url "constant.nrrd" valueRange 0 255 }
})"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderSettings settings;
  settings.width = settings.height = 9;
  settings.threads = 2;
  RenderResult automatic = world->render(settings);
  ASSERT_EQ(automatic.error, "");
  EXPECT_EQ(automatic.method, RenderMethod::cpuraycast);
  EXPECT_NE(automatic.methodReason.find("llvmpipe"), std::string::npos) << automatic.methodReason;
  settings.method = RenderMethod::cpuraycast;
  RenderResult explicitly = world->render(settings);
  EXPECT_EQ(explicitly.method, RenderMethod::cpuraycast);
  EXPECT_EQ(explicitly.methodReason, "");
  EXPECT_EQ(automatic.image.pixels, explicitly.image.pixels);
  EXPECT_TRUE(world->ok()) << world->diagnostics().str();
}

TEST_F(WorldTest, AMissingVolumeIsALocatedError) {
  auto world = World::load(
      writeWorld("#VRML V2.0 utf8\nShape { geometry Volume { url \"nothere.nrrd\" } }\n"));
  ASSERT_TRUE(world->ok());
  RenderList list = world->renderList({});
  EXPECT_TRUE(list.volumes.empty());
  ASSERT_FALSE(world->ok());
  EXPECT_NE(world->diagnostics().str().find("nothere.nrrd"), std::string::npos)
      << world->diagnostics().str();
}

TEST_F(WorldTest, ClipAndMultiVolumeReachTheRenderList) {
  writeConstantVolume("a.nrrd", 50);
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
Clip { mode "outside"
  clipGeometry Transform { translation 0 1 0 children Shape { geometry Sphere { radius 0.5 } } }
  children MultiVolume { composite "sorted" children [
    Shape { geometry Volume { url "a.nrrd" } }
    Transform { translation 0.5 0 0 children Shape { geometry Volume { url "a.nrrd" } } } ] } })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.clipRegions.size(), 1u);
  EXPECT_EQ(list.clipRegions[0].mode, ClipRegion::Mode::outside);
  ASSERT_EQ(list.clipRegions[0].shapes.size(), 1u);
  EXPECT_EQ(list.clipRegions[0].shapes[0].kind, ClipShape::Kind::sphere);
  glm::vec4 centre = list.clipRegions[0].shapes[0].worldToShape * glm::vec4(0, 1, 0, 1);
  EXPECT_NEAR(glm::length(glm::vec3(centre)), 0.0f, 1e-6f);
  ASSERT_EQ(list.volumes.size(), 2u);
  EXPECT_EQ(list.volumes[0].sortedGroup, 0);
  EXPECT_EQ(list.volumes[1].sortedGroup, 0);
  EXPECT_EQ(list.volumes[1].clipRegions, std::vector<uint32_t>{0});
}

TEST_F(WorldTest, IsoSurfaceOfAUsedVolumeIsASurface) {
  std::string path = (dir_ / "sphere.nrrd").string();
  ASSERT_EQ(
      writeNrrd(path, *generateVolume(GeneratedVolume::sphereDistance, glm::ivec3(32)), false), "");
  auto world = World::load(writeWorld(R"(#VRML V2.0 utf8
Shape { geometry DEF V Volume { url "sphere.nrrd" valueRange 0 255 size 4 4 4 } }
Shape { appearance Appearance { material Material {} } geometry IsoSurface { volume USE V value 0.5 } })"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.volumes.size(), 1u);
  EXPECT_EQ(world->volumeReads(), 1u);
  ASSERT_EQ(list.surfaces.size(), 1u);
  // value 1 − r at half-height: a sphere of radius 1 in the [-2, 2] box that `size` gives.
  for (const glm::vec3& p : list.surfaces[0].mesh->positions)
    ASSERT_NEAR(glm::length(p), 1.0f, 0.05f);
}

TEST_F(WorldTest, X3dVolumeDataRendersLikeAVolume) {
  // The same constant box as above, written with the X3D VolumeRendering nodes.
  auto world = World::load(writeWorld(R"(#X3D V3.3 utf8
PROFILE Immersive
COMPONENT VolumeRendering:1
NavigationInfo { headlight FALSE }
Viewpoint { position 0 0 6 fieldOfView 0.3 }
VolumeData {
  dimensions 2 2 2
  voxels PixelTexture3D { image [ 1 2 2 2  100 100 100 100 100 100 100 100 ] }
  renderStyle OpacityMapVolumeStyle {
    transferFunction TransferFunction { key [0 1] color [0.2 0.6 1, 0.2 0.6 1] opacity [0.3 0.3] unitDistance 0.5 }
  }
})"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  RenderSettings settings;
  settings.width = settings.height = 9;
  settings.method = RenderMethod::reference;
  RenderResult result = world->render(settings);
  ASSERT_EQ(result.error, "");
  const double alpha = 1.0 - std::exp(2.0 * std::log(1.0 - 0.3) / 0.5);
  EXPECT_NEAR(result.image.at(4, 4).b, alpha, 1.0 / 255);
  EXPECT_NEAR(result.image.at(4, 4).r, 0.2 * alpha, 1.0 / 255);
  EXPECT_EQ(world->volumeReads(), 0u);  // made from the node, no file
}

// A constant 2-wide volume under a Clip whose box keeps (or cuts) a slab 1 deep: the centre
// pixel integrates exactly the kept length.
class ClipModeTest : public WorldTest {
 protected:
  std::string clipWorld(const std::string& mode, const std::string& clipTranslation) {
    writeConstantVolume("constant.nrrd", 255);
    return writeWorld(R"(#VRML V2.0 utf8
NavigationInfo { headlight FALSE }
Viewpoint { position 0 0 6 fieldOfView 0.3 }
Clip { mode ")" + mode +
                      R"("
  clipGeometry DEF Cutter Transform { translation )" +
                      clipTranslation + R"( children Shape { geometry Box { size 4 4 1 } } }
  children DEF Part Transform { children Shape {
    appearance Appearance { texture TransferFunction { key [0 1] color [1 1 1, 1 1 1] opacity [0.5 0.5] unitDistance 1 } }
    geometry Volume { url "constant.nrrd" valueRange 0 255 } } } })");
  }
  static float centre(World& world) {
    RenderSettings settings;
    settings.width = settings.height = 9;
    settings.method = RenderMethod::reference;
    RenderResult result = world.render(settings);
    EXPECT_EQ(result.error, "");
    return result.image.at(4, 4).r;
  }
  static float kept(double length) { return static_cast<float>(1.0 - std::pow(0.5, length)); }
};

TEST_F(ClipModeTest, InsideKeepsTheSlab) {
  auto world = World::load(clipWorld("inside", "0 0 0"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  EXPECT_NEAR(centre(*world), kept(1.0), 1.0 / 255);
}

TEST_F(ClipModeTest, InsideIsAWindowThatDoesNotCarryTheData) {
  auto world = World::load(clipWorld("inside", "0 0 1.5"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  // The window z 1 .. 2 overlaps the data (z -1 .. 1) nowhere along the centre ray.
  EXPECT_NEAR(centre(*world), 0.0f, 1.0 / 255);
}

TEST_F(ClipModeTest, OutsideKeepsTheRest) {
  auto world = World::load(clipWorld("outside", "0 0 0.75"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  // The slab covers z 0.25 .. 1.25, so z -1 .. 0.25 (1.25 long) is kept.
  EXPECT_NEAR(centre(*world), kept(1.25), 1.0 / 255);
}

TEST_F(ClipModeTest, AttachCarriesTheKeptPieceWithTheClipGeometry) {
  auto world = World::load(clipWorld("attach", "0 0 0"));
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  EXPECT_NEAR(centre(*world), kept(1.0), 1.0 / 255);
  // Moving the cutter 1.5 toward the viewer takes the slab with it, out past the data's
  // own box (z -1 .. 1): an `inside` window there would hold no data and show nothing.
  Node* cutter = world->scene().namedNodes.at("Cutter");
  cutter->set("translation", glm::vec3(0, 0, 1.5f));
  EXPECT_NEAR(centre(*world), kept(1.0), 1.0 / 255);
  // Sideways out of the view, the piece leaves the centre ray.
  cutter->set("translation", glm::vec3(3, 0, 0));
  EXPECT_NEAR(centre(*world), 0.0f, 1.0 / 255);
}

}  // namespace
}  // namespace volscene
