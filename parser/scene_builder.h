#pragma once
// What both encodings do to build a scene once they have read a name or a value: node
// creation by type name, DEF/USE tables and their scopes, PROTO declaration and
// instancing, IS connections, ROUTE checks, IMPORT/EXPORT, header statements, Inlines and
// EXTERNPROTO files, and the limits. The classic parser and the XML reader each read their
// own syntax and call these. Internal to the parser.
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "nodes/proto.h"
#include "parser/load_context.h"

namespace volscene {

/// A name or keyword as written, with where it was written.
struct Located {
  std::string_view text;
  SourceLocation location;
};

/// Builds one file's scene; see the file comment.
class SceneBuilder {
 public:
  /// `scene.header` says the file's encoding and version already.
  SceneBuilder(LoadContext& context, const std::string& fileName, Scene& scene, bool x3d);
  SceneBuilder(const SceneBuilder&) = delete;
  SceneBuilder& operator=(const SceneBuilder&) = delete;

  /// Makes a node, counting it against the node limit; null once the limit is hit.
  Node* createNode(std::shared_ptr<const NodeType> type, const SourceLocation& where);
  /// Copies a PROTO instance's body with its IS'd values (the first level is 1).
  void expand(Node* instance, size_t protoDepth);
  /// Reads the world an Inline node names, when urls are read.
  void loadInline(Node* node);

 protected:
  /// The DEF/USE names, PROTOs and ROUTEs of a file, a PROTO body or a field default.
  struct Scope {
    Scope* parent = nullptr;  // for PROTO lookup only: DEF names do not cross scopes
    std::map<std::string, Node*, std::less<>>* names = nullptr;
    std::map<std::string, Node*, std::less<>> ownNames;
    // A PROTO interface default may USE the names DEF'd before the PROTO, as Castle Game
    // Engine reads it; its own DEFs stay its own.
    const std::map<std::string, Node*, std::less<>>* outerNames = nullptr;
    std::unordered_map<std::string, ProtoDefinition*> protos;
    std::unordered_set<std::string> skippedNames;  // DEFs of skipped unknown nodes
    ProtoDefinition* proto = nullptr;              // the PROTO whose body this is: IS is allowed
    std::vector<Route>* routes = nullptr;
  };
  /// Opens a scope for as long as it lives.
  struct ScopeGuard {
    SceneBuilder& b;
    Scope scope;
    ScopeGuard(SceneBuilder& builder, ProtoDefinition* proto, std::vector<Route>* routes)
        : b(builder) {
      scope.parent = b.scope_;
      scope.names = &scope.ownNames;
      scope.proto = proto;
      scope.routes = routes;
      b.scope_ = &scope;
    }
    ~ScopeGuard() { b.scope_ = scope.parent; }
    ScopeGuard(const ScopeGuard&) = delete;
    ScopeGuard& operator=(const ScopeGuard&) = delete;
  };
  /// A PROTO interface default being read: its own scope, and a template like a body.
  struct DefaultGuard {
    ScopeGuard guard;
    DefaultGuard(SceneBuilder& builder, ProtoDefinition& def)
        : guard(builder, nullptr, &def.routes) {
      guard.scope.outerNames = guard.scope.parent->names;
      ++builder.templateDepth_;
    }
    ~DefaultGuard() { --guard.b.templateDepth_; }
  };
  /// A PROTO body being read.
  struct BodyGuard {
    ScopeGuard guard;
    BodyGuard(SceneBuilder& builder, ProtoDefinition* def) : guard(builder, def, &def->routes) {
      ++builder.templateDepth_;
      builder.defining_.push_back(def);
      ++builder.depth_;
    }
    ~BodyGuard() {
      --guard.b.depth_;
      guard.b.defining_.pop_back();
      --guard.b.templateDepth_;
    }
  };

  void error(const SourceLocation& where, std::string message) {
    context_.diagnostics.error(where, std::move(message));
  }
  void warning(const SourceLocation& where, std::string message) {
    context_.diagnostics.warning(where, std::move(message));
  }
  bool aborted() const { return context_.nodeLimitHit; }
  SourceLocation at(uint32_t line, uint32_t column) const { return {file_, line, column}; }

  /// Opens the file's top scope; finish() publishes its PROTOs.
  void begin(Scope& top);
  void finish(Scope& top);

  // Nodes.
  /// What a node type name stands for here: a PROTO in scope, a built-in type (a copy of
  /// its own for types with user fields), or nothing.
  struct TypeChoice {
    std::shared_ptr<const NodeType> type;
    std::shared_ptr<NodeType> userType;  // Script and shaders: extended by declarations
    const ProtoDefinition* proto = nullptr;
    bool selfInstance = false;  // a PROTO used in its own body: an error, not a skip
  };
  /// Looks `name` up; reports an unknown type (warning or error by option) and a PROTO
  /// instantiating itself, returning no type for both.
  TypeChoice chooseType(const Located& name);
  /// Reports a node nested deeper than the limit; true when it is.
  bool tooDeep(const Located& typeName);
  /// Creates the node for `choice`, DEF'd as `defName` when not empty, and opens it: its
  /// fields are read next, then endNode. Null once the node limit is hit.
  Node* beginNode(const TypeChoice& choice, const Located& typeName, std::string_view defName);
  /// Closes a node: expands a PROTO instance or loads an Inline outside templates.
  void endNode(Node* node);
  /// The node DEF'd as `name` for USE; null (reported unless it names a skipped node).
  Node* useNode(const Located& name, const SourceLocation& keyword);
  /// Reports a node that cannot stand where `accepts` asks; true when it can.
  bool checkRole(const NodeType& type, NodeRole accepts, const std::string& where,
                 const SourceLocation& at);
  /// Records the DEF name of a skipped node, so its USEs and ROUTEs are not reported.
  void skipName(std::string_view name) { scope_->skippedNames.insert(std::string(name)); }
  /// Declares a field of a node with user fields (Script, shaders). Returns the field's
  /// index, the same field's when it is declared again alike, or -1 on a clash (reported).
  int declareUserField(Node* node, const std::shared_ptr<NodeType>& userType, FieldDecl decl,
                       const Located& keyword, const Located& name);
  /// Index of the field `name` names on `type`; -1 after reporting an unknown field.
  int findFieldOf(const NodeType& type, const Located& name);
  /// Reports a value given to an eventIn or eventOut; true when the field can hold one.
  bool canHoldValue(const NodeType& type, int index, const Located& name);
  /// `node.field IS protoField` inside the current PROTO body.
  void bindIs(Node* node, int field, const Located& fieldName, const Located& protoField);

  // Declarations.
  /// A new PROTO or EXTERNPROTO definition (not yet visible).
  ProtoDefinition* newProto(const Located& name, const SourceLocation& keyword, bool external);
  /// Adds a field to a PROTO interface or a user-field type; false on a clash (reported).
  bool addDeclaration(NodeType& type, FieldDecl decl, const SourceLocation& where,
                      const std::string& owner);
  /// Makes a PROTO or EXTERNPROTO visible in the current scope.
  void declare(ProtoDefinition* def) {
    scope_->protos[def->type->name] = def;
    if (scope_->proto) scope_->proto->declarations.push_back(def);
  }
  /// After a PROTO body: the interface takes the roles of the first body node.
  void finishProto(ProtoDefinition* def);
  /// Declares an EXTERNPROTO and resolves its urls (when urls are read).
  void resolveExternProto(ProtoDefinition* def, const SourceLocation& keyword);
  /// ROUTE from.fromField TO to.toField, checked against the nodes' interfaces.
  void addRoute(const Located& fromNode, const Located& fromField, const Located& toNode,
                const Located& toField, const SourceLocation& keyword);
  void addImport(const Located& inlineName, const Located& exported, const Located& local,
                 const SourceLocation& keyword);
  void addExport(const Located& local, const Located& exported, const SourceLocation& keyword);

  // Header statements.
  void setProfile(const Located& name);
  void addComponent(const Located& name, int level, const SourceLocation& levelAt);
  void addUnit(const Located& category, const Located& name, double factor,
               const SourceLocation& keyword);

  LoadContext& context_;
  const ParseOptions& options_;
  /// The options' registry, else the built-in one for the file's version (X3D 4's access
  /// types differ).
  const NodeRegistry& registry_;
  std::shared_ptr<const std::string> file_;
  Scene& scene_;
  bool x3d_;
  Scope* scope_ = nullptr;
  int templateDepth_ = 0;  // > 0 inside PROTO bodies and interface defaults
  size_t depth_ = 0;
  std::vector<Node*> open_;                       // nodes whose body is being read
  std::vector<const ProtoDefinition*> defining_;  // PROTOs whose body is being read

 private:
  void copyNodeDefaults(Node* instance);
  ProtoDefinition* findProto(std::string_view name) const;
  friend class Copier;
};

/// "\"text\"", for messages.
std::string inQuotes(std::string_view s);

}  // namespace volscene
