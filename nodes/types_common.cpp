#include "nodes/types_common.h"

namespace volscene::tables {

FieldDecl x3d(FieldDecl decl) {
  decl.x3dOnly = true;
  return decl;
}

FieldDecl metadata() {
  return {"metadata", FieldType::SFNode, FieldAccess::exposedField, {}, NodeRole::metadata};
}

std::vector<FieldDecl> join(std::vector<FieldDecl> base, const std::vector<FieldDecl>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

}  // namespace volscene::tables
