// The built-in node tables checked against the standards' text: ISO/IEC 14772-1 (VRML97)
// §6 node reference, ISO/IEC 19775-1 (X3D) and SPEC §2.
#include "nodes/registry.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace volscene {
namespace {

using Strings = std::vector<std::string>;

const NodeRegistry& reg() {
  return NodeRegistry::builtin();
}

// The field `field` of type `type`; fails the test (and returns null) when either is missing.
const FieldDecl* decl(const std::string& type, const std::string& field) {
  auto t = reg().find(type);
  if (!t) {
    ADD_FAILURE() << "no node type " << type;
    return nullptr;
  }
  int i = t->findExactField(field);
  if (i < 0) {
    ADD_FAILURE() << type << " has no field " << field;
    return nullptr;
  }
  return &t->fields[static_cast<size_t>(i)];
}

template <class T>
T defaultOf(const std::string& type, const std::string& field) {
  const FieldDecl* d = decl(type, field);
  if (!d) return T{};
  const T* value = std::get_if<T>(&d->defaultValue);
  if (!value) {
    ADD_FAILURE() << type << "." << field << " default has the wrong representation";
    return T{};
  }
  return *value;
}

void expectVec3(const std::string& type, const std::string& field, glm::vec3 expected) {
  glm::vec3 v = defaultOf<glm::vec3>(type, field);
  for (int i = 0; i < 3; ++i)
    EXPECT_FLOAT_EQ(v[i], expected[i]) << type << "." << field << "[" << i << "]";
}

// The 54 nodes of ISO/IEC 14772-1 §6 with the number of fields and events each declares.
const std::map<std::string, size_t> kVrml97FieldCounts = {
    {"Anchor", 8},
    {"Appearance", 3},
    {"AudioClip", 8},
    {"Background", 12},
    {"Billboard", 6},
    {"Box", 1},
    {"Collision", 8},
    {"Color", 1},
    {"ColorInterpolator", 4},
    {"Cone", 4},
    {"Coordinate", 1},
    {"CoordinateInterpolator", 4},
    {"Cylinder", 5},
    {"CylinderSensor", 9},
    {"DirectionalLight", 5},
    {"ElevationGrid", 14},
    {"Extrusion", 14},
    {"Fog", 5},
    {"FontStyle", 9},
    {"Group", 5},
    {"ImageTexture", 3},
    {"IndexedFaceSet", 18},
    {"IndexedLineSet", 7},
    {"Inline", 3},
    {"LOD", 3},
    {"Material", 6},
    {"MovieTexture", 9},
    {"NavigationInfo", 7},
    {"Normal", 1},
    {"NormalInterpolator", 4},
    {"OrientationInterpolator", 4},
    {"PixelTexture", 3},
    {"PlaneSensor", 8},
    {"PointLight", 7},
    {"PointSet", 2},
    {"PositionInterpolator", 4},
    {"ProximitySensor", 8},
    {"ScalarInterpolator", 4},
    {"Script", 3},
    {"Shape", 2},
    {"Sound", 10},
    {"Sphere", 1},
    {"SphereSensor", 6},
    {"SpotLight", 10},
    {"Switch", 2},
    {"Text", 4},
    {"TextureCoordinate", 1},
    {"TextureTransform", 4},
    {"TimeSensor", 9},
    {"TouchSensor", 7},
    {"Transform", 10},
    {"Viewpoint", 8},
    {"VisibilitySensor", 6},
    {"WorldInfo", 2},
};

TEST(RegistryVrml97, AllFiftyFourNodesPresent) {
  EXPECT_EQ(kVrml97FieldCounts.size(), 54u);
  for (const auto& [name, count] : kVrml97FieldCounts) {
    auto type = reg().find(name);
    ASSERT_TRUE(type) << name;
    EXPECT_EQ(type->name, name);
    EXPECT_EQ(type->origin, NodeOrigin::vrml97) << name;
  }
  size_t vrml97 = 0;
  for (const auto& type : reg().types()) vrml97 += type->origin == NodeOrigin::vrml97;
  EXPECT_EQ(vrml97, 54u);
}

TEST(RegistryVrml97, FieldCountsMatchTheStandard) {
  for (const auto& [name, count] : kVrml97FieldCounts) {
    auto type = reg().find(name);
    ASSERT_TRUE(type) << name;
    size_t standard = 0;
    for (const FieldDecl& d : type->fields) standard += !d.x3dOnly;
    EXPECT_EQ(standard, count) << name;
  }
}

TEST(RegistryVrml97, EventsHaveTheStandardAccess) {
  auto access = [](const std::string& type, const std::string& field) {
    const FieldDecl* d = decl(type, field);
    return d ? d->access : FieldAccess::field;
  };
  EXPECT_EQ(access("Viewpoint", "set_bind"), FieldAccess::eventIn);
  EXPECT_EQ(access("Background", "set_bind"), FieldAccess::eventIn);
  EXPECT_EQ(access("Fog", "set_bind"), FieldAccess::eventIn);
  EXPECT_EQ(access("NavigationInfo", "set_bind"), FieldAccess::eventIn);
  EXPECT_EQ(access("Group", "addChildren"), FieldAccess::eventIn);
  EXPECT_EQ(access("Anchor", "removeChildren"), FieldAccess::eventIn);
  EXPECT_EQ(access("ScalarInterpolator", "set_fraction"), FieldAccess::eventIn);
  EXPECT_EQ(access("ElevationGrid", "set_height"), FieldAccess::eventIn);
  EXPECT_EQ(access("Extrusion", "set_spine"), FieldAccess::eventIn);
  EXPECT_EQ(access("IndexedFaceSet", "set_texCoordIndex"), FieldAccess::eventIn);
  EXPECT_EQ(access("TimeSensor", "fraction_changed"), FieldAccess::eventOut);
  EXPECT_EQ(access("TouchSensor", "hitTexCoord_changed"), FieldAccess::eventOut);
  EXPECT_EQ(access("Collision", "collideTime"), FieldAccess::eventOut);
  EXPECT_EQ(access("Viewpoint", "description"), FieldAccess::field);
  EXPECT_EQ(access("Collision", "proxy"), FieldAccess::field);
  EXPECT_EQ(access("Sound", "spatialize"), FieldAccess::field);
  EXPECT_EQ(access("Transform", "translation"), FieldAccess::exposedField);
  EXPECT_EQ(decl("ProximitySensor", "orientation_changed")->type, FieldType::SFRotation);
  EXPECT_EQ(decl("CoordinateInterpolator", "value_changed")->type, FieldType::MFVec3f);
  EXPECT_EQ(decl("PixelTexture", "image")->type, FieldType::SFImage);

  auto transform = reg().find("Transform");
  EXPECT_EQ(transform->findField("set_translation"), transform->findExactField("translation"));
  EXPECT_EQ(transform->findField("scale_changed"), transform->findExactField("scale"));
  EXPECT_LT(transform->findField("set_bboxSize"), 0);  // a field, not an exposedField
}

TEST(RegistryVrml97, DefaultsMatchTheStandard) {
  expectVec3("Viewpoint", "position", {0, 0, 10});
  EXPECT_FLOAT_EQ(defaultOf<float>("Viewpoint", "fieldOfView"), 0.785398f);
  EXPECT_TRUE(defaultOf<bool>("Viewpoint", "jump"));
  EXPECT_EQ(defaultOf<Rotation>("Viewpoint", "orientation"), (Rotation{{0, 0, 1}, 0}));
  EXPECT_FLOAT_EQ(defaultOf<float>("Cylinder", "height"), 2.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("Cylinder", "radius"), 1.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("Cone", "bottomRadius"), 1.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("Cone", "height"), 2.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("Sphere", "radius"), 1.0f);
  expectVec3("Box", "size", {2, 2, 2});
  EXPECT_FLOAT_EQ(defaultOf<float>("SpotLight", "cutOffAngle"), 0.785398f);
  EXPECT_FLOAT_EQ(defaultOf<float>("SpotLight", "beamWidth"), 1.570796f);
  expectVec3("SpotLight", "direction", {0, 0, -1});
  expectVec3("PointLight", "attenuation", {1, 0, 0});
  EXPECT_FLOAT_EQ(defaultOf<float>("PointLight", "radius"), 100.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("DirectionalLight", "ambientIntensity"), 0.0f);
  expectVec3("DirectionalLight", "direction", {0, 0, -1});
  EXPECT_EQ(defaultOf<Strings>("NavigationInfo", "type"), (Strings{"WALK", "ANY"}));
  EXPECT_EQ(defaultOf<std::vector<float>>("NavigationInfo", "avatarSize"),
            (std::vector<float>{0.25f, 1.6f, 0.75f}));
  EXPECT_TRUE(defaultOf<bool>("NavigationInfo", "headlight"));
  EXPECT_FLOAT_EQ(defaultOf<float>("NavigationInfo", "speed"), 1.0f);
  EXPECT_EQ(defaultOf<std::vector<glm::vec2>>("Extrusion", "crossSection"),
            (std::vector<glm::vec2>{{1, 1}, {1, -1}, {-1, -1}, {-1, 1}, {1, 1}}));
  EXPECT_EQ(defaultOf<std::vector<glm::vec3>>("Extrusion", "spine"),
            (std::vector<glm::vec3>{{0, 0, 0}, {0, 1, 0}}));
  EXPECT_EQ(defaultOf<std::vector<glm::vec2>>("Extrusion", "scale"),
            (std::vector<glm::vec2>{{1, 1}}));
  EXPECT_EQ(defaultOf<std::vector<Rotation>>("Extrusion", "orientation"),
            (std::vector<Rotation>{{{0, 0, 1}, 0}}));
  EXPECT_DOUBLE_EQ(defaultOf<double>("TimeSensor", "cycleInterval"), 1.0);
  EXPECT_FALSE(defaultOf<bool>("TimeSensor", "loop"));
  EXPECT_TRUE(defaultOf<bool>("TimeSensor", "enabled"));
  EXPECT_EQ(defaultOf<std::vector<glm::vec3>>("Background", "skyColor"),
            (std::vector<glm::vec3>{{0, 0, 0}}));
  EXPECT_TRUE(defaultOf<std::vector<glm::vec3>>("Background", "groundColor").empty());
  expectVec3("Material", "diffuseColor", {0.8f, 0.8f, 0.8f});
  EXPECT_FLOAT_EQ(defaultOf<float>("Material", "ambientIntensity"), 0.2f);
  EXPECT_FLOAT_EQ(defaultOf<float>("Material", "shininess"), 0.2f);
  expectVec3("Material", "specularColor", {0, 0, 0});
  expectVec3("Sound", "direction", {0, 0, 1});
  EXPECT_FLOAT_EQ(defaultOf<float>("Sound", "maxBack"), 10.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("Sound", "minFront"), 1.0f);
  EXPECT_EQ(defaultOf<Strings>("FontStyle", "family"), (Strings{"SERIF"}));
  EXPECT_EQ(defaultOf<Strings>("FontStyle", "justify"), (Strings{"BEGIN"}));
  EXPECT_EQ(defaultOf<std::string>("FontStyle", "style"), "PLAIN");
  EXPECT_FLOAT_EQ(defaultOf<float>("FontStyle", "size"), 1.0f);
  EXPECT_EQ(defaultOf<std::string>("Fog", "fogType"), "LINEAR");
  expectVec3("Fog", "color", {1, 1, 1});
  EXPECT_FLOAT_EQ(defaultOf<float>("CylinderSensor", "diskAngle"), 0.262f);
  EXPECT_FLOAT_EQ(defaultOf<float>("CylinderSensor", "maxAngle"), -1.0f);
  EXPECT_EQ(defaultOf<glm::vec2>("PlaneSensor", "maxPosition"), glm::vec2(-1, -1));
  EXPECT_EQ(defaultOf<Rotation>("SphereSensor", "offset"), (Rotation{{0, 1, 0}, 0}));
  EXPECT_EQ(defaultOf<int32_t>("Switch", "whichChoice"), -1);
  expectVec3("Transform", "scale", {1, 1, 1});
  expectVec3("Transform", "bboxSize", {-1, -1, -1});
  expectVec3("Billboard", "axisOfRotation", {0, 1, 0});
  EXPECT_EQ(defaultOf<glm::vec2>("TextureTransform", "scale"), glm::vec2(1, 1));
  EXPECT_FLOAT_EQ(defaultOf<float>("ElevationGrid", "xSpacing"), 1.0f);
  EXPECT_EQ(defaultOf<int32_t>("ElevationGrid", "xDimension"), 0);
  EXPECT_TRUE(defaultOf<bool>("ElevationGrid", "solid"));
  EXPECT_TRUE(defaultOf<bool>("ImageTexture", "repeatS"));
  EXPECT_FLOAT_EQ(defaultOf<float>("MovieTexture", "speed"), 1.0f);
  EXPECT_FLOAT_EQ(defaultOf<float>("AudioClip", "pitch"), 1.0f);
  EXPECT_TRUE(defaultOf<bool>("Collision", "collide"));
  EXPECT_FALSE(defaultOf<bool>("Script", "directOutput"));
  EXPECT_TRUE(defaultOf<bool>("IndexedFaceSet", "convex"));
  EXPECT_FLOAT_EQ(defaultOf<float>("Text", "maxExtent"), 0.0f);
  EXPECT_EQ(defaultOf<PixelImage>("PixelTexture", "image"), PixelImage{});
  EXPECT_EQ(defaultOf<Node*>("Shape", "geometry"), nullptr);
}

TEST(RegistryVrml97, EveryNodeFieldNamesTheRolesItAccepts) {
  for (const auto& [name, count] : kVrml97FieldCounts) {
    for (const FieldDecl& d : reg().find(name)->fields) {
      if (d.type == FieldType::SFNode || d.type == FieldType::MFNode) {
        EXPECT_NE(d.accepts, NodeRole::none) << name << "." << d.name;
      }
    }
  }
}

TEST(RegistryVrml97, X3dAdditionsAreMarked) {
  for (auto [type, field] : {std::pair{"Viewpoint", "centerOfRotation"},
                             {"Switch", "children"},
                             {"LOD", "children"},
                             {"Collision", "enabled"},
                             {"Inline", "load"},
                             {"TimeSensor", "pauseTime"},
                             {"TimeSensor", "isPaused"},
                             {"PointLight", "global"},
                             {"Group", "metadata"}}) {
    const FieldDecl* d = decl(type, field);
    ASSERT_TRUE(d);
    EXPECT_TRUE(d->x3dOnly) << type << "." << field;
  }
  EXPECT_FALSE(decl("Switch", "choice")->x3dOnly);
  EXPECT_FALSE(defaultOf<bool>("DirectionalLight", "global"));
  EXPECT_TRUE(defaultOf<bool>("SpotLight", "global"));
}

TEST(RegistryRoles, SlotsAcceptTheStandardsNodes) {
  auto accepts = [](const std::string& type, const std::string& field, const std::string& value) {
    const FieldDecl* d = decl(type, field);
    auto v = reg().find(value);
    EXPECT_TRUE(v) << value;
    return d && v && hasRole(v->roles, d->accepts);
  };
  EXPECT_TRUE(accepts("Shape", "geometry", "Box"));
  EXPECT_TRUE(accepts("Shape", "geometry", "Volume"));
  EXPECT_TRUE(accepts("Shape", "geometry", "IndexedTriangleSet"));
  EXPECT_FALSE(accepts("Shape", "geometry", "Material"));
  EXPECT_FALSE(accepts("Group", "children", "Box"));
  EXPECT_TRUE(accepts("Group", "children", "VolumeData"));
  EXPECT_TRUE(accepts("Appearance", "material", "TwoSidedMaterial"));
  EXPECT_FALSE(accepts("Appearance", "material", "ImageTexture"));
  for (const char* texture :
       {"ImageTexture", "MultiTexture", "ImageTexture3D", "ComposedTexture3D", "TransferFunction"})
    EXPECT_TRUE(accepts("Appearance", "texture", texture)) << texture;
  EXPECT_TRUE(accepts("VolumeData", "voxels", "ImageTexture3D"));
  EXPECT_TRUE(accepts("VolumeData", "renderStyle", "ComposedVolumeStyle"));
  EXPECT_TRUE(accepts("ComposedVolumeStyle", "renderStyle", "EdgeEnhancementVolumeStyle"));
  EXPECT_FALSE(accepts("VolumeData", "renderStyle", "Material"));
  EXPECT_TRUE(accepts("OpacityMapVolumeStyle", "transferFunction", "TransferFunction"));
  EXPECT_TRUE(accepts("Transform", "metadata", "MetadataString"));
  EXPECT_TRUE(accepts("MetadataSet", "value", "MetadataFloat"));
  EXPECT_TRUE(accepts("IndexedFaceSet", "coord", "CoordinateDouble"));
  EXPECT_TRUE(accepts("IndexedFaceSet", "color", "ColorRGBA"));
  EXPECT_TRUE(accepts("IndexedFaceSet", "texCoord", "MultiTextureCoordinate"));
  EXPECT_FALSE(accepts("IndexedFaceSet", "coord", "Normal"));
  EXPECT_TRUE(accepts("Text", "fontStyle", "FontStyle"));
  EXPECT_TRUE(accepts("Clip", "clipGeometry", "Sphere"));
  EXPECT_TRUE(accepts("Clip", "clipGeometry", "Transform"));
  EXPECT_TRUE(accepts("SegmentalReplacer", "volume", "Shape"));
  EXPECT_TRUE(accepts("SegmentalReplacer", "volume", "VolumeData"));
}

TEST(RegistryX3d, VolumeRenderingComponentPresent) {
  for (const char* name :
       {"VolumeData", "SegmentedVolumeData", "IsoSurfaceVolumeData", "OpacityMapVolumeStyle",
        "ProjectionVolumeStyle", "ShadedVolumeStyle", "BoundaryEnhancementVolumeStyle",
        "EdgeEnhancementVolumeStyle", "SilhouetteEnhancementVolumeStyle", "ToneMappedVolumeStyle",
        "CartoonVolumeStyle", "ComposedVolumeStyle", "BlendedVolumeStyle"}) {
    auto type = reg().find(name);
    ASSERT_TRUE(type) << name;
    EXPECT_EQ(type->origin, NodeOrigin::x3d) << name;
    EXPECT_EQ(type->component, "VolumeRendering") << name;
    EXPECT_GE(type->findExactField("metadata"), 0) << name;
  }
  expectVec3("VolumeData", "dimensions", {1, 1, 1});
  EXPECT_EQ(defaultOf<std::string>("ProjectionVolumeStyle", "type"), "MAX");
  EXPECT_FLOAT_EQ(defaultOf<float>("BoundaryEnhancementVolumeStyle", "boundaryOpacity"), 0.9f);
  EXPECT_EQ(defaultOf<glm::vec4>("EdgeEnhancementVolumeStyle", "edgeColor"), glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(defaultOf<glm::vec4>("ToneMappedVolumeStyle", "coolColor"), glm::vec4(0, 0, 1, 0));
  EXPECT_EQ(defaultOf<int32_t>("CartoonVolumeStyle", "colorSteps"), 4);
  EXPECT_EQ(defaultOf<std::string>("BlendedVolumeStyle", "weightFunction1"), "CONSTANT");
}

TEST(RegistryX3d, OtherDefaultsMatchTheStandard) {
  EXPECT_EQ(defaultOf<glm::vec4>("ClipPlane", "plane"), glm::vec4(0, 1, 0, 0));
  EXPECT_EQ(defaultOf<std::vector<float>>("OrthoViewpoint", "fieldOfView"),
            (std::vector<float>{-1, -1, 1, 1}));
  EXPECT_EQ(defaultOf<std::vector<int32_t>>("PixelTexture3D", "image"),
            (std::vector<int32_t>{0, 0, 0, 0}));
  EXPECT_FALSE(defaultOf<bool>("ImageTexture3D", "repeatS"));
  EXPECT_EQ(defaultOf<glm::mat4>("TextureTransformMatrix3D", "matrix"), glm::mat4(1.0f));
  EXPECT_EQ(defaultOf<std::string>("ArcClose2D", "closureType"), "PIE");
  EXPECT_EQ(defaultOf<glm::vec2>("Rectangle2D", "size"), glm::vec2(2, 2));
  EXPECT_EQ(defaultOf<int32_t>("IntegerTrigger", "integerKey"), -1);
  EXPECT_EQ(decl("IndexedTriangleSet", "index")->type, FieldType::MFInt32);
  EXPECT_EQ(decl("IndexedTriangleSet", "set_index")->access, FieldAccess::eventIn);
  EXPECT_EQ(decl("TriangleFanSet", "fanCount")->access, FieldAccess::exposedField);
}

TEST(RegistryExtension, InterfacesAreThoseOfSpecSection2) {
  struct Expected {
    const char* type;
    const char* field;
    FieldType fieldType;
    FieldAccess access;
  };
  using enum FieldType;
  using enum FieldAccess;
  const std::map<std::string, size_t> counts = {
      {"Volume", 7}, {"TransferFunction", 4}, {"IsoSurface", 3},       {"VolumeLOD", 6},
      {"Clip", 6},   {"MultiVolume", 2},      {"SegmentalReplacer", 4}};
  for (const auto& [name, count] : counts) {
    auto type = reg().find(name);
    ASSERT_TRUE(type) << name;
    EXPECT_EQ(type->origin, NodeOrigin::extension);
    EXPECT_EQ(type->fields.size(), count) << name;
  }
  for (const Expected& e : std::vector<Expected>{
           {"Volume", "url", MFString, exposedField},
           {"Volume", "size", SFVec3f, field},
           {"Volume", "valueRange", SFVec2f, exposedField},
           {"TransferFunction", "opacity", MFFloat, exposedField},
           {"IsoSurface", "volume", SFNode, field},
           {"IsoSurface", "step", SFInt32, exposedField},
           {"VolumeLOD", "level", MFNode, exposedField},
           {"VolumeLOD", "range", MFFloat, field},
           {"VolumeLOD", "level_changed", SFInt32, eventOut},
           {"Clip", "clipGeometry", MFNode, exposedField},
           {"Clip", "bboxSize", SFVec3f, field},
           {"MultiVolume", "composite", SFString, exposedField},
           {"SegmentalReplacer", "region", MFNode, exposedField},
       }) {
    const FieldDecl* d = decl(e.type, e.field);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->type, e.fieldType) << e.type << "." << e.field;
    EXPECT_EQ(d->access, e.access) << e.type << "." << e.field;
  }
  EXPECT_EQ(defaultOf<int32_t>("Volume", "slice"), -1);
  EXPECT_EQ(defaultOf<int32_t>("Volume", "sliceAxis"), 2);
  EXPECT_TRUE(defaultOf<bool>("Volume", "perspective"));
  EXPECT_EQ(defaultOf<std::vector<float>>("TransferFunction", "key"), (std::vector<float>{0, 1}));
  EXPECT_FLOAT_EQ(defaultOf<float>("IsoSurface", "value"), 0.5f);
  EXPECT_EQ(defaultOf<int32_t>("VolumeLOD", "interactionLevel"), -1);
  EXPECT_EQ(defaultOf<std::string>("Clip", "mode"), "inside");
  expectVec3("Clip", "bboxSize", {-1, -1, -1});
  EXPECT_EQ(defaultOf<std::string>("MultiVolume", "composite"), "interleaved");
  EXPECT_TRUE(defaultOf<bool>("SegmentalReplacer", "enabled"));
}

TEST(RegistryAll, ScriptAndShadersTakeUserFields) {
  for (const char* name : {"Script", "ComposedShader", "PackagedShader", "ShaderProgram"})
    EXPECT_TRUE(reg().find(name)->userFields) << name;
  EXPECT_FALSE(reg().find("Transform")->userFields);
  EXPECT_FALSE(reg().find("ShaderPart")->userFields);
  auto script = reg().find("Script");
  EXPECT_EQ(script->findExactField("url"), 0);
  EXPECT_GE(script->findExactField("directOutput"), 0);
  EXPECT_GE(script->findExactField("mustEvaluate"), 0);
}

TEST(RegistryAll, NamesAreUniqueAndFound) {
  std::set<std::string> names;
  for (const auto& type : reg().types()) {
    EXPECT_TRUE(names.insert(type->name).second) << type->name;
    EXPECT_EQ(reg().find(type->name), type);
  }
  EXPECT_EQ(reg().find("NoSuchNode"), nullptr);
}

TEST(RegistryAll, DefaultsHoldTheirDeclaredType) {
  for (const auto& type : reg().types())
    for (const FieldDecl& d : type->fields)
      EXPECT_TRUE(holdsType(d.defaultValue, d.type)) << type->name << "." << d.name;
}

TEST(RegistryAll, X3dNodesHaveMetadata) {
  for (const auto& type : reg().types()) {
    if (type->origin == NodeOrigin::extension) continue;
    const int i = type->findExactField("metadata");
    ASSERT_GE(i, 0) << type->name;
    EXPECT_TRUE(
        hasRole(reg().find("MetadataSet")->roles, type->fields[static_cast<size_t>(i)].accepts))
        << type->name;
  }
}

}  // namespace
}  // namespace volscene
