// The pointing-device sensors (VRML97 §4.6.7.5, §6.8, §6.34, §6.44, §6.53): a ray picks
// the nearest surface of the last frame; the sensors that geometry enables see the press,
// the drag and the release.
#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/quaternion.hpp>
#include <optional>

#include "runtime/events_internal.h"
#include "runtime/interpolate.h"

namespace volscene {
namespace {

struct Hit {
  size_t surface = 0;
  float t = 0.0f;
  glm::vec3 point{0.0f};   ///< world space
  glm::vec3 normal{0.0f};  ///< world space, unit
};

// Möller-Trumbore against every triangle of every surface; t is the ray parameter, which
// an affine change of frame keeps, so hits in different batches compare directly.
std::optional<Hit> pick(const RenderList& list, glm::vec3 origin, glm::vec3 direction) {
  std::optional<Hit> best;
  for (size_t s = 0; s < list.surfaces.size(); ++s) {
    const SurfaceBatch& batch = list.surfaces[s];
    if (!batch.mesh || batch.mesh->primitive != Primitive::triangles) continue;
    const glm::mat4 toLocal = glm::inverse(batch.modelMatrix);
    const glm::vec3 o = glm::vec3(toLocal * glm::vec4(origin, 1.0f));
    const glm::vec3 d = glm::mat3(toLocal) * direction;
    const auto& p = batch.mesh->positions;
    const auto& index = batch.mesh->indices;
    for (size_t i = 0; i + 2 < index.size(); i += 3) {
      const glm::vec3 a = p[index[i]], e1 = p[index[i + 1]] - a, e2 = p[index[i + 2]] - a;
      const glm::vec3 q = glm::cross(d, e2);
      const float det = glm::dot(e1, q);
      if (std::abs(det) < 1e-12f) continue;
      const glm::vec3 r = o - a;
      const float u = glm::dot(r, q) / det;
      const glm::vec3 w = glm::cross(r, e1);
      const float v = glm::dot(d, w) / det;
      const float t = glm::dot(e2, w) / det;
      if (u < 0.0f || v < 0.0f || u + v > 1.0f || t <= 0.0f || (best && t >= best->t)) continue;
      const glm::vec3 n = glm::transpose(glm::mat3(toLocal)) * glm::cross(e1, e2);
      best = Hit{s, t, origin + t * direction, glm::normalize(n)};
    }
  }
  return best;
}

// The nearer intersection of a ray with the sphere |p| = radius, or the point of the
// sphere nearest the ray where it misses.
glm::vec3 onSphere(glm::vec3 o, glm::vec3 d, float radius) {
  d = glm::normalize(d);
  const float b = glm::dot(o, d);
  const float c = glm::dot(o, o) - radius * radius;
  const float disc = b * b - c;
  const glm::vec3 p = disc >= 0.0f ? o + (-b - std::sqrt(disc)) * d : o - b * d;
  const float length = glm::length(p);
  return length > 0.0f ? p * (radius / length) : glm::vec3(0.0f, 0.0f, radius);
}

// The same for the infinite cylinder of `radius` about the y axis.
glm::vec3 onCylinder(glm::vec3 o, glm::vec3 d, float radius) {
  const glm::vec2 o2(o.x, o.z), d2(d.x, d.z);
  const float a = glm::dot(d2, d2);
  if (a < 1e-12f) return o;
  const float b = glm::dot(o2, d2) / a;
  const float disc = b * b - (glm::dot(o2, o2) - radius * radius) / a;
  return disc >= 0.0f ? o + (-b - std::sqrt(disc)) * d : o - b * d;
}

// The angle of a point about the y axis, 0 along +z, as a rotation about +y turns +z.
float angleAboutY(glm::vec3 p) {
  return std::atan2(p.x, p.z);
}

}  // namespace

std::optional<SurfaceHit> pickSurface(const RenderList& list, glm::vec3 origin,
                                      glm::vec3 direction) {
  std::optional<Hit> hit = pick(list, origin, direction);
  if (!hit) return std::nullopt;
  return SurfaceHit{hit->surface, hit->t, hit->point, hit->normal};
}

void EventRuntime::Impl::pointer(const PointerInput& input, const RenderList& list,
                                 const TraversalObservations& seen) {
  beginCascade();
  const std::optional<Hit> hit = pick(list, input.origin, input.direction);
  const int32_t group =
      hit && hit->surface < seen.surfaceGroups.size() ? seen.surfaceGroups[hit->surface] : -1;
  static const std::vector<TraversalObservations::Placed> none;
  const auto& sensors = group >= 0 ? seen.pointingGroups[static_cast<size_t>(group)] : none;
  auto isOverNow = [&](const Node* node) {
    return std::any_of(sensors.begin(), sensors.end(),
                       [&](const auto& p) { return p.node == node; });
  };

  // isOver, and the TouchSensor's hit while the pointer is over its geometry.
  for (Node* node : over)
    if (!isOverNow(node)) emitNamed(node, "isOver", false);
  std::vector<Node*> nowOver;
  for (const auto& placed : sensors) {
    Node* node = const_cast<Node*>(placed.node);
    if (!valueOr(*node, "enabled", true)) continue;
    nowOver.push_back(node);
    if (std::find(over.begin(), over.end(), node) == over.end()) emitNamed(node, "isOver", true);
    if (kindOf(*node) == EventKind::touchSensor) {
      const glm::mat4 toLocal = glm::inverse(placed.model);
      emitNamed(node, "hitPoint_changed", glm::vec3(toLocal * glm::vec4(hit->point, 1.0f)));
      emitNamed(node, "hitNormal_changed",
                glm::normalize(glm::transpose(glm::mat3(placed.model)) * hit->normal));
    }
  }
  over = std::move(nowOver);

  const bool pressed = input.buttonDown && !buttonWasDown;
  const bool released = !input.buttonDown && buttonWasDown;
  buttonWasDown = input.buttonDown;
  if (pressed && hit) {
    for (const auto& placed : sensors) {
      Node* node = const_cast<Node*>(placed.node);
      if (!valueOr(*node, "enabled", true)) continue;
      Grab grab;
      grab.node = node;
      grab.kind = kindOf(*node);
      grab.worldToLocal = glm::inverse(placed.model);
      grab.startPoint = glm::vec3(grab.worldToLocal * glm::vec4(hit->point, 1.0f));
      if (grab.kind == EventKind::cylinderSensor) {
        // Looking along the axis (within diskAngle) turns it as a disk, else as a cylinder.
        const glm::vec3 bearing = glm::normalize(glm::mat3(grab.worldToLocal) * input.direction);
        const float fromAxis = std::acos(std::min(1.0f, std::abs(bearing.y)));
        grab.disk = fromAxis < valueOr(*node, "diskAngle", 0.262f);
        grab.lastAngle = angleAboutY(grab.startPoint);
        grab.angle = valueOr(*node, "offset", 0.0f);
      }
      emitNamed(node, "isActive", true);
      grabs.push_back(std::move(grab));
    }
  } else if (released) {
    for (Grab& grab : grabs) release(grab, isOverNow(grab.node));
    grabs.clear();
  } else if (input.buttonDown) {
    for (Grab& grab : grabs) drag(grab, input.origin, input.direction);
  }
  drain();
}

void EventRuntime::Impl::drag(Grab& grab, glm::vec3 origin, glm::vec3 direction) {
  Node* node = grab.node;
  const glm::vec3 o = glm::vec3(grab.worldToLocal * glm::vec4(origin, 1.0f));
  const glm::vec3 d = glm::mat3(grab.worldToLocal) * direction;
  switch (grab.kind) {
    case EventKind::planeSensor: {
      // The plane z = the first hit's z in the sensor's frame.
      if (std::abs(d.z) < 1e-12f) return;
      const float t = (grab.startPoint.z - o.z) / d.z;
      if (t <= 0.0f) return;
      const glm::vec3 p = o + t * d;
      glm::vec3 translation = valueOr(*node, "offset", glm::vec3(0.0f)) + (p - grab.startPoint);
      const glm::vec2 lo = valueOr(*node, "minPosition", glm::vec2(0.0f));
      const glm::vec2 hi = valueOr(*node, "maxPosition", glm::vec2(-1.0f));
      // A limit applies on an axis whose minimum is not above its maximum.
      for (int axis = 0; axis < 2; ++axis)
        if (lo[axis] <= hi[axis])
          translation[axis] = std::clamp(translation[axis], lo[axis], hi[axis]);
      emitNamed(node, "trackPoint_changed", p);
      emitNamed(node, "translation_changed", translation);
      grab.last = translation;
      break;
    }
    case EventKind::sphereSensor: {
      const float radius = glm::length(grab.startPoint);
      if (!(radius > 0.0f)) return;
      const glm::vec3 p = onSphere(o, d, radius);
      const glm::quat turn = glm::rotation(grab.startPoint / radius, p / radius);
      const Rotation rotation =
          toRotation(glm::normalize(turn * toQuat(valueOr(*node, "offset", Rotation{}))));
      emitNamed(node, "trackPoint_changed", p);
      emitNamed(node, "rotation_changed", rotation);
      grab.last = rotation;
      break;
    }
    case EventKind::cylinderSensor: {
      glm::vec3 p;
      if (grab.disk) {
        if (std::abs(d.y) < 1e-12f) return;
        const float t = (grab.startPoint.y - o.y) / d.y;
        if (t <= 0.0f) return;
        p = o + t * d;
      } else {
        p = onCylinder(o, d, glm::length(glm::vec2(grab.startPoint.x, grab.startPoint.z)));
      }
      // Accumulate the turn so dragging past half a revolution keeps going.
      const float a = angleAboutY(p);
      float delta = a - grab.lastAngle;
      delta -= 2.0f * glm::pi<float>() * std::round(delta / (2.0f * glm::pi<float>()));
      grab.lastAngle = a;
      grab.angle += delta;
      float angle = grab.angle;
      const float lo = valueOr(*node, "minAngle", 0.0f);
      const float hi = valueOr(*node, "maxAngle", -1.0f);
      if (lo <= hi) angle = std::clamp(angle, lo, hi);
      const Rotation rotation{glm::vec3(0.0f, 1.0f, 0.0f), angle};
      emitNamed(node, "trackPoint_changed", p);
      emitNamed(node, "rotation_changed", rotation);
      grab.last = rotation;
      break;
    }
    default:
      return;
  }
  grab.moved = true;
}

void EventRuntime::Impl::release(Grab& grab, bool stillOver) {
  Node* node = grab.node;
  emitNamed(node, "isActive", false);
  if (grab.kind == EventKind::touchSensor) {
    if (stillOver) emitNamed(node, "touchTime", now);
    return;
  }
  if (!grab.moved || !valueOr(*node, "autoOffset", true)) return;
  // autoOffset: the next drag starts from where this one ended.
  FieldValue offset = grab.last;
  if (grab.kind == EventKind::cylinderSensor) offset = std::get<Rotation>(grab.last).angle;
  const int32_t field = fieldIndex(*node, "offset");
  if (field < 0 || !holdsType(offset, node->type().fields[static_cast<size_t>(field)].type)) return;
  store(node, field, offset);
  emit(node, field, offset, false);
}

}  // namespace volscene
