#pragma once

// The event runtime's state, shared by its source files (events.cpp: cascades, routes,
// PROTO forwarding, the API; event_nodes.cpp: the nodes that run; pointing.cpp: the
// pointing sensors).

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "runtime/events.h"

namespace volscene {

/// What a node does when events reach it, decided once per node type.
enum class EventKind : uint8_t {
  other,
  timeSensor,
  scalarInterpolator,
  positionInterpolator,
  position2DInterpolator,
  colorInterpolator,
  orientationInterpolator,
  coordinateInterpolator,
  coordinate2DInterpolator,
  normalInterpolator,
  booleanSequencer,
  integerSequencer,
  booleanToggle,
  booleanTrigger,
  booleanFilter,
  integerTrigger,
  timeTrigger,
  viewpoint,
  navigationInfo,
  background,
  fog,
  proximitySensor,
  visibilitySensor,
  touchSensor,
  planeSensor,
  cylinderSensor,
  sphereSensor,
  script,
};

/// The four bindable stacks, in EventKind order from viewpoint.
constexpr size_t bindableKinds = 4;

struct EventRuntime::Impl {
  /// A field of a node: the end of a route or IS binding.
  struct Endpoint {
    const Node* node = nullptr;
    int32_t field = -1;
    bool operator==(const Endpoint&) const = default;
  };
  struct EndpointHash {
    size_t operator()(const Endpoint& e) const {
      return std::hash<const void*>()(e.node) * 31u + static_cast<size_t>(e.field);
    }
  };
  struct RouteTarget {
    Node* node = nullptr;
    int32_t field = -1;
    /// The cascade that last carried an event along this route.
    uint64_t lastCascade = 0;
  };
  /// Routes leaving one eventOut: a range of `targets`.
  struct RouteRange {
    uint32_t begin = 0, end = 0;
  };
  struct Event {
    Node* node = nullptr;
    int32_t field = -1;
    FieldValue value;
  };

  struct TimeSensor {
    Node* node = nullptr;
    bool active = false;
    bool paused = false;
    /// startTime not yet acted on (set at load, by set_startTime or set_enabled TRUE).
    bool pendingStart = true;
    double start = 0.0;
    double pausedAt = 0.0;
    double pausedTotal = 0.0;
    int64_t cycle = 0;
    // Field indices.
    int32_t cycleInterval, enabled, loop, startTime, stopTime, pauseTime, resumeTime;
    int32_t cycleTime, fraction, isActive, time, elapsedTime, isPaused;
  };

  struct EnvironmentState {
    bool inside = false;
    glm::vec3 position{0.0f};
    glm::quat orientation{1.0f, 0.0f, 0.0f, 0.0f};
  };

  /// A pointing sensor grabbed by a button press, with what the drag started from.
  struct Grab {
    Node* node = nullptr;
    EventKind kind = EventKind::other;
    glm::mat4 worldToLocal{1.0f};
    glm::vec3 startPoint{0.0f};  ///< the hit, in the sensor's frame
    bool disk = false;           ///< CylinderSensor: rotating as a disk
    float lastAngle = 0.0f;      ///< CylinderSensor: the pointer's angle about the axis
    float angle = 0.0f;          ///< CylinderSensor: the rotation so far, offset included
    FieldValue last;             ///< the last translation/rotation sent (for autoOffset)
    bool moved = false;
  };

  Impl(Scene& s, Diagnostics& d) : scene(s), diagnostics(d) {}

  // events.cpp
  void collect(Scene& from, std::vector<const Scene*>& scenesSeen);
  void collectNode(Node* node, int depth);
  void adopt(const FieldValue& value);
  void buildRoutes();
  EventKind kindOf(const Node& node);
  void beginCascade() { ++cascade; }
  void drain();
  void deliver(Node* node, int32_t field, const FieldValue& value);
  void emit(Node* node, int32_t field, const FieldValue& value, bool store = true);
  void emitNamed(Node* node, std::string_view field, const FieldValue& value);
  void store(Node* node, int32_t field, const FieldValue& value);
  /// The node a name gives (see EventRuntime::sendEvent), or null with the reason in `why`.
  Node* findNode(std::string_view name, std::string& why) const;

  // event_nodes.cpp
  /// False when the node refuses the value (a running TimeSensor's startTime).
  bool accepts(Node* node, EventKind kind, int32_t field, const FieldValue& value);
  void react(Node* node, EventKind kind, int32_t field, const FieldValue& value);
  TimeSensor& timeSensor(Node* node);
  void tick(TimeSensor& sensor);
  void interpolate(Node* node, EventKind kind, float fraction);
  void sequence(Node* node, EventKind kind, int64_t index);
  void bind(Node* node, size_t stack, bool on);
  void observeEnvironment(const RenderList& list, const TraversalObservations& seen, int width,
                          int height);
  void observeLevels(const TraversalObservations& seen);

  // pointing.cpp
  void pointer(const PointerInput& input, const std::optional<PickHit>& hit,
               const TraversalObservations& seen);
  void drag(Grab& grab, glm::vec3 origin, glm::vec3 direction);
  void release(Grab& grab, bool stillOver);

  Scene& scene;
  Diagnostics& diagnostics;
  double now = 0.0;
  /// The time of the previous tick: TimeSensor runs that ended before it show nothing.
  double lastTick = 0.0;
  uint64_t cascade = 0;
  uint64_t delivered = 0;

  std::unordered_map<const NodeType*, EventKind> kinds;
  std::unordered_map<Endpoint, RouteRange, EndpointHash> routesFrom;
  std::vector<RouteTarget> targets;
  /// Body fields IS'd to eventOuts or exposedFields of PROTO instances: events leaving
  /// them leave the instance too.
  std::unordered_multimap<Endpoint, std::pair<Node*, int32_t>, EndpointHash> isOut;
  std::vector<Event> queue;
  size_t queueHead = 0;

  std::vector<TimeSensor> timeSensors;
  std::unordered_map<const Node*, size_t> timeSensorIndex;
  std::unordered_map<const Node*, int64_t> sequencerAt;
  std::array<std::vector<Node*>, bindableKinds> stacks;
  std::array<bool, bindableKinds> boundByEvent{};
  std::unordered_map<const Node*, EnvironmentState> environment;
  std::unordered_map<const Node*, int32_t> levels;

  std::vector<Grab> grabs;
  std::vector<Node*> over;
  bool buttonWasDown = false;

  /// The routes of the scene and its Inlines, until buildRoutes() indexes them.
  std::vector<Route> routes;
  /// Every node gathered: those reachable at load, and those events brought since.
  std::unordered_map<const Node*, bool> visited;
};

/// The index of field `name` in the node's type, or -1.
inline int32_t fieldIndex(const Node& node, std::string_view name) {
  return node.type().findExactField(name);
}

}  // namespace volscene
