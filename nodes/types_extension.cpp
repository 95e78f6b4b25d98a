// volscene's extension nodes (SPEC §2).
#include "nodes/registry.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void registerExtensionTypes(NodeRegistry& r) {
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;

  r.add({"Volume", NodeOrigin::extension, R::geometry, {
      {"url", MFString, exposedField},
      {"intermediate", SFBool, exposedField, false},
      {"perspective", SFBool, exposedField, true},
      {"slice", SFInt32, exposedField, -1},
      {"sliceAxis", SFInt32, exposedField, 2},
      {"valueRange", SFVec2f, exposedField},
      {"size", SFVec3f, field},
  }});

  r.add({"TransferFunction", NodeOrigin::extension, R::texture, {
      {"key", MFFloat, exposedField, std::vector<float>{0.0f, 1.0f}},
      {"color", MFColor, exposedField, std::vector<glm::vec3>{glm::vec3(0.0f), glm::vec3(1.0f)}},
      {"opacity", MFFloat, exposedField, std::vector<float>{0.0f, 1.0f}},
      {"unitDistance", SFFloat, exposedField, 0.0},
  }});

  r.add({"IsoSurface", NodeOrigin::extension, R::geometry, {
      {"volume", SFNode, field, {}, R::geometry},
      {"value", SFFloat, exposedField, 0.5},
      {"step", SFInt32, exposedField, 1},
  }});

  // `level_changed` is the index of the shown level, as X3D's LOD: it shadows the MFNode
  // event that the exposedField `level` would otherwise have.
  r.add({"VolumeLOD", NodeOrigin::extension, R::child, {
      {"level", MFNode, exposedField, {}, R::child},
      {"center", SFVec3f, field},
      {"range", MFFloat, field},
      {"interactionLevel", SFInt32, exposedField, -1},
      {"forceLevel", SFInt32, exposedField, -1},
      {"level_changed", SFInt32, eventOut},
  }});

  // Clip geometry is Shape/Transform/Group or a bare Box, Sphere, Cylinder, Cone or
  // IndexedFaceSet.
  constexpr NodeRole clipGeometry = R::child | R::geometry;

  r.add({"Clip", NodeOrigin::extension, R::child, {
      {"children", MFNode, exposedField, {}, R::child},
      {"clipGeometry", MFNode, exposedField, {}, clipGeometry},
      {"mode", SFString, exposedField, std::string("inside")},
      {"enabled", SFBool, exposedField, true},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
  }});

  r.add({"MultiVolume", NodeOrigin::extension, R::child, {
      {"children", MFNode, exposedField, {}, R::child},
      {"composite", SFString, exposedField, std::string("interleaved")},
  }});

  // `volume` is a Shape holding a Volume or an X3D VolumeData node, both children.
  r.add({"SegmentalReplacer", NodeOrigin::extension, R::child, {
      {"volume", SFNode, exposedField, {}, R::child},
      {"surface", SFNode, exposedField, {}, R::child},
      {"region", MFNode, exposedField, {}, clipGeometry},
      {"enabled", SFBool, exposedField, true},
  }});
}

// clang-format on

}  // namespace volscene
