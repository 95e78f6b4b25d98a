#include "parser/xml_reader.h"

#include <expat.h>

#include <algorithm>
#include <charconv>
#include <climits>

#include "parser/scene_builder.h"
#include "parser/tokenizer.h"
#include "parser/value_reader.h"

namespace volscene {
namespace {

using enum FieldType;

// One element of the document as expat reported it. The whole document is read before the
// scene is built, so that the builder walks it in the order the classic parser reads.
struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  uint32_t line = 0;
  uint32_t column = 0;
  size_t offset = 0;  // byte index of '<' in the document
  std::string text;   // character data directly inside (a Script's CDATA body)
  std::vector<std::unique_ptr<Element>> children;

  const std::string* attribute(std::string_view key) const {
    for (const auto& [k, v] : attributes)
      if (k == key) return &v;
    return nullptr;
  }
};

// Reads a document into Elements through expat, with DTD entity declarations refused
// (no entity expansion at all, so no "billion laughs") and external entities never read.
class DocumentReader {
 public:
  DocumentReader(std::string_view text, std::shared_ptr<const std::string> file,
                 const ParseOptions& options, Diagnostics& diagnostics)
      : text_(text), file_(std::move(file)), options_(options), diagnostics_(diagnostics) {}

  std::unique_ptr<Element> read() {
    XML_Parser parser = XML_ParserCreate(nullptr);
    if (!parser) {
      diagnostics_.error({file_, 0, 0}, "cannot start the XML parser");
      return nullptr;
    }
    parser_ = parser;
    XML_SetUserData(parser, this);
    XML_SetElementHandler(parser, &DocumentReader::start, &DocumentReader::end);
    XML_SetCharacterDataHandler(parser, &DocumentReader::characters);
    XML_SetEntityDeclHandler(parser, &DocumentReader::entityDeclaration);
    XML_SetParamEntityParsing(parser, XML_PARAM_ENTITY_PARSING_NEVER);
    // expat takes int lengths; a larger document goes in pieces.
    constexpr size_t piece = size_t{1} << 26;
    bool ok = true;
    for (size_t at = 0; ok && !stopped_;) {
      const size_t n = std::min(piece, text_.size() - at);
      const bool last = at + n == text_.size();
      ok = XML_Parse(parser, text_.data() + at, static_cast<int>(n), last) == XML_STATUS_OK;
      at += n;
      if (last) break;
    }
    if (!ok && !stopped_)
      diagnostics_.error(here(), std::string("XML: ") + XML_ErrorString(XML_GetErrorCode(parser)));
    XML_ParserFree(parser);
    return std::move(root_);
  }

 private:
  SourceLocation here() const {
    return {file_, static_cast<uint32_t>(XML_GetCurrentLineNumber(parser_)),
            static_cast<uint32_t>(XML_GetCurrentColumnNumber(parser_) + 1)};
  }
  void stop(std::string message) {
    diagnostics_.error(here(), std::move(message));
    stopped_ = true;
    XML_StopParser(parser_, XML_FALSE);
  }

  static void start(void* data, const XML_Char* name, const XML_Char** attributes) {
    auto& self = *static_cast<DocumentReader*>(data);
    if (self.stopped_) return;
    // Each node level takes at most three element levels (ProtoDeclare, ProtoBody, field),
    // so this bounds the reader's recursion without cutting what the node limit allows.
    if (self.open_.size() > 3 * self.options_.maxNestingDepth + 8)
      return self.stop("elements nested deeper than the limit of " +
                       std::to_string(3 * self.options_.maxNestingDepth + 8));
    auto element = std::make_unique<Element>();
    element->name = name;
    for (const XML_Char** a = attributes; *a; a += 2) element->attributes.emplace_back(a[0], a[1]);
    element->line = static_cast<uint32_t>(XML_GetCurrentLineNumber(self.parser_));
    element->column = static_cast<uint32_t>(XML_GetCurrentColumnNumber(self.parser_) + 1);
    element->offset = static_cast<size_t>(XML_GetCurrentByteIndex(self.parser_));
    Element* raw = element.get();
    if (self.open_.empty()) {
      self.root_ = std::move(element);
    } else {
      self.open_.back()->children.push_back(std::move(element));
    }
    self.open_.push_back(raw);
  }
  static void end(void* data, const XML_Char*) {
    auto& self = *static_cast<DocumentReader*>(data);
    if (!self.open_.empty()) self.open_.pop_back();
  }
  static void characters(void* data, const XML_Char* s, int length) {
    auto& self = *static_cast<DocumentReader*>(data);
    if (!self.open_.empty()) self.open_.back()->text.append(s, static_cast<size_t>(length));
  }
  static void entityDeclaration(void* data, const XML_Char* name, int, const XML_Char*, int,
                                const XML_Char*, const XML_Char*, const XML_Char*,
                                const XML_Char*) {
    auto& self = *static_cast<DocumentReader*>(data);
    self.stop("XML: the DTD declares entity " + inQuotes(name) +
              "; entity declarations are refused (no entity expansion)");
  }

  std::string_view text_;
  std::shared_ptr<const std::string> file_;
  const ParseOptions& options_;
  Diagnostics& diagnostics_;
  XML_Parser parser_ = nullptr;
  bool stopped_ = false;
  std::unique_ptr<Element> root_;
  std::vector<Element*> open_;
};

// Attributes every element may carry that are no fields; the HTML ones (class, id, style)
// only where the node has no field of that name (FontStyle.style).
bool isMarkupAttribute(std::string_view name, const NodeType& type) {
  if (name == "DEF" || name == "USE" || name == "containerField" || name.starts_with("xmlns") ||
      name.starts_with("xsd:"))
    return true;
  return (name == "class" || name == "id" || name == "style") && type.findExactField(name) < 0;
}

std::string_view trim(std::string_view s) {
  const size_t first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

class XmlReader : public SceneBuilder {
 public:
  XmlReader(LoadContext& context, std::string_view text, const std::string& fileName, Scene& scene)
      : SceneBuilder(context, fileName, scene, true), text_(text) {}

  void read(const Element& root);

 private:
  SourceLocation at(const Element& e) const { return SceneBuilder::at(e.line, e.column); }
  /// Where the value of attribute `name` starts (after its quote), or with `atName` where
  /// its name starts; the element's place when it cannot be found.
  SourceLocation attributeAt(const Element& e, std::string_view name, bool atName = false) const;
  Located attribute(const Element& e, std::string_view name) const {
    const std::string* value = e.attribute(name);
    return {value ? std::string_view(*value) : std::string_view(), attributeAt(e, name)};
  }
  /// The attribute's value, or a located error naming what needs it.
  const std::string* required(const Element& e, std::string_view name);

  void readHead(const Element& head);
  void readStatements(const Element& parent, std::vector<Node*>* rootNodes);
  /// A declaration or statement that may stand among nodes; false when `e` is none.
  bool readDeclaration(const Element& e);
  void readProtoDeclare(const Element& e);
  void readExternProtoDeclare(const Element& e);
  /// A `field` element's name, type and accessType; nothing after a located error.
  std::optional<FieldDecl> readFieldDeclaration(const Element& e, const std::string& owner);
  /// The `field` children of an interface (ProtoInterface, ExternProtoDeclare).
  void readInterface(ProtoDefinition& def, const Element& parent, bool external);
  void readRoute(const Element& e);
  void readImport(const Element& e);
  void readExport(const Element& e);

  Node* readNode(const Element& e);
  void readFields(Node* node, const Element& e, const std::shared_ptr<NodeType>& userType);
  void readUserField(Node* node, const std::shared_ptr<NodeType>& userType, const Element& e);
  void readFieldValue(Node* node, const Element& e);
  void readIs(Node* node, const Element& e);
  void addChild(Node* parent, Node* child, const Element& e);
  /// Reads the node children of `e` into SFNode/MFNode value `out` of type `type`.
  void readNodeChildren(FieldValue& out, FieldType type, NodeRole accepts, const Element& e,
                        const std::string& where);
  /// Parses attribute text as a value of `type`; false after a located error.
  bool readText(FieldValue& out, FieldType type, const Located& text, const std::string& where);
  void skip(const Element& e);

  std::string_view text_;
};

SourceLocation XmlReader::attributeAt(const Element& e, std::string_view name, bool atName) const {
  // expat gives the start tag's position only; the attribute is found in the tag's text.
  const size_t tagEnd = std::min(text_.find('>', e.offset), text_.size());
  size_t found = std::string_view::npos;
  for (size_t p = text_.find(name, e.offset); p < tagEnd; p = text_.find(name, p + 1)) {
    const unsigned char before = static_cast<unsigned char>(text_[p - 1]);
    size_t q = p + name.size();
    while (q < tagEnd &&
           (text_[q] == ' ' || text_[q] == '\t' || text_[q] == '\n' || text_[q] == '\r'))
      ++q;
    if (before <= ' ' && q < tagEnd && text_[q] == '=') {
      found = atName ? p : text_.find_first_of("'\"", q);
      if (found != std::string_view::npos && !atName) ++found;
      break;
    }
  }
  if (found == std::string_view::npos || found > tagEnd) return at(e);
  uint32_t line = e.line;
  uint32_t column = e.column;
  for (size_t p = e.offset; p < found; ++p) {
    const unsigned char c = static_cast<unsigned char>(text_[p]);
    if (c == '\n') {
      ++line;
      column = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++column;
    }
  }
  return SceneBuilder::at(line, column);
}

const std::string* XmlReader::required(const Element& e, std::string_view name) {
  const std::string* value = e.attribute(name);
  if (!value) error(at(e), e.name + ": the " + std::string(name) + " attribute is missing");
  return value;
}

bool XmlReader::readText(FieldValue& out, FieldType type, const Located& text,
                         const std::string& where) {
  const std::string_view value = trim(text.text);
  if (type == SFString) {
    out = std::string(text.text);
    return true;
  }
  if (type == SFNode || type == MFNode) {
    if (value.empty() || value == "NULL") return true;
    error(text.location, where + ": a " + std::string(fieldTypeName(type)) +
                             " value is written as child elements, not as " + inQuotes(value));
    return false;
  }
  if (type == MFString && !value.empty() && value.front() != '"') {
    // `url='a.png'`: one unquoted string, as X3D browsers read it.
    out = std::vector<std::string>{std::string(value)};
    return true;
  }
  Tokenizer tokens(text.text, true);
  // Columns inside the value; entity references in it were one character each.
  const SourceLocation start = text.location;
  auto locate = [&](const Token& t) {
    return SourceLocation{
        start.file, start.line + (t.line > 0 ? t.line - 1 : 0),
        t.line <= 1 ? start.column + (t.column > 0 ? t.column - 1 : 0) : t.column};
  };
  ValueReader reader(tokens, context_.diagnostics, file_, options_, ValueReader::Encoding::xml,
                     locate);
  FieldValue parsed = defaultValueOf(type);
  if (!reader.read(parsed, type, where)) return false;
  out = std::move(parsed);
  return true;
}

void XmlReader::read(const Element& root) {
  scene_.header.encoding = WorldHeader::Encoding::x3d;
  if (root.name != "X3D") {
    error(at(root),
          "expected the X3D element at the top of the document, got " + inQuotes(root.name));
    return;
  }
  const Located version = attribute(root, "version");
  static constexpr std::string_view versions[] = {"3.0", "3.1", "3.2", "3.3", "4.0", "4.1"};
  if (version.text.empty())
    warning(at(root), "X3D: no version attribute; read as version 3.3");
  else if (std::find(std::begin(versions), std::end(versions), version.text) == std::end(versions))
    error(version.location, "X3D: unsupported version " + inQuotes(version.text));
  scene_.header.version = version.text.empty() ? "3.3" : std::string(version.text);
  if (const Located profile = attribute(root, "profile"); !profile.text.empty())
    setProfile(profile);
  Scope top;
  begin(top);
  for (const auto& child : root.children) {
    if (aborted()) break;
    if (child->name == "head")
      readHead(*child);
    else if (child->name == "Scene")
      readStatements(*child, &scene_.rootNodes);
    else
      warning(at(*child), "X3D: unexpected element " + inQuotes(child->name) + " skipped");
  }
  finish(top);
}

void XmlReader::readHead(const Element& head) {
  for (const auto& child : head.children) {
    const Element& e = *child;
    if (e.name == "component") {
      const std::string* name = required(e, "name");
      const std::string* level = required(e, "level");
      if (!name || !level) continue;
      int value = 0;
      const std::string_view text = trim(*level);
      auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
        error(attributeAt(e, "level"),
              "component " + *name + ": expected a level, got " + inQuotes(*level));
        continue;
      }
      addComponent(attribute(e, "name"), value, attributeAt(e, "level"));
    } else if (e.name == "unit") {
      const std::string* category = required(e, "category");
      const std::string* name = required(e, "name");
      const std::string* factor = required(e, "conversionFactor");
      if (!category || !name || !factor) continue;
      FieldValue value;
      if (!readText(value, SFDouble, attribute(e, "conversionFactor"), "unit " + *category))
        continue;
      addUnit(attribute(e, "category"), attribute(e, "name"), std::get<double>(value), at(e));
    } else if (e.name == "meta") {
      const std::string* name = e.attribute("name");
      const std::string* content = e.attribute("content");
      scene_.header.meta.emplace_back(name ? *name : "", content ? *content : "");
    } else {
      warning(at(e), "head: unexpected element " + inQuotes(e.name) + " skipped");
    }
  }
}

void XmlReader::readStatements(const Element& parent, std::vector<Node*>* rootNodes) {
  for (const auto& child : parent.children) {
    if (aborted()) return;
    if (readDeclaration(*child)) continue;
    if (child->name == "IMPORT") {
      readImport(*child);
    } else if (child->name == "EXPORT") {
      readExport(*child);
    } else if (Node* node = readNode(*child)) {
      rootNodes->push_back(node);
    }
  }
}

bool XmlReader::readDeclaration(const Element& e) {
  if (e.name == "ProtoDeclare")
    readProtoDeclare(e);
  else if (e.name == "ExternProtoDeclare")
    readExternProtoDeclare(e);
  else if (e.name == "ROUTE")
    readRoute(e);
  else
    return false;
  return true;
}

void XmlReader::readInterface(ProtoDefinition& def, const Element& parent, bool external) {
  NodeType& type = *def.type;
  const std::string owner = (external ? "ExternProtoDeclare " : "ProtoDeclare ") + type.name;
  for (const auto& child : parent.children) {
    const Element& e = *child;
    if (e.name != "field") {
      error(at(e), owner + ": expected a field element, got " + inQuotes(e.name));
      continue;
    }
    std::optional<FieldDecl> decl = readFieldDeclaration(e, owner);
    if (!decl) continue;
    const bool hasValue = !external && (decl->access == FieldAccess::field ||
                                        decl->access == FieldAccess::exposedField);
    if (hasValue) {
      DefaultGuard guard(*this, def);
      const std::string where = type.name + "." + decl->name;
      if (e.attribute("value"))
        readText(decl->defaultValue, decl->type, attribute(e, "value"), where);
      if (decl->type == SFNode || decl->type == MFNode)
        readNodeChildren(decl->defaultValue, decl->type, NodeRole::none, e, where);
    }
    addDeclaration(type, std::move(*decl), attributeAt(e, "name"), owner);
  }
}

std::optional<FieldDecl> XmlReader::readFieldDeclaration(const Element& e,
                                                         const std::string& owner) {
  const std::string* name = required(e, "name");
  const std::string* typeName = required(e, "type");
  const std::string* accessName = required(e, "accessType");
  if (!name || !typeName || !accessName) return std::nullopt;
  auto type = fieldTypeFromName(*typeName);
  if (!type) {
    error(attributeAt(e, "type"), owner + ": unknown field type " + inQuotes(*typeName));
    return std::nullopt;
  }
  auto access = fieldAccessFromName(*accessName);
  if (!access) {
    error(attributeAt(e, "accessType"), owner + ": unknown accessType " + inQuotes(*accessName));
    return std::nullopt;
  }
  return FieldDecl{*name, *type, *access, defaultValueOf(*type)};
}

void XmlReader::readProtoDeclare(const Element& e) {
  const std::string* name = required(e, "name");
  if (!name) return skip(e);
  ProtoDefinition* def = newProto(attribute(e, "name"), at(e), false);
  const Element* interface = nullptr;
  const Element* body = nullptr;
  for (const auto& child : e.children) {
    if (child->name == "ProtoInterface" && !interface)
      interface = child.get();
    else if (child->name == "ProtoBody" && !body)
      body = child.get();
    else
      error(at(*child), "ProtoDeclare " + *name + ": unexpected element " + inQuotes(child->name));
  }
  if (interface) readInterface(*def, *interface, false);
  if (!body) {
    error(at(e), "ProtoDeclare " + *name + ": no ProtoBody");
    return;
  }
  if (depth_ >= options_.maxNestingDepth) {
    error(at(e), "PROTO " + inQuotes(*name) + " nested deeper than the limit of " +
                     std::to_string(options_.maxNestingDepth) + "; skipped");
    return skip(*body);
  }
  // Visible in its own body so that self-instantiation is reported, not unknown.
  declare(def);
  {
    BodyGuard guard(*this, def);
    readStatements(*body, &def->body);
  }
  finishProto(def);
}

void XmlReader::readExternProtoDeclare(const Element& e) {
  const std::string* name = required(e, "name");
  if (!name) return;
  ProtoDefinition* def = newProto(attribute(e, "name"), at(e), true);
  readInterface(*def, e, true);
  FieldValue urls = std::vector<std::string>{};
  if (e.attribute("url"))
    readText(urls, MFString, attribute(e, "url"), "ExternProtoDeclare " + *name);
  def->urls = std::get<std::vector<std::string>>(urls);
  resolveExternProto(def, at(e));
}

void XmlReader::readRoute(const Element& e) {
  for (std::string_view key : {"fromNode", "fromField", "toNode", "toField"})
    if (!required(e, key)) return;
  addRoute(attribute(e, "fromNode"), attribute(e, "fromField"), attribute(e, "toNode"),
           attribute(e, "toField"), at(e));
}

void XmlReader::readImport(const Element& e) {
  if (!required(e, "inlineDEF") || !required(e, "importedDEF")) return;
  const Located exported = attribute(e, "importedDEF");
  const Located as = attribute(e, "AS");
  addImport(attribute(e, "inlineDEF"), exported, as.text.empty() ? exported : as, at(e));
}

void XmlReader::readExport(const Element& e) {
  if (!required(e, "localDEF")) return;
  const Located local = attribute(e, "localDEF");
  const Located as = attribute(e, "AS");
  addExport(local, as.text.empty() ? local : as, at(e));
}

void XmlReader::skip(const Element& e) {
  // DEF names inside a skipped subtree are not reported again where they are USEd.
  if (const std::string* def = e.attribute("DEF")) skipName(*def);
  for (const auto& child : e.children) skip(*child);
}

Node* XmlReader::readNode(const Element& e) {
  const bool instance = e.name == "ProtoInstance";
  Located typeName{e.name, at(e)};
  if (instance) {
    if (!required(e, "name")) return nullptr;
    typeName = attribute(e, "name");
  }
  if (const std::string* use = e.attribute("USE")) {
    Node* node = useNode(attribute(e, "USE"), at(e));
    if (node && !instance && node->type().name != e.name)
      warning(at(e), e.name + " USE " + inQuotes(*use) + " names a " + inQuotes(node->type().name) +
                         " node");
    for (const auto& [key, value] : e.attributes)
      if (key != "USE" && key != "containerField" && key != "class" && !(instance && key == "name"))
        warning(attributeAt(e, key), e.name + " USE " + inQuotes(*use) + ": attribute " +
                                         inQuotes(key) + " ignored (a USE takes no fields)");
    return node;
  }
  const std::string* defName = e.attribute("DEF");
  if (tooDeep(typeName)) {
    skip(e);
    return nullptr;
  }
  TypeChoice choice = chooseType(typeName);
  if (!choice.type) {
    skip(e);
    return nullptr;
  }
  Node* node = beginNode(choice, typeName, defName ? std::string_view(*defName) : "");
  if (!node) return nullptr;
  readFields(node, e, choice.userType);
  endNode(node);
  return node;
}

void XmlReader::readFields(Node* node, const Element& e,
                           const std::shared_ptr<NodeType>& userType) {
  const bool instance = e.name == "ProtoInstance";
  // Declared fields first, so that attributes may give them values.
  if (userType)
    for (const auto& child : e.children)
      if (child->name == "field") readUserField(node, userType, *child);
  for (const auto& [key, value] : e.attributes) {
    if (isMarkupAttribute(key, node->type()) || (instance && key == "name")) continue;
    const Located name = attribute(e, key);
    const Located fieldName{key, attributeAt(e, key, true)};
    const NodeType& type = node->type();
    const int index = findFieldOf(type, fieldName);
    if (index < 0 || !canHoldValue(type, index, fieldName)) continue;
    const FieldDecl& decl = type.fields[static_cast<size_t>(index)];
    readText(node->value(static_cast<size_t>(index)), decl.type, name, type.name + "." + decl.name);
  }
  if (userType && userType->name == "Script") {
    // A CDATA body is the script itself, the first of its urls.
    const std::string_view body = trim(e.text);
    if (!body.empty()) {
      const int url = node->type().findExactField("url");
      auto& urls = std::get<std::vector<std::string>>(node->value(static_cast<size_t>(url)));
      const bool scheme = body.starts_with("javascript:") || body.starts_with("ecmascript:");
      urls.insert(urls.begin(), (scheme ? "" : "javascript:") + std::string(body));
    }
  }
  for (const auto& child : e.children) {
    if (aborted()) return;
    const Element& c = *child;
    if (c.name == "field" && userType) continue;
    if (c.name == "IS")
      readIs(node, c);
    else if (c.name == "fieldValue" && instance)
      readFieldValue(node, c);
    else if (readDeclaration(c))
      continue;
    else if (Node* value = readNode(c))
      addChild(node, value, c);
  }
}

void XmlReader::readUserField(Node* node, const std::shared_ptr<NodeType>& userType,
                              const Element& e) {
  std::optional<FieldDecl> decl = readFieldDeclaration(e, userType->name);
  if (!decl) return;
  const FieldType type = decl->type;
  const FieldAccess access = decl->access;
  const std::string where = userType->name + "." + decl->name;
  const int index = declareUserField(node, userType, std::move(*decl), attribute(e, "accessType"),
                                     attribute(e, "name"));
  if (index < 0 || (access != FieldAccess::field && access != FieldAccess::exposedField)) return;
  FieldValue& value = node->value(static_cast<size_t>(index));
  if (e.attribute("value")) readText(value, type, attribute(e, "value"), where);
  if (type == SFNode || type == MFNode) readNodeChildren(value, type, NodeRole::none, e, where);
}

void XmlReader::readFieldValue(Node* node, const Element& e) {
  const std::string* name = required(e, "name");
  if (!name) return;
  const NodeType& type = node->type();
  const Located fieldName = attribute(e, "name");
  const int index = findFieldOf(type, fieldName);
  if (index < 0 || !canHoldValue(type, index, fieldName)) return skip(e);
  const FieldDecl& decl = type.fields[static_cast<size_t>(index)];
  const std::string where = type.name + "." + decl.name;
  FieldValue& value = node->value(static_cast<size_t>(index));
  if (e.attribute("value")) readText(value, decl.type, attribute(e, "value"), where);
  if (decl.type == SFNode || decl.type == MFNode)
    readNodeChildren(value, decl.type, decl.accepts, e, where);
}

void XmlReader::readNodeChildren(FieldValue& out, FieldType type, NodeRole accepts,
                                 const Element& e, const std::string& where) {
  std::vector<Node*> nodes;
  for (const auto& child : e.children) {
    if (readDeclaration(*child)) continue;
    Node* node = readNode(*child);
    if (!node || !checkRole(node->type(), accepts, where, at(*child))) continue;
    nodes.push_back(node);
  }
  // No child element means NULL (or an empty list), whatever the default.
  if (type == MFNode) {
    out = std::move(nodes);
    return;
  }
  if (nodes.size() > 1)
    error(at(*e.children.back()),
          where + ": an SFNode holds one node, got " + std::to_string(nodes.size()));
  out = nodes.empty() ? nullptr : nodes.front();
}

void XmlReader::readIs(Node* node, const Element& e) {
  for (const auto& child : e.children) {
    const Element& c = *child;
    if (c.name != "connect") {
      error(at(c), "IS: expected a connect element, got " + inQuotes(c.name));
      continue;
    }
    if (!required(c, "nodeField") || !required(c, "protoField")) continue;
    const Located fieldName = attribute(c, "nodeField");
    const int index = findFieldOf(node->type(), fieldName);
    if (index >= 0) bindIs(node, index, fieldName, attribute(c, "protoField"));
  }
}

void XmlReader::addChild(Node* parent, Node* child, const Element& e) {
  const NodeType& type = parent->type();
  const std::string* named = e.attribute("containerField");
  const std::string_view container =
      named ? std::string_view(*named)
            : defaultContainerField(child->type(), scene_.header.version);
  int index = type.findExactField(container);
  if (index < 0 && !named) {
    // A default that the parent lacks: the one node field that takes this kind of node
    // (an ImageTexture3D in a VolumeData goes to voxels), as X3D browsers place it.
    for (size_t i = 0; i < type.fields.size() && index < 0; ++i) {
      const FieldDecl& d = type.fields[i];
      if ((d.type == SFNode || d.type == MFNode) && d.access != FieldAccess::eventIn &&
          d.access != FieldAccess::eventOut && d.accepts != NodeRole::none &&
          hasRole(d.accepts, child->type().roles))
        index = static_cast<int>(i);
    }
  }
  const SourceLocation where = named ? attributeAt(e, "containerField") : at(e);
  if (index < 0) {
    error(where, type.name + ": no field " + inQuotes(container) + " to hold the " +
                     child->type().name + " node" + (named ? "" : " (its default containerField)"));
    return;
  }
  const FieldDecl& decl = type.fields[static_cast<size_t>(index)];
  const std::string fieldWhere = type.name + "." + decl.name;
  if (decl.type != SFNode && decl.type != MFNode) {
    error(where, fieldWhere + ": a " + std::string(fieldTypeName(decl.type)) +
                     " field cannot hold the " + child->type().name + " node");
    return;
  }
  if (decl.access == FieldAccess::eventIn || decl.access == FieldAccess::eventOut) {
    error(where, fieldWhere + ": an " + std::string(fieldAccessName(decl.access)) +
                     " cannot be given a value");
    return;
  }
  if (!checkRole(child->type(), decl.accepts, fieldWhere, at(e))) return;
  FieldValue& value = parent->value(static_cast<size_t>(index));
  if (decl.type == MFNode) {
    std::get<std::vector<Node*>>(value).push_back(child);
    return;
  }
  if (std::get<Node*>(value))
    error(at(e), fieldWhere + ": an SFNode holds one node; this " + child->type().name +
                     " node is a second");
  else
    value = child;
}

}  // namespace

std::string_view defaultContainerField(const NodeType& type, std::string_view version) {
  // The node types whose default is not their kind's (ISO/IEC 19776-1, X3DUOM).
  static constexpr std::pair<std::string_view, std::string_view> byType[] = {
      {"ComposedShader", "shaders"},        {"Contour2D", "trimmingContour"},
      {"FillProperties", "fillProperties"}, {"FloatVertexAttribute", "attrib"},
      {"GeoOrigin", "geoOrigin"},           {"HAnimDisplacer", "displacers"},
      {"HAnimMotion", "motions"},           {"LineProperties", "lineProperties"},
      {"Matrix3VertexAttribute", "attrib"}, {"Matrix4VertexAttribute", "attrib"},
      {"PackagedShader", "shaders"},        {"PointProperties", "pointProperties"},
      {"ProgramShader", "shaders"},         {"ShaderPart", "parts"},
      {"ShaderProgram", "programs"},        {"TextureProperties", "textureProperties"},
  };
  // Otherwise the default follows the node's kind.
  static constexpr std::pair<NodeRole, std::string_view> byRole[] = {
      {NodeRole::child, "children"},
      {NodeRole::geometry, "geometry"},
      {NodeRole::appearance, "appearance"},
      {NodeRole::material, "material"},
      {NodeRole::texture, "texture"},
      {NodeRole::textureTransform, "textureTransform"},
      {NodeRole::textureCoordinate, "texCoord"},
      {NodeRole::coordinate, "coord"},
      {NodeRole::color, "color"},
      {NodeRole::normal, "normal"},
      {NodeRole::fontStyle, "fontStyle"},
      {NodeRole::metadata, "metadata"},
      {NodeRole::volumeStyle, "renderStyle"},
  };
  if (type.origin == NodeOrigin::proto) return "children";
  for (const auto& [name, field] : byType)
    if (type.name == name) return field;
  // X3D 4.0 made a metadata node's default "value" (its place in a MetadataSet); where the
  // parent has no value field, its metadata field takes it all the same.
  if (hasRole(type.roles, NodeRole::metadata))
    return !version.empty() && version[0] >= '4' ? "value" : "metadata";
  for (const auto& [role, field] : byRole)
    if (hasRole(type.roles, role)) return field;
  return "children";
}

bool looksLikeXml(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  const size_t first = text.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && text[first] == '<';
}

void parseXmlInto(LoadContext& context, std::string_view text, const std::string& fileName,
                  Scene& scene) {
  auto file = std::make_shared<const std::string>(fileName);
  DocumentReader document(text, file, context.options, context.diagnostics);
  std::unique_ptr<Element> root = document.read();
  scene.header.encoding = WorldHeader::Encoding::x3d;
  scene.header.version = "3.3";
  if (!root) return;
  if (const std::string* version = root->attribute("version")) scene.header.version = *version;
  XmlReader reader(context, text, fileName, scene);
  reader.read(*root);
}

}  // namespace volscene
