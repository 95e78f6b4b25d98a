#pragma once
// The panel's transfer-function editor: the histogram of the volume behind the control
// points, and the arithmetic of dragging a point (kept pure, so it is tested without a
// window).
#include <vector>

#include "nodes/node.h"
#include "runtime/volume_data.h"

namespace volscene {

class Scene;

/// Counts of voxel values in `bins` equal bins over [0,1] after mapping `valueRange` to
/// [0,1] (values outside fall in the end bins); at most about `maxSamples` voxels are read,
/// evenly strided, so a large volume costs no more than a small one.
std::vector<float> valueHistogram(const VolumeData& data, glm::vec2 valueRange, int bins,
                                  size_t maxSamples = size_t{1} << 21);

/// Moves control point `index` to `key` and `opacityValue`: the key stays between its
/// neighbours' (the keys stay ascending) and both stay in [0,1]. False when `index` is not
/// a point of both lists.
bool moveControlPoint(std::vector<float>& keys, std::vector<float>& opacity, size_t index,
                      float key, float opacityValue);

/// The TransferFunction a selected node classifies with: the node itself, or the one of a
/// Shape's Appearance texture; null otherwise.
Node* transferFunctionOf(Node& node);

/// The first Shape (in file order, through every node field) whose Appearance textures
/// with `transfer`; null when none does.
Node* shapeUsing(const Scene& scene, const Node& transfer);

}  // namespace volscene
