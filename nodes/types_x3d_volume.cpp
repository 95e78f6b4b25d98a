// X3D's VolumeRendering component (ISO/IEC 19775-1 §41): volume data nodes and render styles.
#include "nodes/registry.h"
#include "nodes/types_common.h"

namespace volscene {

// The tables are laid out by hand: one field a line, as the standards print them.
// clang-format off

void tables::registerX3dVolumeTypes(NodeRegistry& r) {
  using namespace std::string_literals;
  using enum FieldType;
  using enum FieldAccess;
  using R = NodeRole;
  const FieldDecl meta = metadata();
  const FieldDecl enabled = {"enabled", SFBool, exposedField, true};
  const FieldDecl surfaceNormals = {"surfaceNormals", SFNode, exposedField, {}, R::texture};

  // X3DVolumeDataNode: a child node holding voxels (a 3D texture) of `dimensions` extent.
  const std::vector<FieldDecl> volumeData = {
      meta,
      {"dimensions", SFVec3f, exposedField, glm::vec3(1.0f)},
      {"voxels", SFNode, exposedField, {}, R::texture},
      {"bboxCenter", SFVec3f, field},
      {"bboxSize", SFVec3f, field, glm::vec3(-1.0f)},
      {"visible", SFBool, exposedField, true},
      {"bboxDisplay", SFBool, exposedField, false},
  };
  r.add({"VolumeData", NodeOrigin::x3d, R::child,
         join(volumeData, {{"renderStyle", SFNode, exposedField, {}, R::volumeStyle}}),
         "VolumeRendering", 1});
  r.add({"SegmentedVolumeData", NodeOrigin::x3d, R::child,
         join(volumeData, {{"renderStyle", MFNode, exposedField, {}, R::volumeStyle},
                           {"segmentEnabled", MFBool, exposedField},
                           {"segmentIdentifiers", SFNode, exposedField, {}, R::texture}}),
         "VolumeRendering", 2});
  r.add({"IsoSurfaceVolumeData", NodeOrigin::x3d, R::child,
         join(volumeData, {{"renderStyle", MFNode, exposedField, {}, R::volumeStyle},
                           {"contourStepSize", SFFloat, exposedField, 0.0},
                           {"gradients", SFNode, exposedField, {}, R::texture},
                           {"surfaceTolerance", SFFloat, exposedField, 0.0},
                           {"surfaceValues", MFFloat, exposedField}}),
         "VolumeRendering", 2});

  // Render styles.

  r.add({"OpacityMapVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"transferFunction", SFNode, exposedField, {}, R::texture},
  }, "VolumeRendering", 1});

  r.add({"ProjectionVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"intensityThreshold", SFFloat, exposedField, 0.0},
      {"type", SFString, exposedField, "MAX"s},
  }, "VolumeRendering", 2});

  r.add({"ShadedVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"lighting", SFBool, exposedField, false},
      {"material", SFNode, exposedField, {}, R::material},
      {"shadows", SFBool, exposedField, false},
      surfaceNormals,
      {"phaseFunction", SFString, field, "Henyey-Greenstein"s},
  }, "VolumeRendering", 3});

  r.add({"BoundaryEnhancementVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"boundaryOpacity", SFFloat, exposedField, 0.9},
      {"opacityFactor", SFFloat, exposedField, 2.0},
      {"retainedOpacity", SFFloat, exposedField, 0.2},
  }, "VolumeRendering", 2});

  r.add({"EdgeEnhancementVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"edgeColor", SFColorRGBA, exposedField, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f)},
      {"gradientThreshold", SFFloat, exposedField, 0.4},
      surfaceNormals,
  }, "VolumeRendering", 2});

  r.add({"SilhouetteEnhancementVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"silhouetteBoundaryOpacity", SFFloat, exposedField, 0.0},
      {"silhouetteRetainedOpacity", SFFloat, exposedField, 1.0},
      {"silhouetteSharpness", SFFloat, exposedField, 0.5},
      surfaceNormals,
  }, "VolumeRendering", 2});

  r.add({"ToneMappedVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"coolColor", SFColorRGBA, exposedField, glm::vec4(0.0f, 0.0f, 1.0f, 0.0f)},
      {"warmColor", SFColorRGBA, exposedField, glm::vec4(1.0f, 1.0f, 0.0f, 0.0f)},
      surfaceNormals,
  }, "VolumeRendering", 2});

  r.add({"CartoonVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"colorSteps", SFInt32, exposedField, 4},
      {"orthogonalColor", SFColorRGBA, exposedField, glm::vec4(1.0f)},
      {"parallelColor", SFColorRGBA, exposedField, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f)},
      surfaceNormals,
  }, "VolumeRendering", 3});

  r.add({"ComposedVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"renderStyle", MFNode, exposedField, {}, R::volumeStyle},
  }, "VolumeRendering", 2});

  r.add({"BlendedVolumeStyle", NodeOrigin::x3d, R::volumeStyle, {
      meta, enabled,
      {"renderStyle", SFNode, exposedField, {}, R::volumeStyle},
      {"voxels", SFNode, exposedField, {}, R::texture},
      {"weightConstant1", SFFloat, exposedField, 0.5},
      {"weightConstant2", SFFloat, exposedField, 0.5},
      {"weightFunction1", SFString, exposedField, "CONSTANT"s},
      {"weightFunction2", SFString, exposedField, "CONSTANT"s},
      {"weightTransferFunction1", SFNode, exposedField, {}, R::texture},
      {"weightTransferFunction2", SFNode, exposedField, {}, R::texture},
  }, "VolumeRendering", 3});
}

// clang-format on

}  // namespace volscene
