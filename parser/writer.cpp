#include "parser/writer.h"

#include <algorithm>
#include <charconv>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "nodes/proto.h"
#include "nodes/registry.h"
#include "parser/xml_reader.h"

namespace volscene {
namespace {

bool sameLocation(const SourceLocation& a, const SourceLocation& b) {
  return a.line == b.line && a.column == b.column && a.line != 0 &&
         (a.file == b.file || (a.file && b.file && *a.file == *b.file));
}

// A node that a PROTO instance holds as a copy of its interface default (the copy keeps
// the template's location), or the default itself.
bool isDefaultNode(const Node* value, const Node* fallback) {
  return value == fallback || (value && fallback && &value->type() == &fallback->type() &&
                               sameLocation(value->location(), fallback->location()));
}

bool isDefault(const FieldValue& value, const FieldValue& fallback) {
  if (auto* node = std::get_if<Node*>(&value))
    return isDefaultNode(*node, std::get<Node*>(fallback));
  if (auto* nodes = std::get_if<std::vector<Node*>>(&value)) {
    const auto& other = std::get<std::vector<Node*>>(fallback);
    return nodes->size() == other.size() &&
           std::equal(nodes->begin(), nodes->end(), other.begin(), isDefaultNode);
  }
  return value == fallback;
}

// What a statement sorts by: top-level items keep their order in the file.
struct Item {
  uint32_t line = 0, column = 0;
  int kind = 0;  // order among items at one place: PROTOs, nodes, IMPORTs, ROUTEs, EXPORTs
  size_t sequence = 0;
  const void* what = nullptr;
  auto key() const { return std::tie(line, column, kind, sequence); }
};
enum ItemKind { protoItem, nodeItem, importItem, routeItem, exportItem };

class Writer {
 public:
  Writer(const Scene& scene, bool xml)
      : scene_(scene),
        x3d_(xml || scene.header.encoding == WorldHeader::Encoding::x3d),
        xml_(xml) {}
  std::string write();

 private:
  // DEF names written so far where USE can see them. A PROTO interface default also sees
  // the names of the scope it is declared in (as the parser reads it).
  struct Scope {
    const Scope* outer = nullptr;
    std::unordered_map<const Node*, std::string> written;
    // For a PROTO body: the IS bindings of each template node, as (field, protoField).
    const ProtoDefinition* proto = nullptr;
    std::unordered_map<const Node*, std::vector<std::pair<int, int>>> bindings;
    // The PROTOs and ROUTEs of this scope (shared with its interface defaults) in file
    // order, and how many are written.
    struct Pending {
      std::vector<Item> items;
      size_t written = 0;
    };
    Pending* pending = nullptr;
  };

  void line() {
    out_ += '\n';
    out_.append(2 * static_cast<size_t>(depth_), ' ');
  }
  void header();
  void xmlHeader();
  void statements(std::vector<Item> items, Scope& scope);
  /// Writes the PROTOs and ROUTEs found before `where` that are still to be written: each
  /// goes just before the first node that follows it in the file, where a statement may
  /// stand, so the names it sees (DEFs, PROTOs, shadowed ones too) are those it saw there.
  void statementsBefore(const SourceLocation& where, Scope& scope);
  void statement(const Item& item, Scope& scope);
  void proto(const ProtoDefinition& def, Scope& scope);
  void xmlProto(const ProtoDefinition& def, Scope& scope);
  /// A PROTO body's scope: its IS bindings and its nested declarations and ROUTEs.
  void protoBody(const ProtoDefinition& def, Scope& scope);
  void route(const Route& r, const Scope& scope);
  /// `field` is the parent's field that holds the node (XML: its containerField), empty
  /// where the context says it (a root node, a field element's value).
  void node(const Node* n, Scope& scope, std::string_view field = {});
  void fields(const Node& n, Scope& scope);
  void xmlNode(const Node& n, Scope& scope, std::string_view field, const std::string& name,
               bool use);
  /// XML: a field element (a declaration: name, type, accessType) or a fieldValue element,
  /// with `value` as its value attribute or node children (none when null).
  void xmlField(const FieldDecl& d, const FieldValue* value, bool declaration, Scope& scope);
  /// XML: `key='text'` with the text escaped.
  void attribute(std::string_view key, std::string_view text);
  /// XML: a non-node value as attribute text (SFString as is, MF without brackets).
  std::string attributeText(const FieldValue& v, FieldType type, Scope& scope);
  /// XML: the node children of an SFNode/MFNode value, each in the field `field`.
  void xmlNodes(const FieldValue& v, Scope& scope, std::string_view field);
  void value(const FieldValue& v, FieldType type, Scope& scope);
  void number(float v);
  void number(double v);
  void number(int32_t v);
  void string(const std::string& s);
  std::string_view accessName(FieldAccess access) const;
  /// The X3D version an XML document of this scene says.
  std::string_view xmlVersion() const {
    // Two returns, not `?:`: its common type is std::string, a temporary the view outlives.
    if (scene_.header.encoding == WorldHeader::Encoding::vrml97) return "3.3";
    return scene_.header.version;
  }
  const std::string* writtenName(const Node* n, const Scope& scope) const;
  /// The name a ROUTE can reach `n` by here, or null.
  const std::string* routeName(const Node* n, const Scope& scope) const;
  // True where field `i` of `n` is declared by the node itself (Script, shader nodes).
  bool declaredField(const Node& n, size_t i) const;
  void countReferences(const FieldValue& v);

  const Scene& scene_;
  bool x3d_;
  bool xml_;
  std::string out_;
  int depth_ = 0;
  std::unordered_map<const Node*, int> references_;
  size_t generatedNames_ = 0;
};

void Writer::number(float v) {
  char buffer[32];
  out_.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
}
void Writer::number(double v) {
  char buffer[32];
  out_.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
}
void Writer::number(int32_t v) {
  char buffer[16];
  out_.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
}

void Writer::string(const std::string& s) {
  out_ += '"';
  for (char c : s) {
    if (c == '"' || c == '\\') out_ += '\\';
    out_ += c;
  }
  out_ += '"';
}

std::string_view Writer::accessName(FieldAccess access) const {
  if (!x3d_) return fieldAccessName(access);
  switch (access) {
    case FieldAccess::field:
      return "initializeOnly";
    case FieldAccess::exposedField:
      return "inputOutput";
    case FieldAccess::eventIn:
      return "inputOnly";
    case FieldAccess::eventOut:
      return "outputOnly";
  }
  return "";
}

void Writer::countReferences(const FieldValue& v) {
  // Iterative: a chain of USEs makes a graph far deeper than its text is nested.
  std::vector<const Node*> stack;
  auto push = [&](const FieldValue& value) {
    if (auto* n = std::get_if<Node*>(&value)) stack.push_back(*n);
    if (auto* list = std::get_if<std::vector<Node*>>(&value))
      stack.insert(stack.end(), list->begin(), list->end());
  };
  push(v);
  while (!stack.empty()) {
    const Node* n = stack.back();
    stack.pop_back();
    if (!n || ++references_[n] > 1) continue;
    for (size_t i = 0; i < n->valueCount(); ++i) push(n->value(i));
  }
}

bool Writer::declaredField(const Node& n, size_t i) const {
  if (!n.type().userFields) return false;
  const FieldDecl& d = n.type().fields[i];
  const auto builtin = NodeRegistry::builtin().find(n.type().name);
  if (!builtin) return true;
  const int j = builtin->findExactField(d.name);
  if (j < 0) return true;
  const FieldDecl& b = builtin->fields[static_cast<size_t>(j)];
  return b.type != d.type || b.access != d.access;
}

const std::string* Writer::writtenName(const Node* n, const Scope& scope) const {
  for (const Scope* s = &scope; s; s = s->outer)
    if (auto it = s->written.find(n); it != s->written.end()) return &it->second;
  return nullptr;
}

const std::string* Writer::routeName(const Node* n, const Scope& scope) const {
  if (const std::string* name = writtenName(n, scope)) return name;
  // A node of an Inline's world, known here by the local name of its IMPORT (which a later
  // DEF of the same name may shadow in namedNodes, so the import is resolved again).
  for (const ImportStatement& i : scene_.imports)
    for (const auto& [inlineNode, inlined] : scene_.inlineScenes) {
      if (inlineNode->name() != i.inlineName) continue;
      for (const ExportStatement& e : inlined->exports)
        if (auto it = inlined->namedNodes.find(e.localName);
            e.exportedName == i.exportedName && it != inlined->namedNodes.end() && it->second == n)
          return &i.localName;
    }
  return nullptr;
}

void Writer::header() {
  const WorldHeader& h = scene_.header;
  out_ += x3d_ ? "#X3D V" + h.version + " utf8\n" : std::string("#VRML V2.0 utf8\n");
  if (!h.profile.empty()) out_ += "PROFILE " + h.profile + "\n";
  for (const auto& [name, level] : h.components)
    out_ += "COMPONENT " + name + ":" + std::to_string(level) + "\n";
  for (const WorldHeader::Unit& u : h.units) {
    out_ += "UNIT " + u.category + " " + u.name + " ";
    number(u.conversionFactor);
    out_ += '\n';
  }
  for (const auto& [key, text] : h.meta) {
    out_ += "META ";
    string(key);
    out_ += ' ';
    string(text);
    out_ += '\n';
  }
}

void Writer::xmlHeader() {
  const WorldHeader& h = scene_.header;
  out_ += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<X3D";
  if (!h.profile.empty()) attribute("profile", h.profile);
  // A VRML97 world becomes the X3D version that reads it alike.
  attribute("version", xmlVersion());
  out_ += '>';
  depth_ = 1;
  if (!h.components.empty() || !h.units.empty() || !h.meta.empty()) {
    line();
    out_ += "<head>";
    ++depth_;
    for (const auto& [name, level] : h.components) {
      line();
      out_ += "<component";
      attribute("name", name);
      attribute("level", std::to_string(level));
      out_ += "/>";
    }
    for (const WorldHeader::Unit& u : h.units) {
      line();
      out_ += "<unit";
      attribute("category", u.category);
      attribute("name", u.name);
      std::string factor;
      std::swap(factor, out_);
      number(u.conversionFactor);
      std::swap(factor, out_);
      attribute("conversionFactor", factor);
      out_ += "/>";
    }
    for (const auto& [key, text] : h.meta) {
      line();
      out_ += "<meta";
      attribute("name", key);
      attribute("content", text);
      out_ += "/>";
    }
    --depth_;
    line();
    out_ += "</head>";
  }
  line();
  out_ += "<Scene>";
  depth_ = 1;
}

void Writer::value(const FieldValue& v, FieldType type, Scope& scope) {
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, Node*>) {
          node(x, scope);
        } else if constexpr (std::is_same_v<T, std::vector<Node*>>) {
          out_ += '[';
          ++depth_;
          for (const Node* n : x) {
            if (n) statementsBefore(n->location(), scope);
            line();
            node(n, scope);
          }
          --depth_;
          if (!x.empty()) line();
          out_ += ']';
        } else if constexpr (requires { x.begin(); } && !std::is_same_v<T, std::string>) {
          // An XML attribute holds the list itself.
          if (!xml_) out_ += '[';
          bool first = true;
          for (const auto& element : x) {
            if (!first) out_ += ", ";
            first = false;
            value(FieldValue(element), elementType(type), scope);
          }
          if (!xml_) out_ += ']';
        } else if constexpr (std::is_same_v<T, bool>) {
          out_ += xml_ ? (x ? "true" : "false") : (x ? "TRUE" : "FALSE");
        } else if constexpr (std::is_same_v<T, std::string>) {
          string(x);
        } else if constexpr (std::is_same_v<T, Rotation>) {
          number(x.axis.x);
          out_ += ' ';
          number(x.axis.y);
          out_ += ' ';
          number(x.axis.z);
          out_ += ' ';
          number(x.angle);
        } else if constexpr (std::is_same_v<T, PixelImage>) {
          out_ += std::to_string(x.width) + " " + std::to_string(x.height) + " " +
                  std::to_string(x.components);
          char buffer[16] = "0x";
          for (uint32_t pixel : x.pixels) {
            out_ += ' ';
            out_.append(buffer, std::to_chars(buffer + 2, buffer + sizeof buffer, pixel, 16).ptr);
          }
        } else if constexpr (requires {
                               x.length();
                               x[0][0];
                             }) {
          // Matrices are written row by row; glm indexes columns first.
          for (int row = 0; row < x.length(); ++row)
            for (int col = 0; col < x.length(); ++col) {
              if (row || col) out_ += ' ';
              number(x[col][row]);
            }
        } else if constexpr (requires { x.length(); }) {
          for (int i = 0; i < x.length(); ++i) {
            if (i) out_ += ' ';
            number(x[i]);
          }
        } else {
          number(x);
        }
      },
      v);
}

void Writer::node(const Node* n, Scope& scope, std::string_view field) {
  if (!n) {
    if (!xml_) out_ += "NULL";
    return;
  }
  if (const std::string* name = writtenName(n, scope)) {
    if (xml_) return xmlNode(*n, scope, field, *name, true);
    out_ += "USE " + *name;
    return;
  }
  std::string name = n->name();
  if (name.empty() && references_[n] > 1) name = "volscene_" + std::to_string(++generatedNames_);
  if (!name.empty()) scope.written[n] = name;
  if (xml_) return xmlNode(*n, scope, field, name, false);
  if (!name.empty()) out_ += "DEF " + name + " ";
  out_ += n->type().name + " {";
  const size_t empty = out_.size();
  ++depth_;
  fields(*n, scope);
  --depth_;
  if (out_.size() != empty) line();
  out_ += '}';
}

void Writer::fields(const Node& n, Scope& scope) {
  const NodeType& type = n.type();
  static const std::vector<std::pair<int, int>> none;
  auto found = scope.bindings.find(&n);
  const auto& bindings = found == scope.bindings.end() ? none : found->second;
  for (size_t i = 0; i < type.fields.size(); ++i) {
    const FieldDecl& d = type.fields[i];
    const bool hasValue = d.access == FieldAccess::field || d.access == FieldAccess::exposedField;
    const bool declared = declaredField(n, i);
    const std::string prefix = declared ? std::string(accessName(d.access)) + " " +
                                              std::string(fieldTypeName(d.type)) + " "
                                        : std::string();
    bool bound = false;
    for (const auto& [field, protoField] : bindings) {
      if (field != static_cast<int>(i)) continue;
      line();
      out_ += prefix + d.name + " IS " +
              scope.proto->type->fields[static_cast<size_t>(protoField)].name;
      bound = true;
    }
    const bool differs = hasValue && !isDefault(n.value(i), d.defaultValue);
    // A declaration needs its value (or its IS) to be read at all.
    if (differs || (declared && !bound)) {
      if (auto* one = std::get_if<Node*>(&n.value(i)); one && *one)
        statementsBefore((*one)->location(), scope);
      line();
      out_ += prefix + d.name;
      if (hasValue) {
        out_ += ' ';
        value(n.value(i), d.type, scope);
      }
    }
  }
}

void Writer::attribute(std::string_view key, std::string_view text) {
  out_ += ' ';
  out_ += key;
  out_ += "='";
  for (char c : text) {
    switch (c) {
      case '&':
        out_ += "&amp;";
        break;
      case '<':
        out_ += "&lt;";
        break;
      case '>':
        out_ += "&gt;";
        break;
      case '\'':
        out_ += "&apos;";
        break;
      // Written as references, so that attribute normalization keeps them.
      case '\n':
        out_ += "&#10;";
        break;
      case '\r':
        out_ += "&#13;";
        break;
      case '\t':
        out_ += "&#9;";
        break;
      default:
        out_ += c;
    }
  }
  out_ += '\'';
}

std::string Writer::attributeText(const FieldValue& v, FieldType type, Scope& scope) {
  if (auto* s = std::get_if<std::string>(&v)) return *s;
  std::string text;
  std::swap(text, out_);
  value(v, type, scope);
  std::swap(text, out_);
  return text;
}

void Writer::xmlNodes(const FieldValue& v, Scope& scope, std::string_view field) {
  auto one = [&](const Node* n) {
    if (!n) return;
    statementsBefore(n->location(), scope);
    line();
    node(n, scope, field);
  };
  if (auto* n = std::get_if<Node*>(&v)) one(*n);
  if (auto* list = std::get_if<std::vector<Node*>>(&v))
    for (const Node* n : *list) one(n);
}

void Writer::xmlField(const FieldDecl& d, const FieldValue* value, bool declaration, Scope& scope) {
  const bool nodes = d.type == FieldType::SFNode || d.type == FieldType::MFNode;
  line();
  out_ += declaration ? "<field" : "<fieldValue";
  attribute("name", d.name);
  if (declaration) {
    attribute("type", fieldTypeName(d.type));
    attribute("accessType", accessName(d.access));
  }
  if (value && !nodes) attribute("value", attributeText(*value, d.type, scope));
  out_ += '>';
  const size_t inside = out_.size();
  if (value && nodes) {
    ++depth_;
    xmlNodes(*value, scope, {});
    --depth_;
  }
  if (out_.size() == inside) {
    out_.back() = '/';
    out_ += '>';
  } else {
    line();
    out_ += declaration ? "</field>" : "</fieldValue>";
  }
}

void Writer::xmlNode(const Node& n, Scope& scope, std::string_view field, const std::string& name,
                     bool use) {
  const NodeType& type = n.type();
  const bool instance = type.origin == NodeOrigin::proto;
  const std::string element = instance ? "ProtoInstance" : type.name;
  out_ += '<' + element;
  if (instance) attribute("name", type.name);
  if (!name.empty()) attribute(use ? "USE" : "DEF", name);
  if (!field.empty() && field != defaultContainerField(type, xmlVersion()))
    attribute("containerField", field);
  if (use) {
    out_ += "/>";
    return;
  }
  // Attributes first: the values that are text, of fields the type itself declares.
  auto differs = [&](size_t i) {
    const FieldDecl& d = type.fields[i];
    return (d.access == FieldAccess::field || d.access == FieldAccess::exposedField) &&
           !isDefault(n.value(i), d.defaultValue);
  };
  auto isNodeType = [](FieldType t) { return t == FieldType::SFNode || t == FieldType::MFNode; };
  for (size_t i = 0; i < type.fields.size(); ++i)
    if (!instance && !declaredField(n, i) && !isNodeType(type.fields[i].type) && differs(i))
      attribute(type.fields[i].name, attributeText(n.value(i), type.fields[i].type, scope));
  out_ += '>';
  const size_t empty = out_.size();
  ++depth_;
  if (auto found = scope.bindings.find(&n); found != scope.bindings.end()) {
    line();
    out_ += "<IS>";
    ++depth_;
    for (const auto& [fieldIndex, protoField] : found->second) {
      line();
      out_ += "<connect";
      attribute("nodeField", type.fields[static_cast<size_t>(fieldIndex)].name);
      attribute("protoField", scope.proto->type->fields[static_cast<size_t>(protoField)].name);
      out_ += "/>";
    }
    --depth_;
    line();
    out_ += "</IS>";
  }
  for (size_t i = 0; i < type.fields.size(); ++i) {
    const FieldDecl& d = type.fields[i];
    const bool hasValue = d.access == FieldAccess::field || d.access == FieldAccess::exposedField;
    if (declaredField(n, i))
      xmlField(d, hasValue ? &n.value(i) : nullptr, true, scope);
    else if (instance && differs(i))
      xmlField(d, &n.value(i), false, scope);
  }
  for (size_t i = 0; i < type.fields.size(); ++i)
    if (!instance && !declaredField(n, i) && isNodeType(type.fields[i].type) && differs(i))
      xmlNodes(n.value(i), scope, type.fields[i].name);
  --depth_;
  if (out_.size() == empty) {
    out_.back() = '/';
    out_ += '>';
    return;
  }
  line();
  out_ += "</" + element + ">";
}

void Writer::route(const Route& r, const Scope& scope) {
  const std::string* from = routeName(r.fromNode, scope);
  const std::string* to = routeName(r.toNode, scope);
  // The routes of PROTO expansions join body copies, which are not written: the instances
  // make them again when the text is read.
  if (!from || !to) return;
  line();
  if (xml_) {
    out_ += "<ROUTE";
    attribute("fromNode", *from);
    attribute("fromField", r.fromNode->type().fields[static_cast<size_t>(r.fromField)].name);
    attribute("toNode", *to);
    attribute("toField", r.toNode->type().fields[static_cast<size_t>(r.toField)].name);
    out_ += "/>";
    return;
  }
  out_ += "ROUTE " + *from + "." +
          r.fromNode->type().fields[static_cast<size_t>(r.fromField)].name + " TO " + *to + "." +
          r.toNode->type().fields[static_cast<size_t>(r.toField)].name;
}

void Writer::proto(const ProtoDefinition& def, Scope& scope) {
  line();
  if (xml_) return xmlProto(def, scope);
  out_ += (def.external ? "EXTERNPROTO " : "PROTO ") + def.type->name + " [";
  ++depth_;
  for (const FieldDecl& d : def.type->fields) {
    line();
    out_ +=
        std::string(accessName(d.access)) + " " + std::string(fieldTypeName(d.type)) + " " + d.name;
    if (def.external || (d.access != FieldAccess::field && d.access != FieldAccess::exposedField))
      continue;
    out_ += ' ';
    Scope defaults;
    defaults.outer = &scope;
    defaults.pending = scope.pending;
    value(d.defaultValue, d.type, defaults);
  }
  --depth_;
  line();
  out_ += ']';
  if (def.external) {
    out_ += ' ';
    value(def.urls, FieldType::MFString, scope);
    return;
  }
  out_ += " {";
  protoBody(def, scope);
  line();
  out_ += '}';
}

void Writer::protoBody(const ProtoDefinition& def, Scope&) {
  Scope body;
  body.proto = &def;
  for (const IsBinding& b : def.bindings) body.bindings[b.node].emplace_back(b.field, b.protoField);
  Scope::Pending pending;
  for (const ProtoDefinition* nested : def.declarations)
    pending.items.push_back({nested->location.line, nested->location.column, protoItem, 0, nested});
  for (const Route& r : def.routes)
    pending.items.push_back({r.location.line, r.location.column, routeItem, 0, &r});
  body.pending = &pending;
  std::vector<Item> items;
  for (const Node* n : def.body)
    items.push_back({n->location().line, n->location().column, nodeItem, 0, n});
  for (const ImportStatement& i : def.imports)
    items.push_back({i.location.line, i.location.column, importItem, 0, &i});
  ++depth_;
  statements(std::move(items), body);
  --depth_;
}

void Writer::xmlProto(const ProtoDefinition& def, Scope& scope) {
  out_ += def.external ? "<ExternProtoDeclare" : "<ProtoDeclare";
  attribute("name", def.type->name);
  if (def.external) attribute("url", attributeText(def.urls, FieldType::MFString, scope));
  out_ += '>';
  ++depth_;
  if (!def.external) {
    line();
    out_ += "<ProtoInterface>";
    ++depth_;
  }
  for (const FieldDecl& d : def.type->fields) {
    const bool hasValue =
        !def.external && (d.access == FieldAccess::field || d.access == FieldAccess::exposedField);
    Scope defaults;
    defaults.outer = &scope;
    defaults.pending = scope.pending;
    xmlField(d, hasValue ? &d.defaultValue : nullptr, true, defaults);
  }
  if (!def.external) {
    --depth_;
    line();
    out_ += "</ProtoInterface>";
    line();
    out_ += "<ProtoBody>";
    protoBody(def, scope);
    line();
    out_ += "</ProtoBody>";
  }
  --depth_;
  line();
  out_ += def.external ? "</ExternProtoDeclare>" : "</ProtoDeclare>";
}

void Writer::statementsBefore(const SourceLocation& where, Scope& scope) {
  Scope::Pending* p = scope.pending;
  while (p && p->written < p->items.size()) {
    const Item& item = p->items[p->written];
    if (std::tie(item.line, item.column) > std::tie(where.line, where.column)) return;
    ++p->written;
    statement(item, scope);
  }
}

void Writer::statement(const Item& item, Scope& scope) {
  switch (item.kind) {
    case protoItem:
      proto(*static_cast<const ProtoDefinition*>(item.what), scope);
      break;
    case nodeItem:
      line();
      node(static_cast<const Node*>(item.what), scope);
      break;
    case importItem: {
      const auto& i = *static_cast<const ImportStatement*>(item.what);
      line();
      if (xml_) {
        out_ += "<IMPORT";
        attribute("inlineDEF", i.inlineName);
        attribute("importedDEF", i.exportedName);
        attribute("AS", i.localName);
        out_ += "/>";
        break;
      }
      out_ += "IMPORT " + i.inlineName + "." + i.exportedName + " AS " + i.localName;
      break;
    }
    case routeItem:
      route(*static_cast<const Route*>(item.what), scope);
      break;
    case exportItem: {
      const auto& e = *static_cast<const ExportStatement*>(item.what);
      line();
      if (xml_) {
        out_ += "<EXPORT";
        attribute("localDEF", e.localName);
        attribute("AS", e.exportedName);
        out_ += "/>";
        break;
      }
      out_ += "EXPORT " + e.localName + " AS " + e.exportedName;
      break;
    }
  }
}

void Writer::statements(std::vector<Item> items, Scope& scope) {
  auto byPlace = [](std::vector<Item>& list) {
    for (size_t i = 0; i < list.size(); ++i) list[i].sequence = i;
    std::sort(list.begin(), list.end(),
              [](const Item& a, const Item& b) { return a.key() < b.key(); });
  };
  byPlace(items);
  byPlace(scope.pending->items);
  for (const Item& item : items) {
    statementsBefore({nullptr, item.line, item.column}, scope);
    statement(item, scope);
  }
  statementsBefore({nullptr, UINT32_MAX, UINT32_MAX}, scope);
}

std::string Writer::write() {
  if (xml_)
    xmlHeader();
  else
    header();
  std::unordered_set<const ProtoDefinition*> nested;
  for (const auto& def : scene_.protos()) {
    nested.insert(def->declarations.begin(), def->declarations.end());
    for (const FieldDecl& d : def->type->fields) countReferences(d.defaultValue);
    countReferences(def->body);
  }
  countReferences(scene_.rootNodes);
  Scope::Pending pending;
  for (const auto& def : scene_.protos())
    if (!nested.count(def.get()))
      pending.items.push_back({def->location.line, def->location.column, protoItem, 0, def.get()});
  for (const Route& r : scene_.routes)
    pending.items.push_back({r.location.line, r.location.column, routeItem, 0, &r});
  std::vector<Item> items;
  for (const Node* n : scene_.rootNodes)
    items.push_back({n->location().line, n->location().column, nodeItem, 0, n});
  for (const ImportStatement& i : scene_.imports)
    items.push_back({i.location.line, i.location.column, importItem, 0, &i});
  for (const ExportStatement& e : scene_.exports)
    items.push_back({e.location.line, e.location.column, exportItem, 0, &e});
  Scope top;
  top.pending = &pending;
  if (xml_) ++depth_;
  statements(std::move(items), top);
  if (xml_) out_ += "\n  </Scene>\n</X3D>";
  out_ += '\n';
  return std::move(out_);
}

}  // namespace

std::string writeWorld(const Scene& scene) {
  return Writer(scene, false).write();
}

std::string writeWorldXml(const Scene& scene) {
  return Writer(scene, true).write();
}

}  // namespace volscene
