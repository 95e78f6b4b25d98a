#include "runtime/tessellate.h"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>

namespace volscene {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

glm::vec3 corner(const Mesh& m, size_t k) {
  return m.positions[m.indices[k]];
}

double area(const Mesh& m) {
  double sum = 0;
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3)
    sum += 0.5 * glm::length(glm::cross(glm::dvec3(corner(m, k + 1) - corner(m, k)),
                                        glm::dvec3(corner(m, k + 2) - corner(m, k))));
  return sum;
}

/// Enclosed volume by the divergence theorem (positive when the triangles face outwards).
double volume(const Mesh& m) {
  double sum = 0;
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3)
    sum += glm::dot(glm::dvec3(corner(m, k)),
                    glm::cross(glm::dvec3(corner(m, k + 1)), glm::dvec3(corner(m, k + 2)))) /
           6;
  return sum;
}

/// Every edge, matched by position, is used once in each direction by two triangles.
void expectWatertight(const Mesh& m) {
  auto key = [](glm::vec3 p) {
    std::array<uint32_t, 3> bits;
    std::memcpy(bits.data(), &p, sizeof bits);
    return bits;
  };
  std::map<std::pair<std::array<uint32_t, 3>, std::array<uint32_t, 3>>, int> directed;
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3)
    for (int e = 0; e < 3; ++e) {
      const auto a = key(corner(m, k + e)), b = key(corner(m, k + (e + 1) % 3));
      if (a == b) ADD_FAILURE() << "zero-length edge in triangle " << k / 3;
      ++directed[{a, b}];
    }
  size_t bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0u) << "of " << directed.size() << " directed edges";
}

/// Unit normals, and every triangle facing away from `center` (convex solids).
void expectOutward(const Mesh& m, glm::vec3 center = {}) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (glm::vec3 n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3) {
    const glm::vec3 a = corner(m, k), b = corner(m, k + 1), c = corner(m, k + 2);
    const glm::vec3 g = glm::cross(b - a, c - a);
    EXPECT_GT(glm::dot(g, (a + b + c) / 3.0f - center), 0) << "triangle " << k / 3;
    for (int e = 0; e < 3; ++e)
      EXPECT_GT(glm::dot(m.normals[m.indices[k + e]], g), 0) << "triangle " << k / 3;
  }
}

/// The texture coordinate of the vertex at `p` whose normal is closest to `n`.
glm::vec2 texAt(const Mesh& m, glm::vec3 p, glm::vec3 n) {
  size_t best = SIZE_MAX;
  for (size_t i = 0; i < m.positions.size(); ++i)
    if (glm::length(m.positions[i] - p) < 1e-5f &&
        (best == SIZE_MAX || glm::dot(m.normals[i], n) > glm::dot(m.normals[best], n)))
      best = i;
  if (best == SIZE_MAX) {
    ADD_FAILURE() << "no vertex at " << p.x << " " << p.y << " " << p.z;
    return glm::vec2(NAN);
  }
  return m.texCoords[best];
}

bool mentions(const TessellationResult& r, const std::string& text) {
  for (const auto& w : r.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(TessellatePrimitives, BoxAreaVolumeAndTextureOrientation) {
  const auto r = tessellate(BoxDesc{{4, 2, 1}});
  const Mesh& m = r.mesh;
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(m.indices.size(), 36u);
  EXPECT_NEAR(area(m), 2 * (4 * 2 + 2 * 1 + 1 * 4), 1e-5);
  EXPECT_NEAR(volume(m), 8, 1e-5);
  expectWatertight(m);
  expectOutward(m);
  // Front: upright seen from +Z. Back: upright seen from −Z. Top: −Z up. Bottom: +Z up.
  EXPECT_EQ(texAt(m, {2, 1, 0.5f}, {0, 0, 1}), glm::vec2(1, 1));
  EXPECT_EQ(texAt(m, {2, -1, -0.5f}, {0, 0, -1}), glm::vec2(0, 0));
  EXPECT_EQ(texAt(m, {2, 1, -0.5f}, {1, 0, 0}), glm::vec2(1, 1));
  EXPECT_EQ(texAt(m, {-2, 1, -0.5f}, {0, 1, 0}), glm::vec2(0, 1));
  EXPECT_EQ(texAt(m, {-2, -1, 0.5f}, {0, -1, 0}), glm::vec2(0, 1));
}

TEST(TessellatePrimitives, SphereAreaVolumeAndSeam) {
  const float r = 1.5f;
  const auto result = tessellate(SphereDesc{r});
  const Mesh& m = result.mesh;
  EXPECT_NEAR(area(m), 4 * kPi * r * r, 0.01 * 4 * kPi * r * r);
  EXPECT_NEAR(volume(m), 4.0 / 3 * kPi * r * r * r, 0.02 * 4.0 / 3 * kPi * r * r * r);
  expectWatertight(m);
  expectOutward(m);
  for (size_t i = 0; i < m.positions.size(); ++i)
    EXPECT_NEAR(glm::dot(m.normals[i], m.positions[i] / r), 1.0f, 1e-5f);
  // The seam is at the back; s grows counter-clockwise seen from +Y, t upwards.
  EXPECT_NEAR(texAt(m, {-r, 0, 0}, {-1, 0, 0}).x, 0.25f, 1e-6f);
  EXPECT_NEAR(texAt(m, {0, 0, r}, {0, 0, 1}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(texAt(m, {r, 0, 0}, {1, 0, 0}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(texAt(m, {r, 0, 0}, {1, 0, 0}).y, 0.5f, 1e-6f);
  // Finer tessellation converges on the closed form.
  EXPECT_NEAR(area(tessellate(SphereDesc{r}, 192).mesh), 4 * kPi * r * r, 0.001 * 4 * kPi * r * r);
}

TEST(TessellatePrimitives, CylinderAreaVolumeAndCaps) {
  const float r = 0.5f, h = 3;
  const Mesh m = tessellate(CylinderDesc{r, h}).mesh;
  EXPECT_NEAR(area(m), 2 * kPi * r * (r + h), 0.01 * 2 * kPi * r * (r + h));
  EXPECT_NEAR(volume(m), kPi * r * r * h, 0.01 * kPi * r * r * h);
  expectWatertight(m);
  expectOutward(m);
  EXPECT_NEAR(texAt(m, {0, h / 2, r}, {0, 0, 1}).x, 0.5f, 1e-6f);
  EXPECT_EQ(texAt(m, {0, h / 2, r}, {0, 0, 1}).y, 1.0f);
  // Caps: top upright with the top tilted towards +Z, bottom with it tilted towards −Z.
  EXPECT_NEAR(glm::distance(texAt(m, {0, h / 2, -r}, {0, 1, 0}), glm::vec2(0.5f, 1)), 0, 1e-6);
  EXPECT_NEAR(glm::distance(texAt(m, {0, -h / 2, r}, {0, -1, 0}), glm::vec2(0.5f, 1)), 0, 1e-6);
  EXPECT_NEAR(glm::distance(texAt(m, {-r, -h / 2, 0}, {0, -1, 0}), glm::vec2(0, 0.5f)), 0, 1e-6);

  CylinderDesc open{r, h};
  open.top = open.bottom = false;
  EXPECT_NEAR(area(tessellate(open).mesh), 2 * kPi * r * h, 0.01 * 2 * kPi * r * h);
}

TEST(TessellatePrimitives, ConeAreaVolumeAndNormals) {
  const float r = 1, h = 2;
  const Mesh m = tessellate(ConeDesc{r, h}).mesh;
  const double closedArea = kPi * r * (r + std::sqrt(r * r + h * h));
  EXPECT_NEAR(area(m), closedArea, 0.01 * closedArea);
  EXPECT_NEAR(volume(m), kPi * r * r * h / 3, 0.01 * kPi * r * r * h / 3);
  expectWatertight(m);
  expectOutward(m);
  // The slant normal at the front tilts up by atan(r / h).
  glm::vec3 front(0);
  for (size_t i = 0; i < m.positions.size(); ++i)
    if (glm::length(m.positions[i] - glm::vec3(0, -1, 1)) < 1e-6f && m.normals[i].y > 0)
      front = m.normals[i];
  EXPECT_NEAR(glm::distance(front, glm::normalize(glm::vec3(0, r, h))), 0, 1e-5);
}

TEST(TessellatePrimitives, BadSizesWarn) {
  EXPECT_TRUE(tessellate(SphereDesc{-1}).mesh.positions.empty());
  EXPECT_TRUE(mentions(tessellate(SphereDesc{NAN}), "radius"));
  EXPECT_TRUE(mentions(tessellate(BoxDesc{{1, 0, 1}}), "size.y"));
  EXPECT_TRUE(tessellate(ConeDesc{1, -2}).mesh.indices.empty());
}

IndexedFaceSetDesc polygon(std::vector<glm::vec3> points) {
  IndexedFaceSetDesc d;
  d.coord = std::move(points);
  for (size_t i = 0; i < d.coord.size(); ++i) d.coordIndex.push_back(int32_t(i));
  d.convex = false;
  return d;
}

/// Crossing-number test in the xy plane.
bool insidePolygon(glm::vec2 p, const std::vector<glm::vec3>& poly) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
        p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
      in = !in;
  return in;
}

void expectCovers(const std::vector<glm::vec3>& poly, double exactArea) {
  const Mesh m = tessellate(polygon(poly)).mesh;
  EXPECT_EQ(m.indices.size(), 3 * (poly.size() - 2));
  EXPECT_NEAR(area(m), exactArea, 1e-5 * exactArea);
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3) {
    const glm::vec3 a = corner(m, k), b = corner(m, k + 1), c = corner(m, k + 2);
    EXPECT_GT(glm::cross(b - a, c - a).z, 0) << "triangle " << k / 3 << " is flipped";
    EXPECT_TRUE(insidePolygon(glm::vec2((a + b + c) / 3.0f), poly)) << "triangle " << k / 3;
  }
  for (glm::vec3 n : m.normals) EXPECT_NEAR(glm::distance(n, glm::vec3(0, 0, 1)), 0, 1e-6);
}

TEST(TessellateFaces, ConcavePolygonsAreEarClipped) {
  expectCovers({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}, 3.0);
  std::vector<glm::vec3> star;
  const float outer = 1, inner = 0.4f;
  for (int k = 0; k < 10; ++k) {
    const float a = kPi / 2 + float(k) * kPi / 5, rad = k % 2 ? inner : outer;
    star.emplace_back(rad * std::cos(a), rad * std::sin(a), 0);
  }
  expectCovers(star, 5 * outer * inner * std::sin(kPi / 5));
  // A vertex on a straight edge, and a comb with many reflex corners.
  expectCovers({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 1, 0}, {0, 2, 0}}, 3.0);
  std::vector<glm::vec3> comb{{0, 0, 0}, {10, 0, 0}};
  for (int k = 9; k >= 0; --k)
    comb.insert(comb.end(), {{float(k) + 1, 3, 0}, {float(k) + 0.5f, 1, 0}});
  comb.emplace_back(0, 3, 0);
  expectCovers(comb, 10 + 20 - 10 * (0.5 * 1 * 2));  // base, band, less the notches
}

TEST(TessellateFaces, ConcavePolygonInATiltedPlane) {
  const glm::mat3 tilt = glm::mat3(glm::normalize(glm::vec3(1, 1, 0)),
                                   glm::normalize(glm::vec3(-1, 1, 1)), glm::vec3(0));
  std::vector<glm::vec3> l;
  for (glm::vec2 p : {glm::vec2(0, 0), {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}})
    l.push_back(glm::vec3(tilt[0] * p.x + tilt[1] * p.y + glm::vec3(5, -3, 2)));
  const Mesh m = tessellate(polygon(l)).mesh;
  EXPECT_NEAR(area(m), 3.0 * glm::length(glm::cross(tilt[0], tilt[1])), 1e-5);
}

IndexedFaceSetDesc cube() {
  IndexedFaceSetDesc d;
  for (int k = 0; k < 8; ++k) d.coord.emplace_back(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
  d.coordIndex = {0, 2, 3, 1, -1, 4, 5, 7, 6, -1, 0, 1, 5, 4, -1,
                  2, 6, 7, 3, -1, 0, 4, 6, 2, -1, 1, 3, 7, 5};  // last −1 left out
  return d;
}

TEST(TessellateFaces, CreaseAngleChoosesFacetedOrSmooth) {
  IndexedFaceSetDesc d = cube();
  const Mesh faceted = tessellate(d).mesh;
  EXPECT_EQ(faceted.indices.size(), 36u);
  EXPECT_EQ(faceted.vertexCount(), 24u);
  EXPECT_NEAR(volume(faceted), 8, 1e-5);
  expectWatertight(faceted);
  expectOutward(faceted);
  for (size_t i = 0; i < faceted.vertexCount(); ++i) {
    const glm::vec3 n = faceted.normals[i];
    EXPECT_EQ(std::abs(n.x) + std::abs(n.y) + std::abs(n.z), 1.0f);
    EXPECT_EQ(glm::dot(n, faceted.positions[i]), 1.0f);
  }
  d.creaseAngle = kPi;
  const Mesh smooth = tessellate(d).mesh;
  EXPECT_EQ(smooth.vertexCount(), 8u);
  for (size_t i = 0; i < smooth.vertexCount(); ++i)
    EXPECT_NEAR(glm::distance(smooth.normals[i], glm::normalize(smooth.positions[i])), 0, 1e-6);
  // Between the two: a crease of 89° keeps the cube's 90° edges sharp.
  d.creaseAngle = 89 * kPi / 180;
  EXPECT_EQ(tessellate(d).mesh.vertexCount(), 24u);
}

TEST(TessellateFaces, CreaseAngleSmoothsATessellatedCylinderButNotItsRim) {
  // A cylinder written as an IndexedFaceSet with split seam coordinates.
  IndexedFaceSetDesc d;
  const int n = 24;
  for (int j = 0; j <= n; ++j)
    for (float y : {-1.0f, 1.0f}) {
      const float a = 2 * kPi * float(j % n) / float(n);
      d.coord.emplace_back(std::cos(a), y, -std::sin(a));
    }
  for (int j = 0; j < n; ++j)
    d.coordIndex.insert(d.coordIndex.end(), {2 * j, 2 * j + 2, 2 * j + 3, 2 * j + 1, -1});
  for (int j = 0; j < n; ++j) d.coordIndex.push_back(2 * j + 1);  // the top cap
  d.creaseAngle = 0.5f;
  const Mesh m = tessellate(d).mesh;
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const glm::vec3 radial = glm::normalize(glm::vec3(m.positions[i].x, 0, m.positions[i].z));
    const bool side = std::abs(m.normals[i].y) < 1e-6f;
    if (side)
      EXPECT_NEAR(glm::distance(m.normals[i], radial), 0, 1e-5) << i;
    else
      EXPECT_NEAR(m.normals[i].y, 1.0f, 1e-6) << i;
  }
}

TEST(TessellateFaces, ColorsPerFaceAndPerVertex) {
  IndexedFaceSetDesc d;
  d.coord = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  d.coordIndex = {0, 1, 2, -1, 0, 2, 3, -1};
  const glm::vec4 red(1, 0, 0, 1), green(0, 1, 0, 1), blue(0, 0, 1, 1);
  d.color = {red, green, blue};
  d.colorPerVertex = false;
  auto colorOfFace = [](const Mesh& m, size_t face) {
    EXPECT_EQ(m.colors[m.indices[3 * face]], m.colors[m.indices[3 * face + 1]]);
    return m.colors[m.indices[3 * face]];
  };
  Mesh m = tessellate(d).mesh;
  EXPECT_EQ(colorOfFace(m, 0), red);
  EXPECT_EQ(colorOfFace(m, 1), green);
  d.colorIndex = {2, 0};
  m = tessellate(d).mesh;
  EXPECT_EQ(colorOfFace(m, 0), blue);
  EXPECT_EQ(colorOfFace(m, 1), red);

  // Per vertex: colorIndex parallels coordIndex, or coordIndex indexes the colours.
  d.colorPerVertex = true;
  d.color.push_back(glm::vec4(1, 1, 1, 0.5f));
  d.colorIndex = {3, 3, 3, -1, 0, 1, 2, -1};
  m = tessellate(d).mesh;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m.colors[m.indices[k]], glm::vec4(1, 1, 1, 0.5f));
  EXPECT_EQ(m.colors[m.indices[3]], red);
  EXPECT_EQ(m.colors[m.indices[5]], blue);
  d.colorIndex.clear();
  m = tessellate(d).mesh;
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const size_t c = m.positions[i] == glm::vec3(0, 0, 0)   ? 0
                     : m.positions[i] == glm::vec3(1, 0, 0) ? 1
                     : m.positions[i] == glm::vec3(1, 1, 0) ? 2
                                                            : 3;
    EXPECT_EQ(m.colors[i], d.color[c]);
  }
}

TEST(TessellateFaces, CcwFalseReversesWinding) {
  IndexedFaceSetDesc d;
  d.coord = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}};  // clockwise seen from +Z
  d.coordIndex = {0, 1, 2};
  Mesh m = tessellate(d).mesh;
  auto facing = [](const Mesh& mesh) {
    return glm::cross(corner(mesh, 1) - corner(mesh, 0), corner(mesh, 2) - corner(mesh, 0)).z;
  };
  EXPECT_LT(facing(m), 0);
  EXPECT_EQ(m.normals[0], glm::vec3(0, 0, -1));
  d.ccw = false;
  m = tessellate(d).mesh;
  EXPECT_GT(facing(m), 0);
  EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));
}

TEST(TessellateFaces, GivenNormalsFollowTheIndexRules) {
  IndexedFaceSetDesc d;
  d.coord = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  d.coordIndex = {0, 1, 2, -1, 0, 2, 3, -1};
  d.normal = {{0, 0, 1}, {0, 0, 2}, {1, 0, 0}};  // normals are made unit length
  d.normalPerVertex = false;
  d.normalIndex = {2, 1};
  Mesh m = tessellate(d).mesh;
  EXPECT_EQ(m.normals[m.indices[0]], glm::vec3(1, 0, 0));
  EXPECT_EQ(m.normals[m.indices[3]], glm::vec3(0, 0, 1));
  d.normalPerVertex = true;
  d.normalIndex = {};
  d.normal = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, 0, -1}};  // by coordIndex
  m = tessellate(d).mesh;
  for (size_t i = 0; i < m.vertexCount(); ++i)
    if (m.positions[i] == glm::vec3(0, 1, 0)) {
      EXPECT_EQ(m.normals[i], glm::vec3(0, 0, -1));
    }
}

TEST(TessellateFaces, BadIndicesWarnAndSkipTheFace) {
  IndexedFaceSetDesc d;
  d.coord = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  d.coordIndex = {0, 1, 2, -1, 0, 1, 17, -1, 0, 2, 3, -1, 0, 1, -1};
  d.color = {{1, 0, 0, 1}};
  d.colorIndex = {0, 0, 0, -1, 0, 0, 0, -1, 0, 0, 5, -1, 0, 0, -1};
  auto r = tessellate(d);
  EXPECT_EQ(r.mesh.indices.size(), 3u);
  EXPECT_TRUE(mentions(r, "coordIndex 17 out of range (4 coordinates)"));
  EXPECT_TRUE(mentions(r, "colorIndex 5 out of range (1 colors)"));
  EXPECT_TRUE(mentions(r, "face 3 has fewer than 3 vertices"));
  d.colorIndex.resize(6);
  r = tessellate(d);
  EXPECT_TRUE(mentions(r, "colorIndex has 6 entries, fewer than coordIndex's 15"));
}

TEST(TessellateFaces, DuplicateAndDegenerateVerticesAreDropped) {
  IndexedFaceSetDesc d;
  d.coord = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}};
  d.coordIndex = {0, 0, 1, 1, 2, 3, 4, -1, 0, 1, 4, -1, 0, 1, 1, 0, -1};
  const auto r = tessellate(d);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.mesh.indices.size(), 6u);  // the square; the other faces have no area
  EXPECT_NEAR(area(r.mesh), 1, 1e-6);
}

TEST(TessellateFaces, DefaultTexCoordsFollowTheBoundingBox) {
  // A box 4 wide (X), 2 high (Y), 1 deep (Z): S along X from 0 to 1, T along Y from 0 to 0.5.
  IndexedFaceSetDesc d = cube();
  for (glm::vec3& p : d.coord) p = p * glm::vec3(2, 1, 0.5f) + glm::vec3(1, 2, 3);
  const Mesh m = tessellate(d).mesh;
  ASSERT_EQ(m.texCoords.size(), m.vertexCount());
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const glm::vec3 p = m.positions[i];
    EXPECT_EQ(m.texCoords[i], glm::vec2((p.x + 1) / 4, (p.y - 1) / 4)) << i;
  }
  // Ties go to X, then Y, then Z: a cube maps S to X and T to Y.
  const Mesh c = tessellate(cube()).mesh;
  for (size_t i = 0; i < c.vertexCount(); ++i)
    EXPECT_EQ(c.texCoords[i], (glm::vec2(c.positions[i]) + 1.0f) / 2.0f);
  // Given texture coordinates follow texCoordIndex, or coordIndex without one.
  IndexedFaceSetDesc t = polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}});
  t.texCoord = {{0.1f, 0.2f}, {0.3f, 0.4f}, {0.5f, 0.6f}};
  t.texCoordIndex = {2, 1, 0};
  EXPECT_EQ(tessellate(t).mesh.texCoords[0], glm::vec2(0.5f, 0.6f));
}

TEST(TessellateGrids, ElevationGridPositionsAndDefaultTexCoords) {
  ElevationGridDesc d;
  d.xDimension = 3;
  d.zDimension = 2;
  d.xSpacing = 0.5f;
  d.zSpacing = 2;
  d.height = {0, 1, 2, 3, 4, 5};
  const auto r = tessellate(d);
  const Mesh& m = r.mesh;
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(m.indices.size(), 2u * 2 * 3);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) {
      const glm::vec3 p(0.5f * float(i), float(i + 3 * j), 2.0f * float(j));
      bool found = false;
      for (size_t v = 0; v < m.vertexCount(); ++v)
        if (m.positions[v] == p) {
          found = true;
          EXPECT_EQ(m.texCoords[v], glm::vec2(float(i) / 2, float(j))) << i << " " << j;
        }
      EXPECT_TRUE(found) << i << " " << j;
    }
  for (size_t k = 0; k + 2 < m.indices.size(); k += 3)
    EXPECT_GT(glm::cross(corner(m, k + 1) - corner(m, k), corner(m, k + 2) - corner(m, k)).y, 0);
  // Per-quad colours in row order.
  d.color = {{1, 0, 0, 1}, {0, 1, 0, 1}};
  d.colorPerVertex = false;
  const Mesh c = tessellate(d).mesh;
  for (size_t k = 0; k < c.indices.size(); ++k) {
    const glm::vec3 p = c.positions[c.indices[k]];
    if (p.x != 0.5f) {
      EXPECT_EQ(c.colors[c.indices[k]], d.color[p.x < 0.5f ? 0 : 1]);
    }
  }
}

TEST(TessellateExtrusion, DefaultIsABox) {
  const auto r = tessellate(ExtrusionDesc{});
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_NEAR(area(r.mesh), 16, 1e-5);
  EXPECT_NEAR(volume(r.mesh), 4, 1e-5);
  expectWatertight(r.mesh);
  expectOutward(r.mesh, {0, 0.5f, 0});
}

TEST(TessellateExtrusion, CircleAlongAStraightSpineIsACylinder) {
  const int n = 32;
  ExtrusionDesc d;
  d.crossSection.clear();
  for (int j = 0; j <= n; ++j) {  // counter-clockwise seen from +Y, as the default square
    const float a = 2 * kPi * float(j % n) / float(n);
    d.crossSection.emplace_back(-std::sin(a) * 0.5f, -std::cos(a) * 0.5f);
  }
  d.spine = {{0, -1.5f, 0}, {0, 0, 0}, {0, 1.5f, 0}};
  d.creaseAngle = 1;
  const Mesh e = tessellate(d).mesh;
  const Mesh c = tessellate(CylinderDesc{0.5f, 3}, n).mesh;
  EXPECT_NEAR(area(e), area(c), 1e-4 * area(c));
  EXPECT_NEAR(volume(e), volume(c), 1e-4 * volume(c));
  expectWatertight(e);
  expectOutward(e);
  // Smooth sides (the seam included), sharp rims.
  for (size_t i = 0; i < e.vertexCount(); ++i)
    if (std::abs(e.normals[i].y) < 1e-6f) {
      EXPECT_NEAR(glm::dot(e.normals[i], glm::normalize(e.positions[i] * glm::vec3(1, 0, 1))), 1,
                  1e-5);
    }
  // Tilted spine: the same volume, the caps along the spine.
  d.spine = {{0, 0, 0}, {3, 0, 0}};
  EXPECT_NEAR(volume(tessellate(d).mesh), volume(c), 1e-4 * volume(c));
}

TEST(TessellateExtrusion, BentSpineScaleAndOrientation) {
  ExtrusionDesc d;
  d.spine = {{0, 0, 0}, {0, 1, 0}, {1, 2, 0}, {2, 2, 0}};
  d.scale = {{1, 1}, {0.5f, 0.5f}};  // the last repeats, with a warning
  d.orientation = {Rotation{{0, 1, 0}, kPi / 4}};
  const auto r = tessellate(d);
  EXPECT_TRUE(mentions(r, "scale has 2 values for 4 spine points"));
  EXPECT_GT(volume(r.mesh), 0);
  expectWatertight(r.mesh);
  // The end cap lies in the plane through the last spine point across the spine.
  int capCorners = 0;
  for (size_t k = 0; k < r.mesh.vertexCount(); ++k)
    if (glm::distance(r.mesh.normals[k], glm::vec3(1, 0, 0)) < 1e-4f) {
      ++capCorners;
      EXPECT_NEAR(r.mesh.positions[k].x, 2, 1e-6);
    }
  EXPECT_EQ(capCorners, 4);
}

TEST(TessellateExtrusion, ClosedSpineMakesATorus) {
  const float big = 2, small = 0.25f;
  ExtrusionDesc d;
  d.beginCap = d.endCap = false;
  d.spine.clear();
  d.crossSection.clear();
  for (int k = 0; k <= 64; ++k) {
    const float a = 2 * kPi * float(k % 64) / 64;
    d.spine.emplace_back(big * std::cos(a), 0, big * std::sin(a));
  }
  for (int k = 0; k <= 16; ++k) {
    const float a = 2 * kPi * float(k % 16) / 16;
    d.crossSection.emplace_back(small * std::sin(a), small * std::cos(a));
  }
  const Mesh m = tessellate(d).mesh;
  expectWatertight(m);  // the last ring meets the first: both use the closed-spine plane
  const double exact = 2 * kPi * big * kPi * small * small;
  EXPECT_NEAR(std::abs(volume(m)), exact, 0.03 * exact);
}

TEST(TessellateSets, X3DTriangleSetsAgree) {
  const std::vector<glm::vec3> quad{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  IndexedTriangleSetDesc its;
  its.coord = quad;
  its.index = {0, 1, 2, 0, 2, 3};
  IndexedTriangleStripSetDesc strip;
  strip.coord = quad;
  strip.index = {1, 2, 0, 3};
  TriangleFanSetDesc fan;
  fan.coord = quad;
  fan.fanCount = {4};
  QuadSetDesc qs;
  qs.coord = quad;
  IndexedQuadSetDesc iqs;
  iqs.coord = quad;
  iqs.index = {0, 1, 2, 3};
  TriangleSetDesc ts;
  ts.coord = {quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]};
  TriangleStripSetDesc tss;
  tss.coord = {quad[1], quad[2], quad[0], quad[3]};
  tss.stripCount = {4};
  IndexedTriangleFanSetDesc ifs;
  ifs.coord = quad;
  ifs.index = {0, 1, 2, 3, -1};
  for (const auto& r : {tessellate(its), tessellate(strip), tessellate(fan), tessellate(qs),
                        tessellate(iqs), tessellate(ts), tessellate(tss), tessellate(ifs)}) {
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_NEAR(area(r.mesh), 1, 1e-6);
    for (size_t k = 0; k + 2 < r.mesh.indices.size(); k += 3)
      EXPECT_GT(glm::cross(corner(r.mesh, k + 1) - corner(r.mesh, k),
                           corner(r.mesh, k + 2) - corner(r.mesh, k))
                    .z,
                0);
    for (glm::vec3 n : r.mesh.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  }
  // Per-triangle colours in a TriangleSet.
  ts.color = {{1, 0, 0, 1}, {0, 1, 0, 1}};
  ts.colorPerVertex = false;
  const Mesh m = tessellate(ts).mesh;
  EXPECT_EQ(m.colors[m.indices[0]], ts.color[0]);
  EXPECT_EQ(m.colors[m.indices[5]], ts.color[1]);
}

TEST(TessellateLines, PolylinesPointsAndColours) {
  IndexedLineSetDesc d;
  d.coord = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  d.coordIndex = {0, 1, 2, -1, 3, 0};
  d.color = {{1, 0, 0, 1}, {0, 0, 1, 1}};
  d.colorPerVertex = false;
  d.colorIndex = {1, 0};
  const Mesh m = tessellate(d).mesh;
  EXPECT_EQ(m.primitive, Primitive::lines);
  ASSERT_EQ(m.indices.size(), 6u);
  EXPECT_EQ(m.colors[m.indices[0]], d.color[1]);
  EXPECT_EQ(m.colors[m.indices[5]], d.color[0]);
  EXPECT_EQ(m.positions[m.indices[4]], d.coord[3]);

  LineSetDesc ls;
  ls.coord = d.coord;
  ls.vertexCount = {2, 2};
  EXPECT_EQ(tessellate(ls).mesh.indices.size(), 4u);

  PointSetDesc p;
  p.coord = d.coord;
  p.color = {{1, 1, 1, 1}};
  const auto pr = tessellate(p);
  EXPECT_EQ(pr.mesh.primitive, Primitive::points);
  EXPECT_EQ(pr.mesh.indices.size(), 4u);
  EXPECT_TRUE(pr.mesh.colors.empty());
  EXPECT_TRUE(mentions(pr, "only 1 colors for 4 points"));
}

TEST(TessellateGeometry2D, AreasAndOutlines) {
  EXPECT_NEAR(area(tessellate(Rectangle2DDesc{{3, 2}}).mesh), 6, 1e-6);
  const double annulus = kPi * (4 - 1);
  EXPECT_NEAR(area(tessellate(Disk2DDesc{1, 2}, 256).mesh), annulus, 1e-3 * annulus);
  EXPECT_NEAR(area(tessellate(Disk2DDesc{}, 256).mesh), kPi, 1e-3 * kPi);
  EXPECT_EQ(tessellate(Disk2DDesc{1, 1}).mesh.primitive, Primitive::lines);
  ArcClose2DDesc pie;
  pie.endAngle = kPi;
  EXPECT_NEAR(area(tessellate(pie, 256).mesh), kPi / 2, 1e-3);
  pie.closureType = "CHORD";
  pie.endAngle = kPi / 2;
  EXPECT_NEAR(area(tessellate(pie, 256).mesh), kPi / 4 - 0.5, 1e-3);
  const Mesh arc = tessellate(Arc2DDesc{}, 48).mesh;  // a quarter circle in 12 steps
  EXPECT_EQ(arc.indices.size(), 24u);
  EXPECT_NEAR(glm::distance(arc.positions.back(), glm::vec3(0, 1, 0)), 0, 1e-6);
  EXPECT_EQ(tessellate(Circle2DDesc{}, 48).mesh.indices.size(), 96u);
  TriangleSet2DDesc t;
  t.vertices = {{0, 0}, {2, 0}, {0, 2}};
  EXPECT_NEAR(area(tessellate(t).mesh), 2, 1e-6);
  EXPECT_EQ(tessellate(Polyline2DDesc{{{0, 0}, {1, 0}, {1, 1}}}).mesh.indices.size(), 4u);
  EXPECT_EQ(tessellate(Polypoint2DDesc{{{0, 0}, {1, 0}}}).mesh.indices.size(), 2u);
}

TEST(TessellateHostile, HugeNegativeAndNonFiniteInput) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  IndexedFaceSetDesc d;
  d.coord = {{0, 0, 0}, {1, 0, 0}, {nan, 1, 0}, {0, 1, 0}};
  d.coordIndex = {INT32_MAX, 1, 3, -1, INT32_MIN, 0, 1, -1, -7, -1, 0, 1, 2, -1, 0, 1, 3};
  d.texCoord = {{0, 0}};
  d.texCoordIndex = {INT32_MIN};
  d.normal = {{nan, nan, nan}};
  d.normalPerVertex = false;
  d.normalIndex = {0, 0, 0, 0, 0};
  auto r = tessellate(d);
  EXPECT_TRUE(r.mesh.indices.empty());
  EXPECT_TRUE(mentions(r, "coordinate 2 is not finite"));
  EXPECT_TRUE(mentions(r, "coordIndex 2147483647 out of range"));
  d.texCoord.clear();
  r = tessellate(d);
  ASSERT_EQ(r.mesh.indices.size(), 3u);  // face 0 1 3, its NaN normal replaced
  EXPECT_EQ(r.mesh.normals[0], glm::vec3(0, 0, 1));

  // A flood of bad faces gives a bounded list of warnings.
  IndexedFaceSetDesc flood;
  flood.coordIndex.assign(100000, 5);
  EXPECT_LE(tessellate(flood).warnings.size(), 21u);

  // Empty arrays everywhere.
  EXPECT_TRUE(tessellate(IndexedFaceSetDesc{}).mesh.indices.empty());
  EXPECT_TRUE(tessellate(IndexedLineSetDesc{}).mesh.indices.empty());
  EXPECT_TRUE(tessellate(PointSetDesc{}).mesh.indices.empty());
  EXPECT_TRUE(tessellate(ElevationGridDesc{}).warnings.empty());
  ExtrusionDesc empty;
  empty.spine.clear();
  EXPECT_TRUE(tessellate(empty).mesh.indices.empty());
  EXPECT_TRUE(tessellate(Polyline2DDesc{}).mesh.indices.empty());

  // Sizes that ask for far more than the data holds.
  ElevationGridDesc grid;
  grid.xDimension = INT32_MAX;
  grid.zDimension = INT32_MAX;
  grid.height = {1, 2, 3, 4};
  EXPECT_TRUE(mentions(tessellate(grid), "fewer than the"));
  TriangleFanSetDesc fan;
  fan.coord = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  fan.fanCount = {INT32_MAX, -3};
  EXPECT_TRUE(mentions(tessellate(fan), "fanCount 2147483647 exceeds"));
  LineSetDesc lines;
  lines.coord = fan.coord;
  lines.vertexCount = {-1};
  EXPECT_TRUE(mentions(tessellate(lines), "vertexCount -1"));
  IndexedTriangleSetDesc its;
  its.coord = fan.coord;
  its.index = {0, 1, -1, 0, 1, 2, 2};
  const auto ir = tessellate(its);
  EXPECT_EQ(ir.mesh.indices.size(), 3u);
  EXPECT_TRUE(mentions(ir, "index -1 inside a list of faces"));
  EXPECT_TRUE(mentions(ir, "1 vertices left over"));

  // Non-finite extrusions and 2D shapes.
  ExtrusionDesc e;
  e.spine = {{0, 0, 0}, {0, nan, 0}};
  EXPECT_TRUE(mentions(tessellate(e), "spine 1 is not finite"));
  e.spine = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // all coincident: flat, but no crash
  EXPECT_NO_FATAL_FAILURE(tessellate(e));
  e.spine = {{0, 0, 0}, {0, 1, 0}};
  e.orientation = {Rotation{{0, 0, 0}, nan}};
  EXPECT_NEAR(volume(tessellate(e).mesh), 4, 1e-5);
  EXPECT_TRUE(mentions(tessellate(Arc2DDesc{1, 1, nan}), "finite"));
  EXPECT_TRUE(tessellate(Disk2DDesc{3, 2}).mesh.indices.empty());
  EXPECT_GT(tessellate(SphereDesc{1}, INT_MAX).mesh.vertexCount(), 0u);
}

TEST(TessellateHostile, LargeConcavePolygonFinishes) {
  // A saw-tooth of 8000 corners: ear clipping gives up in bounded time and fans the rest.
  IndexedFaceSetDesc d;
  const int teeth = 4000;
  for (int k = 0; k < teeth; ++k) {
    d.coord.emplace_back(float(k), 0, 0);
    d.coord.emplace_back(float(k) + 0.5f, 1, 0);
  }
  d.coord.emplace_back(float(teeth), 0, 0);
  d.coord.emplace_back(float(teeth), -1, 0);
  d.coord.emplace_back(0, -1, 0);
  for (size_t i = d.coord.size(); i-- > 0;) d.coordIndex.push_back(int32_t(i));
  d.ccw = false;
  const auto r = tessellate(d);
  EXPECT_EQ(r.mesh.indices.size(), 3 * (d.coord.size() - 2));
  EXPECT_TRUE(mentions(r, "face 0 is too large to triangulate exactly"));
}

}  // namespace
}  // namespace volscene
