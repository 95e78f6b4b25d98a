#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

namespace volscene {

class Node;

/// Every VRML97 and X3D field type; each SF type is followed in the MF half by its list.
enum class FieldType : uint8_t {
  SFBool, SFInt32, SFFloat, SFDouble, SFTime, SFString,
  SFVec2f, SFVec2d, SFVec3f, SFVec3d, SFVec4f, SFVec4d,
  SFColor, SFColorRGBA, SFRotation, SFImage,
  SFMatrix3f, SFMatrix3d, SFMatrix4f, SFMatrix4d, SFNode,
  MFBool, MFInt32, MFFloat, MFDouble, MFTime, MFString,
  MFVec2f, MFVec2d, MFVec3f, MFVec3d, MFVec4f, MFVec4d,
  MFColor, MFColorRGBA, MFRotation, MFImage,
  MFMatrix3f, MFMatrix3d, MFMatrix4f, MFMatrix4d, MFNode,
};

/// The standard's name of a field type ("SFVec3f").
std::string_view fieldTypeName(FieldType type);
/// The field type with that name, if it is one.
std::optional<FieldType> fieldTypeFromName(std::string_view name);
/// True for the MF types.
bool isMultiValued(FieldType type);
/// The single-valued type of an MF type's elements (MFVec3f -> SFVec3f); SF types map to themselves.
FieldType elementType(FieldType type);
/// The MF type whose elements are `type` (SFVec3f -> MFVec3f); MF types map to themselves.
FieldType multiValuedType(FieldType type);

/// How a field may be used: the VRML97 names, with X3D's initializeOnly/inputOnly/
/// outputOnly/inputOutput mapped onto them.
enum class FieldAccess : uint8_t { field, exposedField, eventIn, eventOut };

std::string_view fieldAccessName(FieldAccess access);
/// Reads both the VRML97 and the X3D spelling ("exposedField", "inputOutput").
std::optional<FieldAccess> fieldAccessFromName(std::string_view name);

/// SFRotation: a unit axis and an angle in radians.
struct Rotation {
  glm::vec3 axis{0.0f, 0.0f, 1.0f};
  float angle = 0.0f;
  bool operator==(const Rotation&) const = default;
};

/// SFImage: width, height, components (0..4) and width*height pixels, each packing its
/// components as the file writes them (0xRRGGBBAA for four components).
struct PixelImage {
  int32_t width = 0;
  int32_t height = 0;
  int32_t components = 0;
  std::vector<uint32_t> pixels;
  bool operator==(const PixelImage&) const = default;
};

/// The stored value of a field. Types with the same C++ representation share an
/// alternative (SFColor and SFVec3f are both glm::vec3; SFTime and SFDouble both double):
/// the field's declared FieldType says which it is. Node pointers are owned by the
/// Scene that holds the node, so USE and even cycles through Script fields cost nothing.
using FieldValue = std::variant<
    bool, int32_t, float, double, std::string,
    glm::vec2, glm::dvec2, glm::vec3, glm::dvec3, glm::vec4, glm::dvec4,
    Rotation, PixelImage, glm::mat3, glm::dmat3, glm::mat4, glm::dmat4, Node*,
    std::vector<bool>, std::vector<int32_t>, std::vector<float>, std::vector<double>,
    std::vector<std::string>, std::vector<glm::vec2>, std::vector<glm::dvec2>,
    std::vector<glm::vec3>, std::vector<glm::dvec3>, std::vector<glm::vec4>,
    std::vector<glm::dvec4>, std::vector<Rotation>, std::vector<PixelImage>,
    std::vector<glm::mat3>, std::vector<glm::dmat3>, std::vector<glm::mat4>,
    std::vector<glm::dmat4>, std::vector<Node*>>;

/// The default value of a type: FALSE, 0, "", zero vectors, the identity matrix, the
/// (0 0 1 0) rotation, an empty image, NULL, empty MF lists.
FieldValue defaultValueOf(FieldType type);
/// True when `value` holds the alternative that `type` is stored in.
bool holdsType(const FieldValue& value, FieldType type);

}  // namespace volscene
