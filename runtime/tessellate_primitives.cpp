// Box, Sphere, Cone, Cylinder and the Geometry2D shapes, generated directly.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "runtime/tessellate_internal.h"

namespace volscene {

using tess::warn;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

/// Where the standard's wrap-around textures put s on the unit circle about +Y: s = 0
/// at the back (−Z), increasing counter-clockwise seen from +Y.
glm::vec3 around(int j, int segments) {
  const float theta = 2.0f * kPi * float(j % segments) / float(segments);
  return {-std::sin(theta), 0.0f, -std::cos(theta)};
}

uint32_t vertex(Mesh& mesh, glm::vec3 position, glm::vec3 normal, glm::vec2 texCoord) {
  mesh.positions.push_back(position);
  mesh.normals.push_back(normal);
  mesh.texCoords.push_back(texCoord);
  return uint32_t(mesh.positions.size() - 1);
}

void triangle(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c) {
  mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

/// Appends a grid of `rows` × (segments + 1) vertices from `at(row, j)` (position,
/// normal, texture coordinate), rows upwards, columns counter-clockwise seen from +Y, and
/// calls `quad(a, b, c, d, row)` for each cell, corners counter-clockwise seen from outside.
template <typename At, typename Quad>
void appendBand(Mesh& mesh, int rows, int segments, At at, Quad quad) {
  const auto first = uint32_t(mesh.positions.size());
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j <= segments; ++j) {
      auto [p, n, t] = at(i, j);
      vertex(mesh, p, n, t);
    }
  const auto width = uint32_t(segments + 1);
  for (uint32_t i = 0; i + 1 < uint32_t(rows); ++i)
    for (uint32_t j = 0; j < uint32_t(segments); ++j) {
      const uint32_t a = first + i * width + j;
      quad(a, a + 1, a + 1 + width, a + width, i);
    }
}

/// Appends a fan from `center` over `rim` (back to its start when `closed`), which runs
/// counter-clockwise about `normal`; texture coordinates are `tex(position)`.
template <typename Tex>
void appendFan(Mesh& mesh, glm::vec3 center, std::span<const glm::vec3> rim, bool closed,
               glm::vec3 normal, Tex tex) {
  const uint32_t c = vertex(mesh, center, normal, tex(center));
  const auto first = uint32_t(mesh.positions.size());
  for (glm::vec3 p : rim) vertex(mesh, p, normal, tex(p));
  const auto n = uint32_t(rim.size());
  for (uint32_t j = 0; j + (closed ? 0 : 1) < n; ++j)
    triangle(mesh, c, first + j, first + (j + 1) % n);
}

/// A cap of a Cylinder or Cone at height y: the unit texture square's inscribed circle,
/// upright seen from outside with the top of the shape tilted towards +Z (top cap) or
/// −Z (bottom caps).
void appendCap(Mesh& mesh, float y, float radius, int segments, bool top) {
  std::vector<glm::vec3> rim;
  for (int j = 0; j < segments; ++j)
    rim.push_back(around(top ? j : segments - j, segments) * radius + glm::vec3(0, y, 0));
  appendFan(mesh, {0, y, 0}, rim, true, {0, top ? 1.0f : -1.0f, 0}, [&](glm::vec3 p) {
    return glm::vec2(0.5f + p.x / (2 * radius), 0.5f + (top ? -p.z : p.z) / (2 * radius));
  });
}

bool positive(float value, const char* name, TessellationResult& result) {
  if (value > 0 && std::isfinite(value)) return true;
  warn(result, std::string(name) + " " + std::to_string(value) + " must be positive");
  return false;
}

}  // namespace

TessellationResult tessellate(const BoxDesc& d) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  if (!positive(d.size.x, "size.x", result) || !positive(d.size.y, "size.y", result) ||
      !positive(d.size.z, "size.z", result))
    return result;
  // Each face's outward normal n and texture axes s, t (s × t = n): the sides upright
  // seen from outside with +Y up, the top with −Z up, the bottom with +Z up.
  struct Side {
    glm::vec3 n, s, t;
  };
  const Side sides[6] = {{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
                         {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                         {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  const glm::vec3 half = d.size * 0.5f;
  for (const Side& side : sides) {
    uint32_t corner[4];
    for (int k = 0; k < 4; ++k) {
      const glm::vec2 t(float(k == 1 || k == 2), float(k >= 2));
      corner[k] = vertex(mesh, (side.n + (2 * t.x - 1) * side.s + (2 * t.y - 1) * side.t) * half,
                         side.n, t);
    }
    triangle(mesh, corner[0], corner[1], corner[2]);
    triangle(mesh, corner[0], corner[2], corner[3]);
  }
  return result;
}

TessellationResult tessellate(const SphereDesc& d, int segments) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  if (!positive(d.radius, "radius", result)) return result;
  segments = tess::clampSegments(segments);
  const int stacks = std::max(2, segments / 2);
  // Latitude rows from the south pole (t = 0) to the north pole (t = 1). A pole's
  // vertices sit at their sector's middle s, and each polar cell keeps one triangle.
  appendBand(
      mesh, stacks + 1, segments,
      [&](int i, int j) {
        const bool pole = i == 0 || i == stacks;
        const float phi = kPi * float(i) / float(stacks) - 0.5f * kPi;
        const float c = pole ? 0.0f : std::cos(phi);
        const float s = pole ? (i == 0 ? -1.0f : 1.0f) : std::sin(phi);
        const glm::vec3 n = around(j, segments) * c + glm::vec3(0, s, 0);
        const float u = (float(j) + (pole && j < segments ? 0.5f : 0.0f)) / float(segments);
        return std::tuple{n * d.radius, n, glm::vec2(u, float(i) / float(stacks))};
      },
      [&](uint32_t a, uint32_t b, uint32_t c, uint32_t dd, uint32_t row) {
        if (row + 1 == uint32_t(stacks)) {
          triangle(mesh, a, b, dd);  // c and dd are both the pole; dd has this sector's s
          return;
        }
        if (row > 0) triangle(mesh, a, b, c);
        triangle(mesh, a, c, dd);
      });
  return result;
}

TessellationResult tessellate(const CylinderDesc& d, int segments) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  if (!positive(d.radius, "radius", result) || !positive(d.height, "height", result)) return result;
  segments = tess::clampSegments(segments);
  const float h = d.height / 2;
  if (d.side)
    appendBand(
        mesh, 2, segments,
        [&](int i, int j) {
          const glm::vec3 n = around(j, segments);
          return std::tuple{n * d.radius + glm::vec3(0, i ? h : -h, 0), n,
                            glm::vec2(float(j) / float(segments), float(i))};
        },
        [&](uint32_t a, uint32_t b, uint32_t c, uint32_t dd, uint32_t) {
          triangle(mesh, a, b, c);
          triangle(mesh, a, c, dd);
        });
  if (d.top) appendCap(mesh, h, d.radius, segments, true);
  if (d.bottom) appendCap(mesh, -h, d.radius, segments, false);
  return result;
}

TessellationResult tessellate(const ConeDesc& d, int segments) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  if (!positive(d.bottomRadius, "bottomRadius", result) || !positive(d.height, "height", result))
    return result;
  segments = tess::clampSegments(segments);
  const float h = d.height / 2, r = d.bottomRadius;
  if (d.side) {
    // The apex gets one vertex per sector, its normal and s at the sector's middle.
    auto slant = [&](glm::vec3 out) { return glm::normalize(out * d.height + glm::vec3(0, r, 0)); };
    const auto first = uint32_t(mesh.positions.size());
    for (int j = 0; j <= segments; ++j)
      vertex(mesh, around(j, segments) * r + glm::vec3(0, -h, 0), slant(around(j, segments)),
             {float(j) / float(segments), 0.0f});
    for (int j = 0; j < segments; ++j) {
      const float mid = 2.0f * kPi * (float(j) + 0.5f) / float(segments);
      const uint32_t apex = vertex(mesh, {0, h, 0}, slant({-std::sin(mid), 0, -std::cos(mid)}),
                                   {(float(j) + 0.5f) / float(segments), 1.0f});
      triangle(mesh, first + uint32_t(j), first + uint32_t(j) + 1, apex);
    }
  }
  if (d.bottom) appendCap(mesh, -h, r, segments, false);
  return result;
}

namespace {

/// Points on a circle of the z = 0 plane, counter-clockwise seen from +Z from angle
/// `start` over `sweep`; `count` steps (count + 1 points, or count when the circle closes).
std::vector<glm::vec3> arcPoints(float radius, float start, float sweep, int count, bool closed) {
  std::vector<glm::vec3> points;
  for (int k = 0; k < count + (closed ? 0 : 1); ++k) {
    const float a = start + sweep * float(k) / float(count);
    points.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.0f);
  }
  return points;
}

/// The counter-clockwise sweep from startAngle to endAngle; equal angles make a circle.
float sweepOf(float startAngle, float endAngle) {
  float sweep = std::fmod(endAngle - startAngle, 2.0f * kPi);
  if (sweep <= 0) sweep += 2.0f * kPi;
  return sweep;
}

int stepsFor(float sweep, int segments) {
  return std::max(1, int(std::ceil(float(tess::clampSegments(segments)) * sweep / (2.0f * kPi))));
}

TessellationResult lineLoop(std::vector<glm::vec3> points, bool closed) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.primitive = Primitive::lines;
  mesh.solid = false;
  const auto n = uint32_t(points.size());
  mesh.positions = std::move(points);
  for (uint32_t k = 0; k + (closed ? 0 : 1) < n; ++k)
    mesh.indices.insert(mesh.indices.end(), {k, (k + 1) % n});
  return result;
}

/// Texture coordinates of the 2D disks: the unit square's inscribed circle.
auto diskTexture(float radius) {
  return [radius](glm::vec3 p) { return glm::vec2(0.5f) + glm::vec2(p) / (2 * radius); };
}

bool finiteAngles(float a, float b, TessellationResult& result) {
  if (std::isfinite(a) && std::isfinite(b)) return true;
  warn(result, "startAngle and endAngle must be finite");
  return false;
}

}  // namespace

TessellationResult tessellate(const Circle2DDesc& d, int segments) {
  TessellationResult fail;
  if (!positive(d.radius, "radius", fail)) return fail;
  const int n = tess::clampSegments(segments);
  return lineLoop(arcPoints(d.radius, 0, 2 * kPi, n, true), true);
}

TessellationResult tessellate(const Arc2DDesc& d, int segments) {
  TessellationResult fail;
  if (!positive(d.radius, "radius", fail) || !finiteAngles(d.startAngle, d.endAngle, fail))
    return fail;
  const float sweep = sweepOf(d.startAngle, d.endAngle);
  return lineLoop(arcPoints(d.radius, d.startAngle, sweep, stepsFor(sweep, segments), false),
                  false);
}

TessellationResult tessellate(const Rectangle2DDesc& d) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  if (!positive(d.size.x, "size.x", result) || !positive(d.size.y, "size.y", result)) return result;
  for (int k = 0; k < 4; ++k) {
    const glm::vec2 t(float(k == 1 || k == 2), float(k >= 2));
    vertex(mesh, glm::vec3((t - 0.5f) * d.size, 0), {0, 0, 1}, t);
  }
  mesh.indices = {0, 1, 2, 0, 2, 3};
  return result;
}

TessellationResult tessellate(const Disk2DDesc& d, int segments) {
  TessellationResult result;
  if (!positive(d.outerRadius, "outerRadius", result)) return result;
  if (!(d.innerRadius >= 0 && d.innerRadius <= d.outerRadius)) {
    warn(result, "innerRadius must lie between 0 and outerRadius");
    return result;
  }
  const int n = tess::clampSegments(segments);
  if (d.innerRadius == d.outerRadius)
    return lineLoop(arcPoints(d.outerRadius, 0, 2 * kPi, n, true), true);
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  const auto outer = arcPoints(d.outerRadius, 0, 2 * kPi, n, true);
  if (d.innerRadius == 0) {
    appendFan(mesh, glm::vec3(0), outer, true, {0, 0, 1}, diskTexture(d.outerRadius));
    return result;
  }
  const auto inner = arcPoints(d.innerRadius, 0, 2 * kPi, n, true);
  const auto tex = diskTexture(d.outerRadius);
  for (int j = 0; j < n; ++j) {
    vertex(mesh, inner[j], {0, 0, 1}, tex(inner[j]));
    vertex(mesh, outer[j], {0, 0, 1}, tex(outer[j]));
  }
  for (uint32_t j = 0; j < uint32_t(n); ++j) {
    const uint32_t a = 2 * j, b = 2 * ((j + 1) % uint32_t(n));
    triangle(mesh, a, a + 1, b + 1);
    triangle(mesh, a, b + 1, b);
  }
  return result;
}

TessellationResult tessellate(const ArcClose2DDesc& d, int segments) {
  TessellationResult result;
  Mesh& mesh = result.mesh;
  mesh.solid = d.solid;
  if (!positive(d.radius, "radius", result) || !finiteAngles(d.startAngle, d.endAngle, result))
    return result;
  const bool chord = d.closureType == "CHORD";
  if (!chord && d.closureType != "PIE")
    warn(result, "closureType \"" + d.closureType + "\" is neither PIE nor CHORD; using PIE");
  const float sweep = sweepOf(d.startAngle, d.endAngle);
  const auto arc = arcPoints(d.radius, d.startAngle, sweep, stepsFor(sweep, segments), false);
  if (chord)
    appendFan(mesh, arc[0], std::span(arc).subspan(1), false, {0, 0, 1}, diskTexture(d.radius));
  else
    appendFan(mesh, glm::vec3(0), arc, false, {0, 0, 1}, diskTexture(d.radius));
  return result;
}

}  // namespace volscene
