// VRML97 Fog in the GL methods: against the reference on a world with a volume, a
// translucent and an opaque surface, and against the fog equation on an opaque quad.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tests/gl_vs_reference.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

class GlFog : public GlVsReference {};

// visibilityRange 0: no fog.
std::string fogWorld(const char* fogType, int visibilityRange) {
  return std::string(R"(#VRML V2.0 utf8
NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0.3 0.4 3.4 orientation -0.6 1 0 0.15 }
Fog { color 0.8 0.75 0.7 fogType ")") +
         fogType + R"(" visibilityRange )" + std::to_string(visibilityRange) + R"( }
DirectionalLight { direction -0.3 -0.5 -1 }
Shape {
  appearance Appearance {
    texture TransferFunction {
      key [0 0.1 0.5 1] color [0 0 0, 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9] opacity [0 0.1 0.5 0.9]
      unitDistance 0.2
    }
  }
  geometry Volume { url "blobs.nrrd" }
}
Transform { translation 0.15 0.1 0 children Shape {
  appearance Appearance { material Material { diffuseColor 0.2 0.8 0.3 transparency 0.5 } }
  geometry Sphere { radius 0.45 } } }
Transform { translation -0.2 -0.1 -1.3 rotation 1 1 0 0.5 children Shape {
  appearance Appearance { material Material { diffuseColor 0.9 0.3 0.2 } }
  geometry Box { size 0.8 0.8 0.8 } } }
)";
}

// The floors are about 5 dB below what each method reaches on llvmpipe (Mesa 22.3) on this
// world (raycast 69, slices3d 65, slices2d 63 dB), as gl_reference_test.cpp sets its own.
TEST_F(GlFog, EachMethodAgreesWithTheReferenceForBothFogTypes) {
  struct Floor {
    RenderMethod method;
    double db;
  };
  auto clear = load(fogWorld("LINEAR", 0));
  ASSERT_TRUE(clear && clear->ok());
  RgbaImage unfogged = render(*clear, RenderMethod::reference);
  for (const char* type : {"LINEAR", "EXPONENTIAL"}) {
    auto world = load(fogWorld(type, 7));
    ASSERT_TRUE(world && world->ok());
    RgbaImage reference = render(*world, RenderMethod::reference);
    // Unfogged, this world is below every floor: a method that ignored the fog would fail.
    EXPECT_LT(psnr(unfogged, reference), 30.0) << type;
    for (Floor floor : {Floor{RenderMethod::raycast, 64.0}, Floor{RenderMethod::slices3d, 60.0},
                        Floor{RenderMethod::slices2d, 58.0}}) {
      RgbaImage image = render(*world, floor.method);
      ASSERT_EQ(image.width, imageSize);
      double db = psnr(image, reference);
      std::string name = std::string(renderMethodName(floor.method)) + "-" + type;
      std::printf("  PSNR %s (step %.2f) vs reference: %.2f dB (floor %.1f)\n", name.c_str(),
                  static_cast<double>(raycastStep), db, floor.db);
      EXPECT_GE(db, floor.db) << name << ", images in " << dir_.string();
      if (db < floor.db) {
        writeImage(reference, (dir_ / ("reference-" + std::string(type) + ".png")).string());
        writeImage(image, (dir_ / (name + ".png")).string());
      }
      EXPECT_TRUE(world->diagnostics().str().find("Fog") == std::string::npos)
          << world->diagnostics().str();
    }
  }
}

// An unlit opaque quad of colour c, 4 units in front of the eye, under fog of colour F and
// range 10: LINEAR gives F + (c - F)·0.6, EXPONENTIAL F + (c - F)·exp(-4/6).
TEST_F(GlFog, OpaqueQuadTakesTheFogEquationsColour) {
  const glm::vec3 c(0.2f, 0.6f, 0.4f), fogColor(0.9f, 0.5f, 0.1f);
  for (const char* type : {"LINEAR", "EXPONENTIAL"}) {
    auto world = load(std::string(R"(#VRML V2.0 utf8
Viewpoint { position 0 0 4 }
Background { skyColor 0 0 0 }
Fog { color 0.9 0.5 0.1 visibilityRange 10 fogType ")") +
                      type + R"(" }
Shape { geometry IndexedFaceSet {
  coord Coordinate { point [-1 -1 0, 1 -1 0, 1 1 0, -1 1 0] }
  coordIndex [0 1 2 3 -1]
  color Color { color [0.2 0.6 0.4] } colorPerVertex FALSE
} }
)");
    ASSERT_TRUE(world && world->ok());
    float f = std::string(type) == "LINEAR" ? 0.6f : std::exp(-4.0f / 6.0f);
    glm::vec3 expected = fogColor + (c - fogColor) * f;
    for (RenderMethod method :
         {RenderMethod::raycast, RenderMethod::slices3d, RenderMethod::slices2d}) {
      RgbaImage image = render(*world, method);
      ASSERT_EQ(image.width, imageSize);
      glm::vec4 p = image.at(imageSize / 2, imageSize / 2);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(p[i], expected[i], 1.0f / 255.0f)
            << renderMethodName(method) << " " << type << " channel " << i;
    }
  }
}

// The ray caster's fragments from volumes take the fog too: an iso-surface, a maximum
// intensity projection and a `slice k` rectangle, side by side.
TEST_F(GlFog, RaycastFogsIsoSurfacesProjectionsAndSlices) {
  auto sphere = generateVolume(GeneratedVolume::sphereDistance, glm::ivec3(32));
  ASSERT_NE(sphere, nullptr);
  ASSERT_EQ(writeNrrd((dir_ / "sphere.nrrd").string(), *sphere, false), "");
  const std::string text = R"(#X3D V3.3 utf8
PROFILE Full
NavigationInfo { headlight FALSE }
Background { skyColor 0.1 0.1 0.2 }
Viewpoint { position 0 0 4.5 }
Fog { color 0.7 0.75 0.8 visibilityRange 15 fogType "EXPONENTIAL" }
DirectionalLight { direction -0.3 -0.5 -1 }
Transform { translation -1.1 0.6 0 children IsoSurfaceVolumeData {
  dimensions 1 1 1
  voxels ImageTexture3D { url "sphere.nrrd" }
  surfaceValues [ 0.5 ]
  renderStyle ShadedVolumeStyle { lighting TRUE material Material { diffuseColor 1 0.6 0.3 } }
} }
Transform { translation 1.1 0.6 -1 children VolumeData {
  dimensions 1 1 1
  voxels ImageTexture3D { url "blobs.nrrd" }
  renderStyle ProjectionVolumeStyle { type "MAX" }
} }
Transform { translation 0 -0.7 -0.5 children Shape {
  appearance Appearance { texture TransferFunction {
    key [0 1] color [0.2 0.4 1, 1 0.8 0.3] opacity [0.6 1] } }
  geometry Volume { url "blobs.nrrd" slice 16 size 1.2 1.2 1.2 }
} }
)";
  // Floor about 5 dB below what llvmpipe (Mesa 22.3) reaches.
  expectAgreement(text, 48.0);
}

}  // namespace
}  // namespace volscene
