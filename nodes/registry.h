#pragma once

#include <memory>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "nodes/node.h"

namespace volscene {

/// The built-in node types by name: VRML97, the X3D components volscene reads, and the
/// extension nodes of SPEC §2. A name shared by VRML97 and X3D has one table holding the
/// union of both interfaces.
class NodeRegistry {
public:
  /// The registry with every built-in type, built once on first use.
  static const NodeRegistry& builtin();

  /// The type called `name`, or null.
  std::shared_ptr<const NodeType> find(std::string_view name) const;
  const std::vector<std::shared_ptr<const NodeType>>& types() const { return types_; }

  /// Adds a type. Defaults left as the variant's default (`false`) become the type's own
  /// default, numbers are converted to the declared type; any other mismatch, or a
  /// repeated name, throws std::logic_error: tables are code, and a wrong one is a bug.
  void add(NodeType type);

private:
  std::vector<std::shared_ptr<const NodeType>> types_;
  std::unordered_map<std::string_view, size_t> byName_;
};

// One function per table file; builtin() calls each.
void registerVrml97Types(NodeRegistry& registry);
void registerX3dTypes(NodeRegistry& registry);
void registerExtensionTypes(NodeRegistry& registry);

}  // namespace volscene
