// The indexed and counted polygon, line and point sets, each reduced to the IndexedFaceSet
// or IndexedLineSet rules.

#include <climits>
#include <numbers>
#include <numeric>

#include "runtime/tessellate_internal.h"

namespace volscene {

using tess::FaceInput;
using tess::LineInput;
using tess::warn;

TessellationResult tessellate(const IndexedFaceSetDesc& d) {
  TessellationResult result;
  tess::buildFaces(
      {d.coord, d.coordIndex, d.color, d.colorIndex, d.colorPerVertex, d.normal, d.normalIndex,
       d.normalPerVertex, d.texCoord, d.texCoordIndex, d.ccw, d.solid, d.creaseAngle},
      result);
  return result;
}

namespace {

enum class Assembly { triangles, quads, strip, fan };

/// Vertex ids 0, 1, 2 … in runs of `counts` separated by −1; stops with a warning where
/// a count is negative or asks for more coordinates than there are.
std::vector<int32_t> countedRuns(std::span<const int32_t> counts, size_t coordCount,
                                 const char* name, TessellationResult& result) {
  std::vector<int32_t> ids;
  size_t offset = 0;
  for (int32_t count : counts) {
    if (count < 0 || size_t(count) > coordCount - offset) {
      warn(result, std::string(name) + " " + std::to_string(count) + " exceeds the " +
                       std::to_string(coordCount - offset) + " coordinates left");
      break;
    }
    for (int32_t i = 0; i < count; ++i) ids.push_back(int32_t(offset++));
    ids.push_back(-1);
  }
  return ids;
}

/// Appends to `coordIndex` the faces, each followed by −1, that one run of vertex ids makes.
void appendFaces(std::span<const int32_t> run, Assembly kind, std::vector<int32_t>& coordIndex,
                 TessellationResult& result) {
  auto face = [&](std::initializer_list<int32_t> ids) {
    coordIndex.insert(coordIndex.end(), ids);
    coordIndex.push_back(-1);
  };
  if (kind == Assembly::triangles || kind == Assembly::quads) {
    const size_t k = kind == Assembly::triangles ? 3 : 4;
    for (size_t i = 0; i + k <= run.size(); i += k) {
      coordIndex.insert(coordIndex.end(), run.begin() + ptrdiff_t(i),
                        run.begin() + ptrdiff_t(i + k));
      coordIndex.push_back(-1);
    }
    if (run.size() % k)
      warn(result, std::to_string(run.size() % k) + " vertices left over after the last face");
    return;
  }
  if (run.size() < 3) {
    warn(result, std::string(kind == Assembly::strip ? "strip" : "fan") + " of " +
                     std::to_string(run.size()) + " vertices makes no triangle");
    return;
  }
  for (size_t t = 0; t + 2 < run.size(); ++t) {
    if (kind == Assembly::fan)
      face({run[0], run[t + 1], run[t + 2]});
    else if (t % 2 == 0)
      face({run[t], run[t + 1], run[t + 2]});
    else  // every other strip triangle runs the other way round
      face({run[t + 1], run[t], run[t + 2]});
  }
}

/// Tessellates an X3D composed geometry whose vertex ids, in runs separated by −1 for
/// strips and fans, make faces as `kind` says.
TessellationResult composed(const ComposedGeometryDesc& d, std::span<const int32_t> ids,
                            Assembly kind, TessellationResult result = {}) {
  std::vector<int32_t> coordIndex;
  const bool lists = kind == Assembly::triangles || kind == Assembly::quads;
  if (lists) {
    // A list has no separators; −1 there is a bad index, kept bad but not a separator.
    std::vector<int32_t> run(ids.begin(), ids.end());
    for (int32_t& id : run)
      if (id == -1) {
        warn(result, "index -1 inside a list of faces");
        id = INT32_MIN;
      }
    appendFaces(run, kind, coordIndex, result);
  } else {
    tess::forEachRun(ids, [&](size_t begin, size_t end) {
      appendFaces(ids.subspan(begin, end - begin), kind, coordIndex, result);
    });
  }
  // Strips and fans colour (and take given normals) per vertex whatever the flags say;
  // without normals, normalPerVertex chooses smooth or faceted ones.
  FaceInput in{d.coord,
               coordIndex,
               d.color,
               {},
               d.colorPerVertex || !lists,
               d.normal,
               {},
               d.normalPerVertex || !lists,
               d.texCoord,
               {},
               d.ccw,
               d.solid,
               d.normalPerVertex ? std::numbers::pi_v<float> : 0.0f};
  tess::buildFaces(in, result);
  return result;
}

std::vector<int32_t> allVertices(size_t count) {
  std::vector<int32_t> ids(count);
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

std::vector<glm::vec3> inPlane(std::span<const glm::vec2> points) {
  std::vector<glm::vec3> out;
  out.reserve(points.size());
  for (glm::vec2 p : points) out.emplace_back(p, 0.0f);
  return out;
}

TessellationResult points(std::span<const glm::vec3> coord, std::span<const glm::vec4> color) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.primitive = Primitive::points;
  mesh.solid = false;
  const bool colored = !color.empty() && color.size() >= coord.size();
  if (!color.empty() && !colored)
    warn(result, "only " + std::to_string(color.size()) + " colors for " +
                     std::to_string(coord.size()) + " points; colors ignored");
  for (size_t i = 0; i < coord.size(); ++i) {
    if (!tess::finite(coord[i])) {
      warn(result, "coordinate " + std::to_string(i) + " is not finite");
      continue;
    }
    mesh.indices.push_back(uint32_t(mesh.positions.size()));
    mesh.positions.push_back(coord[i]);
    if (colored) mesh.colors.push_back(color[i]);
  }
  return result;
}

}  // namespace

TessellationResult tessellate(const TriangleSetDesc& d) {
  return composed(d, allVertices(d.coord.size()), Assembly::triangles);
}
TessellationResult tessellate(const QuadSetDesc& d) {
  return composed(d, allVertices(d.coord.size()), Assembly::quads);
}
TessellationResult tessellate(const IndexedTriangleSetDesc& d) {
  return composed(d, d.index, Assembly::triangles);
}
TessellationResult tessellate(const IndexedQuadSetDesc& d) {
  return composed(d, d.index, Assembly::quads);
}
TessellationResult tessellate(const IndexedTriangleStripSetDesc& d) {
  return composed(d, d.index, Assembly::strip);
}
TessellationResult tessellate(const IndexedTriangleFanSetDesc& d) {
  return composed(d, d.index, Assembly::fan);
}
TessellationResult tessellate(const TriangleStripSetDesc& d) {
  TessellationResult result;
  const auto ids = countedRuns(d.stripCount, d.coord.size(), "stripCount", result);
  return composed(d, ids, Assembly::strip, std::move(result));
}
TessellationResult tessellate(const TriangleFanSetDesc& d) {
  TessellationResult result;
  const auto ids = countedRuns(d.fanCount, d.coord.size(), "fanCount", result);
  return composed(d, ids, Assembly::fan, std::move(result));
}

TessellationResult tessellate(const TriangleSet2DDesc& d) {
  TriangleSetDesc set;
  set.coord = inPlane(d.vertices);
  set.solid = d.solid;
  set.normalPerVertex = false;
  return tessellate(set);
}

TessellationResult tessellate(const IndexedLineSetDesc& d) {
  TessellationResult result;
  tess::buildLines({d.coord, d.coordIndex, d.color, d.colorIndex, d.colorPerVertex}, result);
  return result;
}

TessellationResult tessellate(const LineSetDesc& d) {
  TessellationResult result;
  const auto ids = countedRuns(d.vertexCount, d.coord.size(), "vertexCount", result);
  tess::buildLines({d.coord, ids, d.color, {}, true}, result);
  return result;
}

TessellationResult tessellate(const Polyline2DDesc& d) {
  TessellationResult result;
  const auto coord = inPlane(d.lineSegments);
  tess::buildLines({coord, allVertices(coord.size()), {}, {}, true}, result);
  return result;
}

TessellationResult tessellate(const PointSetDesc& d) {
  return points(d.coord, d.color);
}

TessellationResult tessellate(const Polypoint2DDesc& d) {
  return points(inPlane(d.point), {});
}

}  // namespace volscene
