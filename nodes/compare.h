#pragma once

#include <optional>
#include <string>

#include "nodes/scene.h"

namespace volscene {

/// The first way two scenes differ as graphs (header, node types and interfaces, field
/// values, DEF names, sharing, routes, PROTO declarations, IMPORT/EXPORT), as
/// "path: what differs" (`rootNodes[2].children[0](Shape).geometry(Box).size: …`), or
/// nothing when they are the same. Source locations are not compared.
std::optional<std::string> firstDifference(const Scene& a, const Scene& b);

/// The first way two node graphs differ, as for scenes; two nulls are the same.
std::optional<std::string> firstDifference(const Node* a, const Node* b);

}  // namespace volscene
