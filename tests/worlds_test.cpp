// Every example world under worlds/ loads without an error and renders a picture.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "render/world.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> exampleWorlds() {
  std::vector<std::string> out;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(VOLSCENE_BINARY_DIR) / "worlds"))
    if (entry.path().extension() == ".wrl" || entry.path().extension() == ".x3dv")
      out.push_back(entry.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ExampleWorlds, EachLoadsAndRendersWithoutErrors) {
  auto worlds = exampleWorlds();
  ASSERT_GE(worlds.size(), 8u) << "the build copies worlds/ into " << VOLSCENE_BINARY_DIR;
  for (const std::string& path : worlds) {
    SCOPED_TRACE(path);
    auto world = World::load(path);
    ASSERT_TRUE(world->ok()) << world->diagnostics().str();
    RenderSettings settings;
    settings.width = 48;
    settings.height = 36;
    RenderResult result = world->render(settings);
    ASSERT_EQ(result.error, "");
    EXPECT_TRUE(world->ok()) << world->diagnostics().str();
    // Something is drawn: the picture is not one flat colour, and holds no NaN.
    glm::vec4 first = result.image.at(0, 0);
    bool varies = false;
    for (const glm::vec4& p : result.image.pixels) {
      ASSERT_FALSE(std::isnan(p.r) || std::isnan(p.g) || std::isnan(p.b));
      varies = varies || glm::length(glm::vec3(p - first)) > 0.02f;
    }
    EXPECT_TRUE(varies);
  }
}

// The X3D styles world: every style in it is drawn by the GL methods, ray casting and
// slicing alike, so none says it falls back to the transfer function.
TEST(ExampleWorlds, X3dStylesAreDrawnByEveryGlMethod) {
  auto world = World::load((fs::path(VOLSCENE_BINARY_DIR) / "worlds" / "x3d-styles.x3dv").string());
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  for (RenderMethod method :
       {RenderMethod::raycast, RenderMethod::slices3d, RenderMethod::slices2d}) {
    RenderSettings settings;
    settings.width = 48;
    settings.height = 36;
    settings.method = method;
    ASSERT_EQ(world->render(settings).error, "") << renderMethodName(method);
  }
  EXPECT_EQ(world->diagnostics().str().find("does not draw"), std::string::npos)
      << world->diagnostics().str();
}

}  // namespace
}  // namespace volscene
