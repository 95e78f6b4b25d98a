#include "nodes/node.h"

#include <stdexcept>

namespace volscene {

int NodeType::findExactField(std::string_view fieldName) const {
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == fieldName) return static_cast<int>(i);
  return -1;
}

int NodeType::findField(std::string_view fieldName) const {
  int exact = findExactField(fieldName);
  if (exact >= 0) return exact;
  auto exposed = [&](std::string_view base) {
    int i = findExactField(base);
    return i >= 0 && fields[static_cast<size_t>(i)].access == FieldAccess::exposedField ? i : -1;
  };
  constexpr std::string_view setPrefix = "set_";
  constexpr std::string_view changedSuffix = "_changed";
  if (fieldName.starts_with(setPrefix)) return exposed(fieldName.substr(setPrefix.size()));
  if (fieldName.ends_with(changedSuffix))
    return exposed(fieldName.substr(0, fieldName.size() - changedSuffix.size()));
  return -1;
}

Node::Node(std::shared_ptr<const NodeType> type, SourceLocation location)
    : type_(std::move(type)), location_(std::move(location)) {
  values_.reserve(type_->fields.size());
  for (const FieldDecl& decl : type_->fields) values_.push_back(decl.defaultValue);
}

void Node::extendType(std::shared_ptr<const NodeType> extended) {
  type_ = std::move(extended);
  for (size_t i = values_.size(); i < type_->fields.size(); ++i)
    values_.push_back(type_->fields[i].defaultValue);
}

size_t Node::checkedIndex(std::string_view name) const {
  int i = type_->findExactField(name);
  if (i < 0) throw std::out_of_range(type_->name + " has no field " + std::string(name));
  return static_cast<size_t>(i);
}

const Node* renderedNode(const Node* node) {
  // PROTO bodies cannot contain their own instance (the parser rejects recursion), so this
  // walk ends; the depth guard only protects against a malformed graph built through the API.
  for (int depth = 0; node && node->type().origin == NodeOrigin::proto; ++depth) {
    if (node->protoBody.empty() || depth >= 1000) return nullptr;
    node = node->protoBody.front();
  }
  return node;
}

Node* renderedNode(Node* node) {
  return const_cast<Node*>(renderedNode(static_cast<const Node*>(node)));
}

}  // namespace volscene
