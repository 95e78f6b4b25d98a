#include "nodes/field.h"

#include <array>

namespace volscene {
namespace {

constexpr int sfCount = static_cast<int>(FieldType::SFNode) + 1;

constexpr std::array<std::string_view, 2 * sfCount> typeNames = {
    "SFBool",     "SFInt32",     "SFFloat",    "SFDouble",   "SFTime",     "SFString",
    "SFVec2f",    "SFVec2d",     "SFVec3f",    "SFVec3d",    "SFVec4f",    "SFVec4d",
    "SFColor",    "SFColorRGBA", "SFRotation", "SFImage",    "SFMatrix3f", "SFMatrix3d",
    "SFMatrix4f", "SFMatrix4d",  "SFNode",     "MFBool",     "MFInt32",    "MFFloat",
    "MFDouble",   "MFTime",      "MFString",   "MFVec2f",    "MFVec2d",    "MFVec3f",
    "MFVec3d",    "MFVec4f",     "MFVec4d",    "MFColor",    "MFColorRGBA", "MFRotation",
    "MFImage",    "MFMatrix3f",  "MFMatrix3d", "MFMatrix4f", "MFMatrix4d", "MFNode",
};

// The variant index each SF type is stored in; its MF list sits sfStorageCount later.
constexpr int sfStorageCount = 18;
constexpr std::array<int, sfCount> sfStorage = {
    0,  // SFBool: bool
    1,  // SFInt32
    2,  // SFFloat
    3,  // SFDouble
    3,  // SFTime: double
    4,  // SFString
    5, 6, 7, 8, 9, 10,  // SFVec2f .. SFVec4d
    7,   // SFColor: vec3
    9,   // SFColorRGBA: vec4
    11,  // SFRotation
    12,  // SFImage
    13, 14, 15, 16,  // matrices
    17,  // SFNode
};

int storageIndex(FieldType type) {
  int t = static_cast<int>(type);
  return t < sfCount ? sfStorage[t] : sfStorage[t - sfCount] + sfStorageCount;
}

template <size_t... I>
FieldValue defaultForIndex(size_t index, std::index_sequence<I...>) {
  FieldValue out;
  (void)((index == I ? (out = FieldValue(std::in_place_index<I>), true) : false) || ...);
  return out;
}

}  // namespace

std::string_view fieldTypeName(FieldType type) { return typeNames[static_cast<int>(type)]; }

std::optional<FieldType> fieldTypeFromName(std::string_view name) {
  for (size_t i = 0; i < typeNames.size(); ++i)
    if (typeNames[i] == name) return static_cast<FieldType>(i);
  return std::nullopt;
}

bool isMultiValued(FieldType type) { return static_cast<int>(type) >= sfCount; }

FieldType elementType(FieldType type) {
  return isMultiValued(type) ? static_cast<FieldType>(static_cast<int>(type) - sfCount) : type;
}

FieldType multiValuedType(FieldType type) {
  return isMultiValued(type) ? type : static_cast<FieldType>(static_cast<int>(type) + sfCount);
}

std::string_view fieldAccessName(FieldAccess access) {
  switch (access) {
    case FieldAccess::field: return "field";
    case FieldAccess::exposedField: return "exposedField";
    case FieldAccess::eventIn: return "eventIn";
    case FieldAccess::eventOut: return "eventOut";
  }
  return "field";
}

std::optional<FieldAccess> fieldAccessFromName(std::string_view name) {
  if (name == "field" || name == "initializeOnly") return FieldAccess::field;
  if (name == "exposedField" || name == "inputOutput") return FieldAccess::exposedField;
  if (name == "eventIn" || name == "inputOnly") return FieldAccess::eventIn;
  if (name == "eventOut" || name == "outputOnly") return FieldAccess::eventOut;
  return std::nullopt;
}

FieldValue defaultValueOf(FieldType type) {
  FieldValue value = defaultForIndex(static_cast<size_t>(storageIndex(type)),
                                     std::make_index_sequence<std::variant_size_v<FieldValue>>{});
  // GLM_FORCE_CTOR_INIT (set for the whole library) makes vectors zero and matrices the
  // identity; node pointers are the one alternative left to clear.
  if (auto* node = std::get_if<Node*>(&value)) *node = nullptr;
  return value;
}

bool holdsType(const FieldValue& value, FieldType type) {
  return static_cast<int>(value.index()) == storageIndex(type);
}

}  // namespace volscene
