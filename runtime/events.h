#pragma once

// The VRML97 event model (ISO/IEC 14772-1 §4.10-4.12) as a runtime: cascades of events
// along ROUTEs, into and out of PROTO instances, and the nodes that run (TimeSensor,
// interpolators, X3D event utilities, environmental and pointing sensors, bindable
// stacks). Node values live in the scene's nodes; the runtime sets them and bumps
// Node::revision.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "nodes/scene.h"
#include "parser/diagnostics.h"
#include "runtime/render_list.h"
#include "runtime/traversal.h"

namespace volscene {

/// The pointing device in world space: a ray from the viewer through the pointer, and
/// whether its button is down.
struct PointerInput {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};
  bool buttonDown = false;
};

/// Where a ray meets the nearest surface of a frame.
struct SurfaceHit {
  /// Index into RenderList::surfaces.
  size_t surface = 0;
  /// The ray parameter: the hit is origin + t * direction.
  float t = 0.0f;
  glm::vec3 point{0.0f};
  glm::vec3 normal{0.0f};
};

/// The nearest triangle surface of `list` along the ray, as the pointing sensors pick.
std::optional<SurfaceHit> pickSurface(const RenderList& list, glm::vec3 origin,
                                      glm::vec3 direction);

/// A field's value read from a node, or why it could not be read.
struct FieldRead {
  FieldValue value;
  FieldType type = FieldType::SFBool;
  std::string error;
  bool ok() const { return error.empty(); }
};

/// Runs the events of one scene. World time starts at the time given to the constructor
/// (0 for a world just loaded); TimeSensor startTime and stopTime are read on that clock.
/// Each timestamp's events form one cascade in which every ROUTE carries at most one
/// event, so loops of routes end.
class EventRuntime {
 public:
  /// Binds the first Viewpoint, NavigationInfo, Background and Fog in file order and
  /// evaluates the TimeSensors at `time`: the world's initialization. Warns once per
  /// world that Script nodes are not run.
  EventRuntime(Scene& scene, Diagnostics& diagnostics, double time = 0.0);
  ~EventRuntime();
  EventRuntime(const EventRuntime&) = delete;
  EventRuntime& operator=(const EventRuntime&) = delete;

  /// The time of the latest cascade.
  double now() const;
  /// Runs the cascade of timestamp `time`: TimeSensors first, then what their events
  /// cause. Time only moves forward; an earlier time is an error (message returned).
  std::string setTime(double time);

  /// Sends `value` to field `field` (an eventIn or exposedField, "set_x" or "x") of the
  /// node DEF'd as `nodeName`, and runs the cascade it causes. Empty on success, else a
  /// message naming the node, field, and what is wrong (unknown name, a field or eventOut,
  /// a value of another type).
  std::string sendEvent(std::string_view nodeName, std::string_view field, const FieldValue& value);
  std::string sendEvent(Node& node, std::string_view field, const FieldValue& value);
  /// The current value of a field, exposedField or eventOut (its last event) of the node
  /// DEF'd as `nodeName`.
  FieldRead readField(std::string_view nodeName, std::string_view field) const;

  /// Fills the options' bound* members with the nodes that events have bound.
  void applyBindings(TraversalOptions& options) const;
  /// The node on top of a bindable stack ("Viewpoint", "NavigationInfo", "Background",
  /// "Fog"), or null when the stack is empty.
  const Node* bound(std::string_view bindableType) const;

  /// Reacts to what one frame's traversal saw: ProximitySensor enter/exit, position and
  /// orientation; VisibilitySensor against the camera's frustum for a width x height
  /// image; LOD and VolumeLOD level_changed when the shown level changes.
  void observeFrame(const RenderList& list, const TraversalObservations& seen, int width,
                    int height);
  /// Drives the pointing sensors (TouchSensor, PlaneSensor, CylinderSensor, SphereSensor)
  /// from the pointer, picking the surfaces of the frame `list` that `seen` describes.
  void pointer(const PointerInput& input, const RenderList& list,
               const TraversalObservations& seen);
  /// True while a pointing sensor is dragged (VolumeLOD's interactionLevel applies).
  bool sensorActive() const;

  /// Events delivered to nodes since construction.
  uint64_t eventCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace volscene
