#pragma once

// Tessellation of the VRML97 (ISO/IEC 14772-1 §6) and X3D geometry nodes into Meshes.
// Each node is described by a plain struct whose members carry the standard's field
// names and defaults; a traversal fills them from nodes. Bad data (indices out of range,
// non-finite coordinates, short attribute arrays) never fails the call: the offending
// face or polyline is skipped and a warning says why.

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "nodes/field.h"
#include "runtime/mesh.h"

namespace volscene {

/// A tessellated node: its mesh and what was wrong with its data. Warnings carry no
/// location: the caller knows which node it passed. A flood is cut short after a few.
struct TessellationResult {
  Mesh mesh;
  std::vector<std::string> warnings;
};

/// Segments around a full circle for the curved nodes: smooth silhouettes at usual sizes.
inline constexpr int kDefaultSegments = 48;

/// VRML97 Box.
struct BoxDesc {
  glm::vec3 size{2.0f, 2.0f, 2.0f};
  bool solid = true;
};

/// VRML97 Sphere.
struct SphereDesc {
  float radius = 1.0f;
  bool solid = true;
};

/// VRML97 Cone.
struct ConeDesc {
  float bottomRadius = 1.0f;
  float height = 2.0f;
  bool side = true;
  bool bottom = true;
  bool solid = true;
};

/// VRML97 Cylinder.
struct CylinderDesc {
  float radius = 1.0f;
  float height = 2.0f;
  bool side = true;
  bool top = true;
  bool bottom = true;
  bool solid = true;
};

/// VRML97 IndexedFaceSet; `color` holds Color (alpha 1) or X3D ColorRGBA values.
struct IndexedFaceSetDesc {
  std::vector<glm::vec3> coord;
  std::vector<int32_t> coordIndex;
  std::vector<glm::vec4> color;
  std::vector<int32_t> colorIndex;
  bool colorPerVertex = true;
  std::vector<glm::vec3> normal;
  std::vector<int32_t> normalIndex;
  bool normalPerVertex = true;
  std::vector<glm::vec2> texCoord;
  std::vector<int32_t> texCoordIndex;
  bool ccw = true;
  /// Not needed: every polygon is tested and ear-clipped when it is not convex.
  bool convex = true;
  bool solid = true;
  float creaseAngle = 0.0f;
};

/// VRML97 ElevationGrid.
struct ElevationGridDesc {
  std::vector<glm::vec4> color;
  bool colorPerVertex = true;
  std::vector<glm::vec3> normal;
  bool normalPerVertex = true;
  std::vector<glm::vec2> texCoord;
  std::vector<float> height;
  bool ccw = true;
  float creaseAngle = 0.0f;
  bool solid = true;
  int32_t xDimension = 0;
  float xSpacing = 1.0f;
  int32_t zDimension = 0;
  float zSpacing = 1.0f;
};

/// VRML97 Extrusion.
struct ExtrusionDesc {
  bool beginCap = true;
  bool ccw = true;
  /// Not needed: the caps are tested and ear-clipped when they are not convex.
  bool convex = true;
  float creaseAngle = 0.0f;
  std::vector<glm::vec2> crossSection{{1, 1}, {1, -1}, {-1, -1}, {-1, 1}, {1, 1}};
  bool endCap = true;
  std::vector<Rotation> orientation{Rotation{}};
  std::vector<glm::vec2> scale{{1, 1}};
  bool solid = true;
  std::vector<glm::vec3> spine{{0, 0, 0}, {0, 1, 0}};
};

/// The fields shared by the X3D triangle and quad sets (X3DComposedGeometryNode).
struct ComposedGeometryDesc {
  std::vector<glm::vec3> coord;
  std::vector<glm::vec4> color;
  bool colorPerVertex = true;
  std::vector<glm::vec3> normal;
  bool normalPerVertex = true;
  std::vector<glm::vec2> texCoord;
  bool ccw = true;
  bool solid = true;
};

/// X3D TriangleSet and QuadSet: consecutive coordinates make the faces.
struct TriangleSetDesc : ComposedGeometryDesc {};
struct QuadSetDesc : ComposedGeometryDesc {};
/// X3D IndexedTriangleSet and IndexedQuadSet.
struct IndexedTriangleSetDesc : ComposedGeometryDesc {
  std::vector<int32_t> index;
};
struct IndexedQuadSetDesc : ComposedGeometryDesc {
  std::vector<int32_t> index;
};
/// X3D TriangleStripSet and TriangleFanSet (colorPerVertex is ignored, as the standard says).
struct TriangleStripSetDesc : ComposedGeometryDesc {
  std::vector<int32_t> stripCount;
};
struct TriangleFanSetDesc : ComposedGeometryDesc {
  std::vector<int32_t> fanCount;
};
/// X3D IndexedTriangleStripSet and IndexedTriangleFanSet: strips or fans separated by −1.
struct IndexedTriangleStripSetDesc : ComposedGeometryDesc {
  std::vector<int32_t> index;
};
struct IndexedTriangleFanSetDesc : ComposedGeometryDesc {
  std::vector<int32_t> index;
};

/// VRML97 IndexedLineSet.
struct IndexedLineSetDesc {
  std::vector<glm::vec3> coord;
  std::vector<int32_t> coordIndex;
  std::vector<glm::vec4> color;
  std::vector<int32_t> colorIndex;
  bool colorPerVertex = true;
};

/// X3D LineSet: consecutive runs of vertexCount coordinates.
struct LineSetDesc {
  std::vector<glm::vec3> coord;
  std::vector<glm::vec4> color;
  std::vector<int32_t> vertexCount;
};

/// VRML97 PointSet.
struct PointSetDesc {
  std::vector<glm::vec3> coord;
  std::vector<glm::vec4> color;
};

/// X3D Geometry2D nodes, in the local z = 0 plane.
struct Rectangle2DDesc {
  glm::vec2 size{2.0f, 2.0f};
  bool solid = false;
};
struct Disk2DDesc {
  float innerRadius = 0.0f;
  float outerRadius = 1.0f;
  bool solid = false;
};
struct Circle2DDesc {
  float radius = 1.0f;
};
struct Arc2DDesc {
  float endAngle = 1.570796f;
  float radius = 1.0f;
  float startAngle = 0.0f;
};
struct ArcClose2DDesc {
  std::string closureType = "PIE";
  float endAngle = 1.570796f;
  float radius = 1.0f;
  float startAngle = 0.0f;
  bool solid = false;
};
struct Polyline2DDesc {
  std::vector<glm::vec2> lineSegments;
};
struct Polypoint2DDesc {
  std::vector<glm::vec2> point;
};
struct TriangleSet2DDesc {
  std::vector<glm::vec2> vertices;
  bool solid = false;
};

/// Closed primitives with the standard's texture mapping (seams at the back, −Z).
TessellationResult tessellate(const BoxDesc& box);
TessellationResult tessellate(const SphereDesc& sphere, int segments = kDefaultSegments);
TessellationResult tessellate(const ConeDesc& cone, int segments = kDefaultSegments);
TessellationResult tessellate(const CylinderDesc& cylinder, int segments = kDefaultSegments);

/// Polygon sets: triangles with normals (given or generated) and texture coordinates
/// (given or the standard's default), counter-clockwise front faces whatever `ccw` says.
TessellationResult tessellate(const IndexedFaceSetDesc& faces);
TessellationResult tessellate(const ElevationGridDesc& grid);
TessellationResult tessellate(const ExtrusionDesc& extrusion);
TessellationResult tessellate(const TriangleSetDesc& set);
TessellationResult tessellate(const QuadSetDesc& set);
TessellationResult tessellate(const IndexedTriangleSetDesc& set);
TessellationResult tessellate(const IndexedQuadSetDesc& set);
TessellationResult tessellate(const TriangleStripSetDesc& set);
TessellationResult tessellate(const TriangleFanSetDesc& set);
TessellationResult tessellate(const IndexedTriangleStripSetDesc& set);
TessellationResult tessellate(const IndexedTriangleFanSetDesc& set);
TessellationResult tessellate(const TriangleSet2DDesc& set);

/// Lines (Primitive::lines) and points (Primitive::points).
TessellationResult tessellate(const IndexedLineSetDesc& lines);
TessellationResult tessellate(const LineSetDesc& lines);
TessellationResult tessellate(const PointSetDesc& points);
TessellationResult tessellate(const Polyline2DDesc& polyline);
TessellationResult tessellate(const Polypoint2DDesc& points);
TessellationResult tessellate(const Circle2DDesc& circle, int segments = kDefaultSegments);
TessellationResult tessellate(const Arc2DDesc& arc, int segments = kDefaultSegments);

/// Flat 2D shapes facing +z.
TessellationResult tessellate(const Rectangle2DDesc& rectangle);
TessellationResult tessellate(const Disk2DDesc& disk, int segments = kDefaultSegments);
TessellationResult tessellate(const ArcClose2DDesc& arc, int segments = kDefaultSegments);

}  // namespace volscene
