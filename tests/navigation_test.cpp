#include "runtime/navigation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>

#include "render/world.h"

namespace volscene {
namespace {

constexpr float pi = 3.14159265358979f;

void expectVec(glm::vec3 actual, glm::vec3 expected, float tolerance = 1e-4f) {
  EXPECT_NEAR(actual.x, expected.x, tolerance) << "x";
  EXPECT_NEAR(actual.y, expected.y, tolerance) << "y";
  EXPECT_NEAR(actual.z, expected.z, tolerance) << "z";
}

glm::vec3 forwardOf(const Camera& camera) {
  return camera.orientation * glm::vec3(0, 0, -1);
}

NavigationInfo infoOf(NavigationType type, float speed = 1.0f) {
  NavigationInfo info;
  info.type = {type};
  info.speed = speed;
  return info;
}

Navigator startAt(glm::vec3 position, NavigationType type, float speed = 1.0f) {
  Camera camera;
  camera.position = position;
  Navigator navigator;
  navigator.reset(camera, glm::vec3(0.0f), infoOf(type, speed));
  return navigator;
}

TEST(Navigation, ReadsTheNavigationInfoFieldsWithVrmlDefaults) {
  auto world = World::parse(
      "#VRML V2.0 utf8\n"
      "DEF N NavigationInfo { type [ \"FLY\" \"BOGUS\" \"EXAMINE\" ] speed 2.5 "
      "avatarSize [ 0.5 1.8 ] headlight FALSE }\n",
      "nav.wrl");
  NavigationInfo info = navigationInfoOf(world->scene().namedNodes.at("N"));
  EXPECT_EQ(info.type, (std::vector{NavigationType::fly, NavigationType::examine}));
  EXPECT_FLOAT_EQ(info.speed, 2.5f);
  expectVec(info.avatarSize, {0.5f, 1.8f, 0.75f});
  EXPECT_FALSE(info.headlight);

  NavigationInfo none = navigationInfoOf(nullptr);
  EXPECT_EQ(none.type, (std::vector{NavigationType::walk, NavigationType::any}));
  EXPECT_TRUE(none.headlight);
  EXPECT_EQ(selectableModes(none),
            (std::vector{NavigationType::walk, NavigationType::examine, NavigationType::fly}));
  EXPECT_TRUE(selectableModes(infoOf(NavigationType::none)).empty());
  EXPECT_EQ(selectableModes(infoOf(NavigationType::examine)), std::vector{NavigationType::examine});
}

TEST(Navigation, ExamineDragOrbitsAboutTheCentre) {
  Navigator nav = startAt({0, 0, 10}, NavigationType::examine);
  // Half the viewport's height is a quarter turn: dragging right swings the camera to -x.
  nav.drag({200.0f, 0.0f}, DragButton::left, 400.0f);
  expectVec(nav.camera().position, {-10.0f, 0.0f, 0.0f});
  expectVec(forwardOf(nav.camera()), {1.0f, 0.0f, 0.0f});
  // Dragging down lifts the camera over the centre.
  Navigator up = startAt({0, 0, 10}, NavigationType::examine);
  up.drag({0.0f, 100.0f}, DragButton::left, 400.0f);
  float s = std::sin(pi / 4), c = std::cos(pi / 4);
  expectVec(up.camera().position, {0.0f, 10.0f * s, 10.0f * c});
  expectVec(forwardOf(up.camera()), {0.0f, -s, -c});
}

TEST(Navigation, ExaminePanMovesCameraAndCentreAndZoomKeepsTheDirection) {
  Navigator nav = startAt({0, 0, 10}, NavigationType::examine);
  Camera camera = nav.camera();
  // One pixel at distance 10 spans 2·10·tan(fov/2)/400 units.
  float unit = 2.0f * 10.0f * std::tan(camera.fieldOfView / 2) / 400.0f;
  nav.drag({40.0f, -20.0f}, DragButton::middle, 400.0f);
  expectVec(nav.camera().position, {-40.0f * unit, -20.0f * unit, 10.0f});
  expectVec(nav.centre(), {-40.0f * unit, -20.0f * unit, 0.0f});
  expectVec(forwardOf(nav.camera()), {0, 0, -1});

  Navigator zoom = startAt({0, 0, 10}, NavigationType::examine);
  zoom.wheel(2.0f);
  expectVec(zoom.camera().position, {0.0f, 0.0f, 10.0f * 0.81f});
  // No closer than avatarSize[0] to the centre.
  zoom.wheel(100.0f);
  expectVec(zoom.camera().position, {0.0f, 0.0f, 0.25f});
}

TEST(Navigation, WalkKeysMoveAtSpeedInTheHorizontalPlane) {
  Navigator nav = startAt({0, 1.6f, 10}, NavigationType::walk, 2.0f);
  // Tilt the camera down: walking still keeps the eye height.
  Camera tilted = nav.camera();
  tilted.orientation = glm::angleAxis(-0.3f, glm::vec3(1, 0, 0));
  nav.reset(tilted, glm::vec3(0.0f), infoOf(NavigationType::walk, 2.0f));
  MoveKeys keys;
  keys.forward = 1.0f;
  nav.move(keys, 1.5f);
  expectVec(nav.camera().position, {0.0f, 1.6f, 7.0f});
  keys = {};
  keys.right = 1.0f;
  nav.move(keys, 0.5f);
  expectVec(nav.camera().position, {1.0f, 1.6f, 7.0f});
  // A second of turning left is a quarter turn: the user then faces -x.
  keys = {};
  keys.turnLeft = 1.0f;
  nav.move(keys, 1.0f);
  expectVec(nav.camera().position, {1.0f, 1.6f, 7.0f});
  glm::vec3 forward = forwardOf(nav.camera());
  EXPECT_NEAR(forward.x, -std::cos(0.3f), 1e-4f);
  EXPECT_NEAR(forward.z, 0.0f, 1e-4f);
  // Up and down are FLY's only.
  keys = {};
  keys.up = 1.0f;
  nav.move(keys, 1.0f);
  expectVec(nav.camera().position, {1.0f, 1.6f, 7.0f});
}

TEST(Navigation, WalkDragTurnsAndMovesForward) {
  Navigator nav = startAt({0, 0, 10}, NavigationType::walk, 1.0f);
  // Up a quarter of the height: 4·speed·(100/400) = 1 metre forward.
  nav.drag({0.0f, -100.0f}, DragButton::left, 400.0f);
  expectVec(nav.camera().position, {0.0f, 0.0f, 9.0f});
  nav.drag({-200.0f, 0.0f}, DragButton::left, 400.0f);
  expectVec(nav.camera().position, {0.0f, 0.0f, 9.0f});
  expectVec(forwardOf(nav.camera()), {-1.0f, 0.0f, 0.0f});
}

TEST(Navigation, FlyMovesAlongTheViewDirectionAndVertically) {
  Navigator nav = startAt({0, 0, 10}, NavigationType::fly, 2.0f);
  nav.drag({0.0f, -100.0f}, DragButton::left, 400.0f);  // pitch up 45 degrees
  float s = std::sin(pi / 4), c = std::cos(pi / 4);
  expectVec(forwardOf(nav.camera()), {0.0f, s, -c});
  expectVec(nav.camera().position, {0.0f, 0.0f, 10.0f});
  MoveKeys keys;
  keys.forward = 1.0f;
  nav.move(keys, 1.0f);
  expectVec(nav.camera().position, {0.0f, 2.0f * s, 10.0f - 2.0f * c});
  keys = {};
  keys.down = 1.0f;
  nav.move(keys, 0.5f);
  expectVec(nav.camera().position, {0.0f, 2.0f * s - 1.0f, 10.0f - 2.0f * c});
}

TEST(Navigation, NoneIgnoresInputAndModesCycleThroughTheSelectableOnes) {
  Navigator none = startAt({0, 0, 10}, NavigationType::none);
  none.drag({100.0f, 100.0f}, DragButton::left, 400.0f);
  none.wheel(3.0f);
  MoveKeys keys;
  keys.forward = 1.0f;
  none.move(keys, 1.0f);
  expectVec(none.camera().position, {0, 0, 10});
  EXPECT_FALSE(none.setMode(NavigationType::examine));

  Navigator any;
  any.reset(Camera{}, glm::vec3(0.0f), NavigationInfo{});
  EXPECT_EQ(any.mode(), NavigationType::walk);
  any.nextMode();
  EXPECT_EQ(any.mode(), NavigationType::examine);
  any.nextMode();
  EXPECT_EQ(any.mode(), NavigationType::fly);
  any.nextMode();
  EXPECT_EQ(any.mode(), NavigationType::walk);
  EXPECT_TRUE(any.setMode(NavigationType::fly));
}

TEST(Navigation, ApplyReplacesTheCameraAndTogglesTheHeadlight) {
  Navigator nav = startAt({0, 0, 10}, NavigationType::examine);
  nav.drag({200.0f, 0.0f}, DragButton::left, 400.0f);
  RenderList list;
  Light headlight;
  headlight.headlight = true;
  list.lights.push_back(headlight);
  nav.apply(list);
  expectVec(list.camera.position, {-10, 0, 0});
  ASSERT_EQ(list.lights.size(), 1u);
  expectVec(list.lights[0].direction, {1, 0, 0});
  nav.toggleHeadlight();
  nav.apply(list);
  EXPECT_TRUE(list.lights.empty());
  nav.toggleHeadlight();
  nav.apply(list);
  EXPECT_EQ(list.lights.size(), 1u);
}

TEST(Navigation, CentreOfRotationFollowsTheViewpointTransform) {
  auto world = World::parse(
      "#X3D V3.3 utf8\nPROFILE Immersive\n"
      "Transform { translation 5 0 0 rotation 0 1 0 1.5707963 children "
      "DEF V Viewpoint { position 0 0 10 centerOfRotation 0 0 2 } }\n",
      "cor.x3dv");
  auto viewpoints = listViewpoints(world->scene());
  ASSERT_EQ(viewpoints.size(), 1u);
  // Local (0 0 2) turned a quarter about y is (2 0 0), then moved by 5 in x.
  expectVec(centreOfRotation(*viewpoints[0].node, viewpoints[0].camera, glm::vec3(-1.0f)),
            {7.0f, 0.0f, 0.0f});
  auto vrml = World::parse("#VRML V2.0 utf8\nViewpoint {}\n", "v.wrl");
  auto plain = listViewpoints(vrml->scene());
  expectVec(centreOfRotation(*plain[0].node, plain[0].camera, glm::vec3(3.0f)), glm::vec3(3.0f));
}

TEST(Navigation, PointerRayGoesThroughThePixel) {
  Camera camera;  // at (0 0 10), fieldOfView across the smaller (vertical) side
  PointerInput centre = pointerRay(camera, {100.0f, 50.0f}, {200, 100});
  expectVec(centre.origin, {0, 0, 10});
  expectVec(centre.direction, {0, 0, -1});
  // The right edge lies tan(fov/2)·(200/100) to the side, one unit ahead.
  PointerInput edge = pointerRay(camera, {200.0f, 0.0f}, {200, 100});
  float t = std::tan(camera.fieldOfView / 2);
  expectVec(edge.direction, glm::normalize(glm::vec3(2.0f * t, t, -1.0f)));
  EXPECT_FALSE(edge.buttonDown);
}

TEST(Picking, ARayFindsTheNearestSurfaceAndItsShape) {
  auto world = World::parse(
      "#VRML V2.0 utf8\n"
      "DEF Far Transform { translation 0 0 -3 children DEF Back Shape { geometry Box {} } }\n"
      "DEF Front Shape { geometry Box { size 1 1 1 } }\n",
      "pick.wrl");
  world->renderList({});
  auto hit = world->pick(glm::vec3(0.1f, 0.2f, 10.0f), glm::vec3(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->hit.distance, 9.5f, 1e-5f);
  expectVec(hit->hit.point, {0.1f, 0.2f, 0.5f});
  expectVec(hit->hit.normal, {0, 0, 1});
  EXPECT_EQ(hit->node, world->scene().namedNodes.at("Front"));
  EXPECT_EQ(hit->name, "Front");
  // Beside the small box, the ray meets the far one; an unnormalised direction is fine.
  auto beside = world->pick(glm::vec3(0.8f, 0.0f, 10.0f), glm::vec3(0, 0, -4));
  ASSERT_TRUE(beside);
  EXPECT_NEAR(beside->hit.distance, 12.0f, 1e-5f);
  EXPECT_EQ(beside->node, world->scene().namedNodes.at("Back"));
  EXPECT_FALSE(world->pick(glm::vec3(5.0f, 0.0f, 10.0f), glm::vec3(0, 0, -1)));
  EXPECT_FALSE(world->pick(glm::vec3(0.0f), glm::vec3(0.0f)));
}

TEST(Navigation, TheUsersCameraDrivesLodAndProximity) {
  // From the Viewpoint (z = 10) the LOD shows its empty far level and the sensor's box
  // (|z| < 1) is far away; where the user has walked to (z = 0.5) both change.
  auto world = World::parse(
      "#VRML V2.0 utf8\n"
      "Viewpoint { position 0 0 10 }\n"
      "LOD { range [ 5 ] level [ Shape { geometry Box {} } Group {} ] }\n"
      "DEF Near ProximitySensor { size 2 2 2 }\n",
      "user.wrl");
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  EXPECT_TRUE(world->renderList({}).surfaces.empty());
  Camera user;
  user.position = {0.0f, 0.0f, 0.5f};
  TraversalOptions options;
  options.userCamera = &user;
  RenderList list = world->renderList(options);
  EXPECT_EQ(list.surfaces.size(), 1u);
  expectVec(list.camera.position, user.position);
  FieldRead active = world->readField("Near", "isActive");
  ASSERT_EQ(active.error, "");
  EXPECT_TRUE(std::get<bool>(active.value));
}

TEST(Navigation, CycleIndexWrapsBothWays) {
  EXPECT_EQ(cycleIndex(0, 3, 1), 1);
  EXPECT_EQ(cycleIndex(2, 3, 1), 0);
  EXPECT_EQ(cycleIndex(0, 3, -1), 2);
  EXPECT_EQ(cycleIndex(0, 0, 1), 0);
}

TEST(Navigation, FrameBoundsFitsTheBoundingSphere) {
  Bounds box;
  box.extend({-1, -1, -1});
  box.extend({3, 1, 1});
  Camera camera = frameBounds(box, pi / 3);
  float radius = std::sqrt(24.0f) / 2.0f;
  // sin(30°) = 1/2: the sphere touches the view cone at twice its radius from the centre.
  expectVec(camera.position, {1.0f, 0.0f, 2.0f * radius});
  expectVec(forwardOf(camera), {0, 0, -1});
  EXPECT_LT(camera.nearDistance, radius);
  EXPECT_GT(camera.farDistance, 3.0f * radius);
}

}  // namespace
}  // namespace volscene
