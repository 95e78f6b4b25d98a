// X3D components volscene reads but does not render, registered so that real files parse:
// Shaders, Layering, Layout, CubeMapTexturing, ParticleSystems, RigidBodyPhysics, NURBS,
// Geospatial, HAnim, Followers, Picking, DIS.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void tables::registerX3dFurtherTypes(NodeRegistry& r) {
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  const FieldDecl meta = metadata();

  // Shaders.

  r.add({"ComposedShader", NodeOrigin::x3d, R::other, {
      meta,
      {"activate", SFBool, eventIn},
      {"parts", MFNode, exposedField, {}, R::other},
      {"language", SFString, field},
      {"isSelected", SFBool, eventOut},
      {"isValid", SFBool, eventOut},
  }, "Shaders", 1});
}

// clang-format on

}  // namespace volscene
