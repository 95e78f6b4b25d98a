// X3D node types that VRML97 does not have, from the components volscene reads (SPEC §3).
#include "nodes/registry.h"

namespace volscene {

void registerX3dTypes(NodeRegistry& r) {
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;

  r.add({"MetadataFloat", NodeOrigin::x3d, R::metadata, {
      {"metadata", SFNode, exposedField, {}, R::metadata},
      {"name", SFString, exposedField},
      {"reference", SFString, exposedField},
      {"value", MFFloat, exposedField},
  }, "Core", 1});
}

}  // namespace volscene
