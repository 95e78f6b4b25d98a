#include "runtime/geometry_nodes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <unordered_map>

#include "runtime/tessellate.h"
#include "runtime/text.h"

namespace volscene {
namespace {

// Copies field `name` into `out` when the node has it with that representation; the
// description keeps the standard's default otherwise.
template <class T>
void read(const Node& node, std::string_view name, T& out) {
  if (const T* value = node.find<T>(name)) out = *value;
}

const Node* child(const Node& node, std::string_view name) {
  const Node* const* value = node.find<Node*>(name);
  return value ? renderedNode(*value) : nullptr;
}

std::vector<glm::vec3> pointsOf(const Node* coordinate) {
  if (!coordinate) return {};
  if (const auto* points = coordinate->find<std::vector<glm::vec3>>("point")) return *points;
  if (const auto* points = coordinate->find<std::vector<glm::dvec3>>("point"))  // CoordinateDouble
    return std::vector<glm::vec3>(points->begin(), points->end());
  return {};
}

std::vector<glm::vec4> colorsOf(const Node* color) {
  if (!color) return {};
  if (const auto* rgba = color->find<std::vector<glm::vec4>>("color")) return *rgba;
  std::vector<glm::vec4> out;
  if (const auto* rgb = color->find<std::vector<glm::vec3>>("color"))
    for (const glm::vec3& c : *rgb) out.emplace_back(c, 1.0f);
  return out;
}

std::vector<glm::vec3> normalsOf(const Node* normal) {
  std::vector<glm::vec3> out;
  if (normal) read(*normal, "vector", out);
  return out;
}

std::vector<glm::vec2> texCoordsOf(const Node* texCoord) {
  std::vector<glm::vec2> out;
  // MultiTexture draws one coordinate set: the first.
  if (texCoord && texCoord->type().name == "MultiTextureCoordinate") {
    const auto* sets = texCoord->find<std::vector<Node*>>("texCoord");
    texCoord = sets && !sets->empty() ? renderedNode(sets->front()) : nullptr;
  }
  if (texCoord) read(*texCoord, "point", out);
  return out;
}

// The attribute nodes every polygon and line set shares.
template <class Desc>
void readAttributes(const Node& node, Desc& desc) {
  desc.coord = pointsOf(child(node, "coord"));
  desc.color = colorsOf(child(node, "color"));
  if constexpr (requires { desc.normal; }) desc.normal = normalsOf(child(node, "normal"));
  if constexpr (requires { desc.texCoord; }) desc.texCoord = texCoordsOf(child(node, "texCoord"));
  if constexpr (requires { desc.colorPerVertex; })
    read(node, "colorPerVertex", desc.colorPerVertex);
  if constexpr (requires { desc.normalPerVertex; })
    read(node, "normalPerVertex", desc.normalPerVertex);
  if constexpr (requires { desc.ccw; }) read(node, "ccw", desc.ccw);
  if constexpr (requires { desc.solid; }) read(node, "solid", desc.solid);
}

template <class Desc>
TessellationResult composed(const Node& node, std::string_view indexField = {},
                            std::string_view countField = {}) {
  Desc desc;
  readAttributes(node, desc);
  if constexpr (requires { desc.index; }) read(node, indexField, desc.index);
  if constexpr (requires { desc.stripCount; }) read(node, countField, desc.stripCount);
  if constexpr (requires { desc.fanCount; }) read(node, countField, desc.fanCount);
  return tessellate(desc);
}

using Tessellator = std::function<TessellationResult(const Node&)>;

const std::unordered_map<std::string_view, Tessellator>& tessellators() {
  static const std::unordered_map<std::string_view, Tessellator> table = {
      {"Box",
       [](const Node& n) {
         BoxDesc d;
         read(n, "size", d.size);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"Sphere",
       [](const Node& n) {
         SphereDesc d;
         read(n, "radius", d.radius);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"Cone",
       [](const Node& n) {
         ConeDesc d;
         read(n, "bottomRadius", d.bottomRadius);
         read(n, "height", d.height);
         read(n, "side", d.side);
         read(n, "bottom", d.bottom);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"Cylinder",
       [](const Node& n) {
         CylinderDesc d;
         read(n, "radius", d.radius);
         read(n, "height", d.height);
         read(n, "side", d.side);
         read(n, "top", d.top);
         read(n, "bottom", d.bottom);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"IndexedFaceSet",
       [](const Node& n) {
         IndexedFaceSetDesc d;
         readAttributes(n, d);
         read(n, "coordIndex", d.coordIndex);
         read(n, "colorIndex", d.colorIndex);
         read(n, "normalIndex", d.normalIndex);
         read(n, "texCoordIndex", d.texCoordIndex);
         read(n, "convex", d.convex);
         read(n, "creaseAngle", d.creaseAngle);
         return tessellate(d);
       }},
      {"ElevationGrid",
       [](const Node& n) {
         ElevationGridDesc d;
         d.color = colorsOf(child(n, "color"));
         d.normal = normalsOf(child(n, "normal"));
         d.texCoord = texCoordsOf(child(n, "texCoord"));
         read(n, "colorPerVertex", d.colorPerVertex);
         read(n, "normalPerVertex", d.normalPerVertex);
         read(n, "height", d.height);
         read(n, "ccw", d.ccw);
         read(n, "creaseAngle", d.creaseAngle);
         read(n, "solid", d.solid);
         read(n, "xDimension", d.xDimension);
         read(n, "xSpacing", d.xSpacing);
         read(n, "zDimension", d.zDimension);
         read(n, "zSpacing", d.zSpacing);
         return tessellate(d);
       }},
      {"Extrusion",
       [](const Node& n) {
         ExtrusionDesc d;
         read(n, "beginCap", d.beginCap);
         read(n, "ccw", d.ccw);
         read(n, "convex", d.convex);
         read(n, "creaseAngle", d.creaseAngle);
         read(n, "crossSection", d.crossSection);
         read(n, "endCap", d.endCap);
         read(n, "orientation", d.orientation);
         read(n, "scale", d.scale);
         read(n, "solid", d.solid);
         read(n, "spine", d.spine);
         return tessellate(d);
       }},
      {"TriangleSet", [](const Node& n) { return composed<TriangleSetDesc>(n); }},
      {"QuadSet", [](const Node& n) { return composed<QuadSetDesc>(n); }},
      {"IndexedTriangleSet",
       [](const Node& n) { return composed<IndexedTriangleSetDesc>(n, "index"); }},
      {"IndexedQuadSet", [](const Node& n) { return composed<IndexedQuadSetDesc>(n, "index"); }},
      {"TriangleStripSet",
       [](const Node& n) { return composed<TriangleStripSetDesc>(n, {}, "stripCount"); }},
      {"TriangleFanSet",
       [](const Node& n) { return composed<TriangleFanSetDesc>(n, {}, "fanCount"); }},
      {"IndexedTriangleStripSet",
       [](const Node& n) { return composed<IndexedTriangleStripSetDesc>(n, "index"); }},
      {"IndexedTriangleFanSet",
       [](const Node& n) { return composed<IndexedTriangleFanSetDesc>(n, "index"); }},
      {"IndexedLineSet",
       [](const Node& n) {
         IndexedLineSetDesc d;
         readAttributes(n, d);
         read(n, "coordIndex", d.coordIndex);
         read(n, "colorIndex", d.colorIndex);
         return tessellate(d);
       }},
      {"LineSet",
       [](const Node& n) {
         LineSetDesc d;
         readAttributes(n, d);
         read(n, "vertexCount", d.vertexCount);
         return tessellate(d);
       }},
      {"PointSet",
       [](const Node& n) {
         PointSetDesc d;
         readAttributes(n, d);
         return tessellate(d);
       }},
      {"Text",
       [](const Node& n) {
         TextDesc d;
         read(n, "string", d.string);
         read(n, "length", d.length);
         read(n, "maxExtent", d.maxExtent);
         read(n, "solid", d.solid);
         if (const Node* style = child(n, "fontStyle")) {
           FontStyleDesc& f = d.fontStyle;
           read(*style, "family", f.family);
           read(*style, "horizontal", f.horizontal);
           read(*style, "justify", f.justify);
           read(*style, "language", f.language);
           read(*style, "leftToRight", f.leftToRight);
           read(*style, "size", f.size);
           read(*style, "spacing", f.spacing);
           read(*style, "style", f.style);
           read(*style, "topToBottom", f.topToBottom);
         }
         return tessellate(d);
       }},
      {"Rectangle2D",
       [](const Node& n) {
         Rectangle2DDesc d;
         read(n, "size", d.size);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"Disk2D",
       [](const Node& n) {
         Disk2DDesc d;
         read(n, "innerRadius", d.innerRadius);
         read(n, "outerRadius", d.outerRadius);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"Circle2D",
       [](const Node& n) {
         Circle2DDesc d;
         read(n, "radius", d.radius);
         return tessellate(d);
       }},
      {"Arc2D",
       [](const Node& n) {
         Arc2DDesc d;
         read(n, "endAngle", d.endAngle);
         read(n, "radius", d.radius);
         read(n, "startAngle", d.startAngle);
         return tessellate(d);
       }},
      {"ArcClose2D",
       [](const Node& n) {
         ArcClose2DDesc d;
         read(n, "closureType", d.closureType);
         read(n, "endAngle", d.endAngle);
         read(n, "radius", d.radius);
         read(n, "startAngle", d.startAngle);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
      {"Polyline2D",
       [](const Node& n) {
         Polyline2DDesc d;
         read(n, "lineSegments", d.lineSegments);
         return tessellate(d);
       }},
      {"Polypoint2D",
       [](const Node& n) {
         Polypoint2DDesc d;
         read(n, "point", d.point);
         return tessellate(d);
       }},
      {"TriangleSet2D",
       [](const Node& n) {
         TriangleSet2DDesc d;
         read(n, "vertices", d.vertices);
         read(n, "solid", d.solid);
         return tessellate(d);
       }},
  };
  return table;
}

}  // namespace

std::shared_ptr<const Mesh> tessellateNode(const Node& geometry, const Scene&,
                                           Diagnostics& diagnostics) {
  const auto& table = tessellators();
  auto it = table.find(geometry.type().name);
  if (it == table.end()) {
    diagnostics.warnOnce("unrendered-" + geometry.type().name, geometry.location(),
                         geometry.type().name + " is parsed but not rendered");
    return nullptr;
  }
  TessellationResult result = it->second(geometry);
  for (const std::string& warning : result.warnings)
    diagnostics.warning(geometry.location(), geometry.type().name + ": " + warning);
  if (result.mesh.indices.empty()) return nullptr;
  return std::make_shared<const Mesh>(std::move(result.mesh));
}

std::optional<ClipShape> clipShapeOf(const Node& geometry, const glm::mat4& shapeToWorld,
                                     const Scene& scene, Diagnostics& diagnostics) {
  ClipShape shape;
  shape.worldToShape = glm::inverse(shapeToWorld);
  const std::string& type = geometry.type().name;
  if (type == "Box") {
    shape.kind = ClipShape::Kind::box;
    read(geometry, "size", shape.size);
  } else if (type == "Sphere") {
    shape.kind = ClipShape::Kind::sphere;
    read(geometry, "radius", shape.radius);
  } else if (type == "Cylinder") {
    shape.kind = ClipShape::Kind::cylinder;
    read(geometry, "radius", shape.radius);
    read(geometry, "height", shape.height);
  } else if (type == "Cone") {
    shape.kind = ClipShape::Kind::cone;
    read(geometry, "bottomRadius", shape.radius);
    read(geometry, "height", shape.height);
  } else if (type == "IndexedFaceSet" || type == "IndexedTriangleSet" || type == "TriangleSet") {
    shape.kind = ClipShape::Kind::mesh;
    shape.mesh = tessellateNode(geometry, scene, diagnostics);
    if (!shape.mesh) return std::nullopt;
  } else {
    diagnostics.warnOnce("clip-geometry-" + type, geometry.location(),
                         "Clip: " + type + " cannot be clip geometry; it is ignored");
    return std::nullopt;
  }
  return shape;
}

std::shared_ptr<TextureImage> textureFromPixels(const PixelImage& image) {
  if (image.width <= 0 || image.height <= 0 || image.components < 1 || image.components > 4 ||
      image.pixels.size() < static_cast<size_t>(image.width) * static_cast<size_t>(image.height))
    return nullptr;
  auto texture = std::make_shared<TextureImage>();
  texture->width = image.width;
  texture->height = image.height;
  texture->components = image.components;
  texture->texels.reserve(image.pixels.size());
  for (size_t i = 0; i < static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
       ++i) {
    uint32_t p = image.pixels[i];
    auto byte = [p](int shift) { return static_cast<float>((p >> shift) & 0xffu) / 255.0f; };
    switch (image.components) {
      case 1:
        texture->texels.emplace_back(byte(0), byte(0), byte(0), 1.0f);
        break;
      case 2:
        texture->texels.emplace_back(byte(8), byte(8), byte(8), byte(0));
        break;
      case 3:
        texture->texels.emplace_back(byte(16), byte(8), byte(0), 1.0f);
        break;
      default:
        texture->texels.emplace_back(byte(24), byte(16), byte(8), byte(0));
        break;
    }
  }
  return texture;
}

namespace {

std::shared_ptr<VolumeData> uint8Volume(glm::ivec3 dims, std::vector<std::byte> bytes) {
  auto volume = std::make_shared<VolumeData>();
  volume->dims = dims;
  volume->type = VoxelType::uint8;
  volume->format = "X3D texture";
  uint8_t lo = 255, hi = 0;
  for (std::byte b : bytes) {
    lo = std::min(lo, static_cast<uint8_t>(b));
    hi = std::max(hi, static_cast<uint8_t>(b));
  }
  volume->valueRange = {lo, hi};
  volume->voxels = makeOwnedVoxels(std::move(bytes));
  return volume;
}

}  // namespace

std::shared_ptr<VolumeData> volumeFromPixels3d(const std::vector<int32_t>& image) {
  if (image.size() < 4) return nullptr;
  const int components = image[0];
  const glm::ivec3 dims(image[1], image[2], image[3]);
  if (components < 1 || components > 4 || glm::any(glm::lessThan(dims, glm::ivec3(1))))
    return nullptr;
  const uint64_t count = uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z);
  if (image.size() - 4 < count) return nullptr;  // never more voxels than values present
  std::vector<std::byte> bytes(count);
  const int shift = 8 * (components - 1);  // the first component is the most significant
  for (uint64_t i = 0; i < count; ++i)
    bytes[i] = static_cast<std::byte>((static_cast<uint32_t>(image[4 + i]) >> shift) & 0xffu);
  return uint8Volume(dims, std::move(bytes));
}

std::shared_ptr<VolumeData> volumeFromSlices(
    const std::vector<std::shared_ptr<const TextureImage>>& slices) {
  if (slices.empty() || !slices[0]) return nullptr;
  const glm::ivec3 dims(slices[0]->width, slices[0]->height, static_cast<int>(slices.size()));
  if (dims.x <= 0 || dims.y <= 0) return nullptr;
  std::vector<std::byte> bytes;
  bytes.reserve(static_cast<size_t>(dims.x) * static_cast<size_t>(dims.y) * slices.size());
  for (const auto& slice : slices) {
    if (!slice || slice->width != dims.x || slice->height != dims.y) return nullptr;
    for (const glm::vec4& t : slice->texels) {
      float luminance = glm::dot(glm::vec3(t), glm::vec3(0.2126f, 0.7152f, 0.0722f));
      bytes.push_back(
          static_cast<std::byte>(std::lround(255.0f * std::clamp(luminance, 0.0f, 1.0f))));
    }
  }
  return uint8Volume(dims, std::move(bytes));
}

}  // namespace volscene
