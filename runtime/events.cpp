#include "runtime/events.h"

#include <algorithm>

#include "runtime/events_internal.h"

namespace volscene {
namespace {

bool acceptsInput(FieldAccess access) {
  return access == FieldAccess::eventIn || access == FieldAccess::exposedField;
}
bool emitsOutput(FieldAccess access) {
  return access == FieldAccess::eventOut || access == FieldAccess::exposedField;
}

std::string quoted(std::string_view text) {
  return "\"" + std::string(text) + "\"";
}

std::string describe(const Node& node) {
  return node.type().name + (node.name().empty() ? "" : " " + quoted(node.name()));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Gathering the scene

EventKind EventRuntime::Impl::kindOf(const Node& node) {
  auto [it, inserted] = kinds.try_emplace(&node.type(), EventKind::other);
  if (!inserted) return it->second;
  static const std::unordered_map<std::string_view, EventKind> byName = {
      {"TimeSensor", EventKind::timeSensor},
      {"ScalarInterpolator", EventKind::scalarInterpolator},
      {"PositionInterpolator", EventKind::positionInterpolator},
      {"PositionInterpolator2D", EventKind::position2DInterpolator},
      {"ColorInterpolator", EventKind::colorInterpolator},
      {"OrientationInterpolator", EventKind::orientationInterpolator},
      {"CoordinateInterpolator", EventKind::coordinateInterpolator},
      {"CoordinateInterpolator2D", EventKind::coordinate2DInterpolator},
      {"NormalInterpolator", EventKind::normalInterpolator},
      {"BooleanSequencer", EventKind::booleanSequencer},
      {"IntegerSequencer", EventKind::integerSequencer},
      {"BooleanToggle", EventKind::booleanToggle},
      {"BooleanTrigger", EventKind::booleanTrigger},
      {"BooleanFilter", EventKind::booleanFilter},
      {"IntegerTrigger", EventKind::integerTrigger},
      {"TimeTrigger", EventKind::timeTrigger},
      {"Viewpoint", EventKind::viewpoint},
      {"NavigationInfo", EventKind::navigationInfo},
      {"Background", EventKind::background},
      {"Fog", EventKind::fog},
      {"ProximitySensor", EventKind::proximitySensor},
      {"VisibilitySensor", EventKind::visibilitySensor},
      {"TouchSensor", EventKind::touchSensor},
      {"PlaneSensor", EventKind::planeSensor},
      {"CylinderSensor", EventKind::cylinderSensor},
      {"SphereSensor", EventKind::sphereSensor},
      {"Script", EventKind::script},
  };
  // PROTO interfaces may share a built-in's name only by declaring it; they forward.
  if (node.type().origin != NodeOrigin::proto) {
    auto found = byName.find(node.type().name);
    if (found != byName.end()) it->second = found->second;
  }
  return it->second;
}

void EventRuntime::Impl::collect(Scene& from, std::vector<const Scene*>& scenesSeen) {
  if (std::find(scenesSeen.begin(), scenesSeen.end(), &from) != scenesSeen.end()) return;
  scenesSeen.push_back(&from);
  routes.insert(routes.end(), from.routes.begin(), from.routes.end());
  for (Node* node : from.rootNodes) collectNode(node, 0);
  for (auto& [inlineNode, inlined] : from.inlineScenes)
    if (inlined) collect(*inlined, scenesSeen);
}

// Every node reachable through node fields and PROTO bodies, once: TimeSensors tick,
// PROTO instances forward, Scripts get their warning.
void EventRuntime::Impl::collectNode(Node* node, int depth) {
  if (!node || depth > 1024 || !visited.emplace(node, true).second) return;
  switch (kindOf(*node)) {
    case EventKind::timeSensor:
      timeSensor(node);
      break;
    case EventKind::script:
      diagnostics.warnOnce("script-not-run", node->location(),
                           "Script nodes are not run: their events go nowhere");
      break;
    default:
      break;
  }
  for (const IsBinding& b : node->isBindings) {
    const FieldAccess outer = node->type().fields[static_cast<size_t>(b.protoField)].access;
    const FieldAccess inner = b.node->type().fields[static_cast<size_t>(b.field)].access;
    if (emitsOutput(outer) && emitsOutput(inner))
      isOut.emplace(Endpoint{b.node, b.field}, std::pair{node, b.protoField});
  }
  for (Node* body : node->protoBody) collectNode(body, depth + 1);
  for (size_t i = 0; i < node->valueCount(); ++i) {
    const FieldValue& v = node->value(i);
    if (Node* const* one = std::get_if<Node*>(&v))
      collectNode(*one, depth + 1);
    else if (const auto* many = std::get_if<std::vector<Node*>>(&v))
      for (Node* child : *many) collectNode(child, depth + 1);
  }
}

// Nodes that events bring (addChildren, set_children, a node made at run time) run from
// now on: their TimeSensors tick, their PROTO instances forward, their Scripts warn.
void EventRuntime::Impl::adopt(const FieldValue& value) {
  if (Node* const* one = std::get_if<Node*>(&value))
    collectNode(*one, 0);
  else if (const auto* many = std::get_if<std::vector<Node*>>(&value))
    for (Node* node : *many) collectNode(node, 0);
}

// Routes grouped by their eventOut, so an event finds its routes with one lookup.
void EventRuntime::Impl::buildRoutes() {
  std::stable_sort(routes.begin(), routes.end(), [](const Route& a, const Route& b) {
    return a.fromNode != b.fromNode ? std::less<>()(a.fromNode, b.fromNode)
                                    : a.fromField < b.fromField;
  });
  targets.reserve(routes.size());
  for (const Route& r : routes) {
    if (!r.fromNode || !r.toNode) continue;
    auto& range = routesFrom[Endpoint{r.fromNode, r.fromField}];
    if (range.begin == range.end) range.begin = range.end = static_cast<uint32_t>(targets.size());
    // A route written twice is one route (VRML97 §4.10.2).
    bool repeated = false;
    for (uint32_t i = range.begin; i < range.end; ++i)
      repeated |= targets[i].node == r.toNode && targets[i].field == r.toField;
    if (repeated) continue;
    targets.push_back({r.toNode, r.toField, 0});
    range.end = static_cast<uint32_t>(targets.size());
  }
  routes.clear();
  routes.shrink_to_fit();
}

// ---------------------------------------------------------------------------------------
// Cascades

void EventRuntime::Impl::drain() {
  // Breadth first: events reach their targets in the order they were sent.
  while (queueHead < queue.size()) {
    Event event = std::move(queue[queueHead++]);
    deliver(event.node, event.field, event.value);
  }
  queue.clear();
  queueHead = 0;
}

void EventRuntime::Impl::store(Node* node, int32_t field, const FieldValue& value) {
  node->value(static_cast<size_t>(field)) = value;
  ++node->revision;
}

void EventRuntime::Impl::deliver(Node* node, int32_t field, const FieldValue& value) {
  ++delivered;
  adopt(value);
  const FieldDecl& decl = node->type().fields[static_cast<size_t>(field)];
  if (node->type().origin == NodeOrigin::proto) {
    // Into the body through IS; the body's own events come back out through isOut.
    bool forwarded = false;
    for (const IsBinding& b : node->isBindings)
      if (b.protoField == field) {
        forwarded = true;
        deliver(b.node, b.field, value);
      }
    if (!forwarded && decl.access == FieldAccess::exposedField) {
      store(node, field, value);
      emit(node, field, value, false);
    }
    return;
  }
  const EventKind kind = kindOf(*node);
  if (decl.access == FieldAccess::exposedField) {
    if (!accepts(node, kind, field, value)) return;
    store(node, field, value);
    emit(node, field, value, false);
    react(node, kind, field, value);
  } else if (decl.access == FieldAccess::eventIn) {
    react(node, kind, field, value);
  }
}

void EventRuntime::Impl::emit(Node* node, int32_t field, const FieldValue& value, bool keep) {
  if (keep) node->value(static_cast<size_t>(field)) = value;
  const Endpoint from{node, field};
  if (auto it = routesFrom.find(from); it != routesFrom.end()) {
    for (uint32_t i = it->second.begin; i < it->second.end; ++i) {
      RouteTarget& target = targets[i];
      if (target.lastCascade == cascade) continue;  // one event per route per timestamp
      target.lastCascade = cascade;
      queue.push_back({target.node, target.field, value});
    }
  }
  if (isOut.empty()) return;
  auto [begin, end] = isOut.equal_range(from);
  for (auto it = begin; it != end; ++it) emit(it->second.first, it->second.second, value, true);
}

void EventRuntime::Impl::emitNamed(Node* node, std::string_view name, const FieldValue& value) {
  const int32_t field = fieldIndex(*node, name);
  if (field >= 0 && holdsType(value, node->type().fields[static_cast<size_t>(field)].type))
    emit(node, field, value);
}

// A DEF name of the world (IMPORTed names among them: the parser puts them there), or
// Inline.exported(.exported…) through the EXPORTs of Inline worlds. An Inline's other names
// are not visible outside it (VRML97 §4.4.6, X3D §4.4.6).
Node* EventRuntime::Impl::findNode(std::string_view name, std::string& why) const {
  const Scene* in = &scene;
  std::string_view path = name;
  std::string_view inlineName;  // the Inline whose EXPORTs name the next part; empty at the top
  for (;;) {
    const size_t dot = path.find('.');
    const std::string_view part = path.substr(0, dot);
    Node* node = nullptr;
    if (inlineName.empty()) {
      auto it = in->namedNodes.find(part);
      if (it != in->namedNodes.end()) node = it->second;
    } else {
      for (const ExportStatement& e : in->exports)
        if (e.exportedName == part) {
          auto it = in->namedNodes.find(e.localName);
          if (it != in->namedNodes.end()) node = it->second;
        }
    }
    if (!node) {
      why = inlineName.empty()
                ? "no node is DEF'd as " + quoted(part)
                : "Inline " + quoted(inlineName) + " EXPORTs no node " + quoted(part);
      // Say where a name that is DEF'd only inside an Inline's world can be reached.
      if (in == &scene && inlineName.empty() && dot == std::string_view::npos)
        for (const auto& [inlineNode, inlined] : scene.inlineScenes) {
          if (!inlined || !inlined->namedNodes.count(part)) continue;
          why += " here; Inline " + quoted(inlineNode->name()) + "'s world DEFs one, seen " +
                 "outside it only through an EXPORT (as \"" + inlineNode->name() +
                 ".<exported name>\") or an IMPORT";
          break;
        }
      return nullptr;
    }
    if (dot == std::string_view::npos) return node;
    if (node->type().name != "Inline") {
      why = quoted(name.substr(0, static_cast<size_t>(part.data() + part.size() - name.data()))) +
            " is a " + node->type().name + ", not an Inline: " + quoted(name) + " names nothing";
      return nullptr;
    }
    auto loaded = in->inlineScenes.find(node);
    if (loaded == in->inlineScenes.end() || !loaded->second) {
      why = "Inline " + quoted(part) + " has no world loaded";
      return nullptr;
    }
    in = loaded->second;
    inlineName = part;
    path = path.substr(dot + 1);
  }
}

// ---------------------------------------------------------------------------------------
// The API

EventRuntime::EventRuntime(Scene& scene, Diagnostics& diagnostics, double time)
    : impl_(std::make_unique<Impl>(scene, diagnostics)) {
  Impl& s = *impl_;
  s.now = s.lastTick = time;
  std::vector<const Scene*> scenesSeen;
  s.collect(scene, scenesSeen);
  s.buildRoutes();
  // VRML97 §4.6.10: the first of each bindable type in file order is bound at load.
  s.beginCascade();
  const BindableNodes bindables = listBindables(scene);
  const std::vector<const Node*>* firsts[bindableKinds] = {
      &bindables.viewpoints, &bindables.navigationInfos, &bindables.backgrounds, &bindables.fogs};
  for (size_t k = 0; k < bindableKinds; ++k)
    if (!firsts[k]->empty()) s.bind(const_cast<Node*>(firsts[k]->front()), k, true);
  s.boundByEvent.fill(false);
  for (auto& sensor : s.timeSensors) s.tick(sensor);
  s.drain();
}

EventRuntime::~EventRuntime() = default;

double EventRuntime::now() const {
  return impl_->now;
}

std::string EventRuntime::setTime(double time) {
  Impl& s = *impl_;
  if (!(time >= s.now))
    return "world time cannot go back from " + std::to_string(s.now) + " to " +
           std::to_string(time);
  s.now = time;
  s.beginCascade();
  // Sensors added to the list while ticking (none today) are ticked next time.
  for (size_t i = 0, n = s.timeSensors.size(); i < n; ++i) s.tick(s.timeSensors[i]);
  s.drain();
  s.lastTick = time;
  return {};
}

std::string EventRuntime::sendEvent(std::string_view nodeName, std::string_view field,
                                    const FieldValue& value) {
  std::string why;
  Node* node = impl_->findNode(nodeName, why);
  if (!node) return why;
  return sendEvent(*node, field, value);
}

std::string EventRuntime::sendEvent(Node& node, std::string_view field, const FieldValue& value) {
  Impl& s = *impl_;
  const int32_t index = node.type().findField(field);
  if (index < 0) return describe(node) + " has no field " + quoted(field);
  const FieldDecl& decl = node.type().fields[static_cast<size_t>(index)];
  if (!acceptsInput(decl.access) ||
      (field.ends_with("_changed") && decl.access == FieldAccess::exposedField))
    return describe(node) + ": " + quoted(field) + " is " +
           (decl.access == FieldAccess::field ? "a field" : "an eventOut") +
           ", not an eventIn: it cannot receive events";
  if (!holdsType(value, decl.type))
    return describe(node) + ": " + quoted(field) + " expects a value of type " +
           std::string(fieldTypeName(decl.type));
  // Each event from outside starts a cascade of its own at the current time.
  s.beginCascade();
  s.deliver(&node, index, value);
  s.drain();
  return {};
}

FieldRead EventRuntime::readField(std::string_view nodeName, std::string_view field) const {
  FieldRead read;
  const Node* node = impl_->findNode(nodeName, read.error);
  if (!node) return read;
  const int32_t index = node->type().findField(field);
  if (index < 0) {
    read.error = describe(*node) + " has no field " + quoted(field);
    return read;
  }
  const FieldDecl& decl = node->type().fields[static_cast<size_t>(index)];
  if (decl.access == FieldAccess::eventIn) {
    read.error = describe(*node) + ": " + quoted(field) + " is an eventIn: it has no value to read";
    return read;
  }
  read.value = node->value(static_cast<size_t>(index));
  read.type = decl.type;
  return read;
}

void EventRuntime::applyBindings(TraversalOptions& options) const {
  const Impl& s = *impl_;
  const Node** slots[bindableKinds] = {&options.boundViewpoint, &options.boundNavigationInfo,
                                       &options.boundBackground, &options.boundFog};
  for (size_t k = 0; k < bindableKinds; ++k)
    if (s.boundByEvent[k]) *slots[k] = s.stacks[k].empty() ? nullptr : s.stacks[k].back();
}

const Node* EventRuntime::bound(std::string_view bindableType) const {
  constexpr std::string_view names[bindableKinds] = {"Viewpoint", "NavigationInfo", "Background",
                                                     "Fog"};
  for (size_t k = 0; k < bindableKinds; ++k)
    if (names[k] == bindableType)
      return impl_->stacks[k].empty() ? nullptr : impl_->stacks[k].back();
  return nullptr;
}

void EventRuntime::observeFrame(const RenderList& list, const TraversalObservations& seen,
                                int width, int height) {
  Impl& s = *impl_;
  s.beginCascade();
  s.observeEnvironment(list, seen, width, height);
  s.observeLevels(seen);
  s.drain();
}

void EventRuntime::pointer(const PointerInput& input, const std::optional<PickHit>& hit,
                           const TraversalObservations& seen) {
  impl_->pointer(input, hit, seen);
}

bool EventRuntime::sensorActive() const {
  return !impl_->grabs.empty();
}

uint64_t EventRuntime::eventCount() const {
  return impl_->delivered;
}

}  // namespace volscene
