// The 54 node types of ISO/IEC 14772-1 (VRML97), with the fields X3D adds to the same
// names (marked x3d()). Each table lists the standard's interface in its order, then
// the X3D additions. Defaults are the standard's.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void registerVrml97Types(NodeRegistry& r) {
  using namespace std::string_literals;
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  using tables::Strings;
  using tables::x3d;
  const FieldDecl meta = x3d(tables::metadata());
  // X3D 4 grouping nodes and Shape can be hidden and show their bounding box.
  const FieldDecl visible = x3d({"visible", SFBool, exposedField, true});
  const FieldDecl bboxDisplay = x3d({"bboxDisplay", SFBool, exposedField, false});
  // X3D's geometry nodes take per-vertex attributes and fog depths.
  const FieldDecl attrib = x3d({"attrib", MFNode, exposedField, {}, R::other});
  const FieldDecl fogCoord = x3d({"fogCoord", SFNode, exposedField, {}, R::other});
  const FieldDecl textureProperties = x3d({"textureProperties", SFNode, field, {}, R::other});
  const FieldDecl sensorDescription = x3d({"description", SFString, exposedField});

  // Grouping and children nodes.

  r.add({"Anchor", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"children", MFNode, exposedField, {}, R::child},
      {"description", SFString, exposedField},
      {"parameter", MFString, exposedField},
      {"url", MFString, exposedField},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      meta, visible, bboxDisplay,
  }, "Networking", 2});

  r.add({"Billboard", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"axisOfRotation", SFVec3f, exposedField, glm::vec3(0.0f, 1.0f, 0.0f)},
      {"children", MFNode, exposedField, {}, R::child},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      meta, visible, bboxDisplay,
  }, "Navigation", 2});

  r.add({"Collision", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"children", MFNode, exposedField, {}, R::child},
      {"collide", SFBool, exposedField, true},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      {"proxy", SFNode, field, {}, R::child},
      {"collideTime", SFTime, eventOut},
      meta,
      // X3D renamed `collide` to `enabled`; files of both kinds use their own name.
      x3d({"enabled", SFBool, exposedField, true}),
      x3d({"isActive", SFBool, eventOut}),
      visible, bboxDisplay,
  }, "Navigation", 2});

  r.add({"Group", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"children", MFNode, exposedField, {}, R::child},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      meta, visible, bboxDisplay,
  }, "Grouping", 1});

  r.add({"Inline", NodeOrigin::vrml97, R::child, {
      {"url", MFString, exposedField},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      meta,
      x3d({"load", SFBool, exposedField, true}),
      visible, bboxDisplay,
  }, "Networking", 2});

  r.add({"LOD", NodeOrigin::vrml97, R::child, {
      {"level", MFNode, exposedField, {}, R::child},
      {"center", SFVec3f, field},
      {"range", MFFloat, field},
      meta,
      // X3D calls the levels `children` and makes LOD a full grouping node.
      x3d({"addChildren", MFNode, eventIn, {}, R::child}),
      x3d({"removeChildren", MFNode, eventIn, {}, R::child}),
      x3d({"children", MFNode, exposedField, {}, R::child}),
      x3d({"forceTransitions", SFBool, field, false}),
      x3d({"bboxCenter", SFVec3f, field}),
      x3d({"bboxSize", SFVec3f, field, glm::vec3(-1.0f)}),
      x3d({"level_changed", SFInt32, eventOut}),
      visible, bboxDisplay,
  }, "Navigation", 2});

  r.add({"Switch", NodeOrigin::vrml97, R::child, {
      {"choice", MFNode, exposedField, {}, R::child},
      {"whichChoice", SFInt32, exposedField, -1},
      meta,
      x3d({"addChildren", MFNode, eventIn, {}, R::child}),
      x3d({"removeChildren", MFNode, eventIn, {}, R::child}),
      x3d({"children", MFNode, exposedField, {}, R::child}),
      x3d({"bboxCenter", SFVec3f, field}),
      x3d({"bboxSize", SFVec3f, field, glm::vec3(-1.0f)}),
      visible, bboxDisplay,
  }, "Grouping", 1});

  r.add({"Transform", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"center", SFVec3f, exposedField},
      {"children", MFNode, exposedField, {}, R::child},
      {"rotation", SFRotation, exposedField},
      {"scale", SFVec3f, exposedField, glm::vec3(1.0f)},
      {"scaleOrientation", SFRotation, exposedField},
      {"translation", SFVec3f, exposedField},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      meta, visible, bboxDisplay,
  }, "Grouping", 1});

  r.add({"Script", NodeOrigin::vrml97, R::child, {
      {"url", MFString, exposedField},
      {"directOutput", SFBool, field, false},
      {"mustEvaluate", SFBool, field, false},
      meta,
  }, "Scripting", 1, true});

  r.add({"WorldInfo", NodeOrigin::vrml97, R::child, {
      {"info", MFString, field},
      {"title", SFString, field},
      meta,
  }, "Core", 1});

  // Sound.

  r.add({"AudioClip", NodeOrigin::vrml97, R::other, {
      {"description", SFString, exposedField},
      {"loop", SFBool, exposedField, false},
      {"pitch", SFFloat, exposedField, 1.0},
      {"startTime", SFTime, exposedField, 0.0},
      {"stopTime", SFTime, exposedField, 0.0},
      {"url", MFString, exposedField},
      {"duration_changed", SFTime, eventOut},
      {"isActive", SFBool, eventOut},
      meta,
      x3d({"pauseTime", SFTime, exposedField, 0.0}),
      x3d({"resumeTime", SFTime, exposedField, 0.0}),
      x3d({"elapsedTime", SFTime, eventOut}),
      x3d({"isPaused", SFBool, eventOut}),
      // X3D 4.0's X3DSoundSourceNode.
      x3d({"enabled", SFBool, exposedField, true}),
      x3d({"gain", SFFloat, exposedField, 1.0}),
  }, "Sound", 1});

  r.add({"Sound", NodeOrigin::vrml97, R::child, {
      {"direction", SFVec3f, exposedField, glm::vec3(0.0f, 0.0f, 1.0f)},
      {"intensity", SFFloat, exposedField, 1.0},
      {"location", SFVec3f, exposedField},
      {"maxBack", SFFloat, exposedField, 10.0},
      {"maxFront", SFFloat, exposedField, 10.0},
      {"minBack", SFFloat, exposedField, 1.0},
      {"minFront", SFFloat, exposedField, 1.0},
      {"priority", SFFloat, exposedField, 0.0},
      {"source", SFNode, exposedField, {}, R::other},
      {"spatialize", SFBool, field, true},
      meta,
      // X3D 4.0's X3DSoundNode.
      x3d({"description", SFString, exposedField}),
      x3d({"enabled", SFBool, exposedField, true}),
  }, "Sound", 1});

  // Lights.

  const FieldDecl shadows = x3d({"shadows", SFBool, exposedField, false});
  const FieldDecl shadowIntensity = x3d({"shadowIntensity", SFFloat, exposedField, 1.0});

  r.add({"DirectionalLight", NodeOrigin::vrml97, R::child, {
      {"ambientIntensity", SFFloat, exposedField, 0.0},
      {"color", SFColor, exposedField, glm::vec3(1.0f)},
      {"direction", SFVec3f, exposedField, glm::vec3(0.0f, 0.0f, -1.0f)},
      {"intensity", SFFloat, exposedField, 1.0},
      {"on", SFBool, exposedField, true},
      meta,
      x3d({"global", SFBool, exposedField, false}),
      shadows, shadowIntensity,
  }, "Lighting", 1});

  r.add({"PointLight", NodeOrigin::vrml97, R::child, {
      {"ambientIntensity", SFFloat, exposedField, 0.0},
      {"attenuation", SFVec3f, exposedField, glm::vec3(1.0f, 0.0f, 0.0f)},
      {"color", SFColor, exposedField, glm::vec3(1.0f)},
      {"intensity", SFFloat, exposedField, 1.0},
      {"location", SFVec3f, exposedField},
      {"on", SFBool, exposedField, true},
      {"radius", SFFloat, exposedField, 100.0},
      meta,
      x3d({"global", SFBool, exposedField, true}),
      shadows, shadowIntensity,
  }, "Lighting", 2});

  r.add({"SpotLight", NodeOrigin::vrml97, R::child, {
      {"ambientIntensity", SFFloat, exposedField, 0.0},
      {"attenuation", SFVec3f, exposedField, glm::vec3(1.0f, 0.0f, 0.0f)},
      {"beamWidth", SFFloat, exposedField, 1.570796},
      {"color", SFColor, exposedField, glm::vec3(1.0f)},
      {"cutOffAngle", SFFloat, exposedField, 0.785398},
      {"direction", SFVec3f, exposedField, glm::vec3(0.0f, 0.0f, -1.0f)},
      {"intensity", SFFloat, exposedField, 1.0},
      {"location", SFVec3f, exposedField},
      {"on", SFBool, exposedField, true},
      {"radius", SFFloat, exposedField, 100.0},
      meta,
      x3d({"global", SFBool, exposedField, true}),
      shadows, shadowIntensity,
  }, "Lighting", 2});

  // Shape, appearance and geometry.

  r.add({"Shape", NodeOrigin::vrml97, R::child, {
      {"appearance", SFNode, exposedField, {}, R::appearance},
      {"geometry", SFNode, exposedField, {}, R::geometry},
      meta,
      x3d({"bboxCenter", SFVec3f, field}),
      x3d({"bboxSize", SFVec3f, field, glm::vec3(-1.0f)}),
      x3d({"castShadow", SFBool, exposedField, true}),
      visible, bboxDisplay,
  }, "Shape", 1});

  r.add({"Appearance", NodeOrigin::vrml97, R::appearance, {
      {"material", SFNode, exposedField, {}, R::material},
      {"texture", SFNode, exposedField, {}, R::texture},
      {"textureTransform", SFNode, exposedField, {}, R::textureTransform},
      meta,
      x3d({"fillProperties", SFNode, exposedField, {}, R::other}),
      x3d({"lineProperties", SFNode, exposedField, {}, R::other}),
      x3d({"pointProperties", SFNode, exposedField, {}, R::other}),
      x3d({"shaders", MFNode, exposedField, {}, R::other}),
      x3d({"backMaterial", SFNode, exposedField, {}, R::material}),
      x3d({"alphaMode", SFString, exposedField, "AUTO"s}),
      x3d({"alphaCutoff", SFFloat, exposedField, 0.5}),
  }, "Shape", 1});

  r.add({"Material", NodeOrigin::vrml97, R::material, {
      {"ambientIntensity", SFFloat, exposedField, 0.2},
      {"diffuseColor", SFColor, exposedField, glm::vec3(0.8f)},
      {"emissiveColor", SFColor, exposedField},
      {"shininess", SFFloat, exposedField, 0.2},
      {"specularColor", SFColor, exposedField},
      {"transparency", SFFloat, exposedField, 0.0},
      meta,
      // X3D 4 texture maps; volscene reads them but does not apply them.
      x3d({"ambientTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"ambientTextureMapping", SFString, exposedField}),
      x3d({"diffuseTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"diffuseTextureMapping", SFString, exposedField}),
      x3d({"emissiveTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"emissiveTextureMapping", SFString, exposedField}),
      x3d({"normalScale", SFFloat, exposedField, 1.0}),
      x3d({"normalTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"normalTextureMapping", SFString, exposedField}),
      x3d({"occlusionStrength", SFFloat, exposedField, 1.0}),
      x3d({"occlusionTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"occlusionTextureMapping", SFString, exposedField}),
      x3d({"shininessTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"shininessTextureMapping", SFString, exposedField}),
      x3d({"specularTexture", SFNode, exposedField, {}, R::texture}),
      x3d({"specularTextureMapping", SFString, exposedField}),
  }, "Shape", 1});

  r.add({"ImageTexture", NodeOrigin::vrml97, R::texture, {
      {"url", MFString, exposedField},
      {"repeatS", SFBool, field, true},
      {"repeatT", SFBool, field, true},
      meta, textureProperties,
      x3d({"description", SFString, exposedField}),
  }, "Texturing", 1});

  r.add({"MovieTexture", NodeOrigin::vrml97, R::texture | R::other, {
      {"loop", SFBool, exposedField, false},
      {"speed", SFFloat, exposedField, 1.0},
      {"startTime", SFTime, exposedField, 0.0},
      {"stopTime", SFTime, exposedField, 0.0},
      {"url", MFString, exposedField},
      {"repeatS", SFBool, field, true},
      {"repeatT", SFBool, field, true},
      {"duration_changed", SFTime, eventOut},
      {"isActive", SFBool, eventOut},
      meta, textureProperties,
      x3d({"description", SFString, exposedField}),
      x3d({"pitch", SFFloat, exposedField, 1.0}),
      x3d({"pauseTime", SFTime, exposedField, 0.0}),
      x3d({"resumeTime", SFTime, exposedField, 0.0}),
      x3d({"elapsedTime", SFTime, eventOut}),
      x3d({"isPaused", SFBool, eventOut}),
  }, "Texturing", 3});

  r.add({"PixelTexture", NodeOrigin::vrml97, R::texture, {
      {"image", SFImage, exposedField},
      {"repeatS", SFBool, field, true},
      {"repeatT", SFBool, field, true},
      meta, textureProperties,
      x3d({"description", SFString, exposedField}),
  }, "Texturing", 1});

  r.add({"TextureTransform", NodeOrigin::vrml97, R::textureTransform, {
      {"center", SFVec2f, exposedField},
      {"rotation", SFFloat, exposedField, 0.0},
      {"scale", SFVec2f, exposedField, glm::vec2(1.0f)},
      {"translation", SFVec2f, exposedField},
      meta,
      x3d({"mapping", SFString, exposedField}),
  }, "Texturing", 1});

  r.add({"Box", NodeOrigin::vrml97, R::geometry, {
      {"size", SFVec3f, field, glm::vec3(2.0f)},
      meta,
      x3d({"solid", SFBool, field, true}),
  }, "Geometry3D", 1});

  r.add({"Cone", NodeOrigin::vrml97, R::geometry, {
      {"bottomRadius", SFFloat, field, 1.0},
      {"height", SFFloat, field, 2.0},
      {"side", SFBool, field, true},
      {"bottom", SFBool, field, true},
      meta,
      x3d({"solid", SFBool, field, true}),
  }, "Geometry3D", 1});

  r.add({"Cylinder", NodeOrigin::vrml97, R::geometry, {
      {"bottom", SFBool, field, true},
      {"height", SFFloat, field, 2.0},
      {"radius", SFFloat, field, 1.0},
      {"side", SFBool, field, true},
      {"top", SFBool, field, true},
      meta,
      x3d({"solid", SFBool, field, true}),
  }, "Geometry3D", 1});

  r.add({"Sphere", NodeOrigin::vrml97, R::geometry, {
      {"radius", SFFloat, field, 1.0},
      meta,
      x3d({"solid", SFBool, field, true}),
  }, "Geometry3D", 1});

  r.add({"ElevationGrid", NodeOrigin::vrml97, R::geometry, {
      {"set_height", MFFloat, eventIn},
      {"color", SFNode, exposedField, {}, R::color},
      {"normal", SFNode, exposedField, {}, R::normal},
      {"texCoord", SFNode, exposedField, {}, R::textureCoordinate},
      {"height", MFFloat, field},
      {"ccw", SFBool, field, true},
      {"colorPerVertex", SFBool, field, true},
      {"creaseAngle", SFFloat, field, 0.0},
      {"normalPerVertex", SFBool, field, true},
      {"solid", SFBool, field, true},
      {"xDimension", SFInt32, field, 0},
      {"xSpacing", SFFloat, field, 1.0},
      {"zDimension", SFInt32, field, 0},
      {"zSpacing", SFFloat, field, 1.0},
      meta, attrib, fogCoord,
  }, "Geometry3D", 2});

  r.add({"Extrusion", NodeOrigin::vrml97, R::geometry, {
      {"set_crossSection", MFVec2f, eventIn},
      {"set_orientation", MFRotation, eventIn},
      {"set_scale", MFVec2f, eventIn},
      {"set_spine", MFVec3f, eventIn},
      {"beginCap", SFBool, field, true},
      {"ccw", SFBool, field, true},
      {"convex", SFBool, field, true},
      {"creaseAngle", SFFloat, field, 0.0},
      {"crossSection", MFVec2f, field,
       std::vector<glm::vec2>{{1, 1}, {1, -1}, {-1, -1}, {-1, 1}, {1, 1}}},
      {"endCap", SFBool, field, true},
      {"orientation", MFRotation, field, std::vector<Rotation>{Rotation{}}},
      {"scale", MFVec2f, field, std::vector<glm::vec2>{{1, 1}}},
      {"solid", SFBool, field, true},
      {"spine", MFVec3f, field, std::vector<glm::vec3>{{0, 0, 0}, {0, 1, 0}}},
      meta,
  }, "Geometry3D", 2});

  r.add({"IndexedFaceSet", NodeOrigin::vrml97, R::geometry, {
      {"set_colorIndex", MFInt32, eventIn},
      {"set_coordIndex", MFInt32, eventIn},
      {"set_normalIndex", MFInt32, eventIn},
      {"set_texCoordIndex", MFInt32, eventIn},
      {"color", SFNode, exposedField, {}, R::color},
      {"coord", SFNode, exposedField, {}, R::coordinate},
      {"normal", SFNode, exposedField, {}, R::normal},
      {"texCoord", SFNode, exposedField, {}, R::textureCoordinate},
      {"ccw", SFBool, field, true},
      {"colorIndex", MFInt32, field},
      {"colorPerVertex", SFBool, field, true},
      {"convex", SFBool, field, true},
      {"coordIndex", MFInt32, field},
      {"creaseAngle", SFFloat, field, 0.0},
      {"normalIndex", MFInt32, field},
      {"normalPerVertex", SFBool, field, true},
      {"solid", SFBool, field, true},
      {"texCoordIndex", MFInt32, field},
      meta, attrib, fogCoord,
  }, "Geometry3D", 2});

  r.add({"IndexedLineSet", NodeOrigin::vrml97, R::geometry, {
      {"set_colorIndex", MFInt32, eventIn},
      {"set_coordIndex", MFInt32, eventIn},
      {"color", SFNode, exposedField, {}, R::color},
      {"coord", SFNode, exposedField, {}, R::coordinate},
      {"colorIndex", MFInt32, field},
      {"colorPerVertex", SFBool, field, true},
      {"coordIndex", MFInt32, field},
      meta, attrib, fogCoord,
      x3d({"normal", SFNode, exposedField, {}, R::normal}),
  }, "Rendering", 1});

  r.add({"PointSet", NodeOrigin::vrml97, R::geometry, {
      {"color", SFNode, exposedField, {}, R::color},
      {"coord", SFNode, exposedField, {}, R::coordinate},
      meta, attrib, fogCoord,
      x3d({"normal", SFNode, exposedField, {}, R::normal}),
  }, "Rendering", 1});

  r.add({"Text", NodeOrigin::vrml97, R::geometry, {
      {"string", MFString, exposedField},
      {"fontStyle", SFNode, exposedField, {}, R::fontStyle},
      {"length", MFFloat, exposedField},
      {"maxExtent", SFFloat, exposedField, 0.0},
      meta,
      x3d({"solid", SFBool, field, false}),
      x3d({"lineBounds", MFVec2f, eventOut}),
      x3d({"origin", SFVec3f, eventOut}),
      x3d({"textBounds", SFVec2f, eventOut}),
  }, "Text", 1});

  r.add({"FontStyle", NodeOrigin::vrml97, R::fontStyle, {
      {"family", MFString, field, Strings{"SERIF"}},
      {"horizontal", SFBool, field, true},
      {"justify", MFString, field, Strings{"BEGIN"}},
      {"language", SFString, field},
      {"leftToRight", SFBool, field, true},
      {"size", SFFloat, field, 1.0},
      {"spacing", SFFloat, field, 1.0},
      {"style", SFString, field, "PLAIN"s},
      {"topToBottom", SFBool, field, true},
      meta,
  }, "Text", 1});

  // Geometric properties.

  r.add({"Color", NodeOrigin::vrml97, R::color, {
      {"color", MFColor, exposedField},
      meta,
  }, "Rendering", 1});

  r.add({"Coordinate", NodeOrigin::vrml97, R::coordinate, {
      {"point", MFVec3f, exposedField},
      meta,
  }, "Rendering", 1});

  r.add({"Normal", NodeOrigin::vrml97, R::normal, {
      {"vector", MFVec3f, exposedField},
      meta,
  }, "Rendering", 2});

  r.add({"TextureCoordinate", NodeOrigin::vrml97, R::textureCoordinate, {
      {"point", MFVec2f, exposedField},
      meta,
      x3d({"mapping", SFString, exposedField}),
  }, "Texturing", 1});

  // Interpolators: one shape of interface, the value type varies.

  auto interpolator = [&](const char* name, FieldType keyValue, FieldType value) {
    r.add({name, NodeOrigin::vrml97, R::child, {
        {"set_fraction", SFFloat, eventIn},
        {"key", MFFloat, exposedField},
        {"keyValue", keyValue, exposedField},
        {"value_changed", value, eventOut},
        meta,
    }, "Interpolation", 1});
  };
  interpolator("ColorInterpolator", MFColor, SFColor);
  interpolator("CoordinateInterpolator", MFVec3f, MFVec3f);
  interpolator("NormalInterpolator", MFVec3f, MFVec3f);
  interpolator("OrientationInterpolator", MFRotation, SFRotation);
  interpolator("PositionInterpolator", MFVec3f, SFVec3f);
  interpolator("ScalarInterpolator", MFFloat, SFFloat);

  // Sensors.

  const FieldDecl isOver = x3d({"isOver", SFBool, eventOut});

  r.add({"CylinderSensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"autoOffset", SFBool, exposedField, true},
      {"diskAngle", SFFloat, exposedField, 0.262},
      {"enabled", SFBool, exposedField, true},
      {"maxAngle", SFFloat, exposedField, -1.0},
      {"minAngle", SFFloat, exposedField, 0.0},
      {"offset", SFFloat, exposedField, 0.0},
      {"isActive", SFBool, eventOut},
      {"rotation_changed", SFRotation, eventOut},
      {"trackPoint_changed", SFVec3f, eventOut},
      meta, sensorDescription, isOver,
      x3d({"axisRotation", SFRotation, exposedField}),
  }, "PointingDeviceSensor", 1});

  r.add({"PlaneSensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"autoOffset", SFBool, exposedField, true},
      {"enabled", SFBool, exposedField, true},
      {"maxPosition", SFVec2f, exposedField, glm::vec2(-1.0f)},
      {"minPosition", SFVec2f, exposedField},
      {"offset", SFVec3f, exposedField},
      {"isActive", SFBool, eventOut},
      {"trackPoint_changed", SFVec3f, eventOut},
      {"translation_changed", SFVec3f, eventOut},
      meta, sensorDescription, isOver,
      x3d({"axisRotation", SFRotation, exposedField}),
  }, "PointingDeviceSensor", 1});

  r.add({"ProximitySensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"center", SFVec3f, exposedField},
      {"size", SFVec3f, exposedField},
      {"enabled", SFBool, exposedField, true},
      {"isActive", SFBool, eventOut},
      {"position_changed", SFVec3f, eventOut},
      {"orientation_changed", SFRotation, eventOut},
      {"enterTime", SFTime, eventOut},
      {"exitTime", SFTime, eventOut},
      meta,
      x3d({"centerOfRotation_changed", SFVec3f, eventOut}),
  }, "EnvironmentalSensor", 1});

  r.add({"SphereSensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"autoOffset", SFBool, exposedField, true},
      {"enabled", SFBool, exposedField, true},
      {"offset", SFRotation, exposedField, Rotation{glm::vec3(0.0f, 1.0f, 0.0f), 0.0f}},
      {"isActive", SFBool, eventOut},
      {"rotation_changed", SFRotation, eventOut},
      {"trackPoint_changed", SFVec3f, eventOut},
      meta, sensorDescription, isOver,
  }, "PointingDeviceSensor", 1});

  r.add({"TimeSensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"cycleInterval", SFTime, exposedField, 1.0},
      {"enabled", SFBool, exposedField, true},
      {"loop", SFBool, exposedField, false},
      {"startTime", SFTime, exposedField, 0.0},
      {"stopTime", SFTime, exposedField, 0.0},
      {"cycleTime", SFTime, eventOut},
      {"fraction_changed", SFFloat, eventOut},
      {"isActive", SFBool, eventOut},
      {"time", SFTime, eventOut},
      meta,
      x3d({"description", SFString, exposedField}),
      x3d({"pauseTime", SFTime, exposedField, 0.0}),
      x3d({"resumeTime", SFTime, exposedField, 0.0}),
      x3d({"elapsedTime", SFTime, eventOut}),
      x3d({"isPaused", SFBool, eventOut}),
  }, "Time", 1});

  r.add({"TouchSensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"enabled", SFBool, exposedField, true},
      {"hitNormal_changed", SFVec3f, eventOut},
      {"hitPoint_changed", SFVec3f, eventOut},
      {"hitTexCoord_changed", SFVec2f, eventOut},
      {"isActive", SFBool, eventOut},
      {"isOver", SFBool, eventOut},
      {"touchTime", SFTime, eventOut},
      meta, sensorDescription,
  }, "PointingDeviceSensor", 1});

  r.add({"VisibilitySensor", NodeOrigin::vrml97, R::child | R::sensor, {
      {"center", SFVec3f, exposedField},
      {"enabled", SFBool, exposedField, true},
      {"size", SFVec3f, exposedField},
      {"enterTime", SFTime, eventOut},
      {"exitTime", SFTime, eventOut},
      {"isActive", SFBool, eventOut},
      meta,
      x3d({"description", SFString, exposedField}),
  }, "EnvironmentalSensor", 2});

  // Bindable nodes.

  const FieldDecl bindTime = x3d({"bindTime", SFTime, eventOut});

  r.add({"Background", NodeOrigin::vrml97, R::child | R::bindable, {
      {"set_bind", SFBool, eventIn},
      {"groundAngle", MFFloat, exposedField},
      {"groundColor", MFColor, exposedField},
      {"backUrl", MFString, exposedField},
      {"bottomUrl", MFString, exposedField},
      {"frontUrl", MFString, exposedField},
      {"leftUrl", MFString, exposedField},
      {"rightUrl", MFString, exposedField},
      {"topUrl", MFString, exposedField},
      {"skyAngle", MFFloat, exposedField},
      {"skyColor", MFColor, exposedField, std::vector<glm::vec3>{glm::vec3(0.0f)}},
      {"isBound", SFBool, eventOut},
      meta, bindTime,
      x3d({"transparency", SFFloat, exposedField, 0.0}),
  }, "EnvironmentalEffects", 1});

  r.add({"Fog", NodeOrigin::vrml97, R::child | R::bindable, {
      {"color", SFColor, exposedField, glm::vec3(1.0f)},
      {"fogType", SFString, exposedField, "LINEAR"s},
      {"visibilityRange", SFFloat, exposedField, 0.0},
      {"set_bind", SFBool, eventIn},
      {"isBound", SFBool, eventOut},
      meta, bindTime,
  }, "EnvironmentalEffects", 2});

  r.add({"NavigationInfo", NodeOrigin::vrml97, R::child | R::bindable, {
      {"set_bind", SFBool, eventIn},
      {"avatarSize", MFFloat, exposedField, std::vector<double>{0.25, 1.6, 0.75}},
      {"headlight", SFBool, exposedField, true},
      {"speed", SFFloat, exposedField, 1.0},
      {"type", MFString, exposedField, Strings{"WALK", "ANY"}},
      {"visibilityLimit", SFFloat, exposedField, 0.0},
      {"isBound", SFBool, eventOut},
      meta, bindTime,
      x3d({"transitionType", MFString, exposedField, Strings{"LINEAR"}}),
      x3d({"transitionTime", SFTime, exposedField, 1.0}),
      x3d({"transitionComplete", SFBool, eventOut}),
  }, "Navigation", 1});

  r.add({"Viewpoint", NodeOrigin::vrml97, R::child | R::bindable, {
      {"set_bind", SFBool, eventIn},
      {"fieldOfView", SFFloat, exposedField, 0.785398},
      {"jump", SFBool, exposedField, true},
      {"orientation", SFRotation, exposedField},
      {"position", SFVec3f, exposedField, glm::vec3(0.0f, 0.0f, 10.0f)},
      {"description", SFString, field},
      {"bindTime", SFTime, eventOut},
      {"isBound", SFBool, eventOut},
      meta,
      x3d({"centerOfRotation", SFVec3f, exposedField}),
      x3d({"retainUserOffsets", SFBool, exposedField, false}),
      x3d({"nearDistance", SFFloat, exposedField, -1.0}),
      x3d({"farDistance", SFFloat, exposedField, -1.0}),
      x3d({"viewAll", SFBool, exposedField, false}),
      x3d({"navigationInfo", SFNode, exposedField, {}, R::bindable}),
  }, "Navigation", 1});
}

// clang-format on

}  // namespace volscene
