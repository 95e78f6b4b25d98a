#include "runtime/navigation.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>

#include "runtime/interpolate.h"

namespace volscene {
namespace {

constexpr float pi = 3.14159265358979f;
constexpr glm::vec3 worldUp{0.0f, 1.0f, 0.0f};

constexpr std::pair<std::string_view, NavigationType> typeNames[] = {
    {"EXAMINE", NavigationType::examine}, {"WALK", NavigationType::walk},
    {"FLY", NavigationType::fly},         {"ANY", NavigationType::any},
    {"NONE", NavigationType::none},
};

}  // namespace

std::string_view navigationTypeName(NavigationType type) {
  for (const auto& [name, t] : typeNames)
    if (t == type) return name;
  return "NONE";
}

NavigationInfo navigationInfoOf(const Node* node) {
  NavigationInfo info;
  if (!node) return info;
  std::vector<NavigationType> types;
  for (const std::string& name : valueOr(*node, "type", std::vector<std::string>{}))
    for (const auto& [n, t] : typeNames)
      if (n == name) types.push_back(t);
  if (!types.empty()) info.type = std::move(types);
  info.speed = std::max(0.0f, valueOr(*node, "speed", info.speed));
  auto avatar = valueOr(*node, "avatarSize", std::vector<float>{});
  for (size_t i = 0; i < std::min<size_t>(3, avatar.size()); ++i)
    if (avatar[i] > 0.0f) info.avatarSize[static_cast<int>(i)] = avatar[i];
  info.headlight = valueOr(*node, "headlight", info.headlight);
  return info;
}

std::vector<NavigationType> selectableModes(const NavigationInfo& info) {
  bool any = std::find(info.type.begin(), info.type.end(), NavigationType::any) != info.type.end();
  std::vector<NavigationType> modes;
  auto add = [&](NavigationType t) {
    if (std::find(modes.begin(), modes.end(), t) == modes.end()) modes.push_back(t);
  };
  for (NavigationType t : info.type)
    if (t != NavigationType::any && t != NavigationType::none) add(t);
  // NONE first means no navigation unless ANY offers it.
  if (!info.type.empty() && info.type.front() == NavigationType::none && !any) return {};
  if (any)
    for (NavigationType t : {NavigationType::examine, NavigationType::walk, NavigationType::fly})
      add(t);
  return modes;
}

void Navigator::reset(const Camera& camera, glm::vec3 centre, const NavigationInfo& info) {
  camera_ = camera;
  centre_ = centre;
  info_ = info;
  headlight_ = info.headlight;
  auto modes = selectableModes(info);
  mode_ = modes.empty() ? NavigationType::none : modes.front();
}

bool Navigator::setMode(NavigationType mode) {
  auto modes = selectableModes(info_);
  if (std::find(modes.begin(), modes.end(), mode) == modes.end()) return false;
  mode_ = mode;
  return true;
}

void Navigator::nextMode() {
  auto modes = selectableModes(info_);
  if (modes.empty()) return;
  auto at = std::find(modes.begin(), modes.end(), mode_);
  mode_ = (at == modes.end() || at + 1 == modes.end()) ? modes.front() : *(at + 1);
}

void Navigator::turn(glm::quat rotation, glm::vec3 pivot) {
  camera_.position = pivot + rotation * (camera_.position - pivot);
  camera_.orientation = glm::normalize(rotation * camera_.orientation);
}

glm::vec3 Navigator::horizontalForward() const {
  glm::vec3 forward = camera_.orientation * glm::vec3(0, 0, -1);
  forward.y = 0.0f;
  // Looking straight down, the camera's up vector points where the user faces.
  if (glm::length(forward) < 1e-6f) {
    forward = camera_.orientation * glm::vec3(0, 1, 0);
    forward.y = 0.0f;
  }
  return glm::length(forward) < 1e-6f ? glm::vec3(0, 0, -1) : glm::normalize(forward);
}

void Navigator::drag(glm::vec2 delta, DragButton button, float viewportHeight) {
  if (mode_ == NavigationType::none || viewportHeight <= 0.0f) return;
  float radiansPerPixel = pi / viewportHeight;
  glm::vec3 right = camera_.orientation * glm::vec3(1, 0, 0);
  glm::quat yaw = glm::angleAxis(-delta.x * radiansPerPixel, worldUp);
  glm::quat pitch = glm::angleAxis(-delta.y * radiansPerPixel, right);
  if (mode_ == NavigationType::examine) {
    float distance = glm::length(camera_.position - centre_);
    if (button == DragButton::left) {
      turn(yaw * pitch, centre_);
    } else if (button == DragButton::middle) {
      // The point at the centre's distance follows the pointer.
      float unitsPerPixel = 2.0f * distance * std::tan(camera_.fieldOfView * 0.5f) / viewportHeight;
      glm::vec3 shift = camera_.orientation * glm::vec3(-delta.x, delta.y, 0.0f) * unitsPerPixel;
      camera_.position += shift;
      centre_ += shift;
    } else {
      wheel(-delta.y * 10.0f / viewportHeight);
    }
    return;
  }
  float metresPerPixel = 4.0f * info_.speed / viewportHeight;
  if (button == DragButton::middle) {
    camera_.position += camera_.orientation * glm::vec3(-delta.x, delta.y, 0.0f) * metresPerPixel;
  } else if (button == DragButton::left) {
    if (mode_ == NavigationType::walk) {
      turn(yaw, camera_.position);
      camera_.position += horizontalForward() * (-delta.y * metresPerPixel);
    } else {
      turn(yaw * pitch, camera_.position);
    }
  }
}

void Navigator::wheel(float clicks) {
  if (mode_ == NavigationType::none) return;
  if (mode_ == NavigationType::examine) {
    glm::vec3 offset = camera_.position - centre_;
    float distance = glm::length(offset);
    if (distance <= 0.0f) return;
    float closer = std::max(distance * std::pow(0.9f, clicks), info_.avatarSize.x);
    camera_.position = centre_ + offset * (closer / distance);
    return;
  }
  glm::vec3 forward = mode_ == NavigationType::walk ? horizontalForward()
                                                    : camera_.orientation * glm::vec3(0, 0, -1);
  camera_.position += forward * (clicks * info_.speed * 0.5f);
}

void Navigator::move(const MoveKeys& keys, float seconds) {
  if (mode_ == NavigationType::none || seconds <= 0.0f) return;
  float turnAngle = (keys.turnLeft - keys.turnRight) * pi * 0.5f * seconds;
  if (mode_ == NavigationType::examine) {
    turn(glm::angleAxis(-turnAngle, worldUp), centre_);
    wheel((keys.forward - keys.backward) * 2.0f * seconds);
    return;
  }
  turn(glm::angleAxis(turnAngle, worldUp), camera_.position);
  float metres = info_.speed * seconds;
  glm::vec3 forward = mode_ == NavigationType::walk ? horizontalForward()
                                                    : camera_.orientation * glm::vec3(0, 0, -1);
  glm::vec3 right = camera_.orientation * glm::vec3(1, 0, 0);
  if (mode_ == NavigationType::walk) right = glm::normalize(glm::cross(forward, worldUp));
  camera_.position += forward * ((keys.forward - keys.backward) * metres) +
                      right * ((keys.right - keys.left) * metres);
  if (mode_ == NavigationType::fly) camera_.position += worldUp * ((keys.up - keys.down) * metres);
}

void Navigator::apply(RenderList& list) const {
  list.camera.position = camera_.position;
  list.camera.orientation = camera_.orientation;
  list.camera.nearDistance = info_.avatarSize.x * 0.5f;
  Bounds box = list.bounds();
  if (!box.empty()) {
    float reach = glm::length(box.max - box.min) + glm::length(box.centre() - camera_.position);
    list.camera.farDistance = std::max(list.camera.farDistance, reach * 1.01f);
  }
  std::erase_if(list.lights, [](const Light& light) { return light.headlight; });
  if (headlight_) {
    Light light;
    light.headlight = true;
    light.direction = camera_.orientation * glm::vec3(0.0f, 0.0f, -1.0f);
    list.lights.push_back(light);
  }
}

glm::vec3 centreOfRotation(const Node& viewpoint, const Camera& camera, glm::vec3 fallback) {
  const glm::vec3* centre = viewpoint.find<glm::vec3>("centerOfRotation");
  // VRML97 Viewpoints carry X3D's default (0 0 0) too; only a centre the world sets counts.
  if (!centre || *centre == glm::vec3(0.0f)) return fallback;
  // The viewpoint's transform, taken as rigid, maps its position to the camera's.
  glm::vec3 local = valueOr(viewpoint, "position", glm::vec3(0, 0, 10));
  glm::quat placed =
      camera.orientation * glm::inverse(toQuat(valueOr(viewpoint, "orientation", Rotation{})));
  return camera.position + placed * (*centre - local);
}

int cycleIndex(int current, int count, int delta) {
  if (count <= 0) return 0;
  int next = (current + delta) % count;
  return next < 0 ? next + count : next;
}

PointerInput pointerRay(const Camera& camera, glm::vec2 pixel, glm::ivec2 size) {
  glm::vec2 ndc(2.0f * pixel.x / static_cast<float>(size.x) - 1.0f,
                1.0f - 2.0f * pixel.y / static_cast<float>(size.y));
  glm::mat4 toWorld = glm::inverse(camera.projectionMatrix(size.x, size.y) * camera.viewMatrix());
  glm::vec4 far = toWorld * glm::vec4(ndc, 1.0f, 1.0f);
  PointerInput input;
  input.origin = camera.position;
  input.direction = glm::normalize(glm::vec3(far) / far.w - camera.position);
  return input;
}

Camera frameBounds(const Bounds& box, float fieldOfView) {
  Camera camera;
  camera.fieldOfView = fieldOfView;
  if (box.empty()) return camera;
  float radius = std::max(glm::length(box.max - box.min) * 0.5f, 1e-6f);
  float distance = radius / std::sin(fieldOfView * 0.5f);
  camera.position = box.centre() + glm::vec3(0.0f, 0.0f, distance);
  camera.nearDistance = std::max((distance - radius) * 0.5f, distance * 1e-3f);
  camera.farDistance = distance + 2.0f * radius;
  return camera;
}

}  // namespace volscene
