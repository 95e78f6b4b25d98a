// X3D-only node types that make worlds move: Interpolation, sensors (EnvironmentalSensor,
// KeyDeviceSensor, Networking's LoadSensor) and EventUtilities.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void tables::registerX3dBehaviourTypes(NodeRegistry& r) {
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  const FieldDecl meta = metadata();
  const FieldDecl setFraction = {"set_fraction", SFFloat, eventIn};
  const FieldDecl key = {"key", MFFloat, exposedField};

  // Interpolation.

  r.add({"CoordinateInterpolator2D", NodeOrigin::x3d, R::child, {
      meta, setFraction, key,
      {"keyValue", MFVec2f, exposedField},
      {"value_changed", MFVec2f, eventOut},
  }, "Interpolation", 3});

  r.add({"PositionInterpolator2D", NodeOrigin::x3d, R::child, {
      meta, setFraction, key,
      {"keyValue", MFVec2f, exposedField},
      {"value_changed", SFVec2f, eventOut},
  }, "Interpolation", 3});

  r.add({"EaseInEaseOut", NodeOrigin::x3d, R::child, {
      meta, setFraction, key,
      {"easeInEaseOut", MFVec2f, exposedField},
      {"modifiedFraction_changed", SFFloat, eventOut},
  }, "Interpolation", 4});

  auto spline = [&](const char* name, FieldType keyValue, FieldType value) {
    r.add({name, NodeOrigin::x3d, R::child, {
        meta, setFraction, key,
        {"closed", SFBool, field, false},
        {"keyValue", keyValue, exposedField},
        {"keyVelocity", keyValue, exposedField},
        {"normalizeVelocity", SFBool, exposedField, false},
        {"value_changed", value, eventOut},
    }, "Interpolation", 4});
  };
  spline("SplinePositionInterpolator", MFVec3f, SFVec3f);
  spline("SplinePositionInterpolator2D", MFVec2f, SFVec2f);
  spline("SplineScalarInterpolator", MFFloat, SFFloat);

  r.add({"SquadOrientationInterpolator", NodeOrigin::x3d, R::child, {
      meta, setFraction, key,
      {"keyValue", MFRotation, exposedField},
      {"normalizeVelocity", SFBool, exposedField, false},
      {"value_changed", SFRotation, eventOut},
  }, "Interpolation", 5});

  // Sensors.

  r.add({"TransformSensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta,
      {"description", SFString, exposedField},
      {"center", SFVec3f, exposedField},
      {"enabled", SFBool, exposedField, true},
      {"size", SFVec3f, exposedField},
      {"targetObject", SFNode, exposedField, {}, R::child},
      {"enterTime", SFTime, eventOut},
      {"exitTime", SFTime, eventOut},
      {"isActive", SFBool, eventOut},
      {"position_changed", SFVec3f, eventOut},
      {"orientation_changed", SFRotation, eventOut},
  }, "EnvironmentalSensor", 3});

  r.add({"KeySensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta,
      {"description", SFString, exposedField},
      {"enabled", SFBool, exposedField, true},
      {"actionKeyPress", SFInt32, eventOut},
      {"actionKeyRelease", SFInt32, eventOut},
      {"altKey", SFBool, eventOut},
      {"controlKey", SFBool, eventOut},
      {"isActive", SFBool, eventOut},
      {"keyPress", SFString, eventOut},
      {"keyRelease", SFString, eventOut},
      {"shiftKey", SFBool, eventOut},
  }, "KeyDeviceSensor", 1});

  r.add({"StringSensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta,
      {"description", SFString, exposedField},
      {"deletionAllowed", SFBool, exposedField, true},
      {"enabled", SFBool, exposedField, true},
      {"enteredText", SFString, eventOut},
      {"finalText", SFString, eventOut},
      {"isActive", SFBool, eventOut},
  }, "KeyDeviceSensor", 2});

  // X3D 3.0-3.2 called the watched nodes `watchList`, X3D 3.3 on `children`.
  r.add({"LoadSensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta,
      {"description", SFString, exposedField},
      {"enabled", SFBool, exposedField, true},
      {"timeOut", SFTime, exposedField, 0.0},
      {"children", MFNode, exposedField},
      {"watchList", MFNode, exposedField},
      {"isActive", SFBool, eventOut},
      {"isLoaded", SFBool, eventOut},
      {"loadTime", SFTime, eventOut},
      {"progress", SFFloat, eventOut},
  }, "Networking", 3});

  // EventUtilities.

  const FieldDecl setBoolean = {"set_boolean", SFBool, eventIn};
  const FieldDecl next = {"next", SFBool, eventIn};
  const FieldDecl previous = {"previous", SFBool, eventIn};

  r.add({"BooleanFilter", NodeOrigin::x3d, R::child, {
      meta, setBoolean,
      {"inputFalse", SFBool, eventOut},
      {"inputNegate", SFBool, eventOut},
      {"inputTrue", SFBool, eventOut},
  }, "EventUtilities", 1});

  r.add({"BooleanSequencer", NodeOrigin::x3d, R::child, {
      meta, next, previous, setFraction, key,
      {"keyValue", MFBool, exposedField},
      {"value_changed", SFBool, eventOut},
  }, "EventUtilities", 1});

  r.add({"BooleanToggle", NodeOrigin::x3d, R::child, {
      meta, setBoolean,
      {"toggle", SFBool, exposedField, false},
  }, "EventUtilities", 1});

  r.add({"BooleanTrigger", NodeOrigin::x3d, R::child, {
      meta,
      {"set_triggerTime", SFTime, eventIn},
      {"triggerTrue", SFBool, eventOut},
  }, "EventUtilities", 1});

  r.add({"IntegerSequencer", NodeOrigin::x3d, R::child, {
      meta, next, previous, setFraction, key,
      {"keyValue", MFInt32, exposedField},
      {"value_changed", SFInt32, eventOut},
  }, "EventUtilities", 1});

  r.add({"IntegerTrigger", NodeOrigin::x3d, R::child, {
      meta, setBoolean,
      {"integerKey", SFInt32, exposedField, -1},
      {"triggerValue", SFInt32, eventOut},
  }, "EventUtilities", 1});

  r.add({"TimeTrigger", NodeOrigin::x3d, R::child, {
      meta, setBoolean,
      {"triggerTime", SFTime, eventOut},
  }, "EventUtilities", 1});
}

// clang-format on

}  // namespace volscene
