#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nodes/node.h"

namespace volscene {

/// ROUTE fromNode.fromField TO toNode.toField, with field indices into the nodes' types.
struct Route {
  Node* fromNode = nullptr;
  int fromField = -1;
  Node* toNode = nullptr;
  int toField = -1;
  SourceLocation location;
};

/// The file's encoding line and X3D header statements.
struct WorldHeader {
  enum class Encoding : uint8_t { vrml97, x3d };
  Encoding encoding = Encoding::vrml97;
  /// "2.0" for VRML97, "3.0" … "4.1" for X3D.
  std::string version = "2.0";
  std::string profile;
  std::vector<std::pair<std::string, int>> components;
  /// UNIT category name conversionFactor.
  struct Unit {
    std::string category, name;
    double conversionFactor = 1.0;
  };
  std::vector<Unit> units;
  std::vector<std::pair<std::string, std::string>> meta;
};

/// A parsed world: owns every node it contains (including PROTO bodies and instances),
/// and lists the root nodes, routes and declarations in file order.
class Scene {
public:
  /// Makes a node owned by this scene.
  Node* createNode(std::shared_ptr<const NodeType> type, SourceLocation location);
  size_t nodeCount() const { return nodes_.size(); }

  /// The file this scene was read from, used to resolve relative urls.
  std::string url;
  WorldHeader header;
  std::vector<Node*> rootNodes;
  std::vector<Route> routes;
  /// Top-level DEF names (the last DEF of a name wins, as VRML97 §4.6.2 says).
  std::map<std::string, Node*, std::less<>> namedNodes;

private:
  std::vector<std::unique_ptr<Node>> nodes_;
};

}  // namespace volscene
