#include "nodes/compare.h"

#include <algorithm>
#include <tuple>
#include <type_traits>
#include <unordered_map>

#include "nodes/proto.h"

namespace volscene {
namespace {

// Walks two graphs side by side, pairing nodes and PROTO definitions as it meets them so
// that sharing (USE) and cycles are compared too: a node of one graph must always meet
// the same node of the other.
class Comparer {
 public:
  bool scenes(const Scene& a, const Scene& b);
  bool node(const Node* a, const Node* b);
  std::string difference() const { return what_; }

 private:
  // Appends to the path for the lifetime of the guard.
  struct Step {
    std::string& path;
    size_t size;
    Step(std::string& p, std::string_view part) : path(p), size(p.size()) { path += part; }
    ~Step() { path.resize(size); }
    Step(const Step&) = delete;
    Step& operator=(const Step&) = delete;
  };
  static std::string index(size_t i) { return "[" + std::to_string(i) + "]"; }

  bool fail(const std::string& what) {
    what_ = path_ + ": " + what;
    return false;
  }
  template <class T>
  bool equal(const T& a, const T& b, std::string_view what) {
    return a == b || fail(std::string(what) + " differ");
  }
  bool value(const FieldValue& a, const FieldValue& b);
  bool decls(const NodeType& a, const NodeType& b);
  bool proto(const ProtoDefinition* a, const ProtoDefinition* b);
  bool bindings(const std::vector<IsBinding>& a, const std::vector<IsBinding>& b);
  bool routes(const std::vector<Route>& a, const std::vector<Route>& b);
  bool imports(const std::vector<ImportStatement>& a, const std::vector<ImportStatement>& b);
  bool nodeList(const std::vector<Node*>& a, const std::vector<Node*>& b);
  std::unordered_map<const Node*, const Node*> nodes_, nodesBack_;
  std::unordered_map<const ProtoDefinition*, const ProtoDefinition*> protos_, protosBack_;
  std::string path_;
  std::string what_;
};

bool Comparer::nodeList(const std::vector<Node*>& a, const std::vector<Node*>& b) {
  if (a.size() != b.size())
    return fail(std::to_string(a.size()) + " nodes against " + std::to_string(b.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    Step step(path_, index(i));
    if (!node(a[i], b[i])) return false;
  }
  return true;
}

bool Comparer::value(const FieldValue& a, const FieldValue& b) {
  if (a.index() != b.index()) return fail("values of different types");
  if (auto* n = std::get_if<Node*>(&a)) return node(*n, std::get<Node*>(b));
  if (auto* list = std::get_if<std::vector<Node*>>(&a))
    return nodeList(*list, std::get<std::vector<Node*>>(b));
  if (a == b) return true;
  return std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (requires {
                        x.size();
                        x[0];
                      } &&
                      !std::is_same_v<T, std::string>) {
          const T& y = std::get<T>(b);
          if (x.size() != y.size())
            return fail(std::to_string(x.size()) + " values against " + std::to_string(y.size()));
          for (size_t i = 0; i < x.size(); ++i)
            if (!(x[i] == y[i])) return fail("values differ at " + index(i));
        }
        return fail("values differ");
      },
      a);
}

bool Comparer::decls(const NodeType& a, const NodeType& b) {
  if (a.fields.size() != b.fields.size())
    return fail(std::to_string(a.fields.size()) + " fields against " +
                std::to_string(b.fields.size()));
  for (size_t i = 0; i < a.fields.size(); ++i) {
    const FieldDecl& x = a.fields[i];
    const FieldDecl& y = b.fields[i];
    if (x.name != y.name || x.type != y.type || x.access != y.access)
      return fail("field " + index(i) + " declared as " + std::string(fieldAccessName(x.access)) +
                  " " + std::string(fieldTypeName(x.type)) + " " + x.name + " against " +
                  std::string(fieldAccessName(y.access)) + " " +
                  std::string(fieldTypeName(y.type)) + " " + y.name);
  }
  return true;
}

bool Comparer::node(const Node* a, const Node* b) {
  if (!a || !b) return (!a && !b) || fail(a ? "a node against NULL" : "NULL against a node");
  if (auto it = nodes_.find(a); it != nodes_.end())
    return it->second == b || fail("the node is shared differently (USE of another node)");
  if (nodesBack_.count(b)) return fail("the node is shared differently (USE of another node)");
  nodes_[a] = b;
  nodesBack_[b] = a;
  const NodeType& ta = a->type();
  const NodeType& tb = b->type();
  Step step(path_, "(" + ta.name + ")");
  if (ta.name != tb.name) return fail("node type " + ta.name + " against " + tb.name);
  if (ta.origin != tb.origin) return fail("node origins differ");
  if (a->name() != b->name()) return fail("DEF " + a->name() + " against DEF " + b->name());
  // Built-in types are shared tables; PROTO and Script types must declare the same fields.
  if (&ta != &tb && !decls(ta, tb)) return false;
  for (size_t i = 0; i < a->valueCount(); ++i) {
    Step field(path_, "." + ta.fields[i].name);
    if (!value(a->value(i), b->value(i))) return false;
  }
  if (a->proto || b->proto) {
    Step def(path_, "<PROTO>");
    if (!proto(a->proto, b->proto)) return false;
  }
  {
    Step body(path_, "<body>");
    if (!nodeList(a->protoBody, b->protoBody)) return false;
  }
  return bindings(a->isBindings, b->isBindings);
}

bool Comparer::bindings(const std::vector<IsBinding>& a, const std::vector<IsBinding>& b) {
  if (a.size() != b.size())
    return fail(std::to_string(a.size()) + " IS bindings against " + std::to_string(b.size()));
  // Their order means nothing; the nodes they name are paired already (body nodes first).
  using Key = std::tuple<const Node*, int, int>;
  std::vector<Key> x, y;
  for (const IsBinding& i : a) {
    auto it = nodes_.find(i.node);
    x.emplace_back(it == nodes_.end() ? nullptr : it->second, i.field, i.protoField);
  }
  for (const IsBinding& i : b) y.emplace_back(i.node, i.field, i.protoField);
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  for (size_t i = 0; i < x.size(); ++i)
    if (x[i] != y[i]) {
      Step step(path_, "<IS>");
      return fail("the IS bindings differ");
    }
  return true;
}

bool Comparer::routes(const std::vector<Route>& a, const std::vector<Route>& b) {
  if (a.size() != b.size())
    return fail(std::to_string(a.size()) + " routes against " + std::to_string(b.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    Step step(path_, "<ROUTE>" + index(i));
    {
      Step from(path_, ".from");
      if (!node(a[i].fromNode, b[i].fromNode)) return false;
    }
    {
      Step to(path_, ".to");
      if (!node(a[i].toNode, b[i].toNode)) return false;
    }
    if (a[i].fromField != b[i].fromField || a[i].toField != b[i].toField)
      return fail("the route fields differ");
  }
  return true;
}

bool Comparer::imports(const std::vector<ImportStatement>& a,
                       const std::vector<ImportStatement>& b) {
  if (a.size() != b.size()) return fail("IMPORT statements differ in number");
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].inlineName != b[i].inlineName || a[i].exportedName != b[i].exportedName ||
        a[i].localName != b[i].localName)
      return fail("IMPORT " + index(i) + " differs");
  return true;
}

bool Comparer::proto(const ProtoDefinition* a, const ProtoDefinition* b) {
  if (!a || !b) return (!a && !b) || fail(a ? "a PROTO against none" : "no PROTO against one");
  if (auto it = protos_.find(a); it != protos_.end())
    return it->second == b || fail("the instances' PROTOs differ");
  if (protosBack_.count(b)) return fail("the instances' PROTOs differ");
  protos_[a] = b;
  protosBack_[b] = a;
  Step step(path_, "(" + a->type->name + ")");
  if (a->type->name != b->type->name)
    return fail("PROTO " + a->type->name + " against " + b->type->name);
  if (a->external != b->external) return fail("PROTO against EXTERNPROTO");
  if (!equal(a->urls, b->urls, "EXTERNPROTO urls") || !decls(*a->type, *b->type)) return false;
  for (size_t i = 0; i < a->type->fields.size(); ++i) {
    Step field(path_, "." + a->type->fields[i].name);
    if (!value(a->type->fields[i].defaultValue, b->type->fields[i].defaultValue)) return false;
  }
  {
    Step body(path_, "<body>");
    if (!nodeList(a->body, b->body)) return false;
  }
  if (!bindings(a->bindings, b->bindings) || !routes(a->routes, b->routes) ||
      !imports(a->imports, b->imports))
    return false;
  Step resolved(path_, "<resolved>");
  return proto(a->resolved, b->resolved);
}

bool Comparer::scenes(const Scene& a, const Scene& b) {
  const WorldHeader& ha = a.header;
  const WorldHeader& hb = b.header;
  {
    Step step(path_, "header");
    if (ha.encoding != hb.encoding || ha.version != hb.version)
      return fail("#" + std::string(ha.encoding == WorldHeader::Encoding::x3d ? "X3D" : "VRML") +
                  " V" + ha.version + " against #" +
                  (hb.encoding == WorldHeader::Encoding::x3d ? "X3D" : "VRML") + " V" + hb.version);
    if (!equal(ha.profile, hb.profile, "PROFILEs") ||
        !equal(ha.components, hb.components, "COMPONENTs") ||
        !equal(ha.meta, hb.meta, "META statements"))
      return false;
    if (ha.units.size() != hb.units.size()) return fail("UNIT statements differ");
    for (size_t i = 0; i < ha.units.size(); ++i)
      if (ha.units[i].category != hb.units[i].category || ha.units[i].name != hb.units[i].name ||
          ha.units[i].conversionFactor != hb.units[i].conversionFactor)
        return fail("UNIT statements differ");
  }
  {
    Step step(path_, "protos");
    if (a.protos().size() != b.protos().size())
      return fail(std::to_string(a.protos().size()) + " PROTO declarations against " +
                  std::to_string(b.protos().size()));
    for (size_t i = 0; i < a.protos().size(); ++i) {
      Step item(path_, index(i));
      if (!proto(a.protos()[i].get(), b.protos()[i].get())) return false;
    }
  }
  {
    Step step(path_, "rootNodes");
    if (!nodeList(a.rootNodes, b.rootNodes)) return false;
  }
  {
    Step step(path_, "namedNodes");
    if (a.namedNodes.size() != b.namedNodes.size())
      return fail(std::to_string(a.namedNodes.size()) + " DEF names against " +
                  std::to_string(b.namedNodes.size()));
    for (auto ia = a.namedNodes.begin(), ib = b.namedNodes.begin(); ia != a.namedNodes.end();
         ++ia, ++ib) {
      Step item(path_, "[" + ia->first + "]");
      if (ia->first != ib->first) return fail("DEF name " + ia->first + " against " + ib->first);
      if (!node(ia->second, ib->second)) return false;
    }
  }
  {
    Step step(path_, "namedProtos");
    if (a.namedProtos.size() != b.namedProtos.size())
      return fail("the named PROTOs differ in number");
    for (auto ia = a.namedProtos.begin(), ib = b.namedProtos.begin(); ia != a.namedProtos.end();
         ++ia, ++ib)
      if (ia->first != ib->first || !proto(ia->second, ib->second))
        return what_.empty() ? fail("PROTO name " + ia->first + " against " + ib->first) : false;
  }
  {
    Step step(path_, "routes");
    if (!routes(a.routes, b.routes)) return false;
  }
  Step step(path_, "imports/exports");
  if (!imports(a.imports, b.imports)) return false;
  if (a.exports.size() != b.exports.size()) return fail("EXPORT statements differ in number");
  for (size_t i = 0; i < a.exports.size(); ++i)
    if (a.exports[i].localName != b.exports[i].localName ||
        a.exports[i].exportedName != b.exports[i].exportedName)
      return fail("EXPORT " + index(i) + " differs");
  return equal(a.inlineScenes.size(), b.inlineScenes.size(), "the numbers of loaded Inlines");
}

}  // namespace

std::optional<std::string> firstDifference(const Scene& a, const Scene& b) {
  Comparer c;
  if (c.scenes(a, b)) return std::nullopt;
  return c.difference();
}

std::optional<std::string> firstDifference(const Node* a, const Node* b) {
  Comparer c;
  if (c.node(a, b)) return std::nullopt;
  return c.difference();
}

}  // namespace volscene
