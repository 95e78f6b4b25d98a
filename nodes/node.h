#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/field.h"
#include "nodes/source_location.h"

namespace volscene {

struct ProtoDefinition;
class Node;

/// One IS binding of a PROTO body: field `field` of body node `node` stands for field
/// `protoField` of the PROTO's interface (VRML97 §4.8.3).
struct IsBinding {
  Node* node = nullptr;
  int field = -1;
  int protoField = -1;
};

/// What a node may stand for where a field of type SFNode/MFNode expects one
/// (VRML97 §4.6.5's node categories; X3D's containerField defaults come from these).
enum class NodeRole : uint32_t {
  none = 0,
  child = 1u << 0,          ///< may appear in a grouping node's children
  geometry = 1u << 1,
  appearance = 1u << 2,
  material = 1u << 3,
  texture = 1u << 4,        ///< 2D textures, 3D textures and TransferFunction
  textureTransform = 1u << 5,
  textureCoordinate = 1u << 6,
  coordinate = 1u << 7,
  color = 1u << 8,
  normal = 1u << 9,
  fontStyle = 1u << 10,
  metadata = 1u << 11,
  volumeStyle = 1u << 12,   ///< X3D volume rendering styles
  bindable = 1u << 13,
  sensor = 1u << 14,
  other = 1u << 15,         ///< anything else a specific field names (e.g. HAnim, NURBS parts)
};
constexpr NodeRole operator|(NodeRole a, NodeRole b) {
  return static_cast<NodeRole>(static_cast<uint32_t>(a) | static_cast<uint32_t>(b));
}
constexpr bool hasRole(NodeRole set, NodeRole role) {
  return (static_cast<uint32_t>(set) & static_cast<uint32_t>(role)) != 0;
}

/// One entry of a node type's interface: name, type, access and default value; for
/// SFNode/MFNode fields, the roles a value must have (none: any node).
struct FieldDecl {
  std::string name;
  FieldType type = FieldType::SFBool;
  FieldAccess access = FieldAccess::field;
  FieldValue defaultValue;
  NodeRole accepts = NodeRole::none;
  /// For a VRML97 node type: a field that X3D added to it (a VRML97 file may not use it).
  bool x3dOnly = false;
};

/// Which standard first defined a node type.
enum class NodeOrigin : uint8_t { vrml97, x3d, extension, proto, script };

/// A node type's interface: the one table that drives parsing, writing, ROUTE checks and
/// event delivery. Built-in types live in the NodeRegistry; PROTOs and Scripts make their own.
struct NodeType {
  std::string name;
  NodeOrigin origin = NodeOrigin::vrml97;
  NodeRole roles = NodeRole::none;
  std::vector<FieldDecl> fields;
  /// X3D component and level this type belongs to ("Grouping", 1); empty for VRML97-only
  /// and extension types.
  std::string component;
  int componentLevel = 0;
  /// True where a node declares fields of its own, as Script and X3D's shader nodes do.
  bool userFields = false;

  /// Index of the field or event named `name`, or -1. For exposedFields, "set_x" and
  /// "x_changed" find "x".
  int findField(std::string_view fieldName) const;
  /// Index of the field named exactly `name` (no set_/_changed forms), or -1.
  int findExactField(std::string_view fieldName) const;
};

/// An instance of a node type. Field values are indexed as the type's `fields`; nodes are
/// owned by the Scene that created them, and point at each other with plain pointers.
class Node {
public:
  Node(std::shared_ptr<const NodeType> type, SourceLocation location);

  const NodeType& type() const { return *type_; }
  const std::shared_ptr<const NodeType>& typePtr() const { return type_; }
  const SourceLocation& location() const { return location_; }

  /// The DEF name, empty if none.
  const std::string& name() const { return name_; }
  void setName(std::string name) { name_ = std::move(name); }

  FieldValue& value(size_t index) { return values_[index]; }
  const FieldValue& value(size_t index) const { return values_[index]; }
  size_t valueCount() const { return values_.size(); }

  /// The value of the field called `name` as T; throws std::bad_variant_access on a type
  /// mismatch and std::out_of_range on an unknown name (a programming error, not input).
  template <class T>
  const T& get(std::string_view name) const {
    return std::get<T>(values_[checkedIndex(name)]);
  }
  template <class T>
  void set(std::string_view name, T value) {
    values_[checkedIndex(name)] = std::move(value);
  }
  /// Pointer to the value of field `name` as T, or null when there is no such field or it
  /// holds another type. For traversals that must not throw on unusual PROTO interfaces.
  template <class T>
  const T* find(std::string_view name) const {
    int i = type_->findExactField(name);
    return i < 0 ? nullptr : std::get_if<T>(&values_[static_cast<size_t>(i)]);
  }

  /// For a PROTO instance: the nodes of its expanded body; the first is the one that
  /// renders (VRML97 §4.8.3). Empty for built-in nodes.
  std::vector<Node*> protoBody;
  /// For a PROTO instance: the definition it was expanded from (null for an unresolved
  /// EXTERNPROTO, whose instance renders nothing).
  const ProtoDefinition* proto = nullptr;
  /// For a PROTO instance: which fields of its own body copies are IS'd to which of its
  /// fields, so the runtime can forward events both ways.
  std::vector<IsBinding> isBindings;
  /// Bumped each time the event runtime sets one of this node's fields, so caches keyed by
  /// node (tessellated meshes) can tell that it changed.
  uint64_t revision = 0;

  /// Replaces the type by one that extends it with fields appended (a Script's declared
  /// interface, read after the node was DEF'd); existing values keep their indices.
  void extendType(std::shared_ptr<const NodeType> extended);

private:
  size_t checkedIndex(std::string_view name) const;

  std::shared_ptr<const NodeType> type_;
  SourceLocation location_;
  std::string name_;
  std::vector<FieldValue> values_;
};

/// The value of field `name` as T, or `fallback` when the node has no such field of that
/// type (an unusual PROTO interface, say): for traversals that must not throw.
template <class T>
T valueOr(const Node& node, std::string_view name, T fallback) {
  const T* value = node.find<T>(name);
  return value ? *value : fallback;
}

/// For a PROTO instance, the node its body renders as (following nested PROTOs); the node
/// itself otherwise. Null for a PROTO whose body is empty.
Node* renderedNode(Node* node);
const Node* renderedNode(const Node* node);

}  // namespace volscene
