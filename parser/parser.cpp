#include "parser/parser.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <filesystem>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "nodes/proto.h"
#include "parser/load_context.h"
#include "parser/tokenizer.h"

namespace volscene {
namespace {

using enum FieldType;

// X3D 4.0's components and their highest levels (ISO/IEC 19775-1 Table 7.x and Annex).
constexpr std::array<std::pair<std::string_view, int>, 37> componentLevels = {{
    {"CADGeometry", 2},
    {"Core", 2},
    {"CubeMapTexturing", 3},
    {"DIS", 2},
    {"EnvironmentalEffects", 4},
    {"EnvironmentalSensor", 3},
    {"EventUtilities", 1},
    {"Followers", 1},
    {"Geometry2D", 2},
    {"Geometry3D", 4},
    {"Geospatial", 2},
    {"Grouping", 3},
    {"H-Anim", 3},
    {"HAnim", 3},
    {"Interpolation", 5},
    {"KeyDeviceSensor", 2},
    {"Layering", 1},
    {"Layout", 2},
    {"Lighting", 3},
    {"Navigation", 3},
    {"Networking", 4},
    {"NURBS", 4},
    {"ParticleSystems", 3},
    {"Picking", 3},
    {"PointingDeviceSensor", 1},
    {"Rendering", 5},
    {"RigidBodyPhysics", 2},
    {"Scripting", 1},
    {"Shaders", 1},
    {"Shape", 5},
    {"Sound", 3},
    {"Text", 1},
    {"TextureProjection", 2},
    {"Texturing", 4},
    {"Texturing3D", 2},
    {"Time", 2},
    {"VolumeRendering", 4},
}};

constexpr std::array<std::string_view, 8> profiles = {
    "Core",      "Interchange", "Interactive",    "MPEG-4",
    "Immersive", "Full",        "CADInterchange", "MedicalInterchange"};

bool isAccessKeyword(std::string_view s) {
  return fieldAccessFromName(s).has_value();
}

std::string inQuotes(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::end:
      return "end of file";
    case TokenKind::string:
      return "string \"" + std::string(t.text.substr(0, 40)) + "\"";
    case TokenKind::error:
      return t.text.size() == 1 ? inQuotes(t.text) : std::string(t.text);
    default:
      return inQuotes(t.text.substr(0, 60));
  }
}

// "an eventIn", "a field".
std::string article(std::string_view word) {
  const bool vowel = std::string_view("aeiou").find(word[0]) != std::string_view::npos;
  return (vowel ? "an " : "a ") + std::string(word);
}

std::string roleNames(NodeRole roles) {
  static constexpr std::array<std::string_view, 16> names = {"child",
                                                             "geometry",
                                                             "appearance",
                                                             "material",
                                                             "texture",
                                                             "textureTransform",
                                                             "textureCoordinate",
                                                             "coordinate",
                                                             "color",
                                                             "normal",
                                                             "fontStyle",
                                                             "metadata",
                                                             "volumeStyle",
                                                             "bindable",
                                                             "sensor",
                                                             "other"};
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (!hasRole(roles, static_cast<NodeRole>(1u << i))) continue;
    if (!out.empty()) out += " or ";
    out += names[i];
  }
  return out;
}

// The access a field name has on a type: "set_x" of an exposedField is its eventIn,
// "x_changed" its eventOut.
FieldAccess effectiveAccess(const NodeType& type, int index, std::string_view name) {
  const FieldDecl& decl = type.fields[static_cast<size_t>(index)];
  if (decl.name == name) return decl.access;
  return name.starts_with("set_") ? FieldAccess::eventIn : FieldAccess::eventOut;
}

// VRML97 §4.8.3 Table 4.4: a body exposedField may stand for any interface kind, every
// other body kind only for the same kind.
bool isCompatible(FieldAccess body, FieldAccess interface) {
  return body == FieldAccess::exposedField || body == interface;
}

class Parser;

// Deep-copies template nodes (a PROTO body or the defaults of its interface), keeping
// DEF/USE sharing and self-references, then expands the PROTO instances among the copies.
class Copier {
 public:
  Copier(Parser& parser, size_t protoDepth) : parser_(parser), protoDepth_(protoDepth) {}
  Node* copy(const Node* node);
  FieldValue copyValue(const FieldValue& value);
  Node* copied(const Node* node) const {
    auto it = copies_.find(node);
    return it == copies_.end() ? nullptr : it->second;
  }
  void finish();

 private:
  Parser& parser_;
  size_t protoDepth_;
  std::unordered_map<const Node*, Node*> copies_;
  std::vector<Node*> created_;
};

class Parser {
 public:
  Parser(LoadContext& context, std::string_view text, const std::string& fileName, Scene& scene,
         bool x3d)
      : context_(context),
        options_(context.options),
        tokens_(text, x3d),
        file_(std::make_shared<const std::string>(fileName)),
        scene_(scene),
        x3d_(x3d) {}

  void parseFile();

  Node* createNode(std::shared_ptr<const NodeType> type, const SourceLocation& where);
  void expand(Node* instance, size_t protoDepth);
  void loadInline(Node* node);

 private:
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
  struct ScopeGuard {
    Parser& p;
    Scope scope;
    ScopeGuard(Parser& parser, ProtoDefinition* proto, std::vector<Route>* routes) : p(parser) {
      scope.parent = p.scope_;
      scope.names = &scope.ownNames;
      scope.proto = proto;
      scope.routes = routes;
      p.scope_ = &scope;
    }
    ~ScopeGuard() { p.scope_ = scope.parent; }
    ScopeGuard(const ScopeGuard&) = delete;
    ScopeGuard& operator=(const ScopeGuard&) = delete;
  };
  struct Context {
    const std::string& where;  // "Transform.translation"
    FieldType type;
  };

  SourceLocation at(const Token& t) const { return {file_, t.line, t.column}; }
  void error(const Token& t, std::string message) {
    context_.diagnostics.error(at(t), std::move(message));
  }
  void warning(const Token& t, std::string message) {
    context_.diagnostics.warning(at(t), std::move(message));
  }
  bool aborted() const { return context_.nodeLimitHit; }
  bool peekIs(std::string_view text) {
    const Token& t = tokens_.peek();
    return t.kind == TokenKind::identifier && t.text == text;
  }
  bool peekKind(TokenKind kind) { return tokens_.peek().kind == kind; }
  bool expectIdentifier(Token& out, const std::string& what);
  bool expectKind(TokenKind kind, std::string_view symbol, const std::string& what);

  // Statements.
  bool parseStatement(std::vector<Node*>* rootNodes);
  /// Reads a PROTO, EXTERNPROTO or ROUTE statement that `keyword` starts, where a node
  /// body or MFNode list holds one; false when `keyword` starts none.
  bool parseDeclaration(const Token& keyword);
  void parseHeaderStatement(const Token& keyword);
  void parseProto(const Token& keyword);
  void parseExternProto(const Token& keyword);
  bool parseInterface(ProtoDefinition& def, bool external);
  void parseRoute(const Token& keyword);
  void parseImport(const Token& keyword);
  void parseExport(const Token& keyword);
  bool addDeclaration(NodeType& type, FieldDecl decl, const Token& at, const std::string& owner);
  /// Makes a PROTO or EXTERNPROTO visible in the current scope.
  void declare(ProtoDefinition* def) {
    scope_->protos[def->type->name] = def;
    if (scope_->proto) scope_->proto->declarations.push_back(def);
  }

  // Nodes.
  struct NodeResult {
    Node* node = nullptr;
    bool ok = true;
  };
  NodeResult parseNode(const std::string& where, NodeRole accepts);
  NodeResult parseUse(const Token& keyword);
  ProtoDefinition* findProto(std::string_view name) const;
  void parseNodeBody(Node* node, const std::shared_ptr<NodeType>& scriptType);
  void parseScriptDeclaration(Node* node, const std::shared_ptr<NodeType>& scriptType,
                              const Token& keyword);
  void parseIs(Node* node, int field, const Token& fieldToken);
  void copyNodeDefaults(Node* instance);

  // Values.
  bool parseValue(FieldValue& out, FieldType type, NodeRole accepts, const std::string& where);
  bool mismatch(const Context& c);
  bool readBool(bool& out, const Context& c);
  bool readInt(int32_t& out, const Context& c);
  template <class T>
  bool readReal(T& out, const Context& c);
  template <int N, class T>
  bool readVec(glm::vec<N, T>& out, const Context& c);
  template <int N, class T>
  bool readMatrix(glm::mat<N, N, T>& out, const Context& c);
  bool readString(std::string& out, const Context& c);
  bool readRotation(Rotation& out, const Context& c);
  bool readImage(PixelImage& out, const Context& c);
  bool readNodeValue(Node*& out, NodeRole accepts, const std::string& where);
  template <class T, class Read>
  bool readList(FieldValue& out, Read read);
  template <class T, class Read>
  bool readSingle(FieldValue& out, Read read);

  // Recovery.
  /// Skips a {…} or […] group; DEF names inside go to `defNames` when given.
  /// `level` counts groups already opened (their opening token read).
  void skipBalanced(std::unordered_set<std::string>* defNames = nullptr, int level = 0);
  void skipValue();
  void resync(const NodeType& type);

  LoadContext& context_;
  const ParseOptions& options_;
  Tokenizer tokens_;
  std::shared_ptr<const std::string> file_;
  Scene& scene_;
  bool x3d_;
  Scope* scope_ = nullptr;
  int templateDepth_ = 0;  // > 0 inside PROTO bodies and interface defaults
  size_t depth_ = 0;
  std::vector<Node*> open_;                       // nodes whose body is being read
  std::vector<const ProtoDefinition*> defining_;  // PROTOs whose body is being read
};

// ---------------------------------------------------------------------------------------
// Copier

Node* Copier::copy(const Node* node) {
  if (!node) return nullptr;
  if (Node* done = copied(node)) return done;
  Node* out = parser_.createNode(node->typePtr(), node->location());
  if (!out) return nullptr;
  copies_[node] = out;
  created_.push_back(out);
  out->setName(node->name());
  out->proto = node->proto;
  for (size_t i = 0; i < node->valueCount(); ++i) out->value(i) = copyValue(node->value(i));
  return out;
}

FieldValue Copier::copyValue(const FieldValue& value) {
  if (auto* node = std::get_if<Node*>(&value)) return copy(*node);
  if (auto* nodes = std::get_if<std::vector<Node*>>(&value)) {
    std::vector<Node*> out;
    out.reserve(nodes->size());
    for (Node* n : *nodes)
      if (Node* c = copy(n)) out.push_back(c);
    return out;
  }
  return value;
}

void Copier::finish() {
  // Expansion may create further nodes; index rather than iterate.
  for (size_t i = 0; i < created_.size(); ++i) {
    Node* node = created_[i];
    if (node->type().origin == NodeOrigin::proto && node->proto)
      parser_.expand(node, protoDepth_ + 1);
    else
      parser_.loadInline(node);
  }
}

// ---------------------------------------------------------------------------------------
// Nodes and PROTO expansion

Node* Parser::createNode(std::shared_ptr<const NodeType> type, const SourceLocation& where) {
  if (context_.nodeLimitHit) return nullptr;
  if (++context_.nodeCount > options_.maxNodes) {
    context_.nodeLimitHit = true;
    context_.diagnostics.error(where, "too many nodes: more than the limit of " +
                                          std::to_string(options_.maxNodes) +
                                          " (PROTO expansions and Inlines included)");
    return nullptr;
  }
  return scene_.createNode(std::move(type), where);
}

void Parser::expand(Node* instance, size_t protoDepth) {
  const ProtoDefinition* def = instance->proto;
  if (!def) return;
  if (protoDepth > options_.maxProtoDepth) {
    context_.diagnostics.error(instance->location(),
                               "PROTO " + inQuotes(instance->type().name) +
                                   ": instances nested deeper than the limit of " +
                                   std::to_string(options_.maxProtoDepth));
    return;
  }
  // Interface field j of the definition is the instance's field mapped[j] (-1: not
  // declared by an EXTERNPROTO, so the definition's default applies).
  std::vector<int> mapped(def->type->fields.size(), -1);
  for (size_t j = 0; j < mapped.size(); ++j) {
    const FieldDecl& d = def->type->fields[j];
    int i = instance->type().findExactField(d.name);
    if (i >= 0 && instance->type().fields[static_cast<size_t>(i)].type == d.type) mapped[j] = i;
  }
  Copier copier(*this, protoDepth);
  for (const Node* root : def->body)
    if (Node* c = copier.copy(root)) instance->protoBody.push_back(c);
  for (const IsBinding& b : def->bindings) {
    Node* target = copier.copied(b.node);
    if (!target) continue;
    const size_t protoField = static_cast<size_t>(b.protoField);
    const int i = mapped[protoField];
    const FieldAccess access = def->type->fields[protoField].access;
    if (access == FieldAccess::field || access == FieldAccess::exposedField)
      target->value(static_cast<size_t>(b.field)) =
          i >= 0 ? instance->value(static_cast<size_t>(i))
                 : copier.copyValue(def->type->fields[protoField].defaultValue);
    if (i >= 0) instance->isBindings.push_back({target, b.field, i});
  }
  for (const Route& r : def->routes) {
    Node* from = copier.copied(r.fromNode);
    Node* to = copier.copied(r.toNode);
    if (from && to) scene_.routes.push_back({from, r.fromField, to, r.toField, r.location});
  }
  copier.finish();
}

void Parser::copyNodeDefaults(Node* instance) {
  // An instance's own values are real nodes; defaults holding nodes are templates of the
  // definition and need a copy of their own.
  Copier copier(*this, 0);
  bool any = false;
  for (size_t i = 0; i < instance->valueCount(); ++i) {
    const FieldValue& v = instance->value(i);
    const FieldValue& d = instance->type().fields[i].defaultValue;
    auto* one = std::get_if<Node*>(&v);
    auto* many = std::get_if<std::vector<Node*>>(&v);
    const bool isDefault = (one && *one && *one == std::get<Node*>(d)) ||
                           (many && !many->empty() && *many == std::get<std::vector<Node*>>(d));
    if (isDefault) {
      instance->value(i) = copier.copyValue(v);
      any = true;
    }
  }
  if (any) copier.finish();
}

void Parser::loadInline(Node* node) {
  if (node->type().name != "Inline" || node->type().origin == NodeOrigin::proto) return;
  if (!options_.loadUrls || templateDepth_ > 0) return;
  const auto* urls = node->find<std::vector<std::string>>("url");
  if (!urls || urls->empty()) return;
  Scene* loaded = loadFromUrls(context_, scene_, *urls, *file_, node->location(), "Inline", true,
                               [](Scene&, std::string_view) { return true; });
  if (loaded) scene_.inlineScenes[node] = loaded;
}

ProtoDefinition* Parser::findProto(std::string_view name) const {
  const std::string key(name);
  for (const Scope* s = scope_; s; s = s->parent) {
    auto it = s->protos.find(key);
    if (it != s->protos.end()) return it->second;
  }
  return nullptr;
}

Parser::NodeResult Parser::parseUse(const Token& keyword) {
  Token name;
  if (!expectIdentifier(name, "a node name after USE")) return {nullptr, false};
  Node* node = nullptr;
  if (auto it = scope_->names->find(name.text); it != scope_->names->end())
    node = it->second;
  else if (scope_->outerNames)
    if (auto outer = scope_->outerNames->find(name.text); outer != scope_->outerNames->end())
      node = outer->second;
  if (!node) {
    if (!scope_->skippedNames.count(std::string(name.text)))
      error(name, "USE of undefined name " + inQuotes(name.text) +
                      " (DEF names do not cross PROTO or field-default scopes)");
    return {nullptr, true};
  }
  if (std::find(open_.begin(), open_.end(), node) != open_.end() &&
      !open_.back()->type().userFields) {
    error(keyword,
          "USE " + inQuotes(name.text) + " inside its own DEF would make the scene graph a cycle");
    return {nullptr, true};
  }
  return {node, true};
}

Parser::NodeResult Parser::parseNode(const std::string& where, NodeRole accepts) {
  Token first = tokens_.next();
  if (first.kind == TokenKind::identifier && first.text == "NULL") return {nullptr, true};
  if (first.kind == TokenKind::identifier && first.text == "USE") {
    NodeResult r = parseUse(first);
    if (r.node && accepts != NodeRole::none && !hasRole(r.node->type().roles, accepts)) {
      error(first, where + ": expected " + article(roleNames(accepts)) + " node, got " +
                       inQuotes(r.node->type().name));
      r.node = nullptr;
    }
    return r;
  }
  Token defName;
  Token typeToken = first;
  if (first.kind == TokenKind::identifier && first.text == "DEF") {
    if (!expectIdentifier(defName, "a node name after DEF")) return {nullptr, false};
    typeToken = tokens_.next();
  }
  if (typeToken.kind != TokenKind::identifier) {
    error(typeToken, where + ": expected a node, got " + describe(typeToken));
    return {nullptr, false};
  }
  if (!peekKind(TokenKind::leftBrace)) {
    error(tokens_.peek(), where + ": expected \"{\" after " + inQuotes(typeToken.text) + ", got " +
                              describe(tokens_.peek()));
    return {nullptr, false};
  }
  if (depth_ >= options_.maxNestingDepth) {
    error(typeToken, "nodes nested deeper than the limit of " +
                         std::to_string(options_.maxNestingDepth) + "; " +
                         inQuotes(typeToken.text) + " skipped");
    skipBalanced();
    if (!defName.text.empty()) scope_->skippedNames.insert(std::string(defName.text));
    return {nullptr, false};
  }

  std::shared_ptr<const NodeType> type;
  std::shared_ptr<NodeType> scriptType;
  const ProtoDefinition* proto = findProto(typeToken.text);
  if (proto) {
    if (std::find(defining_.begin(), defining_.end(), proto) != defining_.end()) {
      error(typeToken, "PROTO " + inQuotes(typeToken.text) + " instantiates itself");
      skipBalanced();
      return {nullptr, false};
    }
    type = proto->type;
  } else if (auto known = context_.registry.find(typeToken.text); known && known->userFields) {
    // Script and the shader nodes declare fields of their own: each node gets its own type.
    scriptType = std::make_shared<NodeType>(*known);
    // A VRML97 Script may declare a field of a name X3D gave the type (metadata, say).
    if (!x3d_) std::erase_if(scriptType->fields, [](const FieldDecl& d) { return d.x3dOnly; });
    if (known->name == "Script") {
      scriptType->origin = NodeOrigin::script;
      context_.diagnostics.warnOnce("Script", at(typeToken), "Script nodes are parsed but not run");
    }
    type = scriptType;
  } else {
    type = std::move(known);
  }
  if (!type) {
    std::string message = "unknown node type " + inQuotes(typeToken.text) + " skipped";
    if (options_.unknownNodesAreErrors)
      error(typeToken, message);
    else
      warning(typeToken, message);
    skipBalanced(&scope_->skippedNames);
    if (!defName.text.empty()) scope_->skippedNames.insert(std::string(defName.text));
    return {nullptr, true};
  }
  Node* node = createNode(type, at(typeToken));
  if (!node) {
    skipBalanced();
    return {nullptr, false};
  }
  if (proto) node->proto = proto->external ? proto->resolved : proto;
  if (!defName.text.empty()) {
    node->setName(std::string(defName.text));
    (*scope_->names)[node->name()] = node;
    scope_->skippedNames.erase(node->name());
  }
  tokens_.next();  // '{'
  open_.push_back(node);
  ++depth_;
  parseNodeBody(node, scriptType);
  --depth_;
  open_.pop_back();
  if (templateDepth_ == 0 && !aborted()) {
    if (type->origin == NodeOrigin::proto) {
      copyNodeDefaults(node);
      expand(node, 1);
    } else {
      loadInline(node);
    }
  }
  if (accepts != NodeRole::none && !hasRole(type->roles, accepts)) {
    error(typeToken, where + ": expected " + article(roleNames(accepts)) + " node, got " +
                         inQuotes(typeToken.text));
    return {nullptr, true};
  }
  return {node, true};
}

void Parser::parseNodeBody(Node* node, const std::shared_ptr<NodeType>& scriptType) {
  const std::string& typeName = node->type().name;
  while (!aborted()) {
    Token t = tokens_.next();
    if (t.kind == TokenKind::rightBrace) return;
    if (t.kind == TokenKind::end) {
      error(t, typeName + ": expected \"}\" to close the node, got end of file");
      return;
    }
    if (t.kind != TokenKind::identifier) {
      error(t, typeName + ": expected a field name, got " + describe(t));
      if (t.kind == TokenKind::leftBracket || t.kind == TokenKind::leftBrace) {
        skipBalanced(nullptr, 1);  // the opening token is read already
      }
      continue;
    }
    if (parseDeclaration(t)) continue;
    if (scriptType && isAccessKeyword(t.text)) {
      parseScriptDeclaration(node, scriptType, t);
      continue;
    }
    const NodeType& type = node->type();
    int index = type.findField(t.text);
    if (index < 0) {
      error(t, typeName + ": unknown field " + inQuotes(t.text));
      if (peekIs("IS")) {
        tokens_.next();
        tokens_.next();
      } else {
        skipValue();
      }
      continue;
    }
    if (peekIs("IS")) {
      tokens_.next();
      parseIs(node, index, t);
      continue;
    }
    const FieldDecl& decl = type.fields[static_cast<size_t>(index)];
    FieldAccess access = effectiveAccess(type, index, t.text);
    if (access == FieldAccess::eventIn || access == FieldAccess::eventOut) {
      error(t, typeName + "." + std::string(t.text) + ": " + article(fieldAccessName(access)) +
                   " cannot be given a value");
      skipValue();
      continue;
    }
    const std::string where = typeName + "." + decl.name;
    if (!parseValue(node->value(static_cast<size_t>(index)), decl.type, decl.accepts, where))
      resync(type);
  }
}

void Parser::parseScriptDeclaration(Node* node, const std::shared_ptr<NodeType>& scriptType,
                                    const Token& keyword) {
  const std::string& owner = scriptType->name;
  FieldAccess access = *fieldAccessFromName(keyword.text);
  if (access == FieldAccess::exposedField && !x3d_)
    error(keyword, owner + ": " + inQuotes(keyword.text) + " is not allowed in a VRML97 " + owner +
                       " (use field, eventIn or eventOut)");
  Token typeToken;
  Token name;
  if (!expectIdentifier(typeToken, owner + ": a field type") ||
      !expectIdentifier(name, owner + ": a field name"))
    return resync(node->type());
  auto type = fieldTypeFromName(typeToken.text);
  if (!type) {
    error(typeToken, owner + ": unknown field type " + inQuotes(typeToken.text));
    return resync(node->type());
  }
  FieldDecl decl{std::string(name.text), *type, access, defaultValueOf(*type)};
  if (int same = scriptType->findExactField(decl.name);
      same >= 0 && scriptType->fields[static_cast<size_t>(same)].type == *type &&
      scriptType->fields[static_cast<size_t>(same)].access == access) {
    // Declaring a field again to add another IS, or to give it a value besides its IS,
    // means the same field, as X3D browsers read it.
    if (peekIs("IS")) {
      tokens_.next();
      parseIs(node, same, name);
    } else if (access == FieldAccess::field || access == FieldAccess::exposedField) {
      if (!parseValue(node->value(static_cast<size_t>(same)), decl.type, NodeRole::none,
                      owner + "." + decl.name))
        resync(node->type());
    }
    return;
  }
  if (!addDeclaration(*scriptType, decl, name, owner)) {
    if (peekIs("IS")) {
      tokens_.next();
      tokens_.next();
    } else if (access == FieldAccess::field || access == FieldAccess::exposedField) {
      skipValue();
    }
    return;
  }
  node->extendType(scriptType);
  const int index = static_cast<int>(scriptType->fields.size() - 1);
  if (peekIs("IS")) {
    tokens_.next();
    parseIs(node, index, name);
    return;
  }
  if (access == FieldAccess::field || access == FieldAccess::exposedField) {
    const std::string where = owner + "." + decl.name;
    if (!parseValue(node->value(static_cast<size_t>(index)), decl.type, NodeRole::none, where))
      resync(node->type());
  }
}

void Parser::parseIs(Node* node, int field, const Token& fieldToken) {
  Token name;
  if (!expectIdentifier(name, "a PROTO field name after IS")) return;
  const NodeType& type = node->type();
  const std::string where = type.name + "." + std::string(fieldToken.text);
  ProtoDefinition* def = scope_->proto;
  if (!def) {
    error(fieldToken, where + ": IS outside a PROTO body");
    return;
  }
  int protoField = def->type->findExactField(name.text);
  if (protoField < 0) {
    error(name,
          where + ": PROTO " + inQuotes(def->type->name) + " has no field " + inQuotes(name.text));
    return;
  }
  const FieldDecl& bodyDecl = type.fields[static_cast<size_t>(field)];
  const FieldDecl& protoDecl = def->type->fields[static_cast<size_t>(protoField)];
  if (bodyDecl.type != protoDecl.type) {
    error(name, where + " (" + std::string(fieldTypeName(bodyDecl.type)) + ") IS " +
                    inQuotes(name.text) + " (" + std::string(fieldTypeName(protoDecl.type)) +
                    "): the types differ");
    return;
  }
  FieldAccess bodyAccess = effectiveAccess(type, field, fieldToken.text);
  if (!isCompatible(bodyAccess, protoDecl.access)) {
    error(name, where + ": " + article(fieldAccessName(bodyAccess)) + " cannot be IS'd to the " +
                    std::string(fieldAccessName(protoDecl.access)) + " " + inQuotes(name.text));
    return;
  }
  def->bindings.push_back({node, field, protoField});
}

// ---------------------------------------------------------------------------------------
// Statements

bool Parser::expectIdentifier(Token& out, const std::string& what) {
  out = tokens_.next();
  if (out.kind == TokenKind::identifier) return true;
  error(out, "expected " + what + ", got " + describe(out));
  return false;
}

bool Parser::expectKind(TokenKind kind, std::string_view symbol, const std::string& what) {
  Token t = tokens_.next();
  if (t.kind == kind) return true;
  error(t, what + ": expected \"" + std::string(symbol) + "\", got " + describe(t));
  return false;
}

void Parser::parseFile() {
  Scope top;
  top.names = &scene_.namedNodes;
  top.routes = &scene_.routes;
  scope_ = &top;
  while (!aborted() && !peekKind(TokenKind::end)) parseStatement(&scene_.rootNodes);
  for (auto& [name, def] : top.protos) scene_.namedProtos[name] = def;
  scope_ = nullptr;
}

bool Parser::parseDeclaration(const Token& keyword) {
  if (keyword.kind != TokenKind::identifier) return false;
  if (keyword.text == "PROTO")
    parseProto(keyword);
  else if (keyword.text == "EXTERNPROTO")
    parseExternProto(keyword);
  else if (keyword.text == "ROUTE")
    parseRoute(keyword);
  else
    return false;
  return true;
}

// One statement of a file or PROTO body; nodes go to `rootNodes`.
bool Parser::parseStatement(std::vector<Node*>* rootNodes) {
  const Token& t = tokens_.peek();
  if (t.kind == TokenKind::identifier) {
    std::string_view k = t.text;
    // VRML97 files written by X3D tools carry X3D statements too; they are read alike.
    if (k == "PROTO" || k == "EXTERNPROTO" || k == "ROUTE" || k == "IMPORT" || k == "EXPORT" ||
        k == "PROFILE" || k == "COMPONENT" || k == "UNIT" || k == "META") {
      Token keyword = tokens_.next();
      if (k == "PROTO")
        parseProto(keyword);
      else if (k == "EXTERNPROTO")
        parseExternProto(keyword);
      else if (k == "ROUTE")
        parseRoute(keyword);
      else if (k == "IMPORT")
        parseImport(keyword);
      else if (k == "EXPORT")
        parseExport(keyword);
      else
        parseHeaderStatement(keyword);
      return true;
    }
  }
  if (t.kind == TokenKind::rightBrace || t.kind == TokenKind::rightBracket ||
      t.kind == TokenKind::error || t.kind == TokenKind::number || t.kind == TokenKind::string) {
    Token bad = tokens_.next();
    error(bad, "expected a node or statement, got " + describe(bad));
    return false;
  }
  NodeResult r = parseNode("top level", NodeRole::none);
  if (r.node) rootNodes->push_back(r.node);
  return r.ok;
}

void Parser::parseHeaderStatement(const Token& keyword) {
  WorldHeader& header = scene_.header;
  if (keyword.text == "PROFILE") {
    Token name;
    if (!expectIdentifier(name, "a profile name after PROFILE")) return;
    header.profile = std::string(name.text);
    if (std::find(profiles.begin(), profiles.end(), name.text) == profiles.end())
      warning(name, "unknown profile " + inQuotes(name.text));
  } else if (keyword.text == "COMPONENT") {
    Token name;
    if (!expectIdentifier(name, "a component name after COMPONENT")) return;
    Token levelToken;
    if (auto colon = name.text.find(':'); colon != std::string_view::npos) {
      // In VRML97 ':' is an identifier character, so "Grouping:2" is one token.
      levelToken = name;
      levelToken.kind = TokenKind::number;
      levelToken.text = name.text.substr(colon + 1);
      levelToken.column += static_cast<uint32_t>(colon + 1);
      name.text = name.text.substr(0, colon);
    } else {
      Token separator = tokens_.next();
      // VRML97 reads a spaced-out ":" (or ":2") as an identifier.
      const bool spelled =
          separator.kind == TokenKind::identifier && separator.text.starts_with(':');
      if (separator.kind != TokenKind::colon && !spelled) {
        error(separator, "COMPONENT " + std::string(name.text) + ": expected \":\", got " +
                             describe(separator));
        return;
      }
      if (spelled && separator.text.size() > 1) {
        levelToken = separator;
        levelToken.kind = TokenKind::number;
        levelToken.text = separator.text.substr(1);
        ++levelToken.column;
      } else {
        levelToken = tokens_.next();
      }
    }
    int level = 0;
    auto [end, ec] = std::from_chars(levelToken.text.data(),
                                     levelToken.text.data() + levelToken.text.size(), level);
    if (levelToken.kind != TokenKind::number || ec != std::errc() ||
        end != levelToken.text.data() + levelToken.text.size()) {
      error(levelToken, "COMPONENT " + std::string(name.text) + ": expected a level, got " +
                            describe(levelToken));
      return;
    }
    auto known = std::find_if(componentLevels.begin(), componentLevels.end(),
                              [&](const auto& c) { return c.first == name.text; });
    if (level < 1)
      error(levelToken, "COMPONENT " + std::string(name.text) + ": level " + std::to_string(level) +
                            " is below 1");
    else if (known != componentLevels.end() && level > known->second)
      error(levelToken, "COMPONENT " + std::string(name.text) + ": level " + std::to_string(level) +
                            " is above the highest, " + std::to_string(known->second));
    else if (known == componentLevels.end())
      warning(name, "unknown component " + inQuotes(name.text));
    header.components.emplace_back(std::string(name.text), level);
  } else if (keyword.text == "UNIT") {
    Token category;
    Token name;
    if (!expectIdentifier(category, "a unit category after UNIT") ||
        !expectIdentifier(name, "a unit name"))
      return;
    double factor = 1.0;
    std::string where = "UNIT " + std::string(category.text);
    if (!readReal(factor, {where, SFDouble})) return;
    header.units.push_back({std::string(category.text), std::string(name.text), factor});
    if (factor != 1.0)
      context_.diagnostics.warnOnce("UNIT", at(keyword),
                                    "UNIT conversion factors are recorded but not applied");
  } else {  // META
    std::string key;
    std::string value;
    if (!readString(key, {"META", SFString}) || !readString(value, {"META", SFString})) return;
    header.meta.emplace_back(std::move(key), std::move(value));
  }
}

bool Parser::addDeclaration(NodeType& type, FieldDecl decl, const Token& where,
                            const std::string& owner) {
  // An exposedField x also answers to set_x and x_changed, so those names clash with it.
  auto clash = [&]() -> const FieldDecl* {
    for (const FieldDecl& d : type.fields) {
      if (d.name == decl.name) return &d;
      if (decl.access == FieldAccess::exposedField &&
          ((d.access == FieldAccess::eventIn && d.name == "set_" + decl.name) ||
           (d.access == FieldAccess::eventOut && d.name == decl.name + "_changed")))
        return &d;
      if (d.access == FieldAccess::exposedField &&
          ((decl.access == FieldAccess::eventIn && decl.name == "set_" + d.name) ||
           (decl.access == FieldAccess::eventOut && decl.name == d.name + "_changed")))
        return &d;
    }
    return nullptr;
  }();
  if (clash) {
    error(where, owner + ": " + std::string(fieldAccessName(decl.access)) + " " +
                     inQuotes(decl.name) + " conflicts with " +
                     std::string(fieldAccessName(clash->access)) + " " + inQuotes(clash->name));
    return false;
  }
  type.fields.push_back(std::move(decl));
  return true;
}

bool Parser::parseInterface(ProtoDefinition& def, bool external) {
  NodeType& type = *def.type;
  const std::string owner = (external ? "EXTERNPROTO " : "PROTO ") + type.name;
  if (!expectKind(TokenKind::leftBracket, "[", owner)) return false;
  while (!aborted()) {
    Token t = tokens_.next();
    if (t.kind == TokenKind::rightBracket) return true;
    if (t.kind != TokenKind::identifier || !isAccessKeyword(t.text)) {
      error(t, owner + ": expected field, exposedField, eventIn or eventOut, got " + describe(t));
      if (t.kind == TokenKind::end) return false;
      continue;
    }
    FieldAccess access = *fieldAccessFromName(t.text);
    Token typeToken;
    Token name;
    if (!expectIdentifier(typeToken, owner + ": a field type") ||
        !expectIdentifier(name, owner + ": a field name"))
      continue;
    auto fieldType = fieldTypeFromName(typeToken.text);
    if (!fieldType) {
      error(typeToken, owner + ": unknown field type " + inQuotes(typeToken.text));
      continue;
    }
    FieldDecl decl{std::string(name.text), *fieldType, access, defaultValueOf(*fieldType)};
    const bool hasValue =
        !external && (access == FieldAccess::field || access == FieldAccess::exposedField);
    if (hasValue) {
      // Each default is a scope of its own for DEF/USE, and a template like the body.
      ScopeGuard guard(*this, nullptr, &def.routes);
      guard.scope.outerNames = guard.scope.parent->names;
      ++templateDepth_;
      const std::string where = type.name + "." + decl.name;
      if (!parseValue(decl.defaultValue, decl.type, NodeRole::none, where)) resync(type);
      --templateDepth_;
    }
    addDeclaration(type, std::move(decl), name, owner);
  }
  return false;
}

void Parser::parseProto(const Token& keyword) {
  Token name;
  if (!expectIdentifier(name, "a name after PROTO")) return;
  ProtoDefinition* def = scene_.createProto();
  def->type = std::make_shared<NodeType>();
  def->type->name = std::string(name.text);
  def->type->origin = NodeOrigin::proto;
  def->location = at(keyword);
  if (!parseInterface(*def, false)) {
    if (peekKind(TokenKind::leftBrace)) skipBalanced();
    return;
  }
  if (!expectKind(TokenKind::leftBrace, "{", "PROTO " + def->type->name)) return;
  if (depth_ >= options_.maxNestingDepth) {
    error(name, "PROTO " + inQuotes(name.text) + " nested deeper than the limit of " +
                    std::to_string(options_.maxNestingDepth) + "; skipped");
    skipBalanced(nullptr, 1);  // the opening token is read already
    return;
  }
  // Visible in its own body so that self-instantiation is reported, not unknown.
  declare(def);
  {
    ScopeGuard guard(*this, def, &def->routes);
    ++templateDepth_;
    defining_.push_back(def);
    ++depth_;
    while (!aborted() && !peekKind(TokenKind::rightBrace) && !peekKind(TokenKind::end))
      parseStatement(&def->body);
    --depth_;
    defining_.pop_back();
    --templateDepth_;
  }
  expectKind(TokenKind::rightBrace, "}", "PROTO " + def->type->name);
  // An empty body (or one of skipped unknown nodes) renders nothing and may stand anywhere.
  def->type->roles =
      def->body.empty() ? static_cast<NodeRole>(0xFFFFu) : def->body.front()->type().roles;
}

void Parser::parseExternProto(const Token& keyword) {
  Token name;
  if (!expectIdentifier(name, "a name after EXTERNPROTO")) return;
  ProtoDefinition* def = scene_.createProto();
  def->type = std::make_shared<NodeType>();
  def->type->name = std::string(name.text);
  def->type->origin = NodeOrigin::proto;
  def->location = at(keyword);
  def->external = true;
  if (!parseInterface(*def, true)) return;
  FieldValue urls = std::vector<std::string>{};
  const std::string where = "EXTERNPROTO " + def->type->name;
  if (!parseValue(urls, MFString, NodeRole::none, where)) return;
  def->urls = std::get<std::vector<std::string>>(urls);
  declare(def);
  // Unresolved instances render nothing, so they may stand anywhere.
  def->type->roles = static_cast<NodeRole>(0xFFFFu);
  if (options_.loadUrls && !def->urls.empty()) {
    auto accept = [&](Scene& scene, std::string_view fragment) {
      const ProtoDefinition* found = nullptr;
      if (fragment.empty()) {
        if (!scene.protos().empty()) found = scene.protos().front().get();
      } else if (auto it = scene.namedProtos.find(fragment); it != scene.namedProtos.end()) {
        found = it->second;
      }
      while (found && found->external) found = found->resolved;
      if (!found) return false;
      for (const FieldDecl& d : def->type->fields) {
        int j = found->type->findExactField(d.name);
        if (j < 0 || found->type->fields[static_cast<size_t>(j)].type != d.type) {
          warning(keyword, where + ": the PROTO found has no " +
                               std::string(fieldTypeName(d.type)) + " field " + inQuotes(d.name));
          return false;
        }
      }
      // The interface takes the definition's defaults (VRML97 §4.9.2).
      for (FieldDecl& d : def->type->fields)
        d.defaultValue =
            found->type->fields[static_cast<size_t>(found->type->findExactField(d.name))]
                .defaultValue;
      def->resolved = found;
      return true;
    };
    loadFromUrls(context_, scene_, def->urls, *file_, def->location, where, false, accept);
  }
  if (def->resolved) {
    def->type->roles = def->resolved->type->roles;
  } else {
    warning(keyword, where + ": no url could be resolved; its instances render nothing");
  }
}

void Parser::parseRoute(const Token& keyword) {
  Token fromNode, fromField, to, toNode, toField;
  if (!expectIdentifier(fromNode, "ROUTE: a node name") ||
      !expectKind(TokenKind::period, ".", "ROUTE") ||
      !expectIdentifier(fromField, "ROUTE: a field name") || !expectIdentifier(to, "ROUTE: TO") ||
      !expectIdentifier(toNode, "ROUTE: a node name") ||
      !expectKind(TokenKind::period, ".", "ROUTE") ||
      !expectIdentifier(toField, "ROUTE: a field name"))
    return;
  if (to.text != "TO") {
    error(to, "ROUTE: expected \"TO\", got " + describe(to));
    return;
  }
  struct End {
    Node* node = nullptr;
    int field = -1;
  };
  auto resolve = [&](const Token& nodeName, const Token& fieldName, FieldAccess wanted,
                     std::string_view kind) -> std::optional<End> {
    auto it = scope_->names->find(nodeName.text);
    if (it == scope_->names->end()) {
      if (!scope_->skippedNames.count(std::string(nodeName.text)))
        error(nodeName, "ROUTE: no node is DEF'd as " + inQuotes(nodeName.text) + " here");
      return std::nullopt;
    }
    Node* node = it->second;
    int field = node->type().findField(fieldName.text);
    FieldAccess access = field < 0 ? wanted : effectiveAccess(node->type(), field, fieldName.text);
    if (field < 0 || (access != wanted && access != FieldAccess::exposedField)) {
      error(fieldName, "ROUTE: " + node->type().name + " " + inQuotes(nodeName.text) + " has no " +
                           std::string(kind) + " " + inQuotes(fieldName.text));
      return std::nullopt;
    }
    return End{node, field};
  };
  auto from = resolve(fromNode, fromField, FieldAccess::eventOut, "eventOut");
  auto dest = resolve(toNode, toField, FieldAccess::eventIn, "eventIn");
  if (!from || !dest) return;
  FieldType a = from->node->type().fields[static_cast<size_t>(from->field)].type;
  FieldType b = dest->node->type().fields[static_cast<size_t>(dest->field)].type;
  if (a != b) {
    error(toField, "ROUTE: " + std::string(fromNode.text) + "." + std::string(fromField.text) +
                       " (" + std::string(fieldTypeName(a)) + ") TO " + std::string(toNode.text) +
                       "." + std::string(toField.text) + " (" + std::string(fieldTypeName(b)) +
                       "): the types differ");
    return;
  }
  scope_->routes->push_back({from->node, from->field, dest->node, dest->field, at(keyword)});
}

void Parser::parseImport(const Token& keyword) {
  Token inlineName, exported, local;
  if (!expectIdentifier(inlineName, "IMPORT: an Inline's name") ||
      !expectKind(TokenKind::period, ".", "IMPORT") ||
      !expectIdentifier(exported, "IMPORT: an exported name"))
    return;
  local = exported;
  if (peekIs("AS")) {
    tokens_.next();
    if (!expectIdentifier(local, "IMPORT: a local name after AS")) return;
  }
  (scope_->proto ? scope_->proto->imports : scene_.imports)
      .push_back({std::string(inlineName.text), std::string(exported.text), std::string(local.text),
                  at(keyword)});
  auto it = scope_->names->find(inlineName.text);
  if (it == scope_->names->end() && scope_->skippedNames.count(std::string(inlineName.text))) {
    scope_->skippedNames.insert(std::string(local.text));
    return;
  }
  if (it == scope_->names->end() || it->second->type().name != "Inline") {
    error(inlineName, "IMPORT: no Inline is DEF'd as " + inQuotes(inlineName.text));
    return;
  }
  auto loaded = scene_.inlineScenes.find(it->second);
  if (loaded == scene_.inlineScenes.end()) {
    // The Inline's file could not be read (already reported) or urls are not loaded.
    scope_->skippedNames.insert(std::string(local.text));
    return;
  }
  const Scene& inlined = *loaded->second;
  for (const ExportStatement& e : inlined.exports) {
    if (e.exportedName != exported.text) continue;
    auto node = inlined.namedNodes.find(e.localName);
    if (node != inlined.namedNodes.end()) (*scope_->names)[std::string(local.text)] = node->second;
    return;
  }
  error(exported,
        "IMPORT: " + inQuotes(inlineName.text) + " exports no node " + inQuotes(exported.text));
}

void Parser::parseExport(const Token& keyword) {
  Token local;
  if (!expectIdentifier(local, "EXPORT: a node name")) return;
  Token exported = local;
  if (peekIs("AS")) {
    tokens_.next();
    if (!expectIdentifier(exported, "EXPORT: a name after AS")) return;
  }
  if (!scope_->names->count(local.text) && !scope_->skippedNames.count(std::string(local.text))) {
    error(local, "EXPORT: no node is DEF'd as " + inQuotes(local.text));
    return;
  }
  scene_.exports.push_back({std::string(local.text), std::string(exported.text), at(keyword)});
}

// ---------------------------------------------------------------------------------------
// Values

bool Parser::mismatch(const Context& c) {
  const Token& t = tokens_.peek();
  error(t, c.where + ": expected " + std::string(fieldTypeName(c.type)) + ", got " + describe(t));
  return false;
}

bool Parser::readBool(bool& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind == TokenKind::identifier) {
    if (t.text == "TRUE" || t.text == "FALSE") {
      out = t.text == "TRUE";
      tokens_.next();
      return true;
    }
    if (t.text == "true" || t.text == "false") {
      warning(t, c.where + ": " + inQuotes(t.text) + " read as " +
                     (t.text == "true" ? "TRUE" : "FALSE") +
                     " (the classic encoding spells booleans in capitals)");
      out = t.text == "true";
      tokens_.next();
      return true;
    }
  }
  return mismatch(c);
}

bool Parser::readInt(int32_t& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::number) return mismatch(c);
  std::string_view s = t.text;
  bool negative = false;
  if (s[0] == '+' || s[0] == '-') {
    negative = s[0] == '-';
    s.remove_prefix(1);
  }
  const bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  if (hex) s.remove_prefix(2);
  uint64_t magnitude = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), magnitude, hex ? 16 : 10);
  // Hex spells bit patterns (0xFFFFFFFF is -1); decimal must fit an int32.
  const uint64_t limit = hex ? 0xFFFFFFFFull : (negative ? 0x80000000ull : 0x7FFFFFFFull);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || magnitude > limit)
    return mismatch(c);
  int64_t value = hex ? static_cast<int64_t>(static_cast<int32_t>(static_cast<uint32_t>(magnitude)))
                      : static_cast<int64_t>(magnitude);
  out = static_cast<int32_t>(negative ? -value : value);
  tokens_.next();
  return true;
}

template <class T>
bool Parser::readReal(T& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::number) return mismatch(c);
  std::string_view s = t.text;
  if (s[0] == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec != std::errc() || end != s.data() + s.size()) return mismatch(c);
  tokens_.next();
  return true;
}

template <int N, class T>
bool Parser::readVec(glm::vec<N, T>& out, const Context& c) {
  for (int i = 0; i < N; ++i)
    if (!readReal(out[i], c)) return false;
  return true;
}

template <int N, class T>
bool Parser::readMatrix(glm::mat<N, N, T>& out, const Context& c) {
  // Written row by row; glm indexes columns first.
  for (int row = 0; row < N; ++row)
    for (int col = 0; col < N; ++col)
      if (!readReal(out[col][row], c)) return false;
  return true;
}

bool Parser::readString(std::string& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::string) return mismatch(c);
  out = unescapeString(t.text);
  tokens_.next();
  return true;
}

bool Parser::readRotation(Rotation& out, const Context& c) {
  return readVec(out.axis, c) && readReal(out.angle, c);
}

bool Parser::readImage(PixelImage& out, const Context& c) {
  const Token first = tokens_.peek();
  if (!readInt(out.width, c) || !readInt(out.height, c) || !readInt(out.components, c))
    return false;
  if (out.width < 0 || out.height < 0 || out.components < 0 || out.components > 4) {
    error(first, c.where + ": SFImage " + std::to_string(out.width) + "x" +
                     std::to_string(out.height) + " with " + std::to_string(out.components) +
                     " components is not a valid image");
    return false;
  }
  const uint64_t count = static_cast<uint64_t>(out.width) * static_cast<uint64_t>(out.height);
  // Every pixel takes at least two bytes of text, so a larger count is a lie.
  if (count > options_.maxDecompressedSize / 2) {
    error(first, c.where + ": SFImage claims " + std::to_string(count) +
                     " pixels, more than the file can hold");
    return false;
  }
  out.pixels.clear();
  out.pixels.reserve(static_cast<size_t>(std::min<uint64_t>(count, 1u << 20)));
  for (uint64_t i = 0; i < count; ++i) {
    int32_t pixel = 0;
    if (!readInt(pixel, c)) return false;
    out.pixels.push_back(static_cast<uint32_t>(pixel));
  }
  return true;
}

bool Parser::readNodeValue(Node*& out, NodeRole accepts, const std::string& where) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::identifier) {
    error(t, where + ": expected a node, got " + describe(t));
    return false;
  }
  NodeResult r = parseNode(where, accepts);
  out = r.node;
  return r.ok;
}

void Parser::skipBalanced(std::unordered_set<std::string>* defNames, int level) {
  do {
    Token t = tokens_.next();
    if (t.kind == TokenKind::end) return;
    if (defNames && t.kind == TokenKind::identifier && t.text == "DEF" &&
        peekKind(TokenKind::identifier))
      defNames->insert(std::string(tokens_.peek().text));
    if (t.kind == TokenKind::leftBrace || t.kind == TokenKind::leftBracket) ++level;
    if (t.kind == TokenKind::rightBrace || t.kind == TokenKind::rightBracket) --level;
  } while (level > 0);
}

template <class T, class Read>
bool Parser::readSingle(FieldValue& out, Read read) {
  T value{};
  if (!read(value)) return false;
  out = std::move(value);
  return true;
}

template <class T, class Read>
bool Parser::readList(FieldValue& out, Read read) {
  std::vector<T> values;
  if (!peekKind(TokenKind::leftBracket)) {
    T value{};
    if (!read(value)) return false;
    values.push_back(std::move(value));
    out = std::move(values);
    return true;
  }
  tokens_.next();
  while (!peekKind(TokenKind::rightBracket)) {
    if (aborted()) return false;
    T value{};
    if (!read(value)) {
      skipBalanced(nullptr, 1);  // the opening token is read already
      return false;
    }
    values.push_back(std::move(value));
  }
  tokens_.next();
  out = std::move(values);
  return true;
}

bool Parser::parseValue(FieldValue& out, FieldType type, NodeRole accepts,
                        const std::string& where) {
  const Context c{where, type};
  auto real = [&](auto& v) { return readReal(v, c); };
  auto vec = [&](auto& v) { return readVec(v, c); };
  auto matrix = [&](auto& v) { return readMatrix(v, c); };
  auto boolean = [&](bool& v) { return readBool(v, c); };
  auto integer = [&](int32_t& v) { return readInt(v, c); };
  auto string = [&](std::string& v) { return readString(v, c); };
  auto rotation = [&](Rotation& v) { return readRotation(v, c); };
  auto image = [&](PixelImage& v) { return readImage(v, c); };
  switch (type) {
    case SFBool:
      return readSingle<bool>(out, boolean);
    case SFInt32:
      return readSingle<int32_t>(out, integer);
    case SFFloat:
      return readSingle<float>(out, real);
    case SFDouble:
    case SFTime:
      return readSingle<double>(out, real);
    case SFString:
      return readSingle<std::string>(out, string);
    case SFVec2f:
      return readSingle<glm::vec2>(out, vec);
    case SFVec2d:
      return readSingle<glm::dvec2>(out, vec);
    case SFVec3f:
    case SFColor:
      return readSingle<glm::vec3>(out, vec);
    case SFVec3d:
      return readSingle<glm::dvec3>(out, vec);
    case SFVec4f:
    case SFColorRGBA:
      return readSingle<glm::vec4>(out, vec);
    case SFVec4d:
      return readSingle<glm::dvec4>(out, vec);
    case SFRotation:
      return readSingle<Rotation>(out, rotation);
    case SFImage:
      return readSingle<PixelImage>(out, image);
    case SFMatrix3f:
      return readSingle<glm::mat3>(out, matrix);
    case SFMatrix3d:
      return readSingle<glm::dmat3>(out, matrix);
    case SFMatrix4f:
      return readSingle<glm::mat4>(out, matrix);
    case SFMatrix4d:
      return readSingle<glm::dmat4>(out, matrix);
    case SFNode: {
      Node* node = nullptr;
      if (!readNodeValue(node, accepts, where)) return false;
      out = node;
      return true;
    }
    case MFBool:
      return readList<bool>(out, boolean);
    case MFInt32:
      return readList<int32_t>(out, integer);
    case MFFloat:
      return readList<float>(out, real);
    case MFDouble:
    case MFTime:
      return readList<double>(out, real);
    case MFString:
      return readList<std::string>(out, string);
    case MFVec2f:
      return readList<glm::vec2>(out, vec);
    case MFVec2d:
      return readList<glm::dvec2>(out, vec);
    case MFVec3f:
    case MFColor:
      return readList<glm::vec3>(out, vec);
    case MFVec3d:
      return readList<glm::dvec3>(out, vec);
    case MFVec4f:
    case MFColorRGBA:
      return readList<glm::vec4>(out, vec);
    case MFVec4d:
      return readList<glm::dvec4>(out, vec);
    case MFRotation:
      return readList<Rotation>(out, rotation);
    case MFImage:
      return readList<PixelImage>(out, image);
    case MFMatrix3f:
      return readList<glm::mat3>(out, matrix);
    case MFMatrix3d:
      return readList<glm::dmat3>(out, matrix);
    case MFMatrix4f:
      return readList<glm::mat4>(out, matrix);
    case MFMatrix4d:
      return readList<glm::dmat4>(out, matrix);
    case MFNode: {
      std::vector<Node*> nodes;
      const bool bracketed = peekKind(TokenKind::leftBracket);
      if (bracketed) tokens_.next();
      bool ok = true;
      while (!aborted()) {
        if (bracketed && peekKind(TokenKind::rightBracket)) {
          tokens_.next();
          break;
        }
        if (bracketed && peekKind(TokenKind::end)) {
          error(tokens_.peek(), where + ": expected \"]\", got end of file");
          return false;
        }
        // Castle Game Engine and others read declarations among a list's nodes.
        if (bracketed && (peekIs("PROTO") || peekIs("EXTERNPROTO") || peekIs("ROUTE"))) {
          parseDeclaration(tokens_.next());
          continue;
        }
        Node* node = nullptr;
        if (!readNodeValue(node, accepts, where)) {
          ok = false;
          if (!bracketed) break;
          const Token& bad = tokens_.peek();
          if (bad.kind != TokenKind::identifier && bad.kind != TokenKind::rightBracket) {
            // Drop what cannot start a node; keep reading the list.
            if (bad.kind == TokenKind::leftBrace || bad.kind == TokenKind::leftBracket)
              skipBalanced();
            else
              tokens_.next();
          }
        }
        if (node) nodes.push_back(node);
        if (!bracketed) break;
      }
      out = std::move(nodes);
      // A bad element is reported; the list keeps the good ones and needs no resync.
      return ok || bracketed;
    }
  }
  return false;
}

void Parser::skipValue() {
  if (peekKind(TokenKind::leftBracket)) return skipBalanced();
  if (!peekKind(TokenKind::identifier)) {
    while (peekKind(TokenKind::number) || peekKind(TokenKind::string) || peekKind(TokenKind::error))
      tokens_.next();
    return;
  }
  Token t = tokens_.next();
  if (t.text == "USE") {
    tokens_.next();
    return;
  }
  if (t.text == "TRUE" || t.text == "FALSE" || t.text == "NULL" || t.text == "true" ||
      t.text == "false")
    return;
  if (t.text == "DEF") {
    tokens_.next();  // the name
    tokens_.next();  // the node type
  }
  if (peekKind(TokenKind::leftBrace)) skipBalanced();
}

void Parser::resync(const NodeType& type) {
  while (!aborted()) {
    const Token& t = tokens_.peek();
    switch (t.kind) {
      case TokenKind::end:
      case TokenKind::rightBrace:
        return;
      case TokenKind::leftBrace:
      case TokenKind::leftBracket:
        skipBalanced();
        break;
      case TokenKind::identifier:
        if (type.findField(t.text) >= 0 || t.text == "PROTO" || t.text == "ROUTE" ||
            t.text == "EXTERNPROTO" || isAccessKeyword(t.text))
          return;
        tokens_.next();
        break;
      default:
        tokens_.next();
        break;
    }
  }
}

}  // namespace

void parseInto(LoadContext& context, std::string_view text, const std::string& fileName,
               Scene& scene) {
  scene.url = fileName;
  Header header = readHeader(text);
  auto file = std::make_shared<const std::string>(fileName);
  if (!header.error.empty()) {
    context.diagnostics.error({file, 1, 1}, header.error);
    return;
  }
  scene.header.encoding = header.x3d ? WorldHeader::Encoding::x3d : WorldHeader::Encoding::vrml97;
  scene.header.version = header.version;
  Parser parser(context, text.substr(header.bomSize), fileName, scene, header.x3d);
  parser.parseFile();
}

ParseResult parseWorld(std::string_view text, std::string fileName, const ParseOptions& options) {
  ParseResult result;
  result.scene = std::make_unique<Scene>();
  LoadContext context{options, options.registry ? *options.registry : NodeRegistry::builtin(),
                      result.diagnostics};
  std::error_code ec;
  std::filesystem::path canonical = std::filesystem::weakly_canonical(fileName, ec);
  context.fileStack.push_back(ec ? fileName : canonical.string());
  if (text.size() > options.maxFileSize)
    result.diagnostics.error({std::make_shared<const std::string>(fileName), 0, 0},
                             "file is " + std::to_string(text.size()) +
                                 " bytes, more than the limit of " +
                                 std::to_string(options.maxFileSize));
  else
    parseInto(context, text, fileName, *result.scene);
  return result;
}

}  // namespace volscene
