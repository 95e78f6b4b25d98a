#include "viewer/transfer_editor.h"

#include <algorithm>
#include <cmath>

#include "nodes/scene.h"

namespace volscene {

std::vector<float> valueHistogram(const VolumeData& data, glm::vec2 valueRange, int bins,
                                  size_t maxSamples) {
  std::vector<float> counts(static_cast<size_t>(std::max(bins, 1)), 0.0f);
  size_t count = data.voxelCount();
  if (count == 0 || !data.voxels) return counts;
  size_t stride = std::max<size_t>(1, count / std::max<size_t>(maxSamples, 1));
  double span = valueRange.y != valueRange.x ? valueRange.y - valueRange.x : 1.0;
  size_t plane = static_cast<size_t>(data.dims.x) * static_cast<size_t>(data.dims.y);
  for (size_t n = 0; n < count; n += stride) {
    int k = static_cast<int>(n / plane);
    int j = static_cast<int>((n % plane) / static_cast<size_t>(data.dims.x));
    int i = static_cast<int>(n % static_cast<size_t>(data.dims.x));
    double v = (data.value(i, j, k) - valueRange.x) / span;
    double bin = std::floor(v * static_cast<double>(counts.size()));
    counts[static_cast<size_t>(std::clamp(bin, 0.0, static_cast<double>(counts.size() - 1)))] +=
        1.0f;
  }
  return counts;
}

bool moveControlPoint(std::vector<float>& keys, std::vector<float>& opacity, size_t index,
                      float key, float opacityValue) {
  if (index >= keys.size() || index >= opacity.size()) return false;
  float low = index == 0 ? 0.0f : keys[index - 1];
  float high = index + 1 == keys.size() ? 1.0f : keys[index + 1];
  keys[index] = std::clamp(key, low, high);
  opacity[index] = std::clamp(opacityValue, 0.0f, 1.0f);
  return true;
}

namespace {

// The Shape whose Appearance textures with `transfer`, searched from `node` down.
Node* shapeBelow(Node* node, const Node* transfer, int depth) {
  if (!node || depth > 48) return nullptr;
  if (node->type().name == "Shape" && transferFunctionOf(*node) == transfer) return node;
  for (size_t i = 0; i < node->valueCount(); ++i) {
    const FieldValue& value = node->value(i);
    if (const auto* one = std::get_if<Node*>(&value))
      if (Node* found = shapeBelow(*one, transfer, depth + 1)) return found;
    if (const auto* many = std::get_if<std::vector<Node*>>(&value))
      for (Node* child : *many)
        if (Node* found = shapeBelow(child, transfer, depth + 1)) return found;
  }
  return nullptr;
}

}  // namespace

Node* shapeUsing(const Scene& scene, const Node& transfer) {
  for (Node* root : scene.rootNodes)
    if (Node* found = shapeBelow(root, &transfer, 0)) return found;
  return nullptr;
}

Node* transferFunctionOf(Node& node) {
  if (node.type().name == "TransferFunction") return &node;
  if (node.type().name != "Shape") return nullptr;
  Node* const* appearance = node.find<Node*>("appearance");
  if (!appearance || !*appearance) return nullptr;
  Node* const* texture = (*appearance)->find<Node*>("texture");
  if (!texture || !*texture || (*texture)->type().name != "TransferFunction") return nullptr;
  return *texture;
}

}  // namespace volscene
