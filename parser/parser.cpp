#include "parser/parser.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <unordered_set>

#include "nodes/proto.h"
#include "parser/load_context.h"
#include "parser/scene_builder.h"
#include "parser/tokenizer.h"
#include "parser/value_reader.h"
#include "parser/xml_reader.h"

namespace volscene {
namespace {

using enum FieldType;

bool isAccessKeyword(std::string_view s) {
  return fieldAccessFromName(s).has_value();
}

std::string describe(const Token& t) {
  return ValueReader::describe(t);
}

// The classic encoding (VRML97 and X3D's classic VRML encoding) read token by token into
// the shared scene builder.
class Parser : public SceneBuilder {
 public:
  Parser(LoadContext& context, std::string_view text, const std::string& fileName, Scene& scene,
         bool x3d)
      : SceneBuilder(context, fileName, scene, x3d),
        tokens_(text, x3d),
        values_(tokens_, context.diagnostics, file_, context.options,
                ValueReader::Encoding::classic) {}

  void parseFile();

 private:
  SourceLocation at(const Token& t) const { return {file_, t.line, t.column}; }
  Located located(const Token& t) const { return {t.text, at(t)}; }
  void error(const Token& t, std::string message) {
    context_.diagnostics.error(at(t), std::move(message));
  }
  void warning(const Token& t, std::string message) {
    context_.diagnostics.warning(at(t), std::move(message));
  }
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

  // Nodes.
  struct NodeResult {
    Node* node = nullptr;
    bool ok = true;
  };
  NodeResult parseNode(const std::string& where, NodeRole accepts);
  void parseNodeBody(Node* node, const std::shared_ptr<NodeType>& userType);
  void parseScriptDeclaration(Node* node, const std::shared_ptr<NodeType>& userType,
                              const Token& keyword);
  void parseIs(Node* node, int field, const Token& fieldToken);

  // Values.
  bool parseValue(FieldValue& out, FieldType type, NodeRole accepts, const std::string& where);
  bool readNodeValue(Node*& out, NodeRole accepts, const std::string& where);

  // Recovery.
  /// Skips a {…} or […] group; DEF names inside go to `defNames` when given.
  /// `level` counts groups already opened (their opening token read).
  void skipBalanced(std::unordered_set<std::string>* defNames = nullptr, int level = 0);
  void skipValue();
  void resync(const NodeType& type);

  Tokenizer tokens_;
  ValueReader values_;
};

// ---------------------------------------------------------------------------------------
// Nodes

Parser::NodeResult Parser::parseNode(const std::string& where, NodeRole accepts) {
  Token first = tokens_.next();
  if (first.kind == TokenKind::identifier && first.text == "NULL") return {nullptr, true};
  if (first.kind == TokenKind::identifier && first.text == "USE") {
    Token name;
    if (!expectIdentifier(name, "a node name after USE")) return {nullptr, false};
    Node* node = useNode(located(name), at(first));
    if (node && !checkRole(node->type(), accepts, where, at(first))) node = nullptr;
    return {node, true};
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
  if (tooDeep(located(typeToken))) {
    skipBalanced();
    if (!defName.text.empty()) skipName(defName.text);
    return {nullptr, false};
  }
  TypeChoice choice = chooseType(located(typeToken));
  if (!choice.type) {
    // An unknown type (reported as a warning unless options say otherwise) leaves the
    // file readable; a PROTO instantiating itself does not.
    const bool selfInstance = choice.selfInstance;
    skipBalanced(selfInstance ? nullptr : &scope_->skippedNames);
    if (!defName.text.empty() && !selfInstance) skipName(defName.text);
    return {nullptr, !selfInstance};
  }
  Node* node = beginNode(choice, located(typeToken), defName.text);
  if (!node) {
    skipBalanced();
    return {nullptr, false};
  }
  tokens_.next();  // '{'
  parseNodeBody(node, choice.userType);
  endNode(node);
  if (!checkRole(*choice.type, accepts, where, at(typeToken))) return {nullptr, true};
  return {node, true};
}

void Parser::parseNodeBody(Node* node, const std::shared_ptr<NodeType>& userType) {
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
    if (userType && isAccessKeyword(t.text)) {
      parseScriptDeclaration(node, userType, t);
      continue;
    }
    const NodeType& type = node->type();
    int index = findFieldOf(type, located(t));
    if (index < 0) {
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
    if (!canHoldValue(type, index, located(t))) {
      skipValue();
      continue;
    }
    const FieldDecl& decl = type.fields[static_cast<size_t>(index)];
    const std::string where = typeName + "." + decl.name;
    if (!parseValue(node->value(static_cast<size_t>(index)), decl.type, decl.accepts, where))
      resync(type);
  }
}

void Parser::parseScriptDeclaration(Node* node, const std::shared_ptr<NodeType>& userType,
                                    const Token& keyword) {
  const std::string& owner = userType->name;
  FieldAccess access = *fieldAccessFromName(keyword.text);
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
  const int index =
      declareUserField(node, userType, std::move(decl), located(keyword), located(name));
  if (peekIs("IS")) {
    tokens_.next();
    if (index >= 0)
      parseIs(node, index, name);
    else
      tokens_.next();
    return;
  }
  if (access != FieldAccess::field && access != FieldAccess::exposedField) return;
  if (index < 0) return skipValue();
  const std::string where = owner + "." + std::string(name.text);
  if (!parseValue(node->value(static_cast<size_t>(index)), *type, NodeRole::none, where))
    resync(node->type());
}

void Parser::parseIs(Node* node, int field, const Token& fieldToken) {
  Token name;
  if (!expectIdentifier(name, "a PROTO field name after IS")) return;
  bindIs(node, field, located(fieldToken), located(name));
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
  begin(top);
  while (!aborted() && !peekKind(TokenKind::end)) parseStatement(&scene_.rootNodes);
  finish(top);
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
  if (keyword.text == "PROFILE") {
    Token name;
    if (!expectIdentifier(name, "a profile name after PROFILE")) return;
    setProfile(located(name));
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
    addComponent(located(name), level, at(levelToken));
  } else if (keyword.text == "UNIT") {
    Token category;
    Token name;
    if (!expectIdentifier(category, "a unit category after UNIT") ||
        !expectIdentifier(name, "a unit name"))
      return;
    double factor = 1.0;
    if (!values_.readReal(factor, "UNIT " + std::string(category.text))) return;
    addUnit(located(category), located(name), factor, at(keyword));
  } else {  // META
    std::string key;
    std::string value;
    if (!values_.readString(key, "META") || !values_.readString(value, "META")) return;
    scene_.header.meta.emplace_back(std::move(key), std::move(value));
  }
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
      DefaultGuard guard(*this, def);
      const std::string where = type.name + "." + decl.name;
      if (!parseValue(decl.defaultValue, decl.type, NodeRole::none, where)) resync(type);
    }
    addDeclaration(type, std::move(decl), at(name), owner);
  }
  return false;
}

void Parser::parseProto(const Token& keyword) {
  Token name;
  if (!expectIdentifier(name, "a name after PROTO")) return;
  ProtoDefinition* def = newProto(located(name), at(keyword), false);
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
    BodyGuard guard(*this, def);
    while (!aborted() && !peekKind(TokenKind::rightBrace) && !peekKind(TokenKind::end))
      parseStatement(&def->body);
  }
  expectKind(TokenKind::rightBrace, "}", "PROTO " + def->type->name);
  finishProto(def);
}

void Parser::parseExternProto(const Token& keyword) {
  Token name;
  if (!expectIdentifier(name, "a name after EXTERNPROTO")) return;
  ProtoDefinition* def = newProto(located(name), at(keyword), true);
  if (!parseInterface(*def, true)) return;
  FieldValue urls = std::vector<std::string>{};
  if (!parseValue(urls, MFString, NodeRole::none, "EXTERNPROTO " + def->type->name)) return;
  def->urls = std::get<std::vector<std::string>>(urls);
  resolveExternProto(def, at(keyword));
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
  addRoute(located(fromNode), located(fromField), located(toNode), located(toField), at(keyword));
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
  addImport(located(inlineName), located(exported), located(local), at(keyword));
}

void Parser::parseExport(const Token& keyword) {
  Token local;
  if (!expectIdentifier(local, "EXPORT: a node name")) return;
  Token exported = local;
  if (peekIs("AS")) {
    tokens_.next();
    if (!expectIdentifier(exported, "EXPORT: a name after AS")) return;
  }
  addExport(located(local), located(exported), at(keyword));
}

// ---------------------------------------------------------------------------------------
// Values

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

bool Parser::parseValue(FieldValue& out, FieldType type, NodeRole accepts,
                        const std::string& where) {
  switch (type) {
    case SFNode: {
      Node* node = nullptr;
      if (!readNodeValue(node, accepts, where)) return false;
      out = node;
      return true;
    }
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
    default:
      return values_.read(out, type, where);
  }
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
  if (looksLikeXml(text)) return parseXmlInto(context, text, fileName, scene);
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
