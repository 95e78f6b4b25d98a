// Which names sendEvent and readField see: the world's DEF names, X3D IMPORTed names, and
// nodes an Inline's world EXPORTs (Inline.exported, nested); other names inside an Inline
// are out of scope and give a clear error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

class EventsNamesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    write("deepest.x3dv", R"(#X3D V3.3 utf8
PROFILE Immersive
DEF Bulb PointLight {}
EXPORT Bulb AS Light)");
    write("part.x3dv", R"(#X3D V3.3 utf8
PROFILE Immersive
DEF Arm Transform {}
DEF Hidden Transform {}
DEF Deeper Inline { url "deepest.x3dv" }
EXPORT Arm
EXPORT Deeper AS Lamp)");
    write("world.x3dv", R"(#X3D V3.3 utf8
PROFILE Immersive
DEF Part Inline { url "part.x3dv" }
DEF Plain Transform {}
DEF Driver Transform {}
IMPORT Part.Arm AS Elbow
ROUTE Driver.translation_changed TO Elbow.set_translation)");
    world_ = World::load((dir_ / "world.x3dv").string());
    ASSERT_TRUE(world_->ok()) << world_->diagnostics().str();
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  glm::vec3 translation(std::string_view name) {
    FieldRead r = world_->readField(name, "translation");
    EXPECT_TRUE(r.ok()) << r.error;
    return r.ok() ? std::get<glm::vec3>(r.value) : glm::vec3(-99.0f);
  }

  TestDir dir_;
  std::unique_ptr<World> world_;
};

TEST_F(EventsNamesTest, ImportedNamesAndExportPathsReachTheInlinesNodes) {
  // The IMPORTed name, its ROUTE, and the Inline's EXPORT name are one node.
  ASSERT_EQ(world_->sendEvent("Driver", "set_translation", glm::vec3(1, 2, 3)), "");
  EXPECT_EQ(translation("Elbow"), glm::vec3(1, 2, 3));
  EXPECT_EQ(translation("Part.Arm"), glm::vec3(1, 2, 3));
  ASSERT_EQ(world_->sendEvent("Part.Arm", "set_translation", glm::vec3(4, 5, 6)), "");
  EXPECT_EQ(translation("Elbow"), glm::vec3(4, 5, 6));
  // An exported Inline leads on to what its own world exports.
  ASSERT_EQ(world_->sendEvent("Part.Lamp.Light", "set_on", false), "");
  FieldRead on = world_->readField("Part.Lamp.Light", "on");
  ASSERT_TRUE(on.ok()) << on.error;
  EXPECT_EQ(std::get<bool>(on.value), false);
}

TEST_F(EventsNamesTest, NamesOutOfScopeAreClearErrors) {
  EXPECT_EQ(world_->sendEvent("Hidden", "set_translation", glm::vec3(0)),
            "no node is DEF'd as \"Hidden\" here; Inline \"Part\"'s world DEFs one, seen outside "
            "it only through an EXPORT (as \"Part.<exported name>\") or an IMPORT");
  EXPECT_EQ(world_->readField("Part.Hidden", "translation").error,
            "Inline \"Part\" EXPORTs no node \"Hidden\"");
  EXPECT_EQ(world_->readField("Part.Lamp.Bulb", "on").error,
            "Inline \"Lamp\" EXPORTs no node \"Bulb\"");
  EXPECT_EQ(world_->sendEvent("Plain.Arm", "set_translation", glm::vec3(0)),
            "\"Plain\" is a Transform, not an Inline: \"Plain.Arm\" names nothing");
  EXPECT_EQ(world_->readField("Part.Arm.Thing", "translation").error,
            "\"Part.Arm\" is a Transform, not an Inline: \"Part.Arm.Thing\" names nothing");
  EXPECT_EQ(world_->readField("Nobody", "translation").error, "no node is DEF'd as \"Nobody\"");
}

}  // namespace
}  // namespace volscene
