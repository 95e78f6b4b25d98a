// X3D components volscene reads but does not render, registered so that real files parse:
// Shaders, CubeMapTexturing, Layering, Layout, ParticleSystems, NURBS and Geospatial.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void tables::registerX3dFurtherTypes(NodeRegistry& r) {
  using namespace std::string_literals;
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  const FieldDecl meta = metadata();
  const FieldDecl addChildren = {"addChildren", MFNode, eventIn, {}, R::child};
  const FieldDecl removeChildren = {"removeChildren", MFNode, eventIn, {}, R::child};
  const FieldDecl children = {"children", MFNode, exposedField, {}, R::child};
  const FieldDecl bboxCenter = {"bboxCenter", SFVec3f, field};
  const FieldDecl bboxSize = {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)};
  const FieldDecl visible = {"visible", SFBool, exposedField, true};
  const FieldDecl bboxDisplay = {"bboxDisplay", SFBool, exposedField, false};
  const std::vector<FieldDecl> grouping = {
      meta, addChildren, removeChildren, children, bboxCenter, bboxSize, visible, bboxDisplay};
  const FieldDecl description = {"description", SFString, exposedField};
  const FieldDecl enabled = {"enabled", SFBool, exposedField, true};
  const FieldDecl textureProperties = {"textureProperties", SFNode, field, {}, R::other};

  // Shaders. The shader nodes declare their uniforms as user fields, as Script does.

  const std::vector<FieldDecl> shader = {
      meta,
      {"activate", SFBool, eventIn},
      {"language", SFString, field},
      {"isSelected", SFBool, eventOut},
      {"isValid", SFBool, eventOut},
  };
  r.add({"ComposedShader", NodeOrigin::x3d, R::other,
         join(shader, {{"parts", MFNode, exposedField, {}, R::other}}), "Shaders", 1, true});
  r.add({"PackagedShader", NodeOrigin::x3d, R::other,
         join(shader, {{"url", MFString, exposedField}}), "Shaders", 1, true});
  r.add({"ProgramShader", NodeOrigin::x3d, R::other,
         join(shader, {{"programs", MFNode, exposedField, {}, R::other}}), "Shaders", 1});
  const std::vector<FieldDecl> shaderSource = {
      meta, description,
      {"url", MFString, exposedField},
      {"type", SFString, field, "VERTEX"s},
  };
  r.add({"ShaderPart", NodeOrigin::x3d, R::other, shaderSource, "Shaders", 1});
  r.add({"ShaderProgram", NodeOrigin::x3d, R::other, shaderSource, "Shaders", 1, true});
  auto vertexAttribute = [&](const char* name, FieldType value, std::vector<FieldDecl> extra) {
    r.add({name, NodeOrigin::x3d, R::other,
           join({meta, {"value", value, exposedField}, {"name", SFString, field}}, extra),
           "Shaders", 1});
  };
  vertexAttribute("FloatVertexAttribute", MFFloat, {{"numComponents", SFInt32, field, 4}});
  vertexAttribute("Matrix3VertexAttribute", MFMatrix3f, {});
  vertexAttribute("Matrix4VertexAttribute", MFMatrix4f, {});

  // CubeMapTexturing. X3D 3 named the faces `back` …, X3D 4 `backTexture` ….

  std::vector<FieldDecl> composedCubeMap = {meta, description, textureProperties};
  for (const char* face : {"back", "bottom", "front", "left", "right", "top"}) {
    composedCubeMap.push_back({face, SFNode, exposedField, {}, R::texture});
    composedCubeMap.push_back({face + "Texture"s, SFNode, exposedField, {}, R::texture});
  }
  r.add({"ComposedCubeMapTexture", NodeOrigin::x3d, R::texture, composedCubeMap,
         "CubeMapTexturing", 1});
  r.add({"ImageCubeMapTexture", NodeOrigin::x3d, R::texture, {
      meta, description, textureProperties,
      {"url", MFString, exposedField},
  }, "CubeMapTexturing", 2});
  r.add({"GeneratedCubeMapTexture", NodeOrigin::x3d, R::texture, {
      meta, description, textureProperties,
      {"update", SFString, exposedField, "NONE"s},
      {"size", SFInt32, field, 128},
  }, "CubeMapTexturing", 3});

  // Layering and Layout. X3D 3 called `pickable` `isPickable`.

  const std::vector<FieldDecl> layer = {
      meta, addChildren, removeChildren, children, visible,
      {"isPickable", SFBool, exposedField, true},
      {"pickable", SFBool, exposedField, true},
      {"viewport", SFNode, exposedField, {}, R::other},
  };
  r.add({"Layer", NodeOrigin::x3d, R::other, layer, "Layering", 1});
  r.add({"LayoutLayer", NodeOrigin::x3d, R::other,
         join(layer, {{"layout", SFNode, exposedField, {}, R::other}}), "Layout", 1});
  r.add({"LayerSet", NodeOrigin::x3d, R::child, {
      meta,
      {"activeLayer", SFInt32, exposedField, 0},
      {"layers", MFNode, exposedField, {}, R::other},
      {"order", MFInt32, exposedField, std::vector<int32_t>{0}},
  }, "Layering", 1});
  r.add({"Viewport", NodeOrigin::x3d, R::child | R::other,
         join(grouping, {{"clipBoundary", MFFloat, exposedField, std::vector<double>{0, 1, 0, 1}}}),
         "Layering", 1});

  const Strings twoWorlds = {"WORLD", "WORLD"};
  r.add({"Layout", NodeOrigin::x3d, R::other, {
      meta,
      {"align", MFString, exposedField, Strings{"CENTER", "CENTER"}},
      {"offset", MFFloat, exposedField, std::vector<double>{0, 0}},
      {"offsetUnits", MFString, exposedField, twoWorlds},
      {"scaleMode", MFString, exposedField, Strings{"NONE", "NONE"}},
      {"size", MFFloat, exposedField, std::vector<double>{1, 1}},
      {"sizeUnits", MFString, exposedField, twoWorlds},
  }, "Layout", 1});
  r.add({"LayoutGroup", NodeOrigin::x3d, R::child,
         join(grouping, {{"layout", SFNode, exposedField, {}, R::other},
                         {"viewport", SFNode, exposedField, {}, R::other}}),
         "Layout", 1});
  r.add({"ScreenGroup", NodeOrigin::x3d, R::child, grouping, "Layout", 2});
  r.add({"ScreenFontStyle", NodeOrigin::x3d, R::fontStyle, {
      meta,
      {"family", MFString, exposedField, Strings{"SERIF"}},
      {"horizontal", SFBool, exposedField, true},
      {"justify", MFString, exposedField, Strings{"BEGIN"}},
      {"language", SFString, exposedField},
      {"leftToRight", SFBool, exposedField, true},
      {"pointSize", SFFloat, exposedField, 12.0},
      {"spacing", SFFloat, exposedField, 1.0},
      {"style", SFString, exposedField, "PLAIN"s},
      {"topToBottom", SFBool, exposedField, true},
  }, "Layout", 2});

  // ParticleSystems.

  r.add({"ParticleSystem", NodeOrigin::x3d, R::child, {
      meta, enabled, bboxCenter, bboxSize, visible, bboxDisplay,
      {"appearance", SFNode, exposedField, {}, R::appearance},
      {"castShadow", SFBool, exposedField, true},
      {"createParticles", SFBool, exposedField, true},
      {"geometry", SFNode, exposedField, {}, R::geometry},
      {"lifetimeVariation", SFFloat, exposedField, 0.25},
      {"maxParticles", SFInt32, exposedField, 200},
      {"particleLifetime", SFFloat, exposedField, 5.0},
      {"particleSize", SFVec2f, exposedField, glm::vec2(0.02f)},
      {"colorKey", MFFloat, field},
      {"colorRamp", SFNode, field, {}, R::color},
      {"emitter", SFNode, field, {}, R::other},
      {"geometryType", SFString, field, "QUAD"s},
      {"physics", MFNode, field, {}, R::other},
      {"texCoordKey", MFFloat, field},
      {"texCoordRamp", SFNode, field, {}, R::textureCoordinate},
      {"isActive", SFBool, eventOut},
  }, "ParticleSystems", 1});

  const std::vector<FieldDecl> emitter = {
      meta,
      {"mass", SFFloat, exposedField, 0.0},
      {"on", SFBool, exposedField, true},
      {"speed", SFFloat, exposedField, 0.0},
      {"variation", SFFloat, exposedField, 0.25},
      {"surfaceArea", SFFloat, field, 0.0},
  };
  const FieldDecl position = {"position", SFVec3f, exposedField};
  const FieldDecl direction = {"direction", SFVec3f, exposedField, glm::vec3(0.0f, 1.0f, 0.0f)};
  const std::vector<FieldDecl> coordIndexed = {
      {"set_coordIndex", MFInt32, eventIn},
      {"coordIndex", MFInt32, field, std::vector<int32_t>{-1}},
  };
  const FieldDecl coord = {"coord", SFNode, exposedField, {}, R::coordinate};
  r.add({"ConeEmitter", NodeOrigin::x3d, R::other,
         join(emitter, {{"angle", SFFloat, exposedField, 0.785398}, direction, position}),
         "ParticleSystems", 1});
  r.add({"ExplosionEmitter", NodeOrigin::x3d, R::other, join(emitter, {position}),
         "ParticleSystems", 1});
  r.add({"PointEmitter", NodeOrigin::x3d, R::other, join(emitter, {direction, position}),
         "ParticleSystems", 1});
  r.add({"PolylineEmitter", NodeOrigin::x3d, R::other,
         join(join(emitter, coordIndexed), {coord, direction}), "ParticleSystems", 1});
  r.add({"SurfaceEmitter", NodeOrigin::x3d, R::other,
         join(join(emitter, coordIndexed), {{"surface", SFNode, field, {}, R::geometry}}),
         "ParticleSystems", 1});
  r.add({"VolumeEmitter", NodeOrigin::x3d, R::other,
         join(join(emitter, coordIndexed), {coord, direction, {"internal", SFBool, field, true}}),
         "ParticleSystems", 1});

  r.add({"BoundedPhysicsModel", NodeOrigin::x3d, R::other, {
      meta, enabled,
      {"geometry", SFNode, exposedField, {}, R::geometry | R::child},
  }, "ParticleSystems", 1});
  r.add({"ForcePhysicsModel", NodeOrigin::x3d, R::other, {
      meta, enabled,
      {"force", SFVec3f, exposedField, glm::vec3(0.0f, -9.8f, 0.0f)},
  }, "ParticleSystems", 1});
  r.add({"WindPhysicsModel", NodeOrigin::x3d, R::other, {
      meta, enabled,
      {"direction", SFVec3f, exposedField},
      {"gustiness", SFFloat, exposedField, 0.1},
      {"speed", SFFloat, exposedField, 0.1},
      {"turbulence", SFFloat, exposedField, 0.0},
  }, "ParticleSystems", 1});

  // NURBS. Curves and contours are `other`: they fill NURBS-specific slots.

  const std::vector<FieldDecl> curve = {
      meta,
      {"tessellation", SFInt32, exposedField, 0},
      {"weight", MFDouble, exposedField},
      {"closed", SFBool, field, false},
      {"knot", MFDouble, field},
      {"order", SFInt32, field, 3},
  };
  r.add({"NurbsCurve", NodeOrigin::x3d, R::geometry | R::other,
         join(curve, {{"controlPoint", SFNode, exposedField, {}, R::coordinate}}), "NURBS", 1});
  r.add({"NurbsCurve2D", NodeOrigin::x3d, R::other,
         join(curve, {{"controlPoint", MFVec2d, exposedField}}), "NURBS", 3});
  r.add({"ContourPolyline2D", NodeOrigin::x3d, R::other, {
      meta,
      {"controlPoint", MFVec2d, exposedField},
  }, "NURBS", 3});
  r.add({"Contour2D", NodeOrigin::x3d, R::other, {
      meta,
      {"addChildren", MFNode, eventIn, {}, R::other},
      {"removeChildren", MFNode, eventIn, {}, R::other},
      {"children", MFNode, exposedField, {}, R::other},
  }, "NURBS", 4});

  const std::vector<FieldDecl> patch = {
      meta,
      {"controlPoint", SFNode, exposedField, {}, R::coordinate},
      {"texCoord", SFNode, exposedField, {}, R::textureCoordinate},
      {"uTessellation", SFInt32, exposedField, 0},
      {"vTessellation", SFInt32, exposedField, 0},
      {"weight", MFDouble, exposedField},
      {"solid", SFBool, field, true},
      {"uClosed", SFBool, field, false},
      {"uDimension", SFInt32, field, 0},
      {"uKnot", MFDouble, field},
      {"uOrder", SFInt32, field, 3},
      {"vClosed", SFBool, field, false},
      {"vDimension", SFInt32, field, 0},
      {"vKnot", MFDouble, field},
      {"vOrder", SFInt32, field, 3},
  };
  r.add({"NurbsPatchSurface", NodeOrigin::x3d, R::geometry | R::other, patch, "NURBS", 1});
  r.add({"NurbsTrimmedSurface", NodeOrigin::x3d, R::geometry | R::other,
         join(patch, {{"addTrimmingContour", MFNode, eventIn, {}, R::other},
                      {"removeTrimmingContour", MFNode, eventIn, {}, R::other},
                      {"trimmingContour", MFNode, exposedField, {}, R::other}}),
         "NURBS", 4});
  const std::vector<FieldDecl> sweep = {
      meta,
      {"trajectoryCurve", SFNode, exposedField, {}, R::other},
      {"ccw", SFBool, field, true},
      {"solid", SFBool, field, true},
  };
  r.add({"NurbsSweptSurface", NodeOrigin::x3d, R::geometry,
         join(sweep, {{"crossSectionCurve", SFNode, exposedField, {}, R::other}}), "NURBS", 3});
  r.add({"NurbsSwungSurface", NodeOrigin::x3d, R::geometry,
         join(sweep, {{"profileCurve", SFNode, exposedField, {}, R::other}}), "NURBS", 3});
  r.add({"NurbsSet", NodeOrigin::x3d, R::child, {
      meta, bboxCenter, bboxSize, visible, bboxDisplay,
      {"addGeometry", MFNode, eventIn, {}, R::geometry},
      {"removeGeometry", MFNode, eventIn, {}, R::geometry},
      {"geometry", MFNode, exposedField, {}, R::geometry},
      {"tessellationScale", SFFloat, exposedField, 1.0},
  }, "NURBS", 2});
  r.add({"NurbsTextureCoordinate", NodeOrigin::x3d, R::textureCoordinate, {
      meta,
      {"controlPoint", MFVec2f, exposedField},
      {"weight", MFFloat, exposedField},
      {"uDimension", SFInt32, field, 0},
      {"uKnot", MFDouble, field},
      {"uOrder", SFInt32, field, 3},
      {"vDimension", SFInt32, field, 0},
      {"vKnot", MFDouble, field},
      {"vOrder", SFInt32, field, 3},
  }, "NURBS", 1});

  const std::vector<FieldDecl> curveInterpolator = {
      meta,
      {"set_fraction", SFFloat, eventIn},
      {"controlPoint", SFNode, exposedField, {}, R::coordinate},
      {"knot", MFDouble, exposedField},
      {"order", SFInt32, exposedField, 3},
      {"weight", MFDouble, exposedField},
  };
  r.add({"NurbsPositionInterpolator", NodeOrigin::x3d, R::child,
         join(curveInterpolator, {{"value_changed", SFVec3f, eventOut}}), "NURBS", 1});
  r.add({"NurbsOrientationInterpolator", NodeOrigin::x3d, R::child,
         join(curveInterpolator, {{"value_changed", SFRotation, eventOut}}), "NURBS", 1});
  r.add({"NurbsSurfaceInterpolator", NodeOrigin::x3d, R::child, {
      meta,
      {"set_fraction", SFVec2f, eventIn},
      {"controlPoint", SFNode, exposedField, {}, R::coordinate},
      {"weight", MFDouble, exposedField},
      {"uDimension", SFInt32, field, 0},
      {"uKnot", MFDouble, field},
      {"uOrder", SFInt32, field, 3},
      {"vDimension", SFInt32, field, 0},
      {"vKnot", MFDouble, field},
      {"vOrder", SFInt32, field, 3},
      {"normal_changed", SFVec3f, eventOut},
      {"position_changed", SFVec3f, eventOut},
  }, "NURBS", 1});

  // Geospatial.

  const FieldDecl geoOrigin = {"geoOrigin", SFNode, field, {}, R::other};
  const FieldDecl geoSystem = {"geoSystem", MFString, field, Strings{"GD", "WE"}};
  r.add({"GeoOrigin", NodeOrigin::x3d, R::other, {
      meta, geoSystem,
      {"geoCoords", SFVec3d, exposedField},
      {"rotateYUp", SFBool, field, false},
  }, "Geospatial", 1});
  r.add({"GeoCoordinate", NodeOrigin::x3d, R::coordinate, {
      meta, geoOrigin, geoSystem,
      {"point", MFVec3d, exposedField},
  }, "Geospatial", 1});
  r.add({"GeoLocation", NodeOrigin::x3d, R::child,
         join(grouping, {geoOrigin, geoSystem, {"geoCoords", SFVec3d, exposedField}}),
         "Geospatial", 1});
  r.add({"GeoTransform", NodeOrigin::x3d, R::child,
         join(grouping, {geoOrigin, geoSystem,
                         {"geoCenter", SFVec3d, exposedField},
                         {"rotation", SFRotation, exposedField},
                         {"scale", SFVec3f, exposedField, glm::vec3(1.0f)},
                         {"scaleOrientation", SFRotation, exposedField},
                         {"translation", SFVec3f, exposedField}}),
         "Geospatial", 2});
  r.add({"GeoElevationGrid", NodeOrigin::x3d, R::geometry, {
      meta, geoOrigin, geoSystem,
      {"set_height", MFDouble, eventIn},
      {"color", SFNode, exposedField, {}, R::color},
      {"normal", SFNode, exposedField, {}, R::normal},
      {"texCoord", SFNode, exposedField, {}, R::textureCoordinate},
      {"yScale", SFFloat, exposedField, 1.0},
      {"ccw", SFBool, field, true},
      {"colorPerVertex", SFBool, field, true},
      {"creaseAngle", SFDouble, field, 0.0},
      {"geoGridOrigin", SFVec3d, field},
      {"height", MFDouble, field, std::vector<double>{0, 0}},
      {"normalPerVertex", SFBool, field, true},
      {"solid", SFBool, field, true},
      {"xDimension", SFInt32, field, 0},
      {"xSpacing", SFDouble, field, 1.0},
      {"zDimension", SFInt32, field, 0},
      {"zSpacing", SFDouble, field, 1.0},
  }, "Geospatial", 1});
  r.add({"GeoViewpoint", NodeOrigin::x3d, R::child | R::bindable, {
      meta, geoOrigin, geoSystem, description,
      {"set_bind", SFBool, eventIn},
      {"centerOfRotation", SFVec3d, exposedField},
      {"fieldOfView", SFFloat, exposedField, 0.785398},
      {"headlight", SFBool, exposedField, true},
      {"jump", SFBool, exposedField, true},
      {"navType", MFString, exposedField, Strings{"EXAMINE", "ANY"}},
      {"orientation", SFRotation, exposedField},
      {"position", SFVec3d, exposedField, glm::dvec3(0.0, 0.0, 100000.0)},
      {"retainUserOffsets", SFBool, exposedField, false},
      {"nearDistance", SFFloat, exposedField, -1.0},
      {"farDistance", SFFloat, exposedField, -1.0},
      {"viewAll", SFBool, exposedField, false},
      {"navigationInfo", SFNode, exposedField, {}, R::bindable},
      {"speedFactor", SFFloat, field, 1.0},
      {"bindTime", SFTime, eventOut},
      {"isBound", SFBool, eventOut},
  }, "Geospatial", 1});
  std::vector<FieldDecl> geoLod = {
      meta, geoOrigin, geoSystem, bboxCenter, bboxSize, visible, bboxDisplay,
      {"center", SFVec3d, field},
      {"range", SFFloat, field, 10.0},
      {"rootNode", MFNode, field, {}, R::child},
      {"rootUrl", MFString, field},
      {"children", MFNode, eventOut, {}, R::child},
      {"level_changed", SFInt32, eventOut},
  };
  for (const char* url : {"child1Url", "child2Url", "child3Url", "child4Url"})
    geoLod.push_back({url, MFString, field});
  r.add({"GeoLOD", NodeOrigin::x3d, R::child, geoLod, "Geospatial", 1});
  r.add({"GeoPositionInterpolator", NodeOrigin::x3d, R::child, {
      meta, geoOrigin, geoSystem,
      {"set_fraction", SFFloat, eventIn},
      {"key", MFFloat, exposedField},
      {"keyValue", MFVec3d, exposedField},
      {"geovalue_changed", SFVec3d, eventOut},
      {"value_changed", SFVec3f, eventOut},
  }, "Geospatial", 1});
  r.add({"GeoTouchSensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta, geoOrigin, geoSystem, description, enabled,
      {"hitGeoCoord_changed", SFVec3d, eventOut},
      {"hitNormal_changed", SFVec3f, eventOut},
      {"hitPoint_changed", SFVec3f, eventOut},
      {"hitTexCoord_changed", SFVec2f, eventOut},
      {"isActive", SFBool, eventOut},
      {"isOver", SFBool, eventOut},
      {"touchTime", SFTime, eventOut},
  }, "Geospatial", 1});
  r.add({"GeoProximitySensor", NodeOrigin::x3d, R::child | R::sensor, {
      meta, geoOrigin, geoSystem, description, enabled,
      {"center", SFVec3f, exposedField},
      {"geoCenter", SFVec3d, exposedField},
      {"size", SFVec3f, exposedField},
      {"centerOfRotation_changed", SFVec3f, eventOut},
      {"enterTime", SFTime, eventOut},
      {"exitTime", SFTime, eventOut},
      {"geoCoord_changed", SFVec3d, eventOut},
      {"isActive", SFBool, eventOut},
      {"orientation_changed", SFRotation, eventOut},
      {"position_changed", SFVec3f, eventOut},
  }, "Geospatial", 2});
  r.add({"GeoMetadata", NodeOrigin::x3d, R::child, {
      meta,
      {"data", MFNode, exposedField},
      {"summary", MFString, exposedField},
      {"url", MFString, exposedField},
  }, "Geospatial", 1});
}

// clang-format on

}  // namespace volscene
