// The viewer's Dear ImGui panel: the selected node alone, the rendering and navigation
// switches, frame times, memory, the node tree and the selected node's fields.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "viewer/transfer_editor.h"
#include "viewer/viewer_impl.h"

namespace volscene {
namespace {

constexpr std::pair<const char*, GlMethod> methods[] = {{"raycast", GlMethod::raycast},
                                                        {"slices3d", GlMethod::slices3d},
                                                        {"slices2d", GlMethod::slices2d}};

// Deep enough for any real world; a Script's field can make a cycle.
constexpr int maxTreeDepth = 48;

std::string labelOf(const Node& node) {
  return node.name().empty() ? node.type().name : node.name() + "  (" + node.type().name + ")";
}

// Resident memory of the process, from /proc.
double residentMegabytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096.0 / (1024.0 * 1024.0);
}

void nodeTree(Viewer::Impl& viewer, Node* node, int depth, int& id) {
  if (!node) return;
  std::vector<Node*> children;
  for (size_t i = 0; i < node->type().fields.size(); ++i) {
    const FieldValue& value = node->value(i);
    if (const auto* one = std::get_if<Node*>(&value); one && *one) children.push_back(*one);
    if (const auto* many = std::get_if<std::vector<Node*>>(&value))
      for (Node* child : *many)
        if (child) children.push_back(child);
  }
  ImGuiTreeNodeFlags flags = ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_SpanAvailWidth;
  if (children.empty() || depth >= maxTreeDepth) flags |= ImGuiTreeNodeFlags_Leaf;
  if (viewer.selected == node) flags |= ImGuiTreeNodeFlags_Selected;
  ImGui::PushID(id++);
  bool open = ImGui::TreeNodeEx(labelOf(*node).c_str(), flags);
  if (ImGui::IsItemClicked() && !ImGui::IsItemToggledOpen()) viewer.select(node);
  if (open) {
    if (depth < maxTreeDepth)
      for (Node* child : children) nodeTree(viewer, child, depth + 1, id);
    ImGui::TreePop();
  }
  ImGui::PopID();
}

// One field: a widget that edits a copy, sent through the event runtime when it changes.
void fieldEditor(Viewer::Impl& viewer, Node& node, size_t index) {
  const FieldDecl& decl = node.type().fields[index];
  if (decl.access == FieldAccess::eventIn) return;
  const FieldValue& value = node.value(index);
  bool editable = decl.access == FieldAccess::exposedField;
  const char* name = decl.name.c_str();
  ImGui::PushID(static_cast<int>(index));
  if (!editable) ImGui::BeginDisabled();
  FieldValue edited = value;
  bool changed = false;
  switch (decl.type) {
    case FieldType::SFBool:
      changed = ImGui::Checkbox(name, &std::get<bool>(edited));
      break;
    case FieldType::SFInt32:
      changed = ImGui::DragInt(name, &std::get<int32_t>(edited));
      break;
    case FieldType::SFFloat:
      changed = ImGui::DragFloat(name, &std::get<float>(edited), 0.01f);
      break;
    case FieldType::SFDouble:
    case FieldType::SFTime:
      changed = ImGui::InputDouble(name, &std::get<double>(edited));
      break;
    case FieldType::SFVec2f:
      changed = ImGui::DragFloat2(name, &std::get<glm::vec2>(edited).x, 0.01f);
      break;
    case FieldType::SFVec3f:
      changed = ImGui::DragFloat3(name, &std::get<glm::vec3>(edited).x, 0.01f);
      break;
    case FieldType::SFVec4f:
      changed = ImGui::DragFloat4(name, &std::get<glm::vec4>(edited).x, 0.01f);
      break;
    case FieldType::SFColor:
      changed = ImGui::ColorEdit3(name, &std::get<glm::vec3>(edited).x);
      break;
    case FieldType::SFColorRGBA:
      changed = ImGui::ColorEdit4(name, &std::get<glm::vec4>(edited).x);
      break;
    case FieldType::SFRotation: {
      Rotation& r = std::get<Rotation>(edited);
      glm::vec4 axisAngle(r.axis, r.angle);
      if (ImGui::DragFloat4(name, &axisAngle.x, 0.01f)) {
        changed = glm::length(glm::vec3(axisAngle)) > 0.0f;
        r = {glm::normalize(glm::vec3(axisAngle)), axisAngle.w};
      }
      break;
    }
    case FieldType::SFString: {
      std::string& text = std::get<std::string>(edited);
      char buffer[512] = {};
      std::snprintf(buffer, sizeof buffer, "%s", text.c_str());
      if (ImGui::InputText(name, buffer, sizeof buffer, ImGuiInputTextFlags_EnterReturnsTrue)) {
        text = buffer;
        changed = true;
      }
      break;
    }
    case FieldType::SFNode: {
      const Node* child = std::get<Node*>(value);
      ImGui::Text("%s: %s", name, child ? labelOf(*child).c_str() : "NULL");
      break;
    }
    case FieldType::MFNode: {
      const auto& children = std::get<std::vector<Node*>>(value);
      if (ImGui::TreeNode(name, "%s [%zu]", name, children.size())) {
        for (const Node* child : children)
          ImGui::BulletText("%s", child ? labelOf(*child).c_str() : "NULL");
        ImGui::TreePop();
      }
      break;
    }
    default:
      ImGui::Text("%s: %s", name, std::string(fieldTypeName(decl.type)).c_str());
      break;
  }
  if (!editable) ImGui::EndDisabled();
  if (changed) viewer.edit(node, decl.name, edited);
  ImGui::PopID();
}

// Control points over the histogram: drag one to move its key and opacity; the colour of
// the chosen one is edited below. Every change goes through the event runtime.
void transferSection(Viewer::Impl& viewer) {
  Node& node = *viewer.transferNode;
  auto keys = valueOr(node, "key", std::vector<float>{});
  auto opacity = valueOr(node, "opacity", std::vector<float>{});
  auto colors = valueOr(node, "color", std::vector<glm::vec3>{});
  ImVec2 origin = ImGui::GetCursorScreenPos();
  ImVec2 size(std::max(ImGui::GetContentRegionAvail().x, 64.0f), 120.0f);
  ImGui::InvisibleButton("##transfer", size);
  bool active = ImGui::IsItemActive();
  ImDrawList& draw = *ImGui::GetWindowDrawList();
  draw.AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y),
                     IM_COL32(20, 20, 24, 255));
  auto at = [&](float key, float value) {
    return ImVec2(origin.x + key * size.x, origin.y + (1.0f - value) * size.y);
  };
  // Log counts, so both the background's peak and the material's are visible.
  const auto& bins = viewer.histogram;
  float top = 0.0f;
  for (float count : bins) top = std::max(top, std::log1p(count));
  for (size_t b = 0; b < bins.size() && top > 0.0f; ++b) {
    float x0 = static_cast<float>(b) / static_cast<float>(bins.size());
    float x1 = static_cast<float>(b + 1) / static_cast<float>(bins.size());
    draw.AddRectFilled(at(x0, std::log1p(bins[b]) / top), at(x1, 0.0f), IM_COL32(90, 90, 100, 255));
  }
  size_t points = std::min(keys.size(), opacity.size());
  for (size_t i = 0; i + 1 < points; ++i)
    draw.AddLine(at(keys[i], opacity[i]), at(keys[i + 1], opacity[i + 1]),
                 IM_COL32(255, 255, 255, 255), 2.0f);
  ImVec2 mouse = ImGui::GetIO().MousePos;
  if (ImGui::IsItemClicked()) {
    viewer.activePoint = -1;
    for (size_t i = 0; i < points; ++i) {
      ImVec2 p = at(keys[i], opacity[i]);
      if (std::abs(p.x - mouse.x) < 7.0f && std::abs(p.y - mouse.y) < 7.0f)
        viewer.activePoint = static_cast<int>(i);
    }
  }
  for (size_t i = 0; i < points; ++i) {
    glm::vec3 c = i < colors.size() ? colors[i] : glm::vec3(1.0f);
    draw.AddCircleFilled(at(keys[i], opacity[i]), 5.0f,
                         ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, 1.0f)));
    if (static_cast<int>(i) == viewer.activePoint)
      draw.AddCircle(at(keys[i], opacity[i]), 7.0f, IM_COL32(255, 220, 0, 255), 0, 2.0f);
  }
  int chosen = viewer.activePoint;
  if (active && chosen >= 0 && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
    float key = (mouse.x - origin.x) / size.x;
    float value = 1.0f - (mouse.y - origin.y) / size.y;
    if (moveControlPoint(keys, opacity, static_cast<size_t>(chosen), key, value)) {
      viewer.edit(node, "key", keys);
      viewer.edit(node, "opacity", opacity);
    }
  }
  if (chosen >= 0 && static_cast<size_t>(chosen) < colors.size()) {
    glm::vec3 c = colors[static_cast<size_t>(chosen)];
    ImGui::Text("point %d: key %.3f opacity %.3f", chosen, keys[static_cast<size_t>(chosen)],
                opacity[static_cast<size_t>(chosen)]);
    if (ImGui::ColorEdit3("colour", &c.x)) {
      colors[static_cast<size_t>(chosen)] = c;
      viewer.edit(node, "color", colors);
    }
  } else {
    ImGui::TextDisabled("click a point to choose it; drag to move it");
  }
}

void renderingSection(Viewer::Impl& viewer) {
  GlRenderOptions& render = viewer.options.render;
  int current = 0;
  for (int i = 0; i < 3; ++i)
    if (methods[i].second == render.method) current = i;
  if (ImGui::Combo(
          "method", &current,
          [](void*, int i, const char** out) {
            *out = methods[i].first;
            return true;
          },
          nullptr, 3))
    render.method = methods[current].second;
  ImGui::SliderFloat("step", &render.step, 0.25f, 4.0f, "%.2f voxels");
  ImGui::Checkbox("pre-integrated", &render.preIntegrated);
  ImGui::SliderFloat("coarser while moving", &viewer.options.interactionCoarsening, 1.0f, 8.0f,
                     "x%.1f");
  Navigator& nav = viewer.navigator;
  std::vector<NavigationType> modes = selectableModes(nav.info());
  if (ImGui::BeginCombo("navigation", std::string(navigationTypeName(nav.mode())).c_str())) {
    for (NavigationType mode : modes)
      if (ImGui::Selectable(std::string(navigationTypeName(mode)).c_str(), mode == nav.mode()))
        nav.setMode(mode);
    ImGui::EndCombo();
  }
  bool headlight = nav.headlight();
  if (ImGui::Checkbox("headlight", &headlight)) nav.toggleHeadlight();
  const Node* bound = viewer.boundViewpoint;
  std::string boundName = "(default)";
  for (const ViewpointInfo& v : viewer.viewpoints)
    if (v.node == bound) boundName = v.description.empty() ? v.name : v.description;
  if (ImGui::BeginCombo("viewpoint", boundName.c_str())) {
    for (size_t i = 0; i < viewer.viewpoints.size(); ++i) {
      const ViewpointInfo& v = viewer.viewpoints[i];
      std::string label =
          std::to_string(i) + ": " + (v.description.empty() ? v.name : v.description);
      if (ImGui::Selectable(label.c_str(), v.node == bound))
        viewer.bindViewpoint(static_cast<int>(i));
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  if (ImGui::Button("reset")) viewer.resetNavigation();
}

void timingSection(Viewer::Impl& viewer) {
  const auto& times = viewer.frameTimes;
  if (times.empty()) return;
  std::vector<float> ms;
  for (const auto& t : times) ms.push_back(t.ms);
  float top = *std::max_element(ms.begin(), ms.end());
  const auto& last = times.back();
  char overlay[96];
  std::snprintf(overlay, sizeof overlay, "last %.1f ms (%s)", last.ms,
                last.interacting ? "interacting" : "full quality");
  ImGui::PlotLines("##frames", ms.data(), static_cast<int>(ms.size()), 0, overlay, 0.0f, top * 1.1f,
                   ImVec2(-1.0f, 60.0f));
  // Which draws were interaction frames: the coarse ones, then the full-quality one.
  std::vector<float> coarse;
  for (const auto& t : times) coarse.push_back(t.interacting ? 1.0f : 0.0f);
  ImGui::PlotHistogram("##coarse", coarse.data(), static_cast<int>(coarse.size()), 0,
                       "interaction frames", 0.0f, 1.0f, ImVec2(-1.0f, 16.0f));
}

void memorySection(Viewer::Impl& viewer) {
  const GlStats& stats = viewer.renderer->stats();
  ImGui::Text("resident %.0f MB", residentMegabytes());
  ImGui::Text("GL uploads: %llu meshes, %llu textures, %llu volumes, %llu transfers",
              static_cast<unsigned long long>(stats.meshUploads),
              static_cast<unsigned long long>(stats.textureUploads),
              static_cast<unsigned long long>(stats.volumeUploads),
              static_cast<unsigned long long>(stats.transferUploads));
  ImGui::Text("fragments %llu of %llu (%.0f MB pool)",
              static_cast<unsigned long long>(stats.fragments),
              static_cast<unsigned long long>(stats.fragmentCapacity),
              static_cast<double>(stats.fragmentCapacity) * 16.0 / (1024.0 * 1024.0));
  ImGui::Text("GL held %.1f MB (cache %.1f MB), resident pages %.1f MB",
              static_cast<double>(stats.gpuBytesHeld) / (1024.0 * 1024.0),
              static_cast<double>(stats.cacheBytes) / (1024.0 * 1024.0),
              static_cast<double>(stats.residentPageBytes) / (1024.0 * 1024.0));
  ImGui::Text("volume files read: %zu", viewer.world.volumeReads());
  ImGui::Text("surfaces %zu, volumes %zu", viewer.sceneList.surfaces.size(),
              viewer.sceneList.volumes.size());
}

}  // namespace

void drawPanel(Viewer::Impl& viewer) {
  ImGui::SetNextWindowPos(
      ImVec2(static_cast<float>(viewer.windowSize.x - viewer.panelWidth), 0.0f));
  ImGui::SetNextWindowSize(
      ImVec2(static_cast<float>(viewer.panelWidth), static_cast<float>(viewer.windowSize.y)));
  ImGui::Begin("volscene", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  if (viewer.selected && viewer.nodeTexture != 0) {
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(viewer.nodeTexture)),
                 ImVec2(static_cast<float>(viewer.nodeSide), static_cast<float>(viewer.nodeSide)),
                 ImVec2(0, 1), ImVec2(1, 0));
    ImGui::Text("%s: %zu surfaces, %zu volumes", labelOf(*viewer.shown).c_str(),
                viewer.nodeSurfaces, viewer.nodeVolumes);
  } else {
    ImGui::TextDisabled("select a node in the tree to see it alone");
  }
  if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen))
    renderingSection(viewer);
  if (ImGui::CollapsingHeader("Frame time", ImGuiTreeNodeFlags_DefaultOpen)) timingSection(viewer);
  if (ImGui::CollapsingHeader("Memory")) memorySection(viewer);
  if (ImGui::CollapsingHeader("Nodes", ImGuiTreeNodeFlags_DefaultOpen)) {
    int id = 0;
    for (Node* node : viewer.world.scene().rootNodes) nodeTree(viewer, node, 0, id);
  }
  if (viewer.transferNode &&
      ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen))
    transferSection(viewer);
  if (viewer.selected && ImGui::CollapsingHeader("Fields", ImGuiTreeNodeFlags_DefaultOpen))
    for (size_t i = 0; i < viewer.selected->type().fields.size(); ++i)
      fieldEditor(viewer, *viewer.selected, i);
  ImGui::End();
}

}  // namespace volscene
