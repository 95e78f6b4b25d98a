// The 54 node types of ISO/IEC 14772-1 (VRML97), with the fields X3D adds to the same
// names. Defaults are the standard's.
#include "nodes/registry.h"

namespace volscene {

void registerVrml97Types(NodeRegistry& r) {
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;

  r.add({"Group", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"children", MFNode, exposedField, {}, R::child},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
  }, "Grouping", 1});

  r.add({"Transform", NodeOrigin::vrml97, R::child, {
      {"addChildren", MFNode, eventIn, {}, R::child},
      {"removeChildren", MFNode, eventIn, {}, R::child},
      {"center", SFVec3f, exposedField},
      {"children", MFNode, exposedField, {}, R::child},
      {"rotation", SFRotation, exposedField},
      {"scale", SFVec3f, exposedField, glm::vec3(1.0f)},
      {"scaleOrientation", SFRotation, exposedField},
      {"translation", SFVec3f, exposedField},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
  }, "Grouping", 1});

  r.add({"Shape", NodeOrigin::vrml97, R::child, {
      {"appearance", SFNode, exposedField, {}, R::appearance},
      {"geometry", SFNode, exposedField, {}, R::geometry},
  }, "Shape", 1});

  r.add({"Appearance", NodeOrigin::vrml97, R::appearance, {
      {"material", SFNode, exposedField, {}, R::material},
      {"texture", SFNode, exposedField, {}, R::texture},
      {"textureTransform", SFNode, exposedField, {}, R::textureTransform},
  }, "Shape", 1});

  r.add({"Material", NodeOrigin::vrml97, R::material, {
      {"ambientIntensity", SFFloat, exposedField, 0.2},
      {"diffuseColor", SFColor, exposedField, glm::vec3(0.8f)},
      {"emissiveColor", SFColor, exposedField},
      {"shininess", SFFloat, exposedField, 0.2},
      {"specularColor", SFColor, exposedField},
      {"transparency", SFFloat, exposedField, 0.0},
  }, "Shape", 1});

  r.add({"Box", NodeOrigin::vrml97, R::geometry, {
      {"size", SFVec3f, field, glm::vec3(2.0f)},
  }, "Geometry3D", 1});

  r.add({"Sphere", NodeOrigin::vrml97, R::geometry, {
      {"radius", SFFloat, field, 1.0},
  }, "Geometry3D", 1});

  r.add({"Viewpoint", NodeOrigin::vrml97, R::child | R::bindable, {
      {"set_bind", SFBool, eventIn},
      {"fieldOfView", SFFloat, exposedField, 0.785398},
      {"jump", SFBool, exposedField, true},
      {"orientation", SFRotation, exposedField},
      {"position", SFVec3f, exposedField, glm::vec3(0.0f, 0.0f, 10.0f)},
      {"description", SFString, field},
      {"bindTime", SFTime, eventOut},
      {"isBound", SFBool, eventOut},
  }, "Navigation", 1});
}

}  // namespace volscene
