#include "nodes/registry.h"

#include <stdexcept>

namespace volscene {
namespace {

// Lets tables write defaults as plain literals (0.5, 1, {0, 1}) whatever the float type.
FieldValue convertDefault(const FieldDecl& decl, const std::string& typeName) {
  const FieldValue& given = decl.defaultValue;
  if (holdsType(given, decl.type)) return given;
  const bool unset = given.index() == 0 && !std::get<bool>(given);
  if (unset) return defaultValueOf(decl.type);
  auto number = [&]() -> std::optional<double> {
    if (auto* i = std::get_if<int32_t>(&given)) return *i;
    if (auto* f = std::get_if<float>(&given)) return *f;
    if (auto* d = std::get_if<double>(&given)) return *d;
    return std::nullopt;
  }();
  if (number) {
    switch (decl.type) {
      case FieldType::SFFloat: return static_cast<float>(*number);
      case FieldType::SFDouble:
      case FieldType::SFTime: return *number;
      case FieldType::SFInt32: return static_cast<int32_t>(*number);
      default: break;
    }
  }
  if (auto* doubles = std::get_if<std::vector<double>>(&given);
      doubles && decl.type == FieldType::MFFloat)
    return std::vector<float>(doubles->begin(), doubles->end());
  throw std::logic_error(typeName + "." + decl.name + ": default does not match " +
                         std::string(fieldTypeName(decl.type)));
}

}  // namespace

const NodeRegistry& NodeRegistry::builtin() {
  static const NodeRegistry registry = [] {
    NodeRegistry r;
    registerVrml97Types(r);
    registerX3dTypes(r);
    registerExtensionTypes(r);
    return r;
  }();
  return registry;
}

std::shared_ptr<const NodeType> NodeRegistry::find(std::string_view name) const {
  auto it = byName_.find(name);
  return it == byName_.end() ? nullptr : types_[it->second];
}

void NodeRegistry::add(NodeType type) {
  if (byName_.count(type.name)) throw std::logic_error("node type " + type.name + " registered twice");
  for (FieldDecl& decl : type.fields) {
    decl.defaultValue = convertDefault(decl, type.name);
    if (type.findExactField(decl.name) != &decl - type.fields.data())
      throw std::logic_error(type.name + "." + decl.name + " declared twice");
  }
  auto stored = std::make_shared<const NodeType>(std::move(type));
  byName_.emplace(stored->name, types_.size());
  types_.push_back(std::move(stored));
}

}  // namespace volscene
