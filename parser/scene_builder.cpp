#include "parser/scene_builder.h"

#include <algorithm>
#include <array>

#include "parser/tokenizer.h"

namespace volscene {

std::string inQuotes(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}

namespace {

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

}  // namespace

// Deep-copies template nodes (a PROTO body or the defaults of its interface), keeping
// DEF/USE sharing and self-references, then expands the PROTO instances among the copies.
class Copier {
 public:
  Copier(SceneBuilder& builder, size_t protoDepth) : builder_(builder), protoDepth_(protoDepth) {}
  Node* copy(const Node* node);
  FieldValue copyValue(const FieldValue& value);
  Node* copied(const Node* node) const {
    auto it = copies_.find(node);
    return it == copies_.end() ? nullptr : it->second;
  }
  void finish();

 private:
  SceneBuilder& builder_;
  size_t protoDepth_;
  std::unordered_map<const Node*, Node*> copies_;
  std::vector<Node*> created_;
};

Node* Copier::copy(const Node* node) {
  if (!node) return nullptr;
  if (Node* done = copied(node)) return done;
  Node* out = builder_.createNode(node->typePtr(), node->location());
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
      builder_.expand(node, protoDepth_ + 1);
    else
      builder_.loadInline(node);
  }
}

// ---------------------------------------------------------------------------------------
// Nodes and PROTO expansion

Node* SceneBuilder::createNode(std::shared_ptr<const NodeType> type, const SourceLocation& where) {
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

void SceneBuilder::expand(Node* instance, size_t protoDepth) {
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

void SceneBuilder::copyNodeDefaults(Node* instance) {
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

void SceneBuilder::loadInline(Node* node) {
  if (node->type().name != "Inline" || node->type().origin == NodeOrigin::proto) return;
  if (!options_.loadUrls || templateDepth_ > 0) return;
  const auto* urls = node->find<std::vector<std::string>>("url");
  if (!urls || urls->empty()) return;
  Scene* loaded = loadFromUrls(context_, scene_, *urls, *file_, node->location(), "Inline", true,
                               [](Scene&, std::string_view) { return true; });
  if (loaded) scene_.inlineScenes[node] = loaded;
}

ProtoDefinition* SceneBuilder::findProto(std::string_view name) const {
  const std::string key(name);
  for (const Scope* s = scope_; s; s = s->parent) {
    auto it = s->protos.find(key);
    if (it != s->protos.end()) return it->second;
  }
  return nullptr;
}

SceneBuilder::SceneBuilder(LoadContext& context, const std::string& fileName, Scene& scene,
                           bool x3d)
    : context_(context),
      options_(context.options),
      registry_(context.registry),
      file_(std::make_shared<const std::string>(fileName)),
      scene_(scene),
      x3d_(x3d) {}

void SceneBuilder::begin(Scope& top) {
  top.names = &scene_.namedNodes;
  top.routes = &scene_.routes;
  scope_ = &top;
}

void SceneBuilder::finish(Scope& top) {
  for (auto& [name, def] : top.protos) scene_.namedProtos[name] = def;
  scope_ = nullptr;
}

Node* SceneBuilder::useNode(const Located& name, const SourceLocation& keyword) {
  Node* node = nullptr;
  if (auto it = scope_->names->find(name.text); it != scope_->names->end())
    node = it->second;
  else if (scope_->outerNames)
    if (auto outer = scope_->outerNames->find(name.text); outer != scope_->outerNames->end())
      node = outer->second;
  if (!node) {
    if (!scope_->skippedNames.count(std::string(name.text)))
      error(name.location, "USE of undefined name " + inQuotes(name.text) +
                               " (DEF names do not cross PROTO or field-default scopes)");
    return nullptr;
  }
  if (std::find(open_.begin(), open_.end(), node) != open_.end() &&
      !open_.back()->type().userFields) {
    error(keyword,
          "USE " + inQuotes(name.text) + " inside its own DEF would make the scene graph a cycle");
    return nullptr;
  }
  return node;
}

bool SceneBuilder::checkRole(const NodeType& type, NodeRole accepts, const std::string& where,
                             const SourceLocation& location) {
  if (accepts == NodeRole::none || hasRole(type.roles, accepts)) return true;
  error(location,
        where + ": expected " + article(roleNames(accepts)) + " node, got " + inQuotes(type.name));
  return false;
}

bool SceneBuilder::tooDeep(const Located& typeName) {
  if (depth_ < options_.maxNestingDepth) return false;
  error(typeName.location, "nodes nested deeper than the limit of " +
                               std::to_string(options_.maxNestingDepth) + "; " +
                               inQuotes(typeName.text) + " skipped");
  return true;
}

SceneBuilder::TypeChoice SceneBuilder::chooseType(const Located& name) {
  TypeChoice choice;
  if (const ProtoDefinition* proto = findProto(name.text)) {
    if (std::find(defining_.begin(), defining_.end(), proto) != defining_.end()) {
      error(name.location, "PROTO " + inQuotes(name.text) + " instantiates itself");
      choice.selfInstance = true;
      return choice;
    }
    choice.proto = proto;
    choice.type = proto->type;
    return choice;
  }
  auto known = registry_.find(name.text);
  if (known && known->userFields) {
    // Script and the shader nodes declare fields of their own: each node gets its own type.
    choice.userType = std::make_shared<NodeType>(*known);
    // A VRML97 Script may declare a field of a name X3D gave the type (metadata, say).
    if (!x3d_) std::erase_if(choice.userType->fields, [](const FieldDecl& d) { return d.x3dOnly; });
    if (known->name == "Script") {
      choice.userType->origin = NodeOrigin::script;
      context_.diagnostics.warnOnce("Script", name.location, "Script nodes are parsed but not run");
    }
    choice.type = choice.userType;
    return choice;
  }
  if (!known) {
    std::string message = "unknown node type " + inQuotes(name.text) + " skipped";
    if (options_.unknownNodesAreErrors)
      error(name.location, message);
    else
      warning(name.location, message);
  }
  choice.type = std::move(known);
  return choice;
}

Node* SceneBuilder::beginNode(const TypeChoice& choice, const Located& typeName,
                              std::string_view defName) {
  Node* node = createNode(choice.type, typeName.location);
  if (!node) return nullptr;
  if (choice.proto) node->proto = choice.proto->external ? choice.proto->resolved : choice.proto;
  if (!defName.empty()) {
    node->setName(std::string(defName));
    (*scope_->names)[node->name()] = node;
    scope_->skippedNames.erase(node->name());
  }
  open_.push_back(node);
  ++depth_;
  return node;
}

void SceneBuilder::endNode(Node* node) {
  --depth_;
  open_.pop_back();
  if (templateDepth_ > 0 || aborted()) return;
  if (node->type().origin == NodeOrigin::proto) {
    copyNodeDefaults(node);
    expand(node, 1);
  } else {
    loadInline(node);
  }
}

int SceneBuilder::findFieldOf(const NodeType& type, const Located& name) {
  const int index = type.findField(name.text);
  if (index < 0) error(name.location, type.name + ": unknown field " + inQuotes(name.text));
  return index;
}

bool SceneBuilder::canHoldValue(const NodeType& type, int index, const Located& name) {
  const FieldAccess access = effectiveAccess(type, index, name.text);
  if (access != FieldAccess::eventIn && access != FieldAccess::eventOut) return true;
  error(name.location, type.name + "." + std::string(name.text) + ": " +
                           article(fieldAccessName(access)) + " cannot be given a value");
  return false;
}

int SceneBuilder::declareUserField(Node* node, const std::shared_ptr<NodeType>& userType,
                                   FieldDecl decl, const Located& keyword, const Located& name) {
  const std::string& owner = userType->name;
  if (decl.access == FieldAccess::exposedField && !x3d_)
    error(keyword.location, owner + ": " + inQuotes(keyword.text) + " is not allowed in a VRML97 " +
                                owner + " (use field, eventIn or eventOut)");
  if (int same = userType->findExactField(decl.name);
      same >= 0 && userType->fields[static_cast<size_t>(same)].type == decl.type &&
      userType->fields[static_cast<size_t>(same)].access == decl.access)
    // Declaring a field again to add another IS, or to give it a value besides its IS,
    // means the same field, as X3D browsers read it.
    return same;
  if (!addDeclaration(*userType, std::move(decl), name.location, owner)) return -1;
  node->extendType(userType);
  return static_cast<int>(userType->fields.size() - 1);
}

void SceneBuilder::bindIs(Node* node, int field, const Located& fieldName,
                          const Located& protoField) {
  const NodeType& type = node->type();
  const std::string where = type.name + "." + std::string(fieldName.text);
  ProtoDefinition* def = scope_->proto;
  if (!def) {
    error(fieldName.location, where + ": IS outside a PROTO body");
    return;
  }
  int protoIndex = def->type->findExactField(protoField.text);
  if (protoIndex < 0) {
    error(protoField.location, where + ": PROTO " + inQuotes(def->type->name) + " has no field " +
                                   inQuotes(protoField.text));
    return;
  }
  const FieldDecl& bodyDecl = type.fields[static_cast<size_t>(field)];
  const FieldDecl& protoDecl = def->type->fields[static_cast<size_t>(protoIndex)];
  if (bodyDecl.type != protoDecl.type) {
    error(protoField.location, where + " (" + std::string(fieldTypeName(bodyDecl.type)) + ") IS " +
                                   inQuotes(protoField.text) + " (" +
                                   std::string(fieldTypeName(protoDecl.type)) +
                                   "): the types differ");
    return;
  }
  FieldAccess bodyAccess = effectiveAccess(type, field, fieldName.text);
  if (!isCompatible(bodyAccess, protoDecl.access)) {
    error(protoField.location,
          where + ": " + article(fieldAccessName(bodyAccess)) + " cannot be IS'd to the " +
              std::string(fieldAccessName(protoDecl.access)) + " " + inQuotes(protoField.text));
    return;
  }
  def->bindings.push_back({node, field, protoIndex});
}

ProtoDefinition* SceneBuilder::newProto(const Located& name, const SourceLocation& keyword,
                                        bool external) {
  ProtoDefinition* def = scene_.createProto();
  def->type = std::make_shared<NodeType>();
  def->type->name = std::string(name.text);
  def->type->origin = NodeOrigin::proto;
  def->location = keyword;
  def->external = external;
  return def;
}

void SceneBuilder::finishProto(ProtoDefinition* def) {
  // An empty body (or one of skipped unknown nodes) renders nothing and may stand anywhere.
  def->type->roles =
      def->body.empty() ? static_cast<NodeRole>(0xFFFFu) : def->body.front()->type().roles;
}

bool SceneBuilder::addDeclaration(NodeType& type, FieldDecl decl, const SourceLocation& where,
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

void SceneBuilder::resolveExternProto(ProtoDefinition* def, const SourceLocation& keyword) {
  const std::string where = "EXTERNPROTO " + def->type->name;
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

void SceneBuilder::addRoute(const Located& fromNode, const Located& fromField,
                            const Located& toNode, const Located& toField,
                            const SourceLocation& keyword) {
  struct End {
    Node* node = nullptr;
    int field = -1;
  };
  auto resolve = [&](const Located& nodeName, const Located& fieldName, FieldAccess wanted,
                     std::string_view kind) -> std::optional<End> {
    auto it = scope_->names->find(nodeName.text);
    if (it == scope_->names->end()) {
      if (!scope_->skippedNames.count(std::string(nodeName.text)))
        error(nodeName.location, "ROUTE: no node is DEF'd as " + inQuotes(nodeName.text) + " here");
      return std::nullopt;
    }
    Node* node = it->second;
    int field = node->type().findField(fieldName.text);
    FieldAccess access = field < 0 ? wanted : effectiveAccess(node->type(), field, fieldName.text);
    if (field < 0 || (access != wanted && access != FieldAccess::exposedField)) {
      error(fieldName.location, "ROUTE: " + node->type().name + " " + inQuotes(nodeName.text) +
                                    " has no " + std::string(kind) + " " +
                                    inQuotes(fieldName.text));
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
    error(toField.location, "ROUTE: " + std::string(fromNode.text) + "." +
                                std::string(fromField.text) + " (" + std::string(fieldTypeName(a)) +
                                ") TO " + std::string(toNode.text) + "." +
                                std::string(toField.text) + " (" + std::string(fieldTypeName(b)) +
                                "): the types differ");
    return;
  }
  scope_->routes->push_back({from->node, from->field, dest->node, dest->field, keyword});
}

void SceneBuilder::addImport(const Located& inlineName, const Located& exported,
                             const Located& local, const SourceLocation& keyword) {
  (scope_->proto ? scope_->proto->imports : scene_.imports)
      .push_back({std::string(inlineName.text), std::string(exported.text), std::string(local.text),
                  keyword});
  auto it = scope_->names->find(inlineName.text);
  if (it == scope_->names->end() && scope_->skippedNames.count(std::string(inlineName.text))) {
    scope_->skippedNames.insert(std::string(local.text));
    return;
  }
  if (it == scope_->names->end() || it->second->type().name != "Inline") {
    error(inlineName.location, "IMPORT: no Inline is DEF'd as " + inQuotes(inlineName.text));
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
  error(exported.location,
        "IMPORT: " + inQuotes(inlineName.text) + " exports no node " + inQuotes(exported.text));
}

void SceneBuilder::addExport(const Located& local, const Located& exported,
                             const SourceLocation& keyword) {
  if (!scope_->names->count(local.text) && !scope_->skippedNames.count(std::string(local.text))) {
    error(local.location, "EXPORT: no node is DEF'd as " + inQuotes(local.text));
    return;
  }
  scene_.exports.push_back({std::string(local.text), std::string(exported.text), keyword});
}

void SceneBuilder::setProfile(const Located& name) {
  scene_.header.profile = std::string(name.text);
  if (std::find(profiles.begin(), profiles.end(), name.text) == profiles.end())
    warning(name.location, "unknown profile " + inQuotes(name.text));
}

void SceneBuilder::addComponent(const Located& name, int level, const SourceLocation& levelAt) {
  auto known = std::find_if(componentLevels.begin(), componentLevels.end(),
                            [&](const auto& c) { return c.first == name.text; });
  const std::string what = "COMPONENT " + std::string(name.text);
  if (level < 1)
    error(levelAt, what + ": level " + std::to_string(level) + " is below 1");
  else if (known != componentLevels.end() && level > known->second)
    error(levelAt, what + ": level " + std::to_string(level) + " is above the highest, " +
                       std::to_string(known->second));
  else if (known == componentLevels.end())
    warning(name.location, "unknown component " + inQuotes(name.text));
  scene_.header.components.emplace_back(std::string(name.text), level);
}

void SceneBuilder::addUnit(const Located& category, const Located& name, double factor,
                           const SourceLocation& keyword) {
  scene_.header.units.push_back({std::string(category.text), std::string(name.text), factor});
  if (factor != 1.0)
    context_.diagnostics.warnOnce("UNIT", keyword,
                                  "UNIT conversion factors are recorded but not applied");
}

}  // namespace volscene
