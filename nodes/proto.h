#pragma once

#include <memory>
#include <string>
#include <vector>

#include "nodes/node.h"
#include "nodes/scene.h"

namespace volscene {

/// A PROTO (or EXTERNPROTO) declaration. Its interface is a NodeType of origin proto; its
/// body is a template of nodes owned by the declaring Scene, deep-copied for each instance
/// with the IS'd fields given the instance's values.
struct ProtoDefinition {
  /// The interface; its roles are those of the first body node.
  std::shared_ptr<NodeType> type;
  SourceLocation location;
  /// The template's root nodes, in order (the first one renders).
  std::vector<Node*> body;
  /// IS bindings between template nodes and the interface.
  std::vector<IsBinding> bindings;
  /// ROUTEs inside the body, between template nodes.
  std::vector<Route> routes;
  /// PROTO and EXTERNPROTO declarations inside the body, in order (owned by the Scene).
  std::vector<const ProtoDefinition*> declarations;
  /// X3D IMPORT statements inside the body.
  std::vector<ImportStatement> imports;

  /// EXTERNPROTO only: the urls as written, and the definition they resolved to (null when
  /// unresolved: instances then render nothing).
  bool external = false;
  std::vector<std::string> urls;
  const ProtoDefinition* resolved = nullptr;
};

}  // namespace volscene
