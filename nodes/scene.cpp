#include "nodes/scene.h"

namespace volscene {

Node* Scene::createNode(std::shared_ptr<const NodeType> type, SourceLocation location) {
  nodes_.push_back(std::make_unique<Node>(std::move(type), std::move(location)));
  return nodes_.back().get();
}

}  // namespace volscene
