#pragma once

// X3D texture coordinate generation (TextureCoordinateGenerator) and MultiTexture stages,
// worked out on the CPU into the render list's plain data (a mesh's texture coordinates, one
// texture image), so that every method draws them the same way.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/render_list.h"

namespace volscene {

/// The TextureCoordinateGenerator modes that are drawn (X3D 19775-1 §18.4.8). Each makes a
/// 3D vector per vertex whose x and y become (s, t):
/// - sphere: OpenGL's sphere map of the camera-space reflection r of the view direction
///   about the normal: (s, t) = r.xy / m + ½, m = 2·|r + (0, 0, 1)|;
/// - sphereLocal: the same in the shape's local frame, viewed along its −z axis;
/// - cameraSpaceNormal, cameraSpacePosition, cameraSpaceReflectionVector: the normal, the
///   position and the reflection r, in camera space;
/// - coord: the local position; coordEye: the camera-space position.
enum class TexCoordMode {
  sphere,
  sphereLocal,
  cameraSpaceNormal,
  cameraSpacePosition,
  cameraSpaceReflectionVector,
  coord,
  coordEye,
};

/// The mode a TextureCoordinateGenerator's `mode` string names; nullopt for modes not drawn
/// (NOISE, NOISE-EYE, SPHERE-REFLECT, SPHERE-REFLECT-LOCAL, anything else).
std::optional<TexCoordMode> texCoordModeOf(std::string_view mode);

/// A copy of `mesh` with texture coordinates generated per vertex by `mode`; `modelView`
/// takes the mesh's local frame to camera space (the camera looks down −z).
std::shared_ptr<const Mesh> withGeneratedTexCoords(const Mesh& mesh, TexCoordMode mode,
                                                   const glm::mat4& modelView);

/// MultiTexture stages combined texel by texel into one image, each stage's mode applied to
/// its texture (Arg1) and the stages before it (Arg2; white before the first): MODULATE,
/// MODULATE2X, MODULATE4X, REPLACE, SELECTARG1, SELECTARG2, ADD, ADDSIGNED, ADDSIGNED2X,
/// SUBTRACT, OFF; a mode "RGB,ALPHA" gives the alpha channel its own. The result then takes
/// the place of a single texture (VRML97 §4.14: RGB replaces the diffuse colour, intensity
/// modulates it). Null with `why` set when the stages cannot be combined: a mode not listed,
/// images of different sizes or repeat flags, a missing image.
std::shared_ptr<TextureImage> combineTextureStages(
    const std::vector<std::shared_ptr<const TextureImage>>& textures,
    const std::vector<std::string>& modes, std::string& why);

}  // namespace volscene
