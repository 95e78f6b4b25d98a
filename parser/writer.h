#pragma once

#include <string>

#include "nodes/scene.h"

namespace volscene {

/// Prints a scene in the encoding its header names: VRML97 (`#VRML V2.0 utf8`) or the X3D
/// classic encoding (`#X3D V3.x utf8` with PROFILE, COMPONENT, UNIT, META, IMPORT and
/// EXPORT). PROTO and EXTERNPROTO declarations are written with their bodies; instances
/// with their field values (not their expanded bodies); a node referenced more than once
/// is DEF'd once and USEd after; only values that differ from the default are written, and
/// numbers in their shortest form that reads back to the same bits, so parsing the text
/// gives the same graph.
std::string writeWorld(const Scene& scene);

/// Prints a scene in the X3D XML encoding (ISO/IEC 19776-1), by the same rules: a VRML97
/// world becomes X3D 3.3, PROTOs become ProtoDeclare/ExternProtoDeclare, instances
/// ProtoInstance with fieldValue, IS connect elements, and containerField is written only
/// where it is not the node's default.
std::string writeWorldXml(const Scene& scene);

}  // namespace volscene
