#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nodes/node.h"

namespace volscene {

struct ProtoDefinition;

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

/// X3D `IMPORT inlineName.exportedName AS localName`.
struct ImportStatement {
  std::string inlineName, exportedName, localName;
  SourceLocation location;
};

/// X3D `EXPORT localName AS exportedName` (exportedName equals localName without AS).
struct ExportStatement {
  std::string localName, exportedName;
  SourceLocation location;
};

/// A parsed world: owns every node it contains (including PROTO bodies and instances),
/// and lists the root nodes, routes and declarations in file order.
class Scene {
 public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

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
  /// Top-level PROTO and EXTERNPROTO declarations by name (what `file.wrl#Name` finds).
  std::map<std::string, ProtoDefinition*, std::less<>> namedProtos;
  std::vector<ImportStatement> imports;
  std::vector<ExportStatement> exports;

  /// Makes a PROTO/EXTERNPROTO definition owned by this scene (nested ones included).
  ProtoDefinition* createProto();
  const std::vector<std::unique_ptr<ProtoDefinition>>& protos() const { return protos_; }

  /// Takes ownership of a scene read for an Inline or an EXTERNPROTO url.
  Scene* addSubscene(std::unique_ptr<Scene> scene);
  /// The world each loaded Inline node shows (Inlines naming the same file share one).
  std::map<const Node*, Scene*> inlineScenes;

 private:
  std::vector<std::unique_ptr<Node>> nodes_;
  std::vector<std::unique_ptr<ProtoDefinition>> protos_;
  std::vector<std::unique_ptr<Scene>> subscenes_;
};

}  // namespace volscene
