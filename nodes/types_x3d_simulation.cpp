// X3D components for simulated motion, registered so that real files parse (volscene does
// not run them): RigidBodyPhysics, H-Anim, Followers and Picking.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void tables::registerX3dSimulationTypes(NodeRegistry& r) {
  using namespace std::string_literals;
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  const FieldDecl meta = metadata();
  const FieldDecl description = {"description", SFString, exposedField};
  const FieldDecl enabled = {"enabled", SFBool, exposedField, true};
  const FieldDecl addChildren = {"addChildren", MFNode, eventIn, {}, R::child};
  const FieldDecl removeChildren = {"removeChildren", MFNode, eventIn, {}, R::child};
  const FieldDecl children = {"children", MFNode, exposedField, {}, R::child};
  const std::vector<FieldDecl> bounded = {
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      {"visible", SFBool, exposedField, true},
      {"bboxDisplay", SFBool, exposedField, false},
  };
  const FieldDecl rotation = {"rotation", SFRotation, exposedField};
  const FieldDecl translation = {"translation", SFVec3f, exposedField};
  auto nodes = [&](const char* name, FieldType type = MFNode, FieldAccess access = exposedField,
                   NodeRole accepts = R::other) -> FieldDecl {
    return {name, type, access, {}, accepts};
  };

  // RigidBodyPhysics.

  const std::vector<FieldDecl> softness = {
      {"appliedParameters", MFString, exposedField, Strings{"BOUNCE"}},
      {"bounce", SFFloat, exposedField, 0.0},
      {"frictionCoefficients", SFVec2f, exposedField},
      {"softnessConstantForceMix", SFFloat, exposedField, 0.0001},
      {"softnessErrorCorrection", SFFloat, exposedField, 0.8},
      {"surfaceSpeed", SFVec2f, exposedField},
  };
  const std::vector<FieldDecl> disabling = {
      {"autoDisable", SFBool, exposedField, false},
      {"disableAngularSpeed", SFFloat, exposedField, 0.0},
      {"disableLinearSpeed", SFFloat, exposedField, 0.0},
      {"disableTime", SFTime, exposedField, 0.0},
  };
  r.add({"RigidBodyCollection", NodeOrigin::x3d, R::child,
         join(join({meta, enabled,
                    nodes("set_contacts", MFNode, eventIn),
                    nodes("bodies"),
                    {"constantForceMix", SFFloat, exposedField, 0.0001},
                    {"contactSurfaceThickness", SFFloat, exposedField, 0.0},
                    {"errorCorrection", SFFloat, exposedField, 0.8},
                    {"gravity", SFVec3f, exposedField, glm::vec3(0.0f, -9.8f, 0.0f)},
                    {"iterations", SFInt32, exposedField, 10},
                    nodes("joints"),
                    {"maxCorrectionSpeed", SFFloat, exposedField, -1.0},
                    {"preferAccuracy", SFBool, exposedField, false},
                    nodes("collider", SFNode, field)},
                   disabling),
              bounded),
         "RigidBodyPhysics", 1});
  r.add({"RigidBody", NodeOrigin::x3d, R::other,
         join({meta, enabled,
               {"angularDampingFactor", SFFloat, exposedField, 0.001},
               {"angularVelocity", SFVec3f, exposedField},
               {"autoDamp", SFBool, exposedField, false},
               {"centerOfMass", SFVec3f, exposedField},
               {"finiteRotationAxis", SFVec3f, exposedField, glm::vec3(0.0f, 1.0f, 0.0f)},
               {"fixed", SFBool, exposedField, false},
               {"forces", MFVec3f, exposedField},
               nodes("geometry"),
               {"inertia", SFMatrix3f, exposedField},
               {"linearDampingFactor", SFFloat, exposedField, 0.001},
               {"linearVelocity", SFVec3f, exposedField},
               {"mass", SFFloat, exposedField, 1.0},
               nodes("massDensityModel", SFNode, exposedField, R::geometry),
               {"orientation", SFRotation, exposedField},
               {"position", SFVec3f, exposedField},
               {"torques", MFVec3f, exposedField},
               {"useFiniteRotation", SFBool, exposedField, false},
               {"useGlobalGravity", SFBool, exposedField, true}},
              disabling),
         "RigidBodyPhysics", 1});
  r.add({"CollidableShape", NodeOrigin::x3d, R::child | R::other,
         join({meta, enabled, rotation, translation, nodes("shape", SFNode, field, R::child)},
              bounded),
         "RigidBodyPhysics", 1});
  r.add({"CollidableOffset", NodeOrigin::x3d, R::child | R::other,
         join({meta, enabled, rotation, translation, nodes("collidable", SFNode, field)},
              bounded),
         "RigidBodyPhysics", 1});
  r.add({"CollisionCollection", NodeOrigin::x3d, R::child | R::other,
         join({meta, enabled, nodes("collidables"),
               {"minBounceSpeed", SFFloat, exposedField, 0.1},
               {"slipFactors", SFVec2f, exposedField}},
              softness),
         "RigidBodyPhysics", 1});
  r.add({"CollisionSpace", NodeOrigin::x3d, R::other,
         join({meta, enabled, nodes("collidables"),
               {"useGeometry", SFBool, exposedField, false}},
              bounded),
         "RigidBodyPhysics", 1});
  r.add({"CollisionSensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta, description, enabled,
      nodes("collider", SFNode),
      nodes("contacts", MFNode, eventOut),
      nodes("intersections", MFNode, eventOut),
      {"isActive", SFBool, eventOut},
  }, "RigidBodyPhysics", 1});
  r.add({"Contact", NodeOrigin::x3d, R::other,
         join({meta,
               nodes("body1", SFNode), nodes("body2", SFNode),
               {"contactNormal", SFVec3f, exposedField, glm::vec3(0.0f, 1.0f, 0.0f)},
               {"depth", SFFloat, exposedField, 0.0},
               {"frictionDirection", SFVec3f, exposedField, glm::vec3(0.0f, 1.0f, 0.0f)},
               nodes("geometry1", SFNode), nodes("geometry2", SFNode),
               {"minBounceSpeed", SFFloat, exposedField, 0.0},
               {"position", SFVec3f, exposedField},
               {"slipCoefficients", SFVec2f, exposedField}},
              softness),
         "RigidBodyPhysics", 1});

  const std::vector<FieldDecl> joint = {
      meta,
      nodes("body1", SFNode), nodes("body2", SFNode),
      {"forceOutput", MFString, exposedField, Strings{"NONE"}},
  };
  const FieldDecl anchorPoint = {"anchorPoint", SFVec3f, exposedField};
  auto out = [&](const char* name, FieldType type = SFFloat) -> FieldDecl {
    return {name, type, eventOut};
  };
  auto number = [&](const char* name, double value) -> FieldDecl {
    return {name, SFFloat, exposedField, value};
  };
  const FieldDecl pi = number("maxAngle", 3.141592653);
  r.add({"BallJoint", NodeOrigin::x3d, R::other,
         join(joint, {anchorPoint, out("body1AnchorPoint", SFVec3f),
                      out("body2AnchorPoint", SFVec3f)}),
         "RigidBodyPhysics", 2});
  r.add({"DoubleAxisHingeJoint", NodeOrigin::x3d, R::other,
         join(joint, {anchorPoint,
                      {"axis1", SFVec3f, exposedField}, {"axis2", SFVec3f, exposedField},
                      number("desiredAngularVelocity1", 0), number("desiredAngularVelocity2", 0),
                      number("maxAngle1", 3.141592653), number("minAngle1", -3.141592653),
                      number("maxTorque1", 0), number("maxTorque2", 0),
                      number("stop1Bounce", 0), number("stop1ConstantForceMix", 0.001),
                      number("stop1ErrorCorrection", 0.8),
                      number("suspensionErrorCorrection", 0.8), number("suspensionForce", 0),
                      out("body1AnchorPoint", SFVec3f), out("body2AnchorPoint", SFVec3f),
                      out("body1Axis", SFVec3f), out("body2Axis", SFVec3f),
                      out("hinge1Angle"), out("hinge1AngleRate"),
                      out("hinge2Angle"), out("hinge2AngleRate")}),
         "RigidBodyPhysics", 2});
  std::vector<FieldDecl> motor = join(joint, {{"enabledAxes", SFInt32, exposedField, 1},
                                              {"autoCalc", SFBool, field, false}});
  for (const char* axis : {"1", "2", "3"}) {
    for (const char* pattern : {"axis#Angle", "axis#Torque", "stop#Bounce"})
      motor.push_back(number(std::string(pattern).replace(4, 1, axis).c_str(), 0));
    motor.push_back({"motor"s + axis + "Axis", SFVec3f, exposedField});
    motor.push_back(number(("stop"s + axis + "ErrorCorrection").c_str(), 0.8));
    motor.push_back(out(("motor"s + axis + "Angle").c_str()));
    motor.push_back(out(("motor"s + axis + "AngleRate").c_str()));
  }
  r.add({"MotorJoint", NodeOrigin::x3d, R::other, motor, "RigidBodyPhysics", 2});
  r.add({"SingleAxisHingeJoint", NodeOrigin::x3d, R::other,
         join(joint, {anchorPoint, {"axis", SFVec3f, exposedField}, pi,
                      number("minAngle", -3.141592653), number("stopBounce", 0),
                      number("stopErrorCorrection", 0.8), out("angle"), out("angleRate"),
                      out("body1AnchorPoint", SFVec3f), out("body2AnchorPoint", SFVec3f)}),
         "RigidBodyPhysics", 2});
  r.add({"SliderJoint", NodeOrigin::x3d, R::other,
         join(joint, {{"axis", SFVec3f, exposedField, glm::vec3(0.0f, 1.0f, 0.0f)},
                      number("maxSeparation", 1), number("minSeparation", 0),
                      number("sliderForce", 0), number("stopBounce", 0),
                      number("stopErrorCorrection", 1), out("separation"),
                      out("separationRate")}),
         "RigidBodyPhysics", 2});
  r.add({"UniversalJoint", NodeOrigin::x3d, R::other,
         join(joint, {anchorPoint,
                      {"axis1", SFVec3f, exposedField}, {"axis2", SFVec3f, exposedField},
                      number("stop1Bounce", 0), number("stop1ErrorCorrection", 0.8),
                      number("stop2Bounce", 0), number("stop2ErrorCorrection", 0.8),
                      out("body1AnchorPoint", SFVec3f), out("body2AnchorPoint", SFVec3f),
                      out("body1Axis", SFVec3f), out("body2Axis", SFVec3f)}),
         "RigidBodyPhysics", 2});

  // H-Anim (X3D 3's HAnim 1 and X3D 4's HAnim 2 fields together).

  const FieldDecl name = {"name", SFString, exposedField};
  const FieldDecl center = {"center", SFVec3f, exposedField};
  const FieldDecl scale = {"scale", SFVec3f, exposedField, glm::vec3(1.0f)};
  const FieldDecl scaleOrientation = {"scaleOrientation", SFRotation, exposedField};
  const std::vector<FieldDecl> hanimGroup = {
      meta, description, name, addChildren, removeChildren, children};
  r.add({"HAnimHumanoid", NodeOrigin::x3d, R::child,
         join({meta, description, name, center, rotation, scale, scaleOrientation,
                    translation,
                    {"info", MFString, exposedField},
                    nodes("joints", MFNode, exposedField, R::child),
                    {"jointBindingPositions", MFVec3f, exposedField},
                    {"jointBindingRotations", MFRotation, exposedField},
                    {"jointBindingScales", MFVec3f, exposedField},
                    {"loa", SFInt32, exposedField, -1},
                    nodes("motions"),
                    {"motionsEnabled", MFBool, exposedField},
                    nodes("segments", MFNode, exposedField, R::child),
                    nodes("sites", MFNode, exposedField, R::child),
                    {"skeletalConfiguration", SFString, exposedField, "BASIC"s},
                    nodes("skeleton", MFNode, exposedField, R::child),
                    nodes("skin", MFNode, exposedField, R::child),
                    nodes("skinBindingCoords", SFNode, exposedField, R::coordinate),
                    nodes("skinBindingNormals", SFNode, exposedField, R::normal),
                    nodes("skinCoord", SFNode, exposedField, R::coordinate),
                    nodes("skinNormal", SFNode, exposedField, R::normal),
                    {"version", SFString, exposedField},
                    nodes("viewpoints", MFNode, exposedField, R::child)},
              bounded),
         "HAnim", 1});
  r.add({"HAnimJoint", NodeOrigin::x3d, R::child,
         join(join(hanimGroup, {center, rotation, scale, scaleOrientation, translation,
                                nodes("displacers"),
                                {"limitOrientation", SFRotation, exposedField},
                                {"llimit", MFFloat, exposedField},
                                {"skinCoordIndex", MFInt32, exposedField},
                                {"skinCoordWeight", MFFloat, exposedField},
                                {"stiffness", MFFloat, exposedField, std::vector<double>{0, 0, 0}},
                                {"ulimit", MFFloat, exposedField}}),
              bounded),
         "HAnim", 1});
  r.add({"HAnimSegment", NodeOrigin::x3d, R::child,
         join(join(hanimGroup, {{"centerOfMass", SFVec3f, exposedField},
                                nodes("coord", SFNode, exposedField, R::coordinate),
                                nodes("displacers"),
                                {"mass", SFFloat, exposedField, 0.0},
                                {"momentsOfInertia", MFFloat, exposedField,
                                 std::vector<double>(9, 0.0)}}),
              bounded),
         "HAnim", 1});
  r.add({"HAnimSite", NodeOrigin::x3d, R::child,
         join(join(hanimGroup, {center, rotation, scale, scaleOrientation, translation}),
              bounded),
         "HAnim", 1});
  r.add({"HAnimDisplacer", NodeOrigin::x3d, R::other, {
      meta, description, name,
      {"coordIndex", MFInt32, exposedField},
      {"displacements", MFVec3f, exposedField},
      {"weight", SFFloat, exposedField, 0.0},
  }, "HAnim", 1});
  // An X3DChildNode since X3D 4.0 (in a Group), and an HAnimHumanoid's motions.
  r.add({"HAnimMotion", NodeOrigin::x3d, R::child | R::other, {
      meta, description, enabled,
      {"next", SFBool, eventIn},
      {"previous", SFBool, eventIn},
      {"channels", SFString, exposedField},
      {"channelsEnabled", MFBool, exposedField},
      {"endFrame", SFInt32, exposedField, 0},
      {"frameDuration", SFTime, exposedField, 0.1},
      {"frameIncrement", SFInt32, exposedField, 1},
      {"frameIndex", SFInt32, exposedField, 0},
      {"joints", SFString, exposedField},
      {"loa", SFInt32, exposedField, -1},
      {"loop", SFBool, exposedField, false},
      {"startFrame", SFInt32, exposedField, 0},
      {"values", MFFloat, exposedField},
      {"cycleTime", SFTime, eventOut},
      {"elapsedTime", SFTime, eventOut},
      {"frameCount", SFInt32, eventOut},
  }, "HAnim", 2});

  // Followers: chasers and dampers differ only in their value type.

  auto follower = [&](const std::string& kind, const std::string& suffix, FieldType value,
                      FieldValue initial) {
    const std::vector<FieldDecl> common = {
        meta,
        {"set_destination", value, eventIn},
        {"set_value", value, eventIn},
        {"initialDestination", value, field, initial},
        {"initialValue", value, field, initial},
        {"isActive", SFBool, eventOut},
        {"value_changed", value, eventOut},
    };
    r.add({kind + "Chaser" + suffix, NodeOrigin::x3d, R::child,
           join(common, {{"duration", SFTime, field, 1.0}}), "Followers", 1});
    r.add({kind + "Damper" + suffix, NodeOrigin::x3d, R::child,
           join(common, {{"order", SFInt32, field, 3},
                         {"tau", SFTime, exposedField, 0.3},
                         {"tolerance", SFFloat, exposedField, -1.0}}),
           "Followers", 1});
  };
  follower("Color", "", SFColor, glm::vec3(0.8f));
  follower("Coordinate", "", MFVec3f, std::vector<glm::vec3>{glm::vec3(0.0f)});
  follower("Orientation", "", SFRotation, Rotation{glm::vec3(0.0f, 1.0f, 0.0f), 0.0f});
  follower("Position", "", SFVec3f, glm::vec3(0.0f));
  follower("Position", "2D", SFVec2f, glm::vec2(0.0f));
  follower("Scalar", "", SFFloat, 0.0f);
  follower("TexCoord", "2D", MFVec2f, std::vector<glm::vec2>{glm::vec2(0.0f)});

  // Picking.

  const FieldDecl objectType = {"objectType", MFString, exposedField, Strings{"ALL"}};
  r.add({"PickableGroup", NodeOrigin::x3d, R::child,
         join({meta, addChildren, removeChildren, children, objectType,
               {"pickable", SFBool, exposedField, true}},
              bounded),
         "Picking", 1});
  const std::vector<FieldDecl> pickSensor = {
      meta, description, enabled, objectType,
      {"matchCriterion", SFString, exposedField, "MATCH_ANY"s},
      nodes("pickingGeometry", SFNode, exposedField, R::geometry),
      nodes("pickTarget", MFNode, exposedField, R::child),
      {"intersectionType", SFString, field, "BOUNDS"s},
      {"sortOrder", SFString, field, "CLOSEST"s},
      {"isActive", SFBool, eventOut},
      nodes("pickedGeometry", MFNode, eventOut, R::child),
  };
  const FieldDecl pickedPoint = out("pickedPoint", MFVec3f);
  r.add({"LinePickSensor", NodeOrigin::x3d, R::child | R::sensor,
         join(pickSensor, {out("pickedNormal", MFVec3f), pickedPoint,
                           out("pickedTextureCoordinate", MFVec3f)}),
         "Picking", 1});
  r.add({"PointPickSensor", NodeOrigin::x3d, R::child | R::sensor, join(pickSensor, {pickedPoint}),
         "Picking", 1});
  r.add({"PrimitivePickSensor", NodeOrigin::x3d, R::child | R::sensor, pickSensor, "Picking", 2});
  r.add({"VolumePickSensor", NodeOrigin::x3d, R::child | R::sensor, pickSensor, "Picking", 3});
}

// clang-format on

}  // namespace volscene
