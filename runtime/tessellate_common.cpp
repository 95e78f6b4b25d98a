#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "runtime/tessellate_internal.h"

namespace volscene::tess {

namespace {

constexpr size_t kMaxWarnings = 20;

std::string str(int64_t value) {
  return std::to_string(value);
}

}  // namespace

void warn(TessellationResult& result, std::string message) {
  if (result.warnings.size() < kMaxWarnings)
    result.warnings.push_back(std::move(message));
  else if (result.warnings.size() == kMaxWarnings)
    result.warnings.push_back("further warnings about this geometry suppressed");
}

bool finite(glm::vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

int clampSegments(int segments) {
  return std::clamp(segments, 3, 1024);
}

int64_t resolve(const Binding& binding, std::span<const int32_t> coordIndex, size_t k, size_t face,
                TessellationResult& result) {
  int64_t value = 0;
  if (binding.perVertex) {
    const bool own = !binding.index.empty();
    const std::span<const int32_t> index = own ? binding.index : coordIndex;
    if (k >= index.size()) {
      warn(result, std::string(binding.indexName) + " has " + str(int64_t(index.size())) +
                       " entries, fewer than coordIndex's " + str(int64_t(coordIndex.size())));
      return -1;
    }
    value = index[k];
    if (value >= 0 && size_t(value) < binding.count) return value;
    warn(result, (own ? std::string(binding.indexName) : std::string("coordIndex")) + " " +
                     str(value) + " out of range (" + str(int64_t(binding.count)) + " " +
                     binding.plural + ")");
    return -1;
  }
  if (binding.index.empty()) {
    if (face < binding.count) return int64_t(face);
    warn(result, "face " + str(int64_t(face)) + " has no entry (" + str(int64_t(binding.count)) +
                     " " + binding.plural + ")");
    return -1;
  }
  if (face >= binding.index.size()) {
    warn(result, std::string(binding.indexName) + " has no entry for face " + str(int64_t(face)));
    return -1;
  }
  value = binding.index[face];
  if (value >= 0 && size_t(value) < binding.count) return value;
  warn(result, std::string(binding.indexName) + " " + str(value) + " out of range (" +
                   str(int64_t(binding.count)) + " " + binding.plural + ")");
  return -1;
}

bool VertexWelder::Key::operator==(const Key& other) const {
  return std::memcmp(v, other.v, sizeof v) == 0;
}

size_t VertexWelder::KeyHash::operator()(const Key& key) const {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  const auto* bytes = reinterpret_cast<const unsigned char*>(key.v);
  for (size_t i = 0; i < sizeof key.v; ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  return size_t(h);
}

uint32_t VertexWelder::add(glm::vec3 position, glm::vec3 normal, glm::vec4 color,
                           glm::vec2 texCoord) {
  Key key{{position.x, position.y, position.z, normal.x, normal.y, normal.z, color.r, color.g,
           color.b, color.a, texCoord.x, texCoord.y}};
  auto [it, inserted] = index_.try_emplace(key, uint32_t(mesh_.positions.size()));
  if (inserted) {
    mesh_.positions.push_back(position);
    if (normals_) mesh_.normals.push_back(normal);
    if (colors_) mesh_.colors.push_back(color);
    if (texCoords_) mesh_.texCoords.push_back(texCoord);
  }
  return it->second;
}

namespace {

/// The standard's default texture coordinates for a polygon set: S along the bounding
/// box's longest side from 0 to 1, T along the second longest from 0 to its length over
/// the longest; ties go to X, then Y, then Z.
struct DefaultTexCoords {
  glm::vec3 lo{INFINITY}, hi{-INFINITY};
  int s = 0, t = 1;
  float size = 0;

  explicit DefaultTexCoords(std::span<const glm::vec3> coord) {
    for (glm::vec3 p : coord)
      if (finite(p)) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
    if (!(lo.x <= hi.x)) lo = hi = glm::vec3(0);
    const glm::vec3 extent = hi - lo;
    int order[3] = {0, 1, 2};
    std::stable_sort(order, order + 3, [&](int a, int b) { return extent[a] > extent[b]; });
    s = order[0];
    t = order[1];
    size = extent[s];
  }
  glm::vec2 operator()(glm::vec3 p) const {
    if (!(size > 0)) return glm::vec2(0);
    return {(p[s] - lo[s]) / size, (p[t] - lo[t]) / size};
  }
};

/// Items 0 … keys.size() − 1 grouped by their key (< count): row k lists its items in
/// items[start[k] … start[k + 1]).
struct Rows {
  std::vector<uint32_t> start, items;
};

Rows rowsOf(std::span<const uint32_t> keys, size_t count) {
  Rows rows{std::vector<uint32_t>(count + 1, 0), std::vector<uint32_t>(keys.size())};
  for (uint32_t k : keys) ++rows.start[k + 1];
  for (size_t k = 0; k < count; ++k) rows.start[k + 1] += rows.start[k];
  std::vector<uint32_t> fill(rows.start.begin(), rows.start.end() - 1);
  for (size_t i = 0; i < keys.size(); ++i) rows.items[fill[keys[i]]++] = uint32_t(i);
  return rows;
}

struct Corner {
  uint32_t coord;
  int64_t color, normal, texCoord;
};

struct Face {
  uint32_t firstCorner, cornerCount;
  glm::vec3 normal;  // unit, towards the front
};

glm::vec3 unitOr(glm::vec3 v, glm::vec3 fallback) {
  const float length = glm::length(v);
  return std::isfinite(length) && length > 0 ? v / length : fallback;
}

}  // namespace

void buildFaces(const FaceInput& in, TessellationResult& result) {
  Mesh& mesh = result.mesh;
  mesh.primitive = Primitive::triangles;
  mesh.solid = in.solid;
  const Binding colorB{in.color.size(), in.colorIndex, in.colorPerVertex, "colorIndex", "colors"};
  const Binding normalB{in.normal.size(), in.normalIndex, in.normalPerVertex, "normalIndex",
                        "normals"};
  const Binding texB{in.texCoord.size(), in.texCoordIndex, true, "texCoordIndex",
                     "texture coordinates"};

  std::vector<Corner> corners;
  std::vector<Face> faces;
  std::vector<uint32_t> triangles;  // indices into `corners`
  std::vector<glm::vec3> ring;
  std::vector<uint32_t> local;
  size_t faceNumber = 0;
  forEachRun(in.coordIndex, [&](size_t begin, size_t end) {
    const size_t face = faceNumber++;
    const auto first = uint32_t(corners.size());
    bool ok = true;
    for (size_t k = begin; k < end; ++k) {
      const int32_t c = in.coordIndex[k];
      if (c < 0 || size_t(c) >= in.coord.size()) {
        warn(result, "coordIndex " + str(c) + " out of range (" + str(int64_t(in.coord.size())) +
                         " coordinates)");
        ok = false;
        continue;
      }
      if (!finite(in.coord[c])) {
        warn(result, "coordinate " + str(c) + " is not finite");
        ok = false;
        continue;
      }
      Corner corner{uint32_t(c), -1, -1, -1};
      if (colorB.count) ok &= (corner.color = resolve(colorB, in.coordIndex, k, face, result)) >= 0;
      if (normalB.count)
        ok &= (corner.normal = resolve(normalB, in.coordIndex, k, face, result)) >= 0;
      if (texB.count) ok &= (corner.texCoord = resolve(texB, in.coordIndex, k, face, result)) >= 0;
      // A corner repeating the previous one adds nothing but a zero-length edge.
      if (corners.size() > first && in.coord[corners.back().coord] == in.coord[c]) continue;
      corners.push_back(corner);
    }
    if (ok && corners.size() - first > 1 &&
        in.coord[corners[first].coord] == in.coord[corners.back().coord])
      corners.pop_back();
    if (ok && end - begin < 3)
      warn(result, "face " + str(int64_t(face)) + " has fewer than 3 vertices");
    const auto count = uint32_t(corners.size() - first);
    if (!ok || count < 3) {
      corners.resize(first);
      return;
    }
    ring.clear();
    for (uint32_t i = first; i < first + count; ++i) ring.push_back(in.coord[corners[i].coord]);
    const glm::dvec3 n = newellNormal(ring);
    const double length = glm::length(n);
    if (!(length > 0) || !std::isfinite(length)) {  // all corners on a line
      corners.resize(first);
      return;
    }
    local.clear();
    if (!triangulatePolygon(ring, n, local))
      warn(result, "face " + str(int64_t(face)) + " is too large to triangulate exactly");
    for (uint32_t i : local) triangles.push_back(first + i);
    faces.push_back({first, count, glm::vec3(n / length) * (in.ccw ? 1.0f : -1.0f)});
  });

  // Per-corner normals: given, or generated by smoothing across the faces that meet at
  // a position (by value, so that split seams smooth too) within the crease angle,
  // weighted by each face's angle at the corner.
  std::vector<glm::vec3> cornerNormal(corners.size());
  if (normalB.count) {
    for (const Face& f : faces)
      for (uint32_t i = f.firstCorner; i < f.firstCorner + f.cornerCount; ++i)
        cornerNormal[i] = unitOr(in.normal[corners[i].normal], f.normal);
  } else {
    // Coordinates at the same position form one group: sort the used ones by position.
    std::vector<uint32_t> coordGroup(in.coord.size(), UINT32_MAX), used;
    for (const Corner& c : corners)
      if (coordGroup[c.coord] == UINT32_MAX) {
        coordGroup[c.coord] = 0;
        used.push_back(c.coord);
      }
    auto less = [&](uint32_t a, uint32_t b) {
      const glm::vec3 p = in.coord[a], q = in.coord[b];
      return p.x != q.x ? p.x < q.x : p.y != q.y ? p.y < q.y : p.z < q.z;
    };
    std::sort(used.begin(), used.end(), less);
    uint32_t groups = 0;
    for (size_t k = 0; k < used.size(); ++k) {
      if (k > 0 && less(used[k - 1], used[k])) ++groups;
      coordGroup[used[k]] = groups;
    }
    if (!used.empty()) ++groups;
    std::vector<uint32_t> cornerGroup(corners.size()), cornerFace(corners.size());
    std::vector<float> cornerAngle(corners.size());
    for (uint32_t fi = 0; fi < faces.size(); ++fi) {
      const Face& f = faces[fi];
      for (uint32_t j = 0; j < f.cornerCount; ++j) {
        const uint32_t i = f.firstCorner + j;
        const glm::vec3 p = in.coord[corners[i].coord];
        const glm::vec3 prev =
            in.coord[corners[f.firstCorner + (j + f.cornerCount - 1) % f.cornerCount].coord];
        const glm::vec3 next = in.coord[corners[f.firstCorner + (j + 1) % f.cornerCount].coord];
        const float d = glm::dot(unitOr(prev - p, {}), unitOr(next - p, {}));
        cornerAngle[i] = std::acos(std::clamp(d, -1.0f, 1.0f));
        cornerFace[i] = fi;
        cornerGroup[i] = coordGroup[corners[i].coord];
      }
    }
    const Rows members = rowsOf(cornerGroup, groups);
    const bool smoothAll = in.creaseAngle >= std::numbers::pi_v<float>;
    const float cosCrease = std::cos(in.creaseAngle);
    for (const Face& f : faces)
      for (uint32_t i = f.firstCorner; i < f.firstCorner + f.cornerCount; ++i) {
        glm::vec3 sum(0);
        const uint32_t g = cornerGroup[i];
        for (uint32_t m = members.start[g]; m < members.start[g + 1]; ++m) {
          const uint32_t other = members.items[m];
          const glm::vec3 n = faces[cornerFace[other]].normal;
          if (cornerFace[other] == cornerFace[i] || smoothAll || glm::dot(n, f.normal) > cosCrease)
            sum += cornerAngle[other] * n;
        }
        cornerNormal[i] = unitOr(sum, f.normal);
      }
  }

  const DefaultTexCoords defaultTex(texB.count ? std::span<const glm::vec3>() : in.coord);
  // Corners of one coordinate with equal attributes share a vertex. Only the last few
  // vertices of a coordinate are compared, which bounds the work on hostile input.
  std::vector<uint32_t> cornerCoord(corners.size()), vertexOf(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) cornerCoord[i] = corners[i].coord;
  const Rows byCoord = rowsOf(cornerCoord, in.coord.size());
  const bool colored = colorB.count > 0;
  for (size_t c = 0; c < in.coord.size(); ++c) {
    const size_t firstVertex = mesh.positions.size();
    for (uint32_t m = byCoord.start[c]; m < byCoord.start[c + 1]; ++m) {
      const uint32_t i = byCoord.items[m];
      const glm::vec3 p = in.coord[c], n = cornerNormal[i];
      const glm::vec4 color = colored ? in.color[corners[i].color] : glm::vec4();
      const glm::vec2 tex = texB.count ? in.texCoord[corners[i].texCoord] : defaultTex(p);
      size_t v = mesh.positions.size();
      for (size_t w = v; w > firstVertex && w + 8 > v; --w)
        if (mesh.normals[w - 1] == n && mesh.texCoords[w - 1] == tex &&
            (!colored || mesh.colors[w - 1] == color))
          v = w - 1;
      if (v == mesh.positions.size()) {
        mesh.positions.push_back(p);
        mesh.normals.push_back(n);
        mesh.texCoords.push_back(tex);
        if (colored) mesh.colors.push_back(color);
      }
      vertexOf[i] = uint32_t(v);
    }
  }
  mesh.indices.reserve(triangles.size());
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const uint32_t a = vertexOf[triangles[t]], b = vertexOf[triangles[t + 1]],
                   c = vertexOf[triangles[t + 2]];
    mesh.indices.insert(mesh.indices.end(), {a, in.ccw ? b : c, in.ccw ? c : b});
  }
}

void buildLines(const LineInput& in, TessellationResult& result) {
  Mesh& mesh = result.mesh;
  mesh.primitive = Primitive::lines;
  mesh.solid = false;
  const Binding colorB{in.color.size(), in.colorIndex, in.colorPerVertex, "colorIndex", "colors"};
  VertexWelder welder(mesh, false, colorB.count > 0, false);
  std::vector<std::pair<uint32_t, int64_t>> run;  // coordinate, colour
  size_t lineNumber = 0;
  forEachRun(in.coordIndex, [&](size_t begin, size_t end) {
    const size_t line = lineNumber++;
    bool ok = true;
    run.clear();
    for (size_t k = begin; k < end; ++k) {
      const int32_t c = in.coordIndex[k];
      if (c < 0 || size_t(c) >= in.coord.size()) {
        warn(result, "coordIndex " + str(c) + " out of range (" + str(int64_t(in.coord.size())) +
                         " coordinates)");
        ok = false;
        continue;
      }
      if (!finite(in.coord[c])) {
        warn(result, "coordinate " + str(c) + " is not finite");
        ok = false;
        continue;
      }
      int64_t color = 0;
      if (colorB.count) ok &= (color = resolve(colorB, in.coordIndex, k, line, result)) >= 0;
      run.push_back({uint32_t(c), color});
    }
    if (!ok) return;
    if (run.size() < 2) {
      warn(result, "polyline " + str(int64_t(line)) + " has fewer than 2 vertices");
      return;
    }
    uint32_t previous = 0;
    for (size_t i = 0; i < run.size(); ++i) {
      const uint32_t v = welder.add(in.coord[run[i].first], {},
                                    colorB.count ? in.color[run[i].second] : glm::vec4());
      if (i > 0) mesh.indices.insert(mesh.indices.end(), {previous, v});
      previous = v;
    }
  });
}

}  // namespace volscene::tess
