// ElevationGrid and Extrusion: both build a coordinate grid with its own texture
// coordinates and hand the faces to the IndexedFaceSet rules.

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/quaternion.hpp>

#include "runtime/tessellate_internal.h"

namespace volscene {

using tess::warn;

namespace {

/// Appends quad (i, j)–(i + 1, j + 1) of a grid whose rows (fixed j) hold `width`
/// vertices, corners first along j when `jFirst`, else along i.
void appendQuad(std::vector<int32_t>& coordIndex, int32_t i, int32_t j, int32_t width,
                bool jFirst) {
  auto at = [&](int32_t x, int32_t z) { return x + z * width; };
  const int32_t a = at(i, j), b = at(i, j + 1), c = at(i + 1, j + 1), d = at(i + 1, j);
  if (jFirst)
    coordIndex.insert(coordIndex.end(), {a, b, c, d, -1});
  else
    coordIndex.insert(coordIndex.end(), {a, d, c, b, -1});
}

}  // namespace

TessellationResult tessellate(const ElevationGridDesc& d) {
  TessellationResult result;
  result.mesh.solid = d.solid;
  if (d.xDimension < 2 || d.zDimension < 2) {
    if (d.xDimension != 0 || d.zDimension != 0)
      warn(result, "xDimension and zDimension must both be at least 2 to make a surface");
    return result;
  }
  const int64_t count = int64_t(d.xDimension) * d.zDimension;
  if (int64_t(d.height.size()) < count) {
    warn(result, "height has " + std::to_string(d.height.size()) + " values, fewer than the " +
                     std::to_string(count) + " that xDimension × zDimension need");
    return result;
  }
  std::vector<glm::vec3> coord;
  std::vector<glm::vec2> texCoord;
  coord.reserve(size_t(count));
  const bool defaultTex = d.texCoord.empty();
  for (int32_t j = 0; j < d.zDimension; ++j)
    for (int32_t i = 0; i < d.xDimension; ++i) {
      coord.emplace_back(d.xSpacing * float(i), d.height[size_t(i + j * d.xDimension)],
                         d.zSpacing * float(j));
      if (defaultTex)
        texCoord.emplace_back(float(i) / float(d.xDimension - 1),
                              float(j) / float(d.zDimension - 1));
    }
  std::vector<int32_t> coordIndex;
  coordIndex.reserve(size_t(count) * 5);
  for (int32_t j = 0; j + 1 < d.zDimension; ++j)
    for (int32_t i = 0; i + 1 < d.xDimension; ++i)
      appendQuad(coordIndex, i, j, d.xDimension, true);  // faces +Y
  tess::buildFaces({coord,
                    coordIndex,
                    d.color,
                    {},
                    d.colorPerVertex,
                    d.normal,
                    {},
                    d.normalPerVertex,
                    defaultTex ? texCoord : d.texCoord,
                    {},
                    d.ccw,
                    d.solid,
                    d.creaseAngle},
                   result);
  return result;
}

namespace {

/// The spine-aligned cross-section planes (VRML97 §6.18): a rotation per spine point
/// whose columns are the plane's X, Y and Z axes.
std::vector<glm::mat3> spineFrames(std::span<const glm::vec3> spine) {
  const size_t n = spine.size();
  const bool closed = n > 2 && spine.front() == spine.back();
  std::vector<glm::vec3> y(n), z(n);
  for (size_t i = 0; i < n; ++i) {
    if (closed && (i == 0 || i == n - 1)) {
      y[i] = spine[1] - spine[n - 2];
      z[i] = glm::cross(spine[1] - spine[0], spine[n - 2] - spine[0]);
    } else {
      y[i] = spine[std::min(i + 1, n - 1)] - spine[i == 0 ? 0 : i - 1];
      if (i > 0 && i + 1 < n) z[i] = glm::cross(spine[i + 1] - spine[i], spine[i - 1] - spine[i]);
    }
  }
  if (!closed && n > 2) {  // the open ends take their neighbours' Z
    z[0] = z[1];
    z[n - 1] = z[n - 2];
  }
  // Undefined axes (coincident or collinear points) copy the nearest earlier defined
  // one, or the first defined one at the start.
  auto fill = [&](std::vector<glm::vec3>& axis) {
    auto defined = [](glm::vec3 v) { return glm::dot(v, v) > 1e-20f; };
    const auto first = std::find_if(axis.begin(), axis.end(), defined);
    if (first == axis.end()) return false;
    glm::vec3 last = *first;
    for (glm::vec3& v : axis) {
      if (defined(v))
        last = v;
      else
        v = last;
    }
    return true;
  };
  const bool haveY = fill(y);
  const bool haveZ = fill(z);
  // A straight spine: the plane is Y = 0 turned from +Y onto the spine's direction.
  const glm::mat3 straight = glm::mat3_cast(
      glm::rotation(glm::vec3(0, 1, 0), haveY ? glm::normalize(y[0]) : glm::vec3(0, 1, 0)));
  std::vector<glm::mat3> frames(n, straight);
  if (!haveY || !haveZ) return frames;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0 && glm::dot(z[i], z[i - 1]) < 0) z[i] = -z[i];
    const glm::vec3 yi = glm::normalize(y[i]);
    const glm::vec3 xi = glm::cross(yi, z[i]);
    if (glm::dot(xi, xi) < 1e-20f) {  // a borrowed Z along this Y: keep the last plane
      if (i > 0) frames[i] = frames[i - 1];
      continue;
    }
    frames[i] = glm::mat3(glm::normalize(xi), yi, glm::cross(glm::normalize(xi), yi));
  }
  return frames;
}

/// Cumulative length along a polyline, scaled to end at 1 (index steps when it has none).
template <typename V>
std::vector<float> unitLengths(std::span<const V> points) {
  std::vector<float> u(points.size(), 0.0f);
  for (size_t i = 1; i < points.size(); ++i)
    u[i] = u[i - 1] + glm::length(points[i] - points[i - 1]);
  const float total = u.empty() ? 0.0f : u.back();
  for (size_t i = 0; i < u.size(); ++i)
    u[i] = total > 0 ? u[i] / total : float(i) / float(std::max<size_t>(u.size() - 1, 1));
  return u;
}

template <typename V>
bool allFinite(std::span<const V> values, const char* name, TessellationResult& result) {
  for (size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < V::length(); ++c)
      if (!std::isfinite(values[i][c])) {
        warn(result, std::string(name) + " " + std::to_string(i) + " is not finite");
        return false;
      }
  return true;
}

}  // namespace

TessellationResult tessellate(const ExtrusionDesc& d) {
  TessellationResult result;
  result.mesh.solid = d.solid;
  const std::span<const glm::vec2> section = d.crossSection;
  const std::span<const glm::vec3> spine = d.spine;
  if (section.size() < 2 || spine.size() < 2) {
    warn(result, "an extrusion needs at least 2 crossSection and 2 spine points");
    return result;
  }
  if (!allFinite(section, "crossSection", result) || !allFinite(spine, "spine", result) ||
      !allFinite(std::span<const glm::vec2>(d.scale), "scale", result))
    return result;
  for (auto [size, name] :
       {std::pair{d.scale.size(), "scale"}, {d.orientation.size(), "orientation"}})
    if (size > 1 && size < spine.size())
      warn(result, std::string(name) + " has " + std::to_string(size) + " values for " +
                       std::to_string(spine.size()) + " spine points; the last is repeated");

  const auto frames = spineFrames(spine);
  const auto u = unitLengths(section), v = unitLengths(spine);
  const auto width = int32_t(section.size()), rows = int32_t(spine.size());
  std::vector<glm::vec3> coord;
  std::vector<glm::vec2> texCoord;
  coord.reserve(size_t(width) * size_t(rows + 2));
  for (int32_t j = 0; j < rows; ++j) {
    const glm::vec2 s =
        d.scale.empty() ? glm::vec2(1) : d.scale[std::min<size_t>(j, d.scale.size() - 1)];
    const Rotation r = d.orientation.empty()
                           ? Rotation{}
                           : d.orientation[std::min<size_t>(j, d.orientation.size() - 1)];
    const float axisLength = glm::length(r.axis);
    const glm::mat3 turn = axisLength > 0 && std::isfinite(axisLength) && std::isfinite(r.angle)
                               ? glm::mat3_cast(glm::angleAxis(r.angle, r.axis / axisLength))
                               : glm::mat3(1.0f);
    for (int32_t i = 0; i < width; ++i) {
      coord.push_back(spine[j] +
                      frames[j] * (turn * glm::vec3(s.x * section[i].x, 0, s.y * section[i].y)));
      texCoord.emplace_back(u[i], v[j]);
    }
  }
  std::vector<int32_t> coordIndex;
  for (int32_t j = 0; j + 1 < rows; ++j)
    for (int32_t i = 0; i + 1 < width; ++i)
      appendQuad(coordIndex, i, j, width, false);  // outwards for a counter-clockwise section

  // Caps copy their ring, so that their texture coordinates (the cross-section scaled
  // uniformly into the unit square) need no separate index.
  const bool closedSection = section.front() == section.back();
  const int32_t capSize = width - (closedSection ? 1 : 0);
  glm::vec2 lo(INFINITY), hi(-INFINITY);
  for (glm::vec2 p : section) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const float extent = std::max(hi.x - lo.x, hi.y - lo.y);
  auto cap = [&](int32_t row, bool reverse) {
    const auto offset = int32_t(coord.size());
    for (int32_t i = 0; i < capSize; ++i) {
      coord.push_back(coord[size_t(row * width + i)]);
      texCoord.push_back(extent > 0 ? (section[i] - lo) / extent : glm::vec2(0));
    }
    for (int32_t i = 0; i < capSize; ++i)
      coordIndex.push_back(offset + (reverse ? capSize - 1 - i : i));
    coordIndex.push_back(-1);
  };
  if (capSize >= 3) {
    if (d.beginCap) cap(0, true);  // faces back along the spine
    if (d.endCap) cap(rows - 1, false);
  }
  tess::buildFaces(
      {coord, coordIndex, {}, {}, true, {}, {}, true, texCoord, {}, d.ccw, d.solid, d.creaseAngle},
      result);
  return result;
}

}  // namespace volscene
