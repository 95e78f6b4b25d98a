// volscene's extension nodes (SPEC §2).
#include "nodes/registry.h"

namespace volscene {

void registerExtensionTypes(NodeRegistry& r) {
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;

  r.add({"Volume", NodeOrigin::extension, R::geometry, {
      {"url", MFString, exposedField},
      {"intermediate", SFBool, exposedField, false},
      {"perspective", SFBool, exposedField, true},
      {"slice", SFInt32, exposedField, -1},
      {"sliceAxis", SFInt32, exposedField, 2},
      {"valueRange", SFVec2f, exposedField},
      {"size", SFVec3f, field},
  }});

  r.add({"TransferFunction", NodeOrigin::extension, R::texture, {
      {"key", MFFloat, exposedField, std::vector<float>{0.0f, 1.0f}},
      {"color", MFColor, exposedField, std::vector<glm::vec3>{glm::vec3(0.0f), glm::vec3(1.0f)}},
      {"opacity", MFFloat, exposedField, std::vector<float>{0.0f, 1.0f}},
      {"unitDistance", SFFloat, exposedField, 0.0},
  }});
}

}  // namespace volscene
