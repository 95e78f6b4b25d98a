// Point and spot lights in the reference against the VRML97 lighting equation (§4.14.4):
// attenuation 1/max(c1 + c2·dL + c3·dL², 1), the radius, and the spot factor between
// beamWidth and cutOffAngle, each multiplying the light's ambient, diffuse and specular terms.

#include <gtest/gtest.h>

#include <cmath>

#include "render/cpu/reference.h"
#include "render/world.h"

namespace volscene {
namespace {

constexpr float kTolerance = 1.0f / 255.0f;
// 90 degrees from z = 10 onto 40 × 40 pixels: pixel (c, r) sees the z = 0 plane at
// ((c − 19.5)·0.5, (19.5 − r)·0.5).
constexpr int kSize = 40;

glm::dvec3 planePoint(int c, int r) {
  return {(c - 19.5) * 0.5, (19.5 - r) * 0.5, 0.0};
}

RenderList litPlane(const Light& light) {
  RenderList list;
  list.camera.fieldOfView = static_cast<float>(3.14159265358979323846 / 2.0);
  auto mesh = std::make_shared<Mesh>();
  mesh->positions = {{-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}};
  mesh->indices = {0, 1, 2, 0, 2, 3};
  SurfaceBatch plane;
  plane.mesh = mesh;
  plane.material.diffuseColor = glm::vec3(0.8f, 0.6f, 0.4f);
  plane.material.ambientIntensity = 0.4f;
  plane.material.specularColor = glm::vec3(0.0f);
  list.surfaces.push_back(plane);
  list.lights.push_back(light);
  return list;
}

// The VRML97 sum for one light on the plane (normal +z, no specular, no emission).
glm::dvec3 expected(const Light& light, glm::dvec3 point, double spot) {
  glm::dvec3 diffuse(0.8, 0.6, 0.4), offset = glm::dvec3(light.position) - point;
  double dL = glm::length(offset);
  if (dL > light.radius) return glm::dvec3(0.0);
  glm::dvec3 a(light.attenuation);
  double attenuation = 1.0 / std::max(a.x + a.y * dL + a.z * dL * dL, 1.0);
  double nDotL = offset.z / dL;
  glm::dvec3 ambient = static_cast<double>(light.ambientIntensity) * diffuse * 0.4;
  return glm::dvec3(light.color) * attenuation * spot *
         (ambient + static_cast<double>(light.intensity) * diffuse * nDotL);
}

void expectColor(glm::vec4 actual, glm::dvec3 e) {
  EXPECT_NEAR(actual.r, e.r, kTolerance);
  EXPECT_NEAR(actual.g, e.g, kTolerance);
  EXPECT_NEAR(actual.b, e.b, kTolerance);
}

TEST(ReferenceLights, PointLightAttenuatesWithDistanceAndStopsAtItsRadius) {
  Light light;
  light.kind = Light::Kind::point;
  light.position = {0.0f, 0.0f, 2.0f};
  light.attenuation = {1.0f, 0.5f, 0.25f};
  light.ambientIntensity = 0.5f;
  light.intensity = 0.9f;
  light.color = {1.0f, 0.9f, 0.8f};
  light.radius = 5.0f;
  RgbaImage image = renderReference(litPlane(light), kSize, kSize);
  for (int c : {20, 24, 27, 31})
    expectColor(image.at(c, 19), expected(light, planePoint(c, 19), 1.0));
  // Pixel 31 is 5.75 units out: dL = 6.1 > radius, so the light is off there.
  EXPECT_LT(image.at(31, 19).r, kTolerance);
  EXPECT_GT(image.at(27, 19).r, 0.05f);
  // Attenuation below 1 is clamped: a light close by is not brighter than unattenuated.
  light.attenuation = {0.0f, 0.1f, 0.0f};
  image = renderReference(litPlane(light), kSize, kSize);
  expectColor(image.at(20, 19), expected(light, planePoint(20, 19), 1.0));
}

TEST(ReferenceLights, SpotLightFallsOffBetweenBeamWidthAndCutOffAngle) {
  Light light;
  light.kind = Light::Kind::spot;
  light.position = {0.0f, 0.0f, 2.0f};
  light.direction = {0.0f, 0.0f, -1.0f};
  light.beamWidth = 0.2f;
  light.cutOffAngle = 0.6f;
  light.ambientIntensity = 0.3f;
  RgbaImage image = renderReference(litPlane(light), kSize, kSize);
  for (int c : {20, 21, 22, 23}) {
    glm::dvec3 p = planePoint(c, 19);
    double angle = std::atan(std::hypot(p.x, p.y) / 2.0);
    double spot = angle <= 0.2 ? 1.0 : angle >= 0.6 ? 0.0 : (angle - 0.6) / (0.2 - 0.6);
    expectColor(image.at(c, 19), expected(light, p, spot));
  }
  // Inside the beam, between beam and cut-off, and outside the cone.
  EXPECT_GT(image.at(20, 19).r, image.at(22, 19).r + 0.05f);
  EXPECT_GT(image.at(22, 19).r, 0.01f);
  EXPECT_LT(image.at(23, 19).r, kTolerance);
}

TEST(ReferenceLights, X3dGlobalFieldScopesAnyLight) {
  auto world = World::parse(R"(#X3D V3.3 utf8
PROFILE Full
NavigationInfo { headlight FALSE }
Group { children [ PointLight { global FALSE location 0 5 0 } Shape { geometry Box {} } ] }
Shape { geometry Sphere {} }
SpotLight { location 0 0 5 }
Group { children [ DirectionalLight { global TRUE } ] })",
                            "lights.x3dv");
  ASSERT_TRUE(world && world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.lights.size(), 3u);
  ASSERT_EQ(list.surfaces.size(), 2u);
  EXPECT_EQ(list.lights[0].kind, Light::Kind::point);
  EXPECT_FALSE(list.lights[0].global);
  EXPECT_TRUE(list.lights[1].global);  // SpotLight: global by default
  EXPECT_EQ(list.lights[2].kind, Light::Kind::directional);
  EXPECT_TRUE(list.lights[2].global);
  EXPECT_EQ(list.surfaces[0].scopedLights, std::vector<uint32_t>{0});
  EXPECT_TRUE(list.surfaces[1].scopedLights.empty());
}

}  // namespace
}  // namespace volscene
