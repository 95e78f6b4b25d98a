#include "runtime/scene_walk.h"

#include <unordered_set>

#include "runtime/traversal.h"

namespace volscene {
namespace {

class Walker {
public:
  explicit Walker(const std::function<void(const Node&, const Scene&)>& visit) : visit_(visit) {}

  void scene(const Scene& s) {
    if (!scenes_.insert(&s).second) return;
    for (const Node* root : s.rootNodes) node(root, s);
  }

private:
  void node(const Node* n, const Scene& s) {
    if (!n || !nodes_.insert(n).second) return;
    visit_(*n, s);
    for (size_t i = 0; i < n->valueCount(); ++i) {
      const FieldValue& value = n->value(i);
      if (const auto* one = std::get_if<Node*>(&value)) node(*one, s);
      if (const auto* many = std::get_if<std::vector<Node*>>(&value))
        for (const Node* child : *many) node(child, s);
    }
    for (const Node* body : n->protoBody) node(body, s);
    auto loaded = s.inlineScenes.find(n);
    if (loaded != s.inlineScenes.end() && loaded->second) scene(*loaded->second);
  }

  const std::function<void(const Node&, const Scene&)>& visit_;
  std::unordered_set<const Node*> nodes_;
  std::unordered_set<const Scene*> scenes_;
};

}  // namespace

void forEachNode(const Scene& scene, const std::function<void(const Node&, const Scene&)>& visit) {
  Walker(visit).scene(scene);
}

std::vector<VolumeReference> volumeReferences(const Scene& scene) {
  std::vector<VolumeReference> out;
  forEachNode(scene, [&](const Node& node, const Scene& owner) {
    const std::string& type = node.type().name;
    if (type != "Volume" && type != "ImageTexture3D") return;
    if (const auto* urls = node.find<std::vector<std::string>>("url"))
      for (const std::string& url : *urls) out.push_back({&node, url, resolveUrl(owner.url, url)});
  });
  return out;
}

}  // namespace volscene
