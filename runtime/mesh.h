#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace volscene {

/// What a mesh's indices draw.
enum class Primitive : uint8_t { triangles, lines, points };

/// Geometry in its local frame, ready to draw: one attribute entry per vertex, indices
/// in threes (triangles, counter-clockwise front faces), twos (lines) or ones (points).
/// Empty attribute arrays mean "not given" (colours come from the material, say).
struct Mesh {
  Primitive primitive = Primitive::triangles;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec4> colors;
  std::vector<glm::vec2> texCoords;
  std::vector<uint32_t> indices;
  /// VRML `solid`: back faces may be culled.
  bool solid = true;

  size_t vertexCount() const { return positions.size(); }
};

}  // namespace volscene
