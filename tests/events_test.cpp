// The event runtime through World: cascades, PROTO forwarding, TimeSensor timing, the
// interpolators against hand-worked values, sequencers and utilities, sensors, bindable
// stacks and level_changed. Worlds are written inline.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>

#include "nodes/registry.h"
#include "render/world.h"
#include "runtime/interpolate.h"

namespace volscene {
namespace {

constexpr float pi = 3.14159265f;

std::unique_ptr<World> parsed(const std::string& text) {
  auto world = World::parse(text, "events.wrl");
  EXPECT_TRUE(world->ok()) << world->diagnostics().str();
  return world;
}

std::string vrml(const std::string& body) {
  return "#VRML V2.0 utf8\n" + body;
}
std::string x3d(const std::string& body) {
  return "#X3D V3.3 utf8\nPROFILE Full\n" + body;
}

template <class T>
T read(const World& world, std::string_view node, std::string_view field) {
  FieldRead r = world.readField(node, field);
  EXPECT_TRUE(r.ok()) << r.error;
  const T* value = std::get_if<T>(&r.value);
  EXPECT_NE(value, nullptr) << node << "." << field << " holds another type";
  return value ? *value : T{};
}

void send(World& world, std::string_view node, std::string_view field, const FieldValue& value) {
  EXPECT_EQ(world.sendEvent(node, field, value), "") << node << "." << field;
}

void expectVec(glm::vec3 actual, glm::vec3 expected, float tolerance = 1e-5f) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// Two rotations are the same turn when their quaternions agree up to sign.
void expectSameTurn(const Rotation& actual, glm::vec3 axis, float angle) {
  glm::quat a = glm::angleAxis(actual.angle, glm::normalize(actual.axis));
  glm::quat b = glm::angleAxis(angle, glm::normalize(axis));
  EXPECT_NEAR(std::abs(glm::dot(a, b)), 1.0f, 1e-5f)
      << "axis " << actual.axis.x << " " << actual.axis.y << " " << actual.axis.z << " angle "
      << actual.angle;
}

// ---------------------------------------------------------------------------------------

TEST(EventsCascade, ExposedFieldSetsTheValueAndSendsChanged) {
  auto world = parsed(vrml(R"(DEF A Transform {} DEF B Transform {}
ROUTE A.translation_changed TO B.set_translation)"));
  send(*world, "A", "set_translation", glm::vec3(1, 2, 3));
  EXPECT_EQ(read<glm::vec3>(*world, "A", "translation"), glm::vec3(1, 2, 3));
  EXPECT_EQ(read<glm::vec3>(*world, "B", "translation"), glm::vec3(1, 2, 3));
  EXPECT_GT(world->scene().namedNodes.at("B")->revision, 0u);
}

TEST(EventsCascade, ALoopOfRoutesCarriesOneEventPerRoutePerTimestamp) {
  auto world = parsed(vrml(R"(DEF A Transform {} DEF B Transform {} DEF C Transform {}
ROUTE A.translation_changed TO B.set_translation
ROUTE B.translation_changed TO C.set_translation
ROUTE C.translation_changed TO A.set_translation)"));
  const uint64_t before = world->events().eventCount();
  send(*world, "A", "translation", glm::vec3(1, 0, 0));
  // A, B, C, and A once more through C -> A; then A -> B has carried its event.
  EXPECT_EQ(world->events().eventCount() - before, 4u);
  EXPECT_EQ(read<glm::vec3>(*world, "C", "translation"), glm::vec3(1, 0, 0));
  // A new cascade may use every route again.
  send(*world, "B", "set_translation", glm::vec3(2, 0, 0));
  EXPECT_EQ(read<glm::vec3>(*world, "A", "translation"), glm::vec3(2, 0, 0));
  EXPECT_EQ(world->events().eventCount() - before, 8u);
}

TEST(EventsCascade, FanOutReachesEveryTargetAndFanInKeepsTheOrderSent) {
  auto world = parsed(x3d(R"(DEF F BooleanFilter {} DEF G BooleanFilter {}
DEF T1 BooleanToggle {} DEF T2 BooleanToggle {}
ROUTE F.inputTrue TO T1.set_boolean
ROUTE F.inputTrue TO T2.set_boolean
ROUTE F.inputTrue TO G.set_boolean
ROUTE F.inputNegate TO G.set_boolean)"));
  send(*world, "F", "set_boolean", true);
  EXPECT_TRUE(read<bool>(*world, "T1", "toggle"));
  EXPECT_TRUE(read<bool>(*world, "T2", "toggle"));
  // G saw TRUE (inputTrue was sent first) and then FALSE.
  EXPECT_TRUE(read<bool>(*world, "G", "inputTrue"));
  EXPECT_FALSE(read<bool>(*world, "G", "inputFalse"));
  EXPECT_TRUE(read<bool>(*world, "G", "inputNegate"));
}

TEST(EventsCascade, EventsCarryTheTimestampOfTheirCascade) {
  auto world = parsed(x3d(R"(DEF Trigger TimeTrigger {} DEF Clock TimeSensor { startTime -1 }
ROUTE Trigger.triggerTime TO Clock.set_startTime)"));
  ASSERT_EQ(world->setTime(2.5), "");
  send(*world, "Trigger", "set_boolean", true);
  EXPECT_EQ(read<double>(*world, "Trigger", "triggerTime"), 2.5);
  EXPECT_EQ(read<double>(*world, "Clock", "startTime"), 2.5);
  ASSERT_EQ(world->setTime(2.75), "");
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.25f);
  EXPECT_NE(world->setTime(1.0), "");  // time does not go back
}

TEST(EventsCascade, GroupsAddAndRemoveChildren) {
  auto world = parsed(vrml(R"(DEF G Group {} DEF Box Shape { geometry Box {} })"));
  Node* box = world->scene().namedNodes.at("Box");
  send(*world, "G", "addChildren", std::vector<Node*>{box});
  EXPECT_EQ(read<std::vector<Node*>>(*world, "G", "children").size(), 1u);
  send(*world, "G", "removeChildren", std::vector<Node*>{box});
  EXPECT_TRUE(read<std::vector<Node*>>(*world, "G", "children").empty());
}

TEST(EventsCascade, NodesAddedAtRunTimeTakePartInEvents) {
  auto world = parsed(vrml(R"(Viewpoint { position 0 0 10 } DEF G Group {} DEF Spare Group {})"));
  Scene& scene = world->scene();
  auto make = [&](std::string_view type) {
    return scene.createNode(NodeRegistry::builtin().find(type), {});
  };
  auto set = [](Node* node, std::string_view field, const FieldValue& value) {
    node->value(static_cast<size_t>(node->type().findField(field))) = value;
  };
  Node* clock = make("TimeSensor");
  set(clock, "loop", true);
  set(clock, "cycleInterval", 2.0);
  Node* touch = make("TouchSensor");
  Node* shape = make("Shape");
  set(shape, "geometry", make("Box"));
  Node* group = make("Group");
  set(group, "children", std::vector<Node*>{touch, shape});
  send(*world, "G", "addChildren", std::vector<Node*>{clock});
  send(*world, "Spare", "set_children", std::vector<Node*>{group});
  // The added TimeSensor ticks: running since startTime 0, a quarter through its cycle.
  ASSERT_EQ(world->setTime(0.5), "");
  ASSERT_NE(clock->find<float>("fraction_changed"), nullptr);
  EXPECT_FLOAT_EQ(*clock->find<float>("fraction_changed"), 0.25f);
  EXPECT_TRUE(*clock->find<bool>("isActive"));
  // The added TouchSensor is found over its sibling Box and clicked.
  world->renderList({});
  world->pointer({glm::vec3(0, 0, 10), glm::vec3(0, 0, -1), false});
  EXPECT_TRUE(*touch->find<bool>("isOver"));
  world->pointer({glm::vec3(0, 0, 10), glm::vec3(0, 0, -1), true});
  world->pointer({glm::vec3(0, 0, 10), glm::vec3(0, 0, -1), false});
  EXPECT_EQ(*touch->find<double>("touchTime"), 0.5);
}

TEST(EventsApi, BadEventsAreClearErrors) {
  auto world = parsed(vrml(R"(DEF T Transform {} DEF Clock TimeSensor {})"));
  EXPECT_EQ(world->sendEvent("Nope", "translation", glm::vec3(0)), "no node is DEF'd as \"Nope\"");
  EXPECT_EQ(world->sendEvent("T", "scal", glm::vec3(0)), "Transform \"T\" has no field \"scal\"");
  EXPECT_EQ(world->sendEvent("T", "bboxCenter", glm::vec3(0)),
            "Transform \"T\": \"bboxCenter\" is a field, not an eventIn: it cannot receive events");
  EXPECT_EQ(world->sendEvent("Clock", "fraction_changed", 0.5f),
            "TimeSensor \"Clock\": \"fraction_changed\" is an eventOut, not an eventIn: it cannot "
            "receive events");
  EXPECT_EQ(world->sendEvent("T", "set_translation", 1.0f),
            "Transform \"T\": \"set_translation\" expects a value of type SFVec3f");
  EXPECT_EQ(world->readField("T", "addChildren").error,
            "Transform \"T\": \"addChildren\" is an eventIn: it has no value to read");
  EXPECT_EQ(world->readField("T", "scale").type, FieldType::SFVec3f);
}

TEST(EventsApi, ScriptsAreNotRunAndSayItOnce) {
  auto world = World::parse(vrml(R"(DEF S1 Script { eventIn SFBool go } DEF S2 Script {}
DEF T BooleanFilter {})"),
                            "events.wrl");
  size_t warnings = 0;
  for (const Diagnostic& d : world->diagnostics().all())
    warnings += d.message.find("Script nodes are not run") != std::string::npos;
  EXPECT_EQ(warnings, 1u);
  EXPECT_EQ(world->sendEvent("S1", "go", true), "");
}

// ---------------------------------------------------------------------------------------

TEST(EventsProto, IsForwardsEventsInAndOutOfInstancesAndRunsTheirRoutes) {
  auto world = parsed(vrml(R"(
PROTO Mover [ exposedField SFVec3f where 0 0 0 eventIn SFFloat set_f eventOut SFVec3f moved ] {
  Group { children [
    DEF T Transform { translation IS where }
    DEF P PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 10 0 0 ]
                                 set_fraction IS set_f value_changed IS moved }
  ] }
  ROUTE P.value_changed TO T.set_translation
}
PROTO Outer [ eventIn SFFloat go eventOut SFVec3f result ] {
  Mover { set_f IS go moved IS result }
}
DEF M Mover {}
DEF O Outer {}
DEF Out Transform {}
DEF Out2 Transform {}
ROUTE M.moved TO Out.set_translation
ROUTE O.result TO Out2.set_translation)"));
  send(*world, "M", "set_f", 0.5f);
  EXPECT_EQ(read<glm::vec3>(*world, "Out", "translation"), glm::vec3(5, 0, 0));
  // The body's route moved T, whose translation IS `where`: the instance's value follows.
  EXPECT_EQ(read<glm::vec3>(*world, "M", "where"), glm::vec3(5, 0, 0));
  send(*world, "O", "go", 0.25f);
  EXPECT_EQ(read<glm::vec3>(*world, "Out2", "translation"), glm::vec3(2.5f, 0, 0));
  // Into an exposedField: the body's Transform, which renders, moves.
  send(*world, "M", "set_where", glm::vec3(0, 7, 0));
  const Node* group = renderedNode(world->scene().namedNodes.at("M"));
  const Node* transform = group->get<std::vector<Node*>>("children").at(0);
  EXPECT_EQ(transform->get<glm::vec3>("translation"), glm::vec3(0, 7, 0));
  EXPECT_EQ(read<glm::vec3>(*world, "M", "where"), glm::vec3(0, 7, 0));
}

// ---------------------------------------------------------------------------------------

TEST(EventsTimeSensor, RunsOneCycleWithoutLoop) {
  auto world = parsed(vrml("DEF Clock TimeSensor { cycleInterval 2 }"));
  EXPECT_TRUE(read<bool>(*world, "Clock", "isActive"));
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.0f);
  world->setTime(0.5);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.25f);
  EXPECT_EQ(read<double>(*world, "Clock", "time"), 0.5);
  world->setTime(1.5);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.75f);
  // Past the cycle's end the last fraction is 1 and the sensor stops.
  world->setTime(2.5);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 1.0f);
  EXPECT_FALSE(read<bool>(*world, "Clock", "isActive"));
}

TEST(EventsTimeSensor, LoopsWithCycleTimeAtEachCycle) {
  auto world = parsed(vrml("DEF Clock TimeSensor { cycleInterval 2 loop TRUE }"));
  EXPECT_EQ(read<double>(*world, "Clock", "cycleTime"), 0.0);
  world->setTime(3.0);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.5f);
  EXPECT_EQ(read<double>(*world, "Clock", "cycleTime"), 3.0);
  // At a whole number of cycles the fraction is 1, not 0 (VRML97 §6.50), as the next
  // cycle begins.
  world->setTime(4.0);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 1.0f);
  EXPECT_EQ(read<double>(*world, "Clock", "cycleTime"), 4.0);
  world->setTime(4.5);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.25f);
  EXPECT_EQ(read<double>(*world, "Clock", "cycleTime"), 4.0);
  EXPECT_TRUE(read<bool>(*world, "Clock", "isActive"));
}

TEST(EventsTimeSensor, StopTimeAtOrBeforeStartTimeIsIgnored) {
  auto world = parsed(vrml(R"(DEF Ignored TimeSensor { loop TRUE startTime 1 stopTime 0.5 }
DEF Stops TimeSensor { loop TRUE startTime 1 stopTime 2.5 })"));
  world->setTime(0.5);
  EXPECT_FALSE(read<bool>(*world, "Ignored", "isActive"));  // before its startTime
  world->setTime(1.25);
  EXPECT_FLOAT_EQ(read<float>(*world, "Ignored", "fraction_changed"), 0.25f);
  EXPECT_FLOAT_EQ(read<float>(*world, "Stops", "fraction_changed"), 0.25f);
  world->setTime(3.0);
  EXPECT_TRUE(read<bool>(*world, "Ignored", "isActive"));
  EXPECT_FALSE(read<bool>(*world, "Stops", "isActive"));
  // The last fraction is the one at stopTime.
  EXPECT_FLOAT_EQ(read<float>(*world, "Stops", "fraction_changed"), 0.5f);
  world->setTime(10.5);
  EXPECT_FLOAT_EQ(read<float>(*world, "Ignored", "fraction_changed"), 0.5f);
  // A running sensor ignores set_startTime, and set_stopTime before its start.
  send(*world, "Ignored", "set_startTime", 5.0);
  send(*world, "Ignored", "set_stopTime", 0.75);
  EXPECT_EQ(read<double>(*world, "Ignored", "startTime"), 1.0);
  EXPECT_EQ(read<double>(*world, "Ignored", "stopTime"), 0.5);
  send(*world, "Ignored", "set_stopTime", 11.0);
  world->setTime(11.5);
  EXPECT_FALSE(read<bool>(*world, "Ignored", "isActive"));
}

TEST(EventsTimeSensor, APausedSensorResumesWhereItStopped) {
  auto world = parsed(x3d("DEF Clock TimeSensor { cycleInterval 10 }"));
  world->setTime(1.0);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.1f);
  send(*world, "Clock", "pauseTime", 2.0);
  world->setTime(3.0);
  EXPECT_TRUE(read<bool>(*world, "Clock", "isPaused"));
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.2f);
  world->setTime(4.0);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.2f);
  send(*world, "Clock", "resumeTime", 5.0);
  world->setTime(6.0);
  EXPECT_FALSE(read<bool>(*world, "Clock", "isPaused"));
  // Three seconds were paused: 6 - 3 = 3 seconds have run.
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.3f);
  EXPECT_DOUBLE_EQ(read<double>(*world, "Clock", "elapsedTime"), 3.0);
  world->setTime(13.0);
  EXPECT_FALSE(read<bool>(*world, "Clock", "isActive"));
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 1.0f);
}

TEST(EventsTimeSensor, DisablingStopsItAndARunBeforeLoadShowsNothing) {
  auto world = parsed(vrml(R"(DEF Clock TimeSensor { loop TRUE }
DEF Old TimeSensor { startTime -5 cycleInterval 1 })"));
  EXPECT_FALSE(read<bool>(*world, "Old", "isActive"));
  EXPECT_FLOAT_EQ(read<float>(*world, "Old", "fraction_changed"), 0.0f);
  world->setTime(0.25);
  send(*world, "Clock", "enabled", false);
  EXPECT_FALSE(read<bool>(*world, "Clock", "isActive"));
  world->setTime(0.5);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.25f);
}

// ---------------------------------------------------------------------------------------

TEST(EventsInterpolator, ScalarHoldsTheEndsAndJumpsAtRepeatedKeys) {
  auto world =
      parsed(vrml("DEF S ScalarInterpolator { key [ 0 0.5 0.5 1 ] keyValue [ 0 1 5 6 ] }"));
  auto at = [&](float f) {
    send(*world, "S", "set_fraction", f);
    return read<float>(*world, "S", "value_changed");
  };
  EXPECT_FLOAT_EQ(at(0.25f), 0.5f);
  EXPECT_FLOAT_EQ(at(0.5f), 5.0f);  // the later value of the repeated key
  EXPECT_FLOAT_EQ(at(0.75f), 5.5f);
  EXPECT_FLOAT_EQ(at(-1.0f), 0.0f);
  EXPECT_FLOAT_EQ(at(2.0f), 6.0f);
}

TEST(EventsInterpolator, PositionColorAnd2DAreLinear) {
  auto world = parsed(x3d(R"(DEF P PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 2 4 6 ] }
DEF C ColorInterpolator { key [ 0 1 ] keyValue [ 1 0 0, 0 0 1 ] }
DEF P2 PositionInterpolator2D { key [ 0 0.5 ] keyValue [ 0 0, 1 2 ] }
DEF C2 CoordinateInterpolator2D { key [ 0 1 ] keyValue [ 0 0, 4 4, 2 0, 0 8 ] })"));
  for (const char* node : {"P", "C", "P2", "C2"}) send(*world, node, "set_fraction", 0.25f);
  expectVec(read<glm::vec3>(*world, "P", "value_changed"), glm::vec3(0.5f, 1.0f, 1.5f));
  // RGB, not HSV: halfway from red to blue is (0.75, 0, 0.25) at a quarter.
  expectVec(read<glm::vec3>(*world, "C", "value_changed"), glm::vec3(0.75f, 0.0f, 0.25f));
  EXPECT_EQ(read<glm::vec2>(*world, "P2", "value_changed"), glm::vec2(0.5f, 1.0f));
  EXPECT_EQ(read<std::vector<glm::vec2>>(*world, "C2", "value_changed"),
            (std::vector<glm::vec2>{{0.5f, 0.0f}, {3.0f, 5.0f}}));
}

TEST(EventsInterpolator, CoordinateAndNormalInterpolateEachValue) {
  auto world = parsed(
      vrml(R"(DEF C CoordinateInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 1 1, 2 0 0, 3 3 3 ] }
DEF N NormalInterpolator { key [ 0 1 ] keyValue [ 1 0 0, 0 0 2 ] })"));
  send(*world, "C", "set_fraction", 0.5f);
  send(*world, "N", "set_fraction", 0.5f);
  auto points = read<std::vector<glm::vec3>>(*world, "C", "value_changed");
  ASSERT_EQ(points.size(), 2u);
  expectVec(points[0], glm::vec3(1, 0, 0));
  expectVec(points[1], glm::vec3(2, 2, 2));
  // Along the great circle: 45 degrees between x and z, of unit length.
  auto normals = read<std::vector<glm::vec3>>(*world, "N", "value_changed");
  ASSERT_EQ(normals.size(), 1u);
  expectVec(normals[0], glm::vec3(std::sqrt(0.5f), 0.0f, std::sqrt(0.5f)));
  send(*world, "N", "set_fraction", 1.0f / 3.0f);
  normals = read<std::vector<glm::vec3>>(*world, "N", "value_changed");
  expectVec(normals[0], glm::vec3(std::cos(pi / 6), 0.0f, std::sin(pi / 6)));
}

TEST(EventsInterpolator, OrientationSlerpsAlongTheShorterArc) {
  auto world = parsed(vrml(
      R"(DEF Quarter OrientationInterpolator { key [ 0 1 ] keyValue [ 0 1 0 0, 0 1 0 1.5707963 ] }
DEF Short OrientationInterpolator { key [ 0 1 ] keyValue [ 0 1 0 0, 0 1 0 4.712389 ] }
DEF Axes OrientationInterpolator { key [ 0 1 ] keyValue [ 1 0 0 1.5707963, 0 1 0 1.5707963 ] })"));
  for (const char* node : {"Quarter", "Short", "Axes"}) send(*world, node, "set_fraction", 0.5f);
  const Rotation quarter = read<Rotation>(*world, "Quarter", "value_changed");
  expectVec(quarter.axis, glm::vec3(0, 1, 0));
  EXPECT_NEAR(quarter.angle, pi / 4, 1e-5f);
  // 270 degrees about +y is 90 about -y: halfway is 45 degrees about -y, not 135 about +y.
  const Rotation shorter = read<Rotation>(*world, "Short", "value_changed");
  EXPECT_NEAR(shorter.angle, pi / 4, 1e-5f);
  expectVec(shorter.axis, glm::vec3(0, -1, 0));
  // Between 90 about x and 90 about y: the slerp midpoint is the normalised sum of the
  // quaternions, (s, s, 0, c) / |..| with s = c = sin 45.
  const float s = std::sin(pi / 4);
  glm::quat mid = glm::normalize(glm::quat(2 * s, s, s, 0));
  expectSameTurn(read<Rotation>(*world, "Axes", "value_changed"), glm::axis(mid), glm::angle(mid));
}

TEST(EventsInterpolator, KeySpansOfUnevenKeyLists) {
  const std::vector<float> key{0.0f, 1.0f, 3.0f};
  EXPECT_FALSE(findKeySpan(key, 0, 0.5f));
  auto span = findKeySpan(key, 3, 2.0f);
  ASSERT_TRUE(span);
  EXPECT_EQ(span->index, 1u);
  EXPECT_FLOAT_EQ(span->weight, 0.5f);
  // Fewer values than keys: the keys without one are not used.
  span = findKeySpan(key, 2, 2.0f);
  EXPECT_EQ(span->index, 1u);
  EXPECT_FLOAT_EQ(span->weight, 0.0f);
}

// ---------------------------------------------------------------------------------------

TEST(EventsSequencer, SequencersStepThroughTheirKeys) {
  auto world = parsed(x3d(R"(DEF I IntegerSequencer { key [ 0 0.5 1 ] keyValue [ 1 2 3 ] }
DEF B BooleanSequencer { key [ 0 0.5 ] keyValue [ FALSE TRUE ] })"));
  auto at = [&](float f) {
    send(*world, "I", "set_fraction", f);
    return read<int32_t>(*world, "I", "value_changed");
  };
  EXPECT_EQ(at(0.2f), 1);
  EXPECT_EQ(at(0.6f), 2);
  EXPECT_EQ(at(1.0f), 3);
  EXPECT_EQ(at(-3.0f), 1);
  send(*world, "I", "next", true);
  EXPECT_EQ(read<int32_t>(*world, "I", "value_changed"), 2);
  send(*world, "I", "previous", true);
  send(*world, "I", "previous", true);
  EXPECT_EQ(read<int32_t>(*world, "I", "value_changed"), 3);  // wraps round
  send(*world, "B", "set_fraction", 0.7f);
  EXPECT_TRUE(read<bool>(*world, "B", "value_changed"));
  // The same index again sends nothing.
  const uint64_t before = world->events().eventCount();
  send(*world, "B", "set_fraction", 0.8f);
  EXPECT_EQ(world->events().eventCount() - before, 1u);
}

TEST(EventsSequencer, BooleanAndIntegerUtilities) {
  auto world = parsed(x3d(R"(DEF Toggle BooleanToggle {} DEF Filter BooleanFilter {}
DEF Trigger BooleanTrigger {} DEF Key IntegerTrigger { integerKey 7 })"));
  send(*world, "Toggle", "set_boolean", true);
  EXPECT_TRUE(read<bool>(*world, "Toggle", "toggle"));
  send(*world, "Toggle", "set_boolean", false);  // only TRUE toggles
  EXPECT_TRUE(read<bool>(*world, "Toggle", "toggle"));
  send(*world, "Toggle", "set_boolean", true);
  EXPECT_FALSE(read<bool>(*world, "Toggle", "toggle"));
  send(*world, "Filter", "set_boolean", false);
  EXPECT_TRUE(read<bool>(*world, "Filter", "inputNegate"));
  EXPECT_FALSE(read<bool>(*world, "Filter", "inputFalse"));
  send(*world, "Trigger", "set_triggerTime", 1.0);
  EXPECT_TRUE(read<bool>(*world, "Trigger", "triggerTrue"));
  send(*world, "Key", "set_boolean", true);
  EXPECT_EQ(read<int32_t>(*world, "Key", "triggerValue"), 7);
}

// ---------------------------------------------------------------------------------------

TEST(EventsWorld, ATimeSensorMovesABoxThroughAnInterpolator) {
  auto world = parsed(vrml(R"(DEF Clock TimeSensor { cycleInterval 1 }
DEF Path PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 4 2 0 ] }
DEF Mover Transform { children Shape { geometry Box {} } }
ROUTE Clock.fraction_changed TO Path.set_fraction
ROUTE Path.value_changed TO Mover.set_translation)"));
  auto translation = [&] {
    RenderList list = world->renderList({});
    EXPECT_EQ(list.surfaces.size(), 1u);
    return list.surfaces.empty() ? glm::vec3(NAN) : glm::vec3(list.surfaces[0].modelMatrix[3]);
  };
  expectVec(translation(), glm::vec3(0, 0, 0));
  ASSERT_EQ(world->setTime(0.5), "");
  expectVec(translation(), glm::vec3(2, 1, 0));
  ASSERT_EQ(world->advanceTime(0.5), "");
  expectVec(translation(), glm::vec3(4, 2, 0));
}

TEST(EventsWorld, ChangedGeometryIsTessellatedAgain) {
  auto world = parsed(vrml(R"(Shape { geometry IndexedFaceSet {
  coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } })"));
  auto widest = [&] {
    RenderList list = world->renderList({});
    float x = 0.0f;
    for (const glm::vec3& p : list.surfaces.at(0).mesh->positions) x = std::max(x, p.x);
    return x;
  };
  EXPECT_FLOAT_EQ(widest(), 1.0f);
  EXPECT_FLOAT_EQ(widest(), 1.0f);
  send(*world, "C", "set_point", std::vector<glm::vec3>{{0, 0, 0}, {3, 0, 0}, {0, 1, 0}});
  EXPECT_FLOAT_EQ(widest(), 3.0f);
}

// ---------------------------------------------------------------------------------------

TEST(EventsBindable, SetBindChangesTheRenderListsCamera) {
  auto world = parsed(vrml(R"(DEF Near Viewpoint { position 0 0 10 }
DEF Far Viewpoint { position 0 0 50 }
Transform { translation 0 5 0 children DEF High Viewpoint { position 0 0 0 } })"));
  EXPECT_TRUE(read<bool>(*world, "Near", "isBound"));
  EXPECT_FALSE(read<bool>(*world, "Far", "isBound"));
  EXPECT_EQ(world->renderList({}).camera.position, glm::vec3(0, 0, 10));
  world->setTime(1.0);
  send(*world, "Far", "set_bind", true);
  EXPECT_EQ(world->renderList({}).camera.position, glm::vec3(0, 0, 50));
  EXPECT_FALSE(read<bool>(*world, "Near", "isBound"));
  EXPECT_TRUE(read<bool>(*world, "Far", "isBound"));
  EXPECT_EQ(read<double>(*world, "Far", "bindTime"), 1.0);
  EXPECT_EQ(world->events().bound("Viewpoint"), world->scene().namedNodes.at("Far"));
  send(*world, "High", "set_bind", true);
  EXPECT_EQ(world->renderList({}).camera.position, glm::vec3(0, 5, 0));
  // Unbinding the top binds the one beneath it again.
  send(*world, "High", "set_bind", false);
  EXPECT_EQ(world->renderList({}).camera.position, glm::vec3(0, 0, 50));
  send(*world, "Far", "set_bind", false);
  EXPECT_EQ(world->renderList({}).camera.position, glm::vec3(0, 0, 10));
  EXPECT_TRUE(read<bool>(*world, "Near", "isBound"));
}

TEST(EventsBindable, BackgroundAndFogStacks) {
  auto world =
      parsed(vrml(R"(DEF Blue Background { skyColor 0 0 1 } DEF Red Background { skyColor 1 0 0 }
DEF Thin Fog { visibilityRange 100 } DEF Thick Fog { visibilityRange 5 })"));
  RenderList list = world->renderList({});
  EXPECT_EQ(list.background.skyColor.at(0), glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(list.fog.visibilityRange, 100.0f);
  send(*world, "Red", "set_bind", true);
  send(*world, "Thick", "set_bind", true);
  list = world->renderList({});
  EXPECT_EQ(list.background.skyColor.at(0), glm::vec3(1, 0, 0));
  EXPECT_FLOAT_EQ(list.fog.visibilityRange, 5.0f);
}

// ---------------------------------------------------------------------------------------

TEST(EventsSensors, ProximitySensorSeesTheViewerEnterAndLeave) {
  auto world = parsed(vrml(R"(DEF Near Viewpoint { position 1 2 10 }
DEF Far Viewpoint { position 0 0 100 }
Transform { translation 0 0 5 children DEF Box ProximitySensor { size 40 40 40 } })"));
  world->renderList({});
  EXPECT_TRUE(read<bool>(*world, "Box", "isActive"));
  EXPECT_EQ(read<double>(*world, "Box", "enterTime"), 0.0);
  // In the sensor's frame the viewer is 5 nearer.
  EXPECT_EQ(read<glm::vec3>(*world, "Box", "position_changed"), glm::vec3(1, 2, 5));
  EXPECT_NEAR(read<Rotation>(*world, "Box", "orientation_changed").angle, 0.0f, 1e-6f);
  world->setTime(2.0);
  send(*world, "Far", "set_bind", true);
  world->renderList({});
  EXPECT_FALSE(read<bool>(*world, "Box", "isActive"));
  EXPECT_EQ(read<double>(*world, "Box", "exitTime"), 2.0);
}

TEST(EventsSensors, VisibilitySensorFollowsTheFrustum) {
  auto world = parsed(vrml(R"(DEF Front Viewpoint { position 0 0 10 }
DEF Back Viewpoint { position 0 0 10 orientation 0 1 0 3.14159 }
DEF Seen VisibilitySensor { size 1 1 1 })"));
  world->renderList({}, 64, 64);
  EXPECT_TRUE(read<bool>(*world, "Seen", "isActive"));
  send(*world, "Back", "set_bind", true);
  world->renderList({}, 64, 64);
  EXPECT_FALSE(read<bool>(*world, "Seen", "isActive"));
}

TEST(EventsSensors, PlaneSensorDragsWithinItsLimitsAndKeepsTheOffset) {
  auto world = parsed(vrml(R"(Viewpoint { position 0 0 10 }
DEF Moved Transform {}
Group { children [
  DEF Drag PlaneSensor { minPosition 0 0 maxPosition 2 0 }
  Shape { geometry Box { size 2 2 0.1 } }
] }
ROUTE Drag.translation_changed TO Moved.set_translation)"));
  world->renderList({});
  auto ray = [](float x, float y, bool down) {
    return PointerInput{glm::vec3(x, y, 10), glm::vec3(0, 0, -1), down};
  };
  world->pointer(ray(0, 0, true));
  EXPECT_TRUE(read<bool>(*world, "Drag", "isActive"));
  world->pointer(ray(1, 0.5f, true));
  // y is held at 0 (min = max), x moves with the pointer over the plane z = 0.05.
  expectVec(read<glm::vec3>(*world, "Moved", "translation"), glm::vec3(1, 0, 0));
  world->pointer(ray(3, 0, true));
  expectVec(read<glm::vec3>(*world, "Drag", "translation_changed"), glm::vec3(2, 0, 0));
  expectVec(read<glm::vec3>(*world, "Drag", "trackPoint_changed"), glm::vec3(3, 0, 0.05f));
  world->pointer(ray(3, 0, false));
  EXPECT_FALSE(read<bool>(*world, "Drag", "isActive"));
  expectVec(read<glm::vec3>(*world, "Drag", "offset"), glm::vec3(2, 0, 0));
  // The next drag starts from the offset.
  world->pointer(ray(0, 0, true));
  world->pointer(ray(-1, 0, true));
  expectVec(read<glm::vec3>(*world, "Moved", "translation"), glm::vec3(1, 0, 0));
  world->pointer(ray(-1, 0, false));
}

TEST(EventsSensors, TouchSensorStartsAnAnimationWhenClicked) {
  auto world = parsed(vrml(R"(Viewpoint { position 0 0 10 }
Group { children [ DEF Touch TouchSensor {} Shape { geometry Box {} } ] }
Shape { geometry Sphere {} }
DEF Clock TimeSensor { startTime -1 }
ROUTE Touch.touchTime TO Clock.set_startTime)"));
  world->renderList({});
  world->setTime(0.5);
  world->pointer({glm::vec3(0.5f, 0, 10), glm::vec3(0, 0, -1), false});
  EXPECT_TRUE(read<bool>(*world, "Touch", "isOver"));
  expectVec(read<glm::vec3>(*world, "Touch", "hitPoint_changed"), glm::vec3(0.5f, 0, 1));
  expectVec(read<glm::vec3>(*world, "Touch", "hitNormal_changed"), glm::vec3(0, 0, 1));
  // The Box's front face maps s = (x + 1) / 2, t = (y + 1) / 2 (VRML97 §6.4).
  const glm::vec2 st = read<glm::vec2>(*world, "Touch", "hitTexCoord_changed");
  EXPECT_NEAR(st.x, 0.75f, 1e-5f);
  EXPECT_NEAR(st.y, 0.5f, 1e-5f);
  world->pointer({glm::vec3(0.5f, 0, 10), glm::vec3(0, 0, -1), true});
  world->pointer({glm::vec3(0.5f, 0, 10), glm::vec3(0, 0, -1), false});
  EXPECT_EQ(read<double>(*world, "Touch", "touchTime"), 0.5);
  world->setTime(0.75);
  EXPECT_FLOAT_EQ(read<float>(*world, "Clock", "fraction_changed"), 0.25f);
  // Off the box the sensor is not over its geometry.
  world->pointer({glm::vec3(5, 5, 10), glm::vec3(0, 0, -1), false});
  EXPECT_FALSE(read<bool>(*world, "Touch", "isOver"));
}

TEST(EventsSensors, SphereAndCylinderSensorsTurnWithTheDrag) {
  auto world = parsed(vrml(R"(Viewpoint { position 0 0 10 }
Group { children [ DEF Ball SphereSensor {} Shape { geometry Box {} } ] }
Transform { translation 10 0 0 children Group { children [
  DEF Can CylinderSensor { minAngle -1 maxAngle 0.4 }
  Shape { geometry Box {} } ] } })"));
  world->renderList({});
  const float x = 0.5f;  // sin 30 degrees on the unit sphere or cylinder
  world->pointer({glm::vec3(0, 0, 10), glm::vec3(0, 0, -1), true});
  world->pointer({glm::vec3(x, 0, 10), glm::vec3(0, 0, -1), true});
  expectSameTurn(read<Rotation>(*world, "Ball", "rotation_changed"), glm::vec3(0, 1, 0), pi / 6);
  world->pointer({glm::vec3(x, 0, 10), glm::vec3(0, 0, -1), false});
  world->pointer({glm::vec3(10, 0, 10), glm::vec3(0, 0, -1), true});
  world->pointer({glm::vec3(10 - x, 0, 10), glm::vec3(0, 0, -1), true});
  const Rotation turned = read<Rotation>(*world, "Can", "rotation_changed");
  EXPECT_EQ(turned.axis, glm::vec3(0, 1, 0));
  EXPECT_NEAR(turned.angle, -pi / 6, 1e-5f);
  // minAngle <= maxAngle: turning the other way is held at 0.4.
  world->pointer({glm::vec3(10 + x, 0, 10), glm::vec3(0, 0, -1), true});
  EXPECT_NEAR(read<Rotation>(*world, "Can", "rotation_changed").angle, 0.4f, 1e-5f);
}

// ---------------------------------------------------------------------------------------

TEST(EventsLod, VolumeLodSendsLevelChangedWhenTheShownLevelChanges) {
  auto world = parsed(vrml(R"(DEF Near Viewpoint { position 0 0 10 }
DEF Far Viewpoint { position 0 0 50 }
DEF V VolumeLOD { range [ 20 ] level [ Shape { geometry Box {} } Shape { geometry Sphere {} } ] }
DEF Shown Switch { whichChoice -1 choice [ Group {} Group {} ] }
ROUTE V.level_changed TO Shown.set_whichChoice)"));
  world->renderList({});
  EXPECT_EQ(read<int32_t>(*world, "V", "level_changed"), 0);
  EXPECT_EQ(read<int32_t>(*world, "Shown", "whichChoice"), 0);
  send(*world, "Far", "set_bind", true);
  world->renderList({});
  EXPECT_EQ(read<int32_t>(*world, "Shown", "whichChoice"), 1);
  // The same level again sends nothing; forceLevel pins level 0.
  send(*world, "Shown", "whichChoice", -1);
  world->renderList({});
  EXPECT_EQ(read<int32_t>(*world, "Shown", "whichChoice"), -1);
  send(*world, "V", "forceLevel", 0);
  world->renderList({});
  EXPECT_EQ(read<int32_t>(*world, "Shown", "whichChoice"), 0);
}

TEST(EventsLod, VolumeLodShowsItsInteractionLevelWhileNavigatingOrDragging) {
  // Level 0 draws the box, level 1 (the interaction level) nothing.
  auto world = parsed(vrml(R"(Viewpoint { position 0 0 10 }
DEF V VolumeLOD { interactionLevel 1 level [
  Group { children [ DEF Drag PlaneSensor {} Shape { geometry Box {} } ] }
  Group {}
] })"));
  TraversalOptions navigating;
  navigating.interacting = true;
  auto shown = [&](const TraversalOptions& options) {
    return world->renderList(options).surfaces.empty() ? 1 : 0;
  };
  EXPECT_EQ(shown({}), 0);
  EXPECT_EQ(shown(navigating), 1);
  EXPECT_EQ(read<int32_t>(*world, "V", "level_changed"), 1);
  EXPECT_EQ(shown({}), 0);
  // While the PlaneSensor is dragged, and not after.
  world->pointer({glm::vec3(0, 0, 10), glm::vec3(0, 0, -1), true});
  ASSERT_TRUE(read<bool>(*world, "Drag", "isActive"));
  EXPECT_EQ(shown({}), 1);
  world->pointer({glm::vec3(0, 0, 10), glm::vec3(0, 0, -1), false});
  EXPECT_EQ(shown({}), 0);
  // forceLevel wins over interaction.
  send(*world, "V", "forceLevel", 0);
  EXPECT_EQ(shown(navigating), 0);
}

TEST(EventsLod, X3dLodSendsLevelChanged) {
  auto world = parsed(x3d(R"(DEF Near Viewpoint { position 0 0 10 }
DEF Far Viewpoint { position 0 0 50 }
DEF L LOD { range [ 20 ] children [ Shape { geometry Box {} } Shape { geometry Sphere {} } ] })"));
  world->renderList({});
  EXPECT_EQ(read<int32_t>(*world, "L", "level_changed"), 0);
  send(*world, "Far", "set_bind", true);
  world->renderList({});
  EXPECT_EQ(read<int32_t>(*world, "L", "level_changed"), 1);
}

}  // namespace
}  // namespace volscene
