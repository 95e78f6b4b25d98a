#include "tools/cli.h"

#include <algorithm>
#include <cstdio>

#include "runtime/traversal.h"
#include "tools/args.h"

namespace volscene {

int usageError(const CLI::App& command, const std::string& message) {
  std::fprintf(stderr, "volscene %s: %s\nRun with --help for more information.\n",
               command.get_name().c_str(), message.c_str());
  return 2;
}

CLI::Option* addSizeOption(CLI::App& command, int& width, int& height) {
  auto set = [&width, &height](const std::string& text) {
    if (!parseSize(text, width, height))
      throw CLI::ValidationError("--size",
                                 "wants WxH with each side 1..16384, got \"" + text + "\"");
  };
  return command.add_option_function<std::string>("--size", set, "image size")
      ->type_name("WxH")
      ->default_str(std::to_string(width) + "x" + std::to_string(height));
}

CLI::Option* addMethodOption(CLI::App& command, RenderMethod& method,
                             const std::vector<RenderMethod>& allowed) {
  std::string names;
  for (RenderMethod m : allowed)
    names += (names.empty() ? "" : " ") + std::string(renderMethodName(m));
  auto set = [&method, allowed, names](const std::string& text) {
    auto chosen = renderMethodFromName(text);
    if (!chosen || std::find(allowed.begin(), allowed.end(), *chosen) == allowed.end())
      throw CLI::ValidationError("--method", "\"" + text + "\" is not one of: " + names);
    method = *chosen;
  };
  return command.add_option_function<std::string>("--method", set, "rendering method: " + names)
      ->type_name("M")
      ->default_str(std::string(renderMethodName(method)));
}

CLI::Option* addStepOption(CLI::App& command, float& step) {
  return command.add_option("--step", step, "sample step, in units of the smallest voxel spacing")
      ->type_name("S")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

std::string unknownViewpoint(const World& world, const std::string& worldPath,
                             const std::string& nameOrIndex) {
  if (nameOrIndex.empty()) return {};
  std::vector<ViewpointInfo> viewpoints = listViewpoints(world.scene());
  if (findViewpoint(viewpoints, nameOrIndex)) return {};
  std::string message = worldPath + " has no Viewpoint \"" + nameOrIndex + "\"";
  if (viewpoints.empty()) return message + "; it has no viewpoints";
  message += "; its viewpoints are:";
  for (size_t i = 0; i < viewpoints.size(); ++i) {
    const ViewpointInfo& v = viewpoints[i];
    message += " " + std::to_string(i);
    if (!v.name.empty()) message += " " + v.name;
    if (!v.description.empty()) message += " \"" + v.description + "\"";
    if (i + 1 < viewpoints.size()) message += ",";
  }
  return message;
}

}  // namespace volscene
