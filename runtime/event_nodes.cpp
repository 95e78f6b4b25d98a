// The nodes that run: TimeSensor (VRML97 §6.50, X3D pause/resume), the interpolators,
// X3D's sequencers and event utilities, bindable stacks, environmental sensors and LOD
// level_changed.
#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <limits>

#include "runtime/events_internal.h"
#include "runtime/interpolate.h"

namespace volscene {
namespace {

template <class T>
T valueOr(const Node& node, int32_t field, T fallback) {
  if (field < 0) return fallback;
  const T* value = std::get_if<T>(&node.value(static_cast<size_t>(field)));
  return value ? *value : fallback;
}

using volscene::valueOr;  // by name, from nodes/node.h

template <class T>
const std::vector<T>& listOf(const Node& node, std::string_view name) {
  static const std::vector<T> none;
  const auto* list = node.find<std::vector<T>>(name);
  return list ? *list : none;
}

bool named(const Node& node, int32_t field, std::string_view name) {
  return node.type().fields[static_cast<size_t>(field)].name == name;
}

// The fraction of a cycle after `elapsed` seconds of running: VRML97 §6.50 makes the end
// of each cycle 1, not 0.
float cycleFraction(double elapsed, double cycleInterval) {
  double f = std::fmod(elapsed, cycleInterval) / cycleInterval;
  if (f == 0.0 && elapsed > 0.0) f = 1.0;
  return static_cast<float>(f);
}

glm::quat rotationOf(const glm::mat4& model) {
  glm::mat3 r(model);
  for (int c = 0; c < 3; ++c) r[c] = glm::normalize(r[c]);
  return glm::normalize(glm::quat_cast(r));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// TimeSensor

EventRuntime::Impl::TimeSensor& EventRuntime::Impl::timeSensor(Node* node) {
  auto [it, inserted] = timeSensorIndex.try_emplace(node, timeSensors.size());
  if (!inserted) return timeSensors[it->second];
  TimeSensor s;
  s.node = node;
  const Node& n = *node;
  s.cycleInterval = fieldIndex(n, "cycleInterval");
  s.enabled = fieldIndex(n, "enabled");
  s.loop = fieldIndex(n, "loop");
  s.startTime = fieldIndex(n, "startTime");
  s.stopTime = fieldIndex(n, "stopTime");
  s.pauseTime = fieldIndex(n, "pauseTime");
  s.resumeTime = fieldIndex(n, "resumeTime");
  s.cycleTime = fieldIndex(n, "cycleTime");
  s.fraction = fieldIndex(n, "fraction_changed");
  s.isActive = fieldIndex(n, "isActive");
  s.time = fieldIndex(n, "time");
  s.elapsedTime = fieldIndex(n, "elapsedTime");
  s.isPaused = fieldIndex(n, "isPaused");
  timeSensors.push_back(s);
  return timeSensors.back();
}

void EventRuntime::Impl::tick(TimeSensor& s) {
  Node* node = s.node;
  const double cycle = valueOr(*node, s.cycleInterval, 1.0);
  if (!valueOr(*node, s.enabled, true) || !(cycle > 0.0)) return;
  const bool loop = valueOr(*node, s.loop, false);
  const double stop = valueOr(*node, s.stopTime, 0.0);
  auto emitAt = [&](int32_t field, const FieldValue& value) {
    if (field >= 0) emit(node, field, value);
  };
  auto emitRunning = [&](double elapsed) {
    emitAt(s.fraction, cycleFraction(elapsed, cycle));
    emitAt(s.time, now);
    emitAt(s.elapsedTime, elapsed);
  };

  if (!s.active) {
    const double start = valueOr(*node, s.startTime, 0.0);
    if (!s.pendingStart || start > now) return;
    s.pendingStart = false;
    // stopTime <= startTime is ignored (VRML97 §6.50).
    double end = stop > start ? stop : std::numeric_limits<double>::infinity();
    if (!loop) end = std::min(end, start + cycle);
    if (end <= lastTick) return;  // the whole run lies before the previous tick
    if (now >= end) {
      // The run began and ended between two ticks: only its final state shows.
      emitRunning(end - start);
      return;
    }
    s.active = true;
    s.paused = false;
    s.start = start;
    s.pausedTotal = 0.0;
    s.cycle = static_cast<int64_t>(std::floor((now - start) / cycle));
    emitAt(s.isActive, true);
    emitAt(s.cycleTime, now);
    emitRunning(now - start);
    return;
  }

  // X3D pause and resume: paused time does not count towards the fraction.
  const double pause = valueOr(*node, s.pauseTime, 0.0);
  const double resume = valueOr(*node, s.resumeTime, 0.0);
  bool justPaused = false;
  if (!s.paused && pause > resume && pause <= now && pause > s.start) {
    s.paused = justPaused = true;
    s.pausedAt = pause;
    emitAt(s.isPaused, true);
  }
  if (s.paused && resume > pause && resume <= now) {
    s.paused = justPaused = false;
    s.pausedTotal += resume - s.pausedAt;
    emitAt(s.isPaused, false);
  }
  const double pausing = s.paused ? now - s.pausedAt : 0.0;
  double end = stop > s.start ? stop : std::numeric_limits<double>::infinity();
  // Without loop the run ends with the current cycle (loop may have been turned off).
  if (!loop)
    end =
        std::min(end, s.start + s.pausedTotal + pausing + cycle * static_cast<double>(s.cycle + 1));
  if (now >= end) {
    const double elapsed = (s.paused ? s.pausedAt : end) - s.start - s.pausedTotal;
    s.active = s.paused = false;
    emitRunning(elapsed);
    emitAt(s.isActive, false);
    return;
  }
  if (s.paused) {
    if (justPaused) emitRunning(s.pausedAt - s.start - s.pausedTotal);
    return;
  }
  const double elapsed = now - s.start - s.pausedTotal;
  const int64_t c = static_cast<int64_t>(std::floor(elapsed / cycle));
  if (c > s.cycle) {
    s.cycle = c;
    emitAt(s.cycleTime, now);
  }
  emitRunning(elapsed);
}

bool EventRuntime::Impl::accepts(Node* node, EventKind kind, int32_t field,
                                 const FieldValue& value) {
  if (kind != EventKind::timeSensor) return true;
  TimeSensor& s = timeSensor(node);
  if (!s.active) return true;
  // VRML97 §6.50: a running sensor ignores new startTime and cycleInterval values, and
  // stopTime values at or before its startTime.
  if (field == s.startTime || field == s.cycleInterval) return false;
  if (field == s.stopTime) return std::get<double>(value) > s.start;
  return true;
}

// ---------------------------------------------------------------------------------------
// Interpolators and sequencers

void EventRuntime::Impl::interpolate(Node* node, EventKind kind, float fraction) {
  const std::vector<float>& key = listOf<float>(*node, "key");
  const int32_t out = fieldIndex(*node, "value_changed");
  if (out < 0 || key.empty()) return;
  auto single = [&]<class T>(const std::vector<T>& values, auto blend) {
    auto span = findKeySpan(key, values.size(), fraction);
    if (!span) return;
    const T& a = values[span->index];
    emit(node, out, span->weight == 0.0f ? a : blend(a, values[span->index + 1], span->weight));
  };
  // Coordinate-like interpolators hold keyValue.size() / key.size() values per key.
  auto several = [&]<class T>(const std::vector<T>& values, auto blend) {
    const size_t per = values.size() / key.size();
    if (per == 0) return;
    auto span = findKeySpan(key, key.size(), fraction);
    auto* result = std::get_if<std::vector<T>>(&node->value(static_cast<size_t>(out)));
    if (!span || !result) return;
    result->resize(per);
    const size_t first = span->index * per;
    for (size_t i = 0; i < per; ++i)
      (*result)[i] = span->weight == 0.0f
                         ? values[first + i]
                         : blend(values[first + i], values[first + per + i], span->weight);
    emit(node, out, *result, false);
  };
  auto linear = [](const auto& a, const auto& b, float w) { return a + (b - a) * w; };
  switch (kind) {
    case EventKind::scalarInterpolator:
      single(listOf<float>(*node, "keyValue"), linear);
      break;
    case EventKind::positionInterpolator:
    // VRML97 interpolates colours in RGB, as browsers do.
    case EventKind::colorInterpolator:
      single(listOf<glm::vec3>(*node, "keyValue"), linear);
      break;
    case EventKind::position2DInterpolator:
      single(listOf<glm::vec2>(*node, "keyValue"), linear);
      break;
    case EventKind::orientationInterpolator:
      single(listOf<Rotation>(*node, "keyValue"), slerpRotation);
      break;
    case EventKind::coordinateInterpolator:
      several(listOf<glm::vec3>(*node, "keyValue"), linear);
      break;
    case EventKind::coordinate2DInterpolator:
      several(listOf<glm::vec2>(*node, "keyValue"), linear);
      break;
    case EventKind::normalInterpolator:
      several(listOf<glm::vec3>(*node, "keyValue"), slerpDirection);
      break;
    default:
      break;
  }
}

// X3D §30.4: a sequencer sends its value when the index changes, and on next/previous.
void EventRuntime::Impl::sequence(Node* node, EventKind kind, int64_t index) {
  const int32_t out = fieldIndex(*node, "value_changed");
  if (out < 0) return;
  int64_t& current = sequencerAt.try_emplace(node, -1).first->second;
  current = index;
  if (kind == EventKind::booleanSequencer) {
    const auto& values = listOf<bool>(*node, "keyValue");
    if (index >= 0 && static_cast<size_t>(index) < values.size())
      emit(node, out, static_cast<bool>(values[static_cast<size_t>(index)]));
  } else {
    const auto& values = listOf<int32_t>(*node, "keyValue");
    if (index >= 0 && static_cast<size_t>(index) < values.size())
      emit(node, out, values[static_cast<size_t>(index)]);
  }
}

// ---------------------------------------------------------------------------------------
// Reactions to eventIns and exposedFields

void EventRuntime::Impl::react(Node* node, EventKind kind, int32_t field, const FieldValue& value) {
  const bool* flag = std::get_if<bool>(&value);
  switch (kind) {
    case EventKind::timeSensor: {
      TimeSensor& s = timeSensor(node);
      if (field == s.startTime && !s.active) s.pendingStart = true;
      if (field == s.enabled && flag && *flag) s.pendingStart = !s.active;
      if (field == s.enabled && flag && !*flag && s.active) {
        s.active = s.paused = false;
        if (s.isActive >= 0) emit(node, s.isActive, false);
      }
      return;
    }
    case EventKind::scalarInterpolator:
    case EventKind::positionInterpolator:
    case EventKind::position2DInterpolator:
    case EventKind::colorInterpolator:
    case EventKind::orientationInterpolator:
    case EventKind::coordinateInterpolator:
    case EventKind::coordinate2DInterpolator:
    case EventKind::normalInterpolator:
      if (const float* f = std::get_if<float>(&value); f && named(*node, field, "set_fraction"))
        interpolate(node, kind, *f);
      return;
    case EventKind::booleanSequencer:
    case EventKind::integerSequencer: {
      const auto& key = listOf<float>(*node, "key");
      const size_t count = kind == EventKind::booleanSequencer
                               ? listOf<bool>(*node, "keyValue").size()
                               : listOf<int32_t>(*node, "keyValue").size();
      const size_t n = std::min(key.size(), count);
      if (n == 0) return;
      const int64_t current = sequencerAt.try_emplace(node, -1).first->second;
      if (const float* f = std::get_if<float>(&value); f && named(*node, field, "set_fraction")) {
        const auto index = static_cast<int64_t>(sequencerIndex(key, n, *f));
        if (index != current) sequence(node, kind, index);
      } else if (flag && *flag && named(*node, field, "next")) {
        sequence(node, kind, (current + 1) % static_cast<int64_t>(n));
      } else if (flag && *flag && named(*node, field, "previous")) {
        sequence(node, kind, current <= 0 ? static_cast<int64_t>(n) - 1 : current - 1);
      }
      return;
    }
    case EventKind::booleanToggle:
      if (flag && *flag && named(*node, field, "set_boolean")) {
        const int32_t toggle = fieldIndex(*node, "toggle");
        const bool next = !valueOr(*node, toggle, false);
        store(node, toggle, next);
        emit(node, toggle, next, false);
      }
      return;
    case EventKind::booleanTrigger:
      if (named(*node, field, "set_triggerTime")) emitNamed(node, "triggerTrue", true);
      return;
    case EventKind::booleanFilter:
      if (flag && named(*node, field, "set_boolean")) {
        emitNamed(node, *flag ? "inputTrue" : "inputFalse", *flag);
        emitNamed(node, "inputNegate", !*flag);
      }
      return;
    case EventKind::integerTrigger:
      if (flag && *flag && named(*node, field, "set_boolean"))
        emitNamed(node, "triggerValue", valueOr(*node, "integerKey", -1));
      return;
    case EventKind::timeTrigger:
      if (named(*node, field, "set_boolean")) emitNamed(node, "triggerTime", now);
      return;
    case EventKind::viewpoint:
    case EventKind::navigationInfo:
    case EventKind::background:
    case EventKind::fog:
      if (flag && named(*node, field, "set_bind"))
        bind(node, static_cast<size_t>(kind) - static_cast<size_t>(EventKind::viewpoint), *flag);
      return;
    default:
      break;
  }
  // Grouping nodes' addChildren/removeChildren edit `children` (VRML97 §6.52).
  const auto* nodes = std::get_if<std::vector<Node*>>(&value);
  const bool add = nodes && named(*node, field, "addChildren");
  if (!nodes || !(add || named(*node, field, "removeChildren"))) return;
  const int32_t children = fieldIndex(*node, "children");
  auto* list = children < 0
                   ? nullptr
                   : std::get_if<std::vector<Node*>>(&node->value(static_cast<size_t>(children)));
  if (!list) return;
  for (Node* child : *nodes) {
    auto at = std::find(list->begin(), list->end(), child);
    if (add && at == list->end()) list->push_back(child);
    if (!add && at != list->end()) list->erase(at);
  }
  ++node->revision;
  emit(node, children, node->value(static_cast<size_t>(children)), false);
}

// ---------------------------------------------------------------------------------------
// Bindable stacks (VRML97 §4.6.10)

void EventRuntime::Impl::bind(Node* node, size_t stack, bool on) {
  std::vector<Node*>& nodes = stacks[stack];
  Node* top = nodes.empty() ? nullptr : nodes.back();
  auto at = std::find(nodes.begin(), nodes.end(), node);
  if (on) {
    if (top == node) return;
    if (at != nodes.end()) nodes.erase(at);
    nodes.push_back(node);
    if (top) emitNamed(top, "isBound", false);
    emitNamed(node, "isBound", true);
    emitNamed(node, "bindTime", now);
  } else {
    if (at == nodes.end()) return;
    nodes.erase(at);
    if (top != node) return;
    emitNamed(node, "isBound", false);
    if (!nodes.empty()) {
      emitNamed(nodes.back(), "isBound", true);
      emitNamed(nodes.back(), "bindTime", now);
    }
  }
  boundByEvent[stack] = true;
}

// ---------------------------------------------------------------------------------------
// Environmental sensors and LOD levels

void EventRuntime::Impl::observeEnvironment(const RenderList& list,
                                            const TraversalObservations& seen, int width,
                                            int height) {
  if (seen.environmentSensors.empty()) return;
  const Camera& camera = list.camera;
  const glm::mat4 viewProjection =
      camera.projectionMatrix(std::max(width, 1), std::max(height, 1)) * camera.viewMatrix();
  // A node used in several places counts as inside (visible) if any of its uses is.
  std::unordered_map<const Node*, const TraversalObservations::Placed*> firstInside;
  std::vector<const Node*> order;
  for (const auto& placed : seen.environmentSensors) {
    const Node& n = *placed.node;
    if (!firstInside.try_emplace(placed.node, nullptr).second && firstInside[placed.node]) continue;
    if (std::find(order.begin(), order.end(), placed.node) == order.end())
      order.push_back(placed.node);
    const glm::vec3 centre = valueOr(n, "center", glm::vec3(0.0f));
    const glm::vec3 half = valueOr(n, "size", glm::vec3(0.0f)) * 0.5f;
    if (!valueOr(n, "enabled", true) || !(half.x > 0.0f && half.y > 0.0f && half.z > 0.0f))
      continue;
    bool inside = false;
    if (kindOf(n) == EventKind::proximitySensor) {
      const glm::vec3 local =
          glm::vec3(glm::inverse(placed.model) * glm::vec4(camera.position, 1.0f));
      inside = glm::all(glm::lessThanEqual(glm::abs(local - centre), half));
    } else {
      // Visible unless all eight corners lie beyond one plane of the frustum.
      std::array<int, 6> outside{};
      for (int c = 0; c < 8; ++c) {
        glm::vec3 corner =
            centre + half * glm::vec3(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
        glm::vec4 clip = viewProjection * placed.model * glm::vec4(corner, 1.0f);
        for (int axis = 0; axis < 3; ++axis) {
          outside[static_cast<size_t>(2 * axis)] += clip[axis] < -clip.w;
          outside[static_cast<size_t>(2 * axis + 1)] += clip[axis] > clip.w;
        }
      }
      inside = std::none_of(outside.begin(), outside.end(), [](int n8) { return n8 == 8; });
    }
    if (inside) firstInside[placed.node] = &placed;
  }
  for (const Node* constNode : order) {
    // The runtime owns the scene's values; the traversal only reads them.
    Node* node = const_cast<Node*>(constNode);
    EnvironmentState& state = environment[node];
    const TraversalObservations::Placed* inside = firstInside[constNode];
    const bool entering = inside && !state.inside;
    if (entering) {
      emitNamed(node, "isActive", true);
      emitNamed(node, "enterTime", now);
    } else if (!inside && state.inside) {
      emitNamed(node, "isActive", false);
      emitNamed(node, "exitTime", now);
    }
    state.inside = inside != nullptr;
    if (!inside || kindOf(*node) != EventKind::proximitySensor) continue;
    // The viewer in the sensor's frame, sent when it moves or turns there.
    const glm::vec3 position =
        glm::vec3(glm::inverse(inside->model) * glm::vec4(camera.position, 1.0f));
    const glm::quat orientation =
        glm::normalize(glm::conjugate(rotationOf(inside->model)) * camera.orientation);
    if (entering || position != state.position) emitNamed(node, "position_changed", position);
    if (entering || orientation != state.orientation)
      emitNamed(node, "orientation_changed", toRotation(orientation));
    state.position = position;
    state.orientation = orientation;
  }
}

void EventRuntime::Impl::observeLevels(const TraversalObservations& seen) {
  for (const auto& [constNode, level] : seen.levels) {
    Node* node = const_cast<Node*>(constNode);
    auto [it, first] = levels.try_emplace(node, level);
    if (!first && it->second == level) continue;
    it->second = level;
    emitNamed(node, "level_changed", level);
  }
}

}  // namespace volscene
