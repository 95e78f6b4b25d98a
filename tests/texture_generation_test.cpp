// X3D TextureCoordinateGenerator and MultiTexture through a whole world, drawn by the
// reference: texels at known pixels, worked out from the standard's formulas.

#include "runtime/texture_generation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "render/world.h"

namespace volscene {
namespace {

constexpr float kTolerance = 1.0f / 255.0f;
// 90 degrees from z = 10 onto 40 × 40 pixels: at z = 0 pixel (c, r) sees camera-relative
// (x, y) = ((c − 19.5)·0.5, (19.5 − r)·0.5). Texel centres of a 2 × 2 texture repeat at
// s, t = 0.25 and 0.75: pixels (20, 19) and (21, 18) see (0.25, 0.25) and (0.75, 0.75).
constexpr int kSize = 40;

const glm::vec3 kRed{1, 0, 0}, kGreen{0, 1, 0}, kBlue{0, 0, 1}, kWhite{1, 1, 1};

std::string quadWorld(const std::string& texture, const std::string& texCoord,
                      float cameraX = 0.0f) {
  return "#X3D V3.3 utf8\nPROFILE Full\n"
         "NavigationInfo { headlight FALSE }\n"
         "Viewpoint { position " +
         std::to_string(cameraX) +
         " 0 10 fieldOfView 1.5707963 }\n"
         "Shape { appearance Appearance { texture " +
         texture +
         " }\n"
         "  geometry IndexedFaceSet { coord Coordinate { point [-4 -4 0, 4 -4 0, 4 4 0, -4 4 0] }\n"
         "    coordIndex [0 1 2 3 -1] " +
         texCoord + " } }\n";
}

// Rows from the bottom: red, green along t = 0; blue, white along t = 1.
const std::string kChecker = "PixelTexture { image 2 2 3 0xFF0000 0x00FF00 0x0000FF 0xFFFFFF }";

struct Rendered {
  RgbaImage image;
  std::string diagnostics;
};

Rendered render(const std::string& text) {
  auto world = World::parse(text, "texgen.x3dv");
  EXPECT_TRUE(world && world->ok()) << (world ? world->diagnostics().str() : "no world");
  if (!world) return {};
  RenderSettings settings;
  settings.width = settings.height = kSize;
  settings.method = RenderMethod::reference;
  settings.threads = 1;
  RenderResult result = world->render(settings);
  EXPECT_EQ(result.error, "");
  return {result.image, world->diagnostics().str()};
}

void expectColor(const RgbaImage& image, int x, int y, glm::vec3 expected) {
  glm::vec4 got = image.at(x, y);
  EXPECT_NEAR(got.r, expected.r, kTolerance) << x << ", " << y;
  EXPECT_NEAR(got.g, expected.g, kTolerance) << x << ", " << y;
  EXPECT_NEAR(got.b, expected.b, kTolerance) << x << ", " << y;
}

// Bilinear lookup in the repeating 2 × 2 checker, for the expected values.
glm::vec3 checkerAt(glm::vec2 st) {
  const glm::vec3 texel[2][2] = {{kRed, kGreen}, {kBlue, kWhite}};  // [t][s]
  glm::vec2 p = st * 2.0f - 0.5f;
  glm::vec2 base = glm::floor(p), f = p - base;
  auto at = [&](int i, int j) {
    int s = ((static_cast<int>(base.x) + i) % 2 + 2) % 2,
        t = ((static_cast<int>(base.y) + j) % 2 + 2) % 2;
    return texel[t][s];
  };
  return glm::mix(glm::mix(at(0, 0), at(1, 0), f.x), glm::mix(at(0, 1), at(1, 1), f.x), f.y);
}

TEST(TextureCoordinateGenerator, CoordMapsLocalXYToTexels) {
  Rendered r =
      render(quadWorld(kChecker, "texCoord TextureCoordinateGenerator { mode \"COORD\" }"));
  expectColor(r.image, 20, 19, kRed);    // (0.25, 0.25)
  expectColor(r.image, 21, 19, kGreen);  // (0.75, 0.25)
  expectColor(r.image, 20, 18, kBlue);   // (0.25, 0.75)
  expectColor(r.image, 21, 18, kWhite);  // (0.75, 0.75)
  expectColor(r.image, 22, 19, kRed);    // (1.25, 0.25): repeated
  expectColor(r.image, 18, 21, kRed);    // (−0.75, −0.75)
}

TEST(TextureCoordinateGenerator, EyeModesFollowTheCameraAndCoordDoesNot) {
  // The viewer moved 0.5 along x: pixel (20, 19) now looks at world x = 0.75.
  const std::string coord = "texCoord TextureCoordinateGenerator { mode \"COORD\" }";
  expectColor(render(quadWorld(kChecker, coord, 0.5f)).image, 20, 19, kGreen);
  for (const char* mode : {"COORD-EYE", "CAMERASPACEPOSITION"}) {
    std::string eye = std::string("texCoord TextureCoordinateGenerator { mode \"") + mode + "\" }";
    expectColor(render(quadWorld(kChecker, eye, 0.5f)).image, 20, 19, kRed);
  }
}

TEST(TextureCoordinateGenerator, NormalAndSphereModes) {
  // The camera-space normal is (0, 0, 1) everywhere: (s, t) = (0, 0), the corner where all
  // four texels meet.
  Rendered normal = render(
      quadWorld(kChecker, "texCoord TextureCoordinateGenerator { mode \"CAMERASPACENORMAL\" }"));
  expectColor(normal.image, 20, 19, glm::vec3(0.5f));
  expectColor(normal.image, 13, 26, glm::vec3(0.5f));

  // Sphere map of the reflection r = (ux, uy, −uz) of the view direction u: at a corner
  // (±4, ±4, −10), s = rx / m + ½ with m = 2·|r + (0, 0, 1)|; the plane's coordinates are
  // affine in x and y, so the pixel at x = 0.25 has s = ½ + 0.25·(s(4) − ½)/4.
  Rendered sphere =
      render(quadWorld(kChecker, "texCoord TextureCoordinateGenerator { mode \"SPHERE\" }"));
  glm::dvec3 u = glm::normalize(glm::dvec3(4, 4, -10));
  double m = 2.0 * glm::length(glm::dvec3(u.x, u.y, -u.z + 1.0));
  double sCorner = u.x / m + 0.5;
  auto st = [&](double x, double y) {
    return glm::vec2(static_cast<float>(0.5 + x / 4.0 * (sCorner - 0.5)),
                     static_cast<float>(0.5 + y / 4.0 * (sCorner - 0.5)));
  };
  expectColor(sphere.image, 20, 19, checkerAt(st(0.25, 0.25)));
  expectColor(sphere.image, 27, 12, checkerAt(st(3.75, 3.75)));
}

TEST(TextureCoordinateGenerator, ModeNotDrawnWarnsOnceAndKeepsTheDefault) {
  Rendered noise =
      render(quadWorld(kChecker, "texCoord TextureCoordinateGenerator { mode \"NOISE\" }"));
  EXPECT_NE(noise.diagnostics.find("texgen.x3dv:7:"), std::string::npos) << noise.diagnostics;
  EXPECT_NE(noise.diagnostics.find("mode \"NOISE\" is not drawn"), std::string::npos);
  // The default mapping of an IndexedFaceSet spans its box: s = (x + 4)/8.
  Rendered plain = render(quadWorld(kChecker, ""));
  expectColor(noise.image, 20, 19, glm::vec3(plain.image.at(20, 19)));
  expectColor(plain.image, 20, 19, checkerAt({4.25f / 8.0f, 4.25f / 8.0f}));
}

TEST(MultiTexture, StagesCombineTexelByTexel) {
  const std::string stages =
      "MultiTexture { mode [\"MODULATE\" \"ADD\"] texture [\n"
      "  PixelTexture { image 2 2 3 0x804020 0x402080 0x208040 0x808080 }\n"
      "  PixelTexture { image 2 2 3 0x202020 0x104000 0x000010 0xA0A0A0 } ] }";
  Rendered r = render(quadWorld(stages, "texCoord TextureCoordinateGenerator { mode \"COORD\" }"));
  auto rgb = [](int hex) {
    return glm::vec3((hex >> 16) & 255, (hex >> 8) & 255, hex & 255) / 255.0f;
  };
  expectColor(r.image, 20, 19, rgb(0x804020) + rgb(0x202020));
  expectColor(r.image, 21, 19, rgb(0x402080) + rgb(0x104000));
  expectColor(r.image, 20, 18, rgb(0x208040) + rgb(0x000010));
  expectColor(r.image, 21, 18, glm::min(rgb(0x808080) + rgb(0xA0A0A0), glm::vec3(1.0f)));

  // SUBTRACT takes the stages before from this one; MODULATE multiplies.
  std::string why;
  auto a = std::make_shared<TextureImage>(), b = std::make_shared<TextureImage>();
  a->width = b->width = 1;
  a->height = b->height = 1;
  a->components = b->components = 3;
  a->texels = {glm::vec4(0.5f, 0.25f, 1.0f, 1.0f)};
  b->texels = {glm::vec4(0.75f, 0.5f, 0.5f, 1.0f)};
  auto subtract = combineTextureStages({a, b}, {"REPLACE", "SUBTRACT"}, why);
  ASSERT_NE(subtract, nullptr) << why;
  EXPECT_EQ(glm::vec3(subtract->texels[0]), glm::vec3(0.25f, 0.25f, 0.0f));
  auto modulate = combineTextureStages({a, b}, {"MODULATE", "MODULATE"}, why);
  ASSERT_NE(modulate, nullptr) << why;
  EXPECT_EQ(glm::vec3(modulate->texels[0]), glm::vec3(0.375f, 0.125f, 0.5f));
  EXPECT_EQ(combineTextureStages({a, b}, {"MODULATE", "DOTPRODUCT3"}, why), nullptr);
  EXPECT_EQ(why, "mode \"DOTPRODUCT3\" is not drawn");
}

TEST(MultiTexture, StagesThatCannotCombineDrawTheFirstWithAWarning) {
  const std::string stages =
      "MultiTexture { texture [\n" + kChecker + "\n  PixelTexture { image 1 1 3 0x000000 } ] }";
  Rendered r = render(quadWorld(stages, "texCoord TextureCoordinateGenerator { mode \"COORD\" }"));
  EXPECT_NE(r.diagnostics.find("MultiTexture: its images differ in size or repeat flags; only "
                               "its first texture is drawn"),
            std::string::npos)
      << r.diagnostics;
  expectColor(r.image, 21, 19, kGreen);
}

}  // namespace
}  // namespace volscene
