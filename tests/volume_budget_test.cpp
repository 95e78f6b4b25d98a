// The volume memory budget: after each frame the least recently used volumes that no frame
// still holds are dropped until the rest fit, and read again when a frame shows them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/world.h"
#include "runtime/volume_write.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

// 8³ uint8 voxels: 512 bytes each.
constexpr size_t kBytes = 512;

class VolumeBudgetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"a", "b", "c"}) {
      VolumeData volume;
      volume.dims = glm::ivec3(8);
      volume.voxels = makeOwnedVoxels(std::vector<std::byte>(kBytes, std::byte{7}));
      ASSERT_EQ(writeNrrd((dir_ / (std::string(name) + ".nrrd")).string(), volume, false), "");
    }
    std::ofstream(dir_ / "world.wrl") << R"(#VRML V2.0 utf8
DEF Choose Switch { whichChoice 0 choice [
  Shape { geometry Volume { url "a.nrrd" } }
  Shape { geometry Volume { url "b.nrrd" } }
  Shape { geometry Volume { url "c.nrrd" } }
] })";
    world_ = World::load((dir_ / "world.wrl").string());
    ASSERT_TRUE(world_->ok()) << world_->diagnostics().str();
  }
  // One frame showing choice `which`.
  void show(int32_t which) {
    ASSERT_EQ(world_->sendEvent("Choose", "set_whichChoice", which), "");
    ASSERT_EQ(world_->renderList({}).volumes.size(), 1u);
  }

  TestDir dir_;
  std::unique_ptr<World> world_;
};

TEST_F(VolumeBudgetTest, WithinTheBudgetEachVolumeIsReadOnce) {
  EXPECT_EQ(world_->volumeReads(), 0u);  // loading reads nothing
  for (int32_t which : {0, 1, 2, 0, 1, 2}) show(which);
  EXPECT_EQ(world_->volumeReads(), 3u);
  EXPECT_EQ(world_->volumeBytesHeld(), 3 * kBytes);
}

TEST_F(VolumeBudgetTest, VolumesNoFrameUsesAreDroppedAndReadAgain) {
  world_->setVolumeBudget(kBytes + kBytes / 2);
  show(0);
  EXPECT_EQ(world_->volumeReads(), 1u);
  show(1);
  // a is no longer shown: it is dropped to fit b alone.
  EXPECT_EQ(world_->volumeReads(), 2u);
  EXPECT_EQ(world_->volumeBytesHeld(), kBytes);
  show(0);
  EXPECT_EQ(world_->volumeReads(), 3u);
  EXPECT_EQ(world_->volumeBytesHeld(), kBytes);
}

TEST_F(VolumeBudgetTest, TheLeastRecentlyUsedGoesFirst) {
  world_->setVolumeBudget(2 * kBytes + kBytes / 2);
  for (int32_t which : {0, 1, 2}) show(which);  // a, the oldest, goes
  EXPECT_EQ(world_->volumeReads(), 3u);
  EXPECT_EQ(world_->volumeBytesHeld(), 2 * kBytes);
  show(1);  // b is still held
  EXPECT_EQ(world_->volumeReads(), 3u);
  show(0);  // a is read again; c, used before b, goes
  EXPECT_EQ(world_->volumeReads(), 4u);
  show(1);
  EXPECT_EQ(world_->volumeReads(), 4u);
  show(2);
  EXPECT_EQ(world_->volumeReads(), 5u);
}

TEST_F(VolumeBudgetTest, WhatAFrameShowsIsKeptOverBudgetWithAWarning) {
  world_->setVolumeBudget(kBytes / 2);
  show(0);
  show(0);
  EXPECT_EQ(world_->volumeReads(), 1u);
  EXPECT_EQ(world_->volumeBytesHeld(), kBytes);
  EXPECT_NE(world_->diagnostics().str().find("exceed the volume memory budget"), std::string::npos)
      << world_->diagnostics().str();
}

}  // namespace
}  // namespace volscene
