#pragma once

// Shared machinery of the tessellators: the polygon and polyline builders every indexed
// node reduces to, the index rules they share, and a vertex welder.

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "runtime/tessellate.h"

namespace volscene::tess {

/// Appends a warning, keeping only the first few of a flood.
void warn(TessellationResult& result, std::string message);

/// True when all components are finite.
bool finite(glm::vec3 v);

/// Clamps a segment count to a sane range.
int clampSegments(int segments);

/// A polygon set as IndexedFaceSet sees it; other nodes build one over their own arrays.
struct FaceInput {
  std::span<const glm::vec3> coord;
  std::span<const int32_t> coordIndex;
  std::span<const glm::vec4> color;
  std::span<const int32_t> colorIndex;
  bool colorPerVertex = true;
  std::span<const glm::vec3> normal;
  std::span<const int32_t> normalIndex;
  bool normalPerVertex = true;
  std::span<const glm::vec2> texCoord;
  std::span<const int32_t> texCoordIndex;
  bool ccw = true;
  bool solid = true;
  float creaseAngle = 0.0f;
};

/// Appends triangles (as index triples into `points`) covering the simple polygon
/// `points`, which runs counter-clockwise about `normal`: a fan when it is convex, ear
/// clipping in the plane otherwise. Returns false when the polygon was too large to clip
/// exactly and the rest was fanned.
bool triangulatePolygon(std::span<const glm::vec3> points, glm::dvec3 normal,
                        std::vector<uint32_t>& triangles);

/// Newell's normal of a polygon: its area vector, twice the area long.
glm::dvec3 newellNormal(std::span<const glm::vec3> points);

/// Triangulates the faces of `input` into `result.mesh`.
void buildFaces(const FaceInput& input, TessellationResult& result);

/// A polyline set as IndexedLineSet sees it.
struct LineInput {
  std::span<const glm::vec3> coord;
  std::span<const int32_t> coordIndex;
  std::span<const glm::vec4> color;
  std::span<const int32_t> colorIndex;
  bool colorPerVertex = true;
};

/// Turns the polylines of `input` into line segments in `result.mesh`.
void buildLines(const LineInput& input, TessellationResult& result);

/// One per-vertex attribute's values and how corners index them: the rules of VRML97
/// §6.23/§6.24 that colours, normals and texture coordinates all follow.
struct Binding {
  size_t count = 0;
  std::span<const int32_t> index;
  bool perVertex = true;
  const char* indexName = "";
  const char* plural = "";
};

/// The entry that corner k (a position in coordIndex) of face `face` takes, or -1 after
/// a warning. Per vertex: index[k], or coordIndex[k] when index is empty. Per face:
/// index[face], or `face` when index is empty.
int64_t resolve(const Binding& binding, std::span<const int32_t> coordIndex, size_t k, size_t face,
                TessellationResult& result);

/// Collects vertices into a mesh, sharing identical ones.
class VertexWelder {
 public:
  explicit VertexWelder(Mesh& mesh, bool normals, bool colors, bool texCoords)
      : mesh_(mesh), normals_(normals), colors_(colors), texCoords_(texCoords) {}
  uint32_t add(glm::vec3 position, glm::vec3 normal = {}, glm::vec4 color = {},
               glm::vec2 texCoord = {});

 private:
  struct Key {
    float v[12];
    bool operator==(const Key& other) const;
  };
  struct KeyHash {
    size_t operator()(const Key& key) const;
  };
  Mesh& mesh_;
  bool normals_, colors_, texCoords_;
  std::unordered_map<Key, uint32_t, KeyHash> index_;
};

/// Splits `ids` at −1 into runs, calling `run(begin, end)` for each non-empty one.
template <typename F>
void forEachRun(std::span<const int32_t> ids, F&& run) {
  size_t begin = 0;
  for (size_t i = 0; i <= ids.size(); ++i) {
    if (i < ids.size() && ids[i] != -1) continue;
    if (i > begin) run(begin, i);
    begin = i + 1;
  }
}

}  // namespace volscene::tess
