#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nodes/scene.h"

namespace volscene {

/// Calls `visit` once for every node reachable from the scene's roots: through every
/// SFNode/MFNode field, PROTO instance bodies and loaded Inlines, in file order.
void forEachNode(const Scene& scene, const std::function<void(const Node&, const Scene&)>& visit);

/// A volume file a world names: a Volume or ImageTexture3D url, resolved.
struct VolumeReference {
  const Node* node = nullptr;
  std::string url;
  /// The absolute path, empty for urls that are not local files.
  std::string path;
};

/// Every volume url the world names, in file order, each node's urls in turn.
std::vector<VolumeReference> volumeReferences(const Scene& scene);

}  // namespace volscene
