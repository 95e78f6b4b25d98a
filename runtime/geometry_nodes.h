#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "nodes/scene.h"
#include "parser/diagnostics.h"
#include "runtime/render_list.h"

namespace volscene {

/// Tessellates a geometry node (Box … IndexedFaceSet, Extrusion, the X3D sets) from its
/// fields; problems with its data are warnings at the node's location. Null for a node
/// that yields nothing to draw, with a warning once per type the engine does not draw.
std::shared_ptr<const Mesh> tessellateNode(const Node& geometry, const Scene& scene,
                                           Diagnostics& diagnostics);

/// The clip solid a Clip's geometry node stands for, placed by `shapeToWorld`: Box,
/// Sphere, Cylinder and Cone analytically, a closed IndexedFaceSet as a mesh.
std::optional<ClipShape> clipShapeOf(const Node& geometry, const glm::mat4& shapeToWorld,
                                     const Scene& scene, Diagnostics& diagnostics);

/// An SFImage as a texture (rows from the bottom, as SFImage stores them); null when empty.
std::shared_ptr<TextureImage> textureFromPixels(const PixelImage& image);

/// An X3D PixelTexture3D image (components width height depth, then the pixels) as a
/// uint8 volume of its first component (intensity, or red); null when malformed.
std::shared_ptr<VolumeData> volumeFromPixels3d(const std::vector<int32_t>& image);

/// 2D slices (ComposedTexture3D) stacked along z as a uint8 volume of their luminance;
/// null when any is missing or the sizes differ.
std::shared_ptr<VolumeData> volumeFromSlices(
    const std::vector<std::shared_ptr<const TextureImage>>& slices);

}  // namespace volscene
