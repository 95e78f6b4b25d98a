#include "nodes/scene.h"

#include "nodes/proto.h"

namespace volscene {

Scene::Scene() = default;
Scene::~Scene() = default;

Node* Scene::createNode(std::shared_ptr<const NodeType> type, SourceLocation location) {
  nodes_.push_back(std::make_unique<Node>(std::move(type), std::move(location)));
  return nodes_.back().get();
}

ProtoDefinition* Scene::createProto() {
  protos_.push_back(std::make_unique<ProtoDefinition>());
  return protos_.back().get();
}

Scene* Scene::addSubscene(std::unique_ptr<Scene> scene) {
  subscenes_.push_back(std::move(scene));
  return subscenes_.back().get();
}

}  // namespace volscene
