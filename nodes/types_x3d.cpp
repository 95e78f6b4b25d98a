// X3D node types that VRML97 does not have, from the components volscene reads (SPEC §3).
// This file holds the scene-description components (Core to Texturing3D, CADGeometry);
// the others are in types_x3d_*.cpp.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void registerX3dTypes(NodeRegistry& r) {
  tables::registerX3dCoreTypes(r);
  tables::registerX3dBehaviourTypes(r);
  tables::registerX3dVolumeTypes(r);
  tables::registerX3dFurtherTypes(r);
  tables::registerX3dSimulationTypes(r);
}

void tables::registerX3dCoreTypes(NodeRegistry& r) {
  using namespace std::string_literals;
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  const FieldDecl meta = metadata();

  // Core. Metadata nodes may also stand in children lists, where X3D files put them.

  auto metadataNode = [&](const char* name, FieldType value) {
    r.add({name, NodeOrigin::x3d, R::metadata | R::child, {
        meta,
        {"name", SFString, exposedField},
        {"reference", SFString, exposedField},
        {"value", value, exposedField, {}, value == MFNode ? R::metadata : R::none},
    }, "Core", 1});
  };
  metadataNode("MetadataBoolean", MFBool);
  metadataNode("MetadataDouble", MFDouble);
  metadataNode("MetadataFloat", MFFloat);
  metadataNode("MetadataInteger", MFInt32);
  metadataNode("MetadataSet", MFNode);
  metadataNode("MetadataString", MFString);

  // Grouping.

  r.add({"StaticGroup", NodeOrigin::x3d, R::child, {
      meta,
      {"children", MFNode, field, {}, R::child},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      {"visible", SFBool, exposedField, true},
      {"bboxDisplay", SFBool, exposedField, false},
  }, "Grouping", 3});

  // Shape.

  r.add({"TwoSidedMaterial", NodeOrigin::x3d, R::material, {
      meta,
      {"ambientIntensity", SFFloat, exposedField, 0.2},
      {"backAmbientIntensity", SFFloat, exposedField, 0.2},
      {"backDiffuseColor", SFColor, exposedField, glm::vec3(0.8f)},
      {"backEmissiveColor", SFColor, exposedField},
      {"backShininess", SFFloat, exposedField, 0.2},
      {"backSpecularColor", SFColor, exposedField},
      {"backTransparency", SFFloat, exposedField, 0.0},
      {"diffuseColor", SFColor, exposedField, glm::vec3(0.8f)},
      {"emissiveColor", SFColor, exposedField},
      {"shininess", SFFloat, exposedField, 0.2},
      {"separateBackColor", SFBool, exposedField, false},
      {"specularColor", SFColor, exposedField},
      {"transparency", SFFloat, exposedField, 0.0},
  }, "Shape", 4});

  r.add({"LineProperties", NodeOrigin::x3d, R::other, {
      meta,
      {"applied", SFBool, exposedField, true},
      {"linetype", SFInt32, exposedField, 1},
      {"linewidthScaleFactor", SFFloat, exposedField, 0.0},
  }, "Shape", 2});

  r.add({"FillProperties", NodeOrigin::x3d, R::other, {
      meta,
      {"filled", SFBool, exposedField, true},
      {"hatchColor", SFColor, exposedField, glm::vec3(1.0f)},
      {"hatched", SFBool, exposedField, true},
      {"hatchStyle", SFInt32, exposedField, 1},
  }, "Shape", 3});

  r.add({"PointProperties", NodeOrigin::x3d, R::other, {
      meta,
      {"attenuation", SFVec3f, exposedField, glm::vec3(1.0f, 0.0f, 0.0f)},
      {"pointSizeMaxValue", SFFloat, exposedField, 1.0},
      {"pointSizeMinValue", SFFloat, exposedField, 1.0},
      {"pointSizeScaleFactor", SFFloat, exposedField, 1.0},
  }, "Shape", 5});

  r.add({"UnlitMaterial", NodeOrigin::x3d, R::material, {
      meta,
      {"emissiveColor", SFColor, exposedField, glm::vec3(1.0f)},
      {"emissiveTexture", SFNode, exposedField, {}, R::texture},
      {"emissiveTextureMapping", SFString, exposedField},
      {"normalScale", SFFloat, exposedField, 1.0},
      {"normalTexture", SFNode, exposedField, {}, R::texture},
      {"normalTextureMapping", SFString, exposedField},
      {"transparency", SFFloat, exposedField, 0.0},
  }, "Shape", 1});

  r.add({"PhysicalMaterial", NodeOrigin::x3d, R::material, {
      meta,
      {"baseColor", SFColor, exposedField, glm::vec3(1.0f)},
      {"baseTexture", SFNode, exposedField, {}, R::texture},
      {"baseTextureMapping", SFString, exposedField},
      {"emissiveColor", SFColor, exposedField},
      {"emissiveTexture", SFNode, exposedField, {}, R::texture},
      {"emissiveTextureMapping", SFString, exposedField},
      {"metallic", SFFloat, exposedField, 1.0},
      {"metallicRoughnessTexture", SFNode, exposedField, {}, R::texture},
      {"metallicRoughnessTextureMapping", SFString, exposedField},
      {"normalScale", SFFloat, exposedField, 1.0},
      {"normalTexture", SFNode, exposedField, {}, R::texture},
      {"normalTextureMapping", SFString, exposedField},
      {"occlusionStrength", SFFloat, exposedField, 1.0},
      {"occlusionTexture", SFNode, exposedField, {}, R::texture},
      {"occlusionTextureMapping", SFString, exposedField},
      {"roughness", SFFloat, exposedField, 1.0},
      {"transparency", SFFloat, exposedField, 0.0},
  }, "Shape", 2});

  // Rendering.

  r.add({"ColorRGBA", NodeOrigin::x3d, R::color, {
      meta,
      {"color", MFColorRGBA, exposedField},
  }, "Rendering", 1});

  r.add({"CoordinateDouble", NodeOrigin::x3d, R::coordinate, {
      meta,
      {"point", MFVec3d, exposedField},
  }, "NURBS", 1});

  r.add({"ClipPlane", NodeOrigin::x3d, R::child, {
      meta,
      {"enabled", SFBool, exposedField, true},
      {"plane", SFVec4f, exposedField, glm::vec4(0.0f, 1.0f, 0.0f, 0.0f)},
  }, "Rendering", 5});

  // The triangle, quad and line sets share X3DComposedGeometryNode's interface.
  const std::vector<FieldDecl> composed = {
      meta,
      {"attrib", MFNode, exposedField, {}, R::other},
      {"color", SFNode, exposedField, {}, R::color},
      {"coord", SFNode, exposedField, {}, R::coordinate},
      {"fogCoord", SFNode, exposedField, {}, R::other},
      {"normal", SFNode, exposedField, {}, R::normal},
      {"texCoord", SFNode, exposedField, {}, R::textureCoordinate},
      {"ccw", SFBool, field, true},
      {"colorPerVertex", SFBool, field, true},
      {"normalPerVertex", SFBool, field, true},
      {"solid", SFBool, field, true},
  };
  const std::vector<FieldDecl> indexed = {
      {"set_index", MFInt32, eventIn},
      {"index", MFInt32, field},
  };
  r.add({"TriangleSet", NodeOrigin::x3d, R::geometry, composed, "Rendering", 3});
  r.add({"IndexedTriangleSet", NodeOrigin::x3d, R::geometry, join(composed, indexed),
         "Rendering", 3});
  r.add({"TriangleStripSet", NodeOrigin::x3d, R::geometry,
         join(composed, {{"stripCount", MFInt32, exposedField}}), "Rendering", 3});
  r.add({"IndexedTriangleStripSet", NodeOrigin::x3d, R::geometry, join(composed, indexed),
         "Rendering", 3});
  r.add({"TriangleFanSet", NodeOrigin::x3d, R::geometry,
         join(composed, {{"fanCount", MFInt32, exposedField}}), "Rendering", 3});
  r.add({"IndexedTriangleFanSet", NodeOrigin::x3d, R::geometry, join(composed, indexed),
         "Rendering", 3});
  r.add({"QuadSet", NodeOrigin::x3d, R::geometry, composed, "CADGeometry", 1});
  r.add({"IndexedQuadSet", NodeOrigin::x3d, R::geometry, join(composed, indexed),
         "CADGeometry", 1});

  r.add({"LineSet", NodeOrigin::x3d, R::geometry, {
      meta,
      {"attrib", MFNode, exposedField, {}, R::other},
      {"color", SFNode, exposedField, {}, R::color},
      {"coord", SFNode, exposedField, {}, R::coordinate},
      {"fogCoord", SFNode, exposedField, {}, R::other},
      {"normal", SFNode, exposedField, {}, R::normal},
      {"vertexCount", MFInt32, exposedField},
  }, "Rendering", 1});

  // Geometry2D.

  r.add({"Arc2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"endAngle", SFFloat, field, 1.570796},
      {"radius", SFFloat, field, 1.0},
      {"startAngle", SFFloat, field, 0.0},
  }, "Geometry2D", 2});

  r.add({"ArcClose2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"closureType", SFString, field, "PIE"s},
      {"endAngle", SFFloat, field, 1.570796},
      {"radius", SFFloat, field, 1.0},
      {"solid", SFBool, field, false},
      {"startAngle", SFFloat, field, 0.0},
  }, "Geometry2D", 2});

  r.add({"Circle2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"radius", SFFloat, field, 1.0},
  }, "Geometry2D", 2});

  r.add({"Disk2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"innerRadius", SFFloat, field, 0.0},
      {"outerRadius", SFFloat, field, 1.0},
      {"solid", SFBool, field, false},
  }, "Geometry2D", 2});

  r.add({"Polyline2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"lineSegments", MFVec2f, field},
  }, "Geometry2D", 1});

  r.add({"Polypoint2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"point", MFVec2f, exposedField},
  }, "Geometry2D", 1});

  r.add({"Rectangle2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"size", SFVec2f, field, glm::vec2(2.0f)},
      {"solid", SFBool, field, false},
  }, "Geometry2D", 1});

  r.add({"TriangleSet2D", NodeOrigin::x3d, R::geometry, {
      meta,
      {"vertices", MFVec2f, exposedField},
      {"solid", SFBool, field, false},
  }, "Geometry2D", 1});

  // Texturing.

  r.add({"MultiTexture", NodeOrigin::x3d, R::texture, {
      meta,
      {"description", SFString, exposedField},
      {"alpha", SFFloat, exposedField, 1.0},
      {"color", SFColor, exposedField, glm::vec3(1.0f)},
      {"function", MFString, exposedField},
      {"mode", MFString, exposedField},
      {"source", MFString, exposedField},
      {"texture", MFNode, exposedField, {}, R::texture},
  }, "Texturing", 2});

  r.add({"MultiTextureCoordinate", NodeOrigin::x3d, R::textureCoordinate, {
      meta,
      {"texCoord", MFNode, exposedField, {}, R::textureCoordinate},
  }, "Texturing", 2});

  r.add({"MultiTextureTransform", NodeOrigin::x3d, R::textureTransform, {
      meta,
      {"textureTransform", MFNode, exposedField, {}, R::textureTransform},
  }, "Texturing", 2});

  r.add({"TextureCoordinateGenerator", NodeOrigin::x3d, R::textureCoordinate, {
      meta,
      {"mapping", SFString, exposedField},
      {"mode", SFString, exposedField, "SPHERE"s},
      {"parameter", MFFloat, exposedField},
  }, "Texturing", 2});

  r.add({"TextureProperties", NodeOrigin::x3d, R::other, {
      meta,
      {"anisotropicDegree", SFFloat, exposedField, 1.0},
      {"borderColor", SFColorRGBA, exposedField},
      {"borderWidth", SFInt32, exposedField, 0},
      {"boundaryModeS", SFString, exposedField, "REPEAT"s},
      {"boundaryModeT", SFString, exposedField, "REPEAT"s},
      {"boundaryModeR", SFString, exposedField, "REPEAT"s},
      {"magnificationFilter", SFString, exposedField, "FASTEST"s},
      {"minificationFilter", SFString, exposedField, "FASTEST"s},
      {"textureCompression", SFString, exposedField, "FASTEST"s},
      {"texturePriority", SFFloat, exposedField, 0.0},
      {"generateMipMaps", SFBool, field, false},
  }, "Texturing", 2});

  // Texturing3D.

  const std::vector<FieldDecl> texture3d = {
      meta,
      {"description", SFString, exposedField},
      {"repeatS", SFBool, field, false},
      {"repeatT", SFBool, field, false},
      {"repeatR", SFBool, field, false},
      {"textureProperties", SFNode, field, {}, R::other},
  };
  r.add({"ImageTexture3D", NodeOrigin::x3d, R::texture,
         join(texture3d, {{"url", MFString, exposedField}}), "Texturing3D", 2});
  r.add({"PixelTexture3D", NodeOrigin::x3d, R::texture,
         join(texture3d, {{"image", MFInt32, exposedField, std::vector<int32_t>{0, 0, 0, 0}}}),
         "Texturing3D", 1});
  r.add({"ComposedTexture3D", NodeOrigin::x3d, R::texture,
         join(texture3d, {{"texture", MFNode, exposedField, {}, R::texture}}), "Texturing3D", 1});

  r.add({"TextureCoordinate3D", NodeOrigin::x3d, R::textureCoordinate, {
      meta,
      {"mapping", SFString, exposedField},
      {"point", MFVec3f, exposedField},
  }, "Texturing3D", 1});

  r.add({"TextureCoordinate4D", NodeOrigin::x3d, R::textureCoordinate, {
      meta,
      {"mapping", SFString, exposedField},
      {"point", MFVec4f, exposedField},
  }, "Texturing3D", 1});

  r.add({"TextureTransform3D", NodeOrigin::x3d, R::textureTransform, {
      meta,
      {"mapping", SFString, exposedField},
      {"center", SFVec3f, exposedField},
      {"rotation", SFRotation, exposedField},
      {"scale", SFVec3f, exposedField, glm::vec3(1.0f)},
      {"translation", SFVec3f, exposedField},
  }, "Texturing3D", 1});

  r.add({"TextureTransformMatrix3D", NodeOrigin::x3d, R::textureTransform, {
      meta,
      {"mapping", SFString, exposedField},
      {"matrix", SFMatrix4f, exposedField},
  }, "Texturing3D", 1});

  // EnvironmentalEffects.

  const auto backgroundTexture = [&](const char* name) -> FieldDecl {
    return {name, SFNode, exposedField, {}, R::texture};
  };
  r.add({"TextureBackground", NodeOrigin::x3d, R::child | R::bindable, {
      meta,
      {"set_bind", SFBool, eventIn},
      {"groundAngle", MFFloat, exposedField},
      {"groundColor", MFColor, exposedField},
      backgroundTexture("backTexture"),
      backgroundTexture("bottomTexture"),
      backgroundTexture("frontTexture"),
      backgroundTexture("leftTexture"),
      backgroundTexture("rightTexture"),
      backgroundTexture("topTexture"),
      {"skyAngle", MFFloat, exposedField},
      {"skyColor", MFColor, exposedField, std::vector<glm::vec3>{glm::vec3(0.0f)}},
      {"transparency", SFFloat, exposedField, 0.0},
      {"bindTime", SFTime, eventOut},
      {"isBound", SFBool, eventOut},
  }, "EnvironmentalEffects", 3});

  r.add({"LocalFog", NodeOrigin::x3d, R::child, {
      meta,
      {"color", SFColor, exposedField, glm::vec3(1.0f)},
      {"enabled", SFBool, exposedField, true},
      {"fogType", SFString, exposedField, "LINEAR"s},
      {"visibilityRange", SFFloat, exposedField, 0.0},
  }, "EnvironmentalEffects", 4});

  r.add({"FogCoordinate", NodeOrigin::x3d, R::other, {
      meta,
      {"depth", MFFloat, exposedField},
  }, "EnvironmentalEffects", 4});

  // Navigation.

  r.add({"OrthoViewpoint", NodeOrigin::x3d, R::child | R::bindable, {
      meta,
      {"set_bind", SFBool, eventIn},
      {"centerOfRotation", SFVec3f, exposedField},
      {"description", SFString, exposedField},
      {"fieldOfView", MFFloat, exposedField, std::vector<double>{-1, -1, 1, 1}},
      {"jump", SFBool, exposedField, true},
      {"orientation", SFRotation, exposedField},
      {"position", SFVec3f, exposedField, glm::vec3(0.0f, 0.0f, 10.0f)},
      {"retainUserOffsets", SFBool, exposedField, false},
      {"nearDistance", SFFloat, exposedField, -1.0},
      {"farDistance", SFFloat, exposedField, -1.0},
      {"viewAll", SFBool, exposedField, false},
      {"navigationInfo", SFNode, exposedField, {}, R::bindable},
      {"bindTime", SFTime, eventOut},
      {"isBound", SFBool, eventOut},
  }, "Navigation", 3});

  r.add({"ViewpointGroup", NodeOrigin::x3d, R::child, {
      meta,
      {"center", SFVec3f, exposedField},
      {"children", MFNode, exposedField, {}, R::child},
      {"description", SFString, exposedField},
      {"displayed", SFBool, exposedField, true},
      {"retainUserOffsets", SFBool, exposedField, false},
      {"size", SFVec3f, exposedField},
  }, "Navigation", 3});

  // CADGeometry.

  const std::vector<FieldDecl> cadGroup = {
      meta,
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"children", MFNode, exposedField, {}, R::child},
      {"name", SFString, exposedField},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
  };
  r.add({"CADAssembly", NodeOrigin::x3d, R::child,
         join(cadGroup, {{"visible", SFBool, exposedField, true},
                         {"bboxDisplay", SFBool, exposedField, false}}),
         "CADGeometry", 2});
  // X3D 3 gave CADLayer one visibility flag per child; an MFBool also reads X3D 4's single one.
  r.add({"CADLayer", NodeOrigin::x3d, R::child,
         join(cadGroup, {{"visible", MFBool, exposedField},
                         {"bboxDisplay", SFBool, exposedField, false}}),
         "CADGeometry", 2});
  r.add({"CADPart", NodeOrigin::x3d, R::child,
         join(cadGroup, {{"center", SFVec3f, exposedField},
                         {"rotation", SFRotation, exposedField},
                         {"scale", SFVec3f, exposedField, glm::vec3(1.0f)},
                         {"scaleOrientation", SFRotation, exposedField},
                         {"translation", SFVec3f, exposedField},
                         {"visible", SFBool, exposedField, true},
                         {"bboxDisplay", SFBool, exposedField, false}}),
         "CADGeometry", 2});
  r.add({"CADFace", NodeOrigin::x3d, R::child, {
      meta,
      {"name", SFString, exposedField},
      {"shape", SFNode, exposedField, {}, R::child},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      {"visible", SFBool, exposedField, true},
      {"bboxDisplay", SFBool, exposedField, false},
  }, "CADGeometry", 2});
}

// clang-format on

}  // namespace volscene
