#include <gtest/gtest.h>

#include "nodes/field.h"
#include "nodes/registry.h"

namespace volscene {
namespace {

TEST(FieldType, NamesRoundTrip) {
  for (int t = 0; t <= static_cast<int>(FieldType::MFNode); ++t) {
    auto type = static_cast<FieldType>(t);
    EXPECT_EQ(fieldTypeFromName(fieldTypeName(type)), type);
  }
  EXPECT_FALSE(fieldTypeFromName("SFVec5f").has_value());
}

TEST(FieldType, SingleAndMultiValuedPairUp) {
  EXPECT_EQ(multiValuedType(FieldType::SFColor), FieldType::MFColor);
  EXPECT_EQ(elementType(FieldType::MFRotation), FieldType::SFRotation);
  EXPECT_TRUE(isMultiValued(FieldType::MFNode));
  EXPECT_FALSE(isMultiValued(FieldType::SFNode));
}

TEST(FieldType, DefaultsHoldTheirType) {
  for (int t = 0; t <= static_cast<int>(FieldType::MFNode); ++t) {
    auto type = static_cast<FieldType>(t);
    EXPECT_TRUE(holdsType(defaultValueOf(type), type)) << fieldTypeName(type);
  }
  EXPECT_EQ(std::get<glm::mat4>(defaultValueOf(FieldType::SFMatrix4f)), glm::mat4(1.0f));
  EXPECT_EQ(std::get<glm::vec3>(defaultValueOf(FieldType::SFVec3f)), glm::vec3(0.0f));
  EXPECT_EQ(std::get<Node*>(defaultValueOf(FieldType::SFNode)), nullptr);
}

TEST(FieldAccess, ReadsVrmlAndX3dSpellings) {
  EXPECT_EQ(fieldAccessFromName("inputOutput"), FieldAccess::exposedField);
  EXPECT_EQ(fieldAccessFromName("eventOut"), FieldAccess::eventOut);
  EXPECT_FALSE(fieldAccessFromName("output").has_value());
}

TEST(NodeRegistry, EveryDefaultMatchesItsDeclaredType) {
  for (const auto& type : NodeRegistry::builtin().types())
    for (const FieldDecl& decl : type->fields)
      EXPECT_TRUE(holdsType(decl.defaultValue, decl.type)) << type->name << "." << decl.name;
}

TEST(NodeRegistry, ExposedFieldsAnswerToEventNames) {
  auto transform = NodeRegistry::builtin().find("Transform");
  ASSERT_TRUE(transform);
  int translation = transform->findExactField("translation");
  EXPECT_GE(translation, 0);
  EXPECT_EQ(transform->findField("set_translation"), translation);
  EXPECT_EQ(transform->findField("translation_changed"), translation);
  EXPECT_EQ(transform->findField("set_bboxSize"), -1);  // a field, not an exposedField
}

TEST(NodeRegistry, MaterialDefaultsAreTheStandards) {
  Node material(NodeRegistry::builtin().find("Material"), {});
  EXPECT_EQ(material.get<glm::vec3>("diffuseColor"), glm::vec3(0.8f));
  EXPECT_FLOAT_EQ(material.get<float>("ambientIntensity"), 0.2f);
  EXPECT_FLOAT_EQ(material.get<float>("transparency"), 0.0f);
}

}  // namespace
}  // namespace volscene
