#pragma once
// Helpers and per-component entry points shared by the built-in node tables; not part of
// the public API.
#include <string>
#include <vector>

#include "nodes/registry.h"

namespace volscene::tables {

using Strings = std::vector<std::string>;

/// Marks a field that X3D added to a VRML97 node type.
FieldDecl x3d(FieldDecl decl);
/// X3D's `metadata` field, which every X3D node has.
FieldDecl metadata();
/// `base` followed by `extra`: for node families that share most of an interface.
std::vector<FieldDecl> join(std::vector<FieldDecl> base, const std::vector<FieldDecl>& extra);

// X3D-only types, one function per group of components; registerX3dTypes calls each.
void registerX3dCoreTypes(NodeRegistry& registry);        // Core … Texturing3D, CADGeometry
void registerX3dBehaviourTypes(NodeRegistry& registry);   // interpolation, sensors, events
void registerX3dVolumeTypes(NodeRegistry& registry);      // VolumeRendering
void registerX3dFurtherTypes(NodeRegistry& registry);     // Shaders, Layering, NURBS, …
void registerX3dSimulationTypes(NodeRegistry& registry);  // RigidBody, HAnim, Followers, …

}  // namespace volscene::tables
