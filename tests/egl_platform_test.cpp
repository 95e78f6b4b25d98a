// The EGL headless platform: a world drawn through EGL matches the same world drawn through
// OSMesa, for the ray caster and a slicing method.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

constexpr int imageSize = 64;
const glm::vec3 sky(0.1f, 0.2f, 0.3f);

// Why EGL cannot be tested here, or empty when it gives a context.
std::string eglRefusal() {
  if (!gl::eglAvailable()) return "volscene was built without EGL";
  Diagnostics diagnostics;
  return gl::createEglPlatform(8, 8, diagnostics) ? "" : diagnostics.str();
}

class EglPlatformTest : public ::testing::TestWithParam<RenderMethod> {
 protected:
  void SetUp() override {
    std::string refusal = eglRefusal();
    if (!refusal.empty()) GTEST_SKIP() << "EGL gives no context: " << refusal;
    ASSERT_EQ(writeNrrd((dir_ / "blobs.nrrd").string(),
                        *generateVolume(GeneratedVolume::blobs, glm::ivec3(32)), false),
              "");
    // The volume fills [-1, 1]³; the translucent sphere cuts into its front, the opaque
    // red box stands before it at the right.
    std::ofstream(dir_ / "world.wrl") << R"(#VRML V2.0 utf8
Viewpoint { position 0 0 4 }
NavigationInfo { headlight TRUE }
Background { skyColor 0.1 0.2 0.3 }
Shape {
  appearance Appearance {
    texture TransferFunction { key [ 0 1 ] color [ 0.2 0.9 0.3, 1 1 0.6 ] opacity [ 0 0.8 ] }
  }
  geometry Volume { url "blobs.nrrd" size 2 2 2 }
}
Transform { translation 0 0 0.6 children Shape {
  appearance Appearance { material Material { diffuseColor 0.2 0.4 1 transparency 0.5 } }
  geometry Sphere { radius 0.5 } } }
Transform { translation 0.6 0 1.3 children Shape {
  appearance Appearance { material Material { diffuseColor 0.9 0.1 0.1 } }
  geometry Box { size 0.4 0.4 0.4 } } }
)";
    world_ = World::load((dir_ / "world.wrl").string());
    ASSERT_TRUE(world_->ok()) << world_->diagnostics().str();
  }
  RgbaImage render(World& world, gl::HeadlessPlatform platform) {
    RenderSettings settings;
    settings.width = settings.height = imageSize;
    settings.method = GetParam();
    settings.platform = platform;
    RenderResult result = world.render(settings);
    EXPECT_EQ(result.error, "") << world.diagnostics().str();
    EXPECT_FALSE(world.diagnostics().hasErrors()) << world.diagnostics().str();
    return result.image;
  }

  TestDir dir_;
  std::unique_ptr<World> world_;
};

TEST_P(EglPlatformTest, DrawsTheWorldAsOsMesaDoes) {
  RgbaImage osmesa = render(*world_, gl::HeadlessPlatform::osmesa);
  const std::string osmesaGl = world_->glDescription();
  RgbaImage egl = render(*world_, gl::HeadlessPlatform::egl);
  const std::string eglGl = world_->glDescription();
  ASSERT_EQ(eglGl.rfind("EGL: ", 0), 0u) << eglGl;
  ASSERT_EQ(osmesaGl.rfind("OSMesa: ", 0), 0u) << osmesaGl;
  ASSERT_EQ(egl.width, imageSize);

  // Not an empty frame: the sky in the corner, the lit red box at its centre's pixel, and
  // the sphere and volume composited over the sky in the middle.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(egl.at(0, 0)[c], sky[c], 1.0f / 255.0f);
  glm::vec4 box = egl.at(49, 32);
  EXPECT_GT(box.r, 0.5f);
  EXPECT_LT(box.g, 0.2f);
  EXPECT_GT(glm::length(glm::vec3(egl.at(imageSize / 2, imageSize / 2)) - sky), 0.1f);

  // The same rasteriser (llvmpipe both ways) gives the same pixels; a GPU through EGL
  // differs from llvmpipe only in rounding.
  const std::string eglRenderer = eglGl.substr(eglGl.find(": "));
  const std::string osmesaRenderer = osmesaGl.substr(osmesaGl.find(": "));
  std::printf("%s\n%s\nPSNR %.1f dB\n", osmesaGl.c_str(), eglGl.c_str(), psnr(egl, osmesa));
  if (eglRenderer == osmesaRenderer)
    EXPECT_EQ(maxAbsDifference(egl, osmesa), 0.0f);
  else
    EXPECT_GE(psnr(egl, osmesa), 35.0);
}

// Both platforms are Mesa in one process (one libglapi): worlds on each, taking turns on
// one thread, must each still draw into their own context.
TEST_P(EglPlatformTest, AnEglAndAnOsMesaWorldTakeTurnsOnOneThread) {
  std::unique_ptr<World> other = World::load((dir_ / "world.wrl").string());
  ASSERT_TRUE(other->ok()) << other->diagnostics().str();
  RgbaImage first = render(*world_, gl::HeadlessPlatform::egl);
  RgbaImage osmesa = render(*other, gl::HeadlessPlatform::osmesa);
  RgbaImage again = render(*world_, gl::HeadlessPlatform::egl);
  RgbaImage osmesaAgain = render(*other, gl::HeadlessPlatform::osmesa);
  EXPECT_EQ(maxAbsDifference(first, again), 0.0f);
  EXPECT_EQ(maxAbsDifference(osmesa, osmesaAgain), 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Methods, EglPlatformTest,
                         ::testing::Values(RenderMethod::raycast, RenderMethod::slices3d),
                         [](const auto& param) {
                           return std::string(renderMethodName(param.param));
                         });

TEST(EglPlatform, RefusesABadSizeWithAnError) {
  Diagnostics diagnostics;
  EXPECT_EQ(gl::createEglPlatform(16, 0, diagnostics), nullptr);
  ASSERT_EQ(diagnostics.errorCount(), 1u);
  const std::string expected = gl::eglAvailable()
                                   ? "EGL: image size 16x0 is out of range (1..16384)"
                                   : "EGL: volscene was built without EGL (libegl-dev)";
  EXPECT_EQ(diagnostics.all()[0].message, expected);
}

TEST(EglPlatform, PlatformsAreNamedForTheCommandLine) {
  EXPECT_EQ(gl::headlessPlatformFromName("egl"), gl::HeadlessPlatform::egl);
  EXPECT_EQ(gl::headlessPlatformFromName("osmesa"), gl::HeadlessPlatform::osmesa);
  EXPECT_EQ(gl::headlessPlatformFromName("EGL"), std::nullopt);
  EXPECT_EQ(gl::headlessPlatformName(gl::HeadlessPlatform::egl), "egl");
}

}  // namespace
}  // namespace volscene
