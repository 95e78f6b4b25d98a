#pragma once

// The fixture of the tests that compare the GL methods with the CPU reference on small
// worlds: both evaluate the compositing rule of SPEC §5, so their images must agree to
// within a stated PSNR.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "render/image.h"
#include "render/world.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tests/test_dir.h"

namespace volscene {

inline constexpr int imageSize = 96;
// The GL methods' step (in voxel spacings) for the comparisons; the reference keeps
// its own 1/8.
inline constexpr float raycastStep = 0.5f;
// Each world's floor is about 5 dB below what the method reaches on llvmpipe (Mesa 22.3);
// the differences left are sample placement (the reference splits its steps at clip
// crossings and samples 16 times as densely) and rasterised against exact surface edges.

/// Worlds written to the test's folder (blobs, head and lobb 32³ volumes beside them),
/// rendered by the reference and the GL methods and compared by PSNR.
class GlVsReference : public ::testing::Test {
 protected:
  void SetUp() override {
    writeVolume("blobs.nrrd", GeneratedVolume::blobs);
    writeVolume("head.nrrd", GeneratedVolume::sheppLogan);
    writeVolume("lobb.nrrd", GeneratedVolume::marschnerLobb);
  }
  void writeVolume(const std::string& name, GeneratedVolume kind) {
    auto volume = generateVolume(kind, glm::ivec3(32));
    ASSERT_NE(volume, nullptr);
    ASSERT_EQ(writeNrrd((dir_ / name).string(), *volume, false), "");
  }

  std::unique_ptr<World> load(const std::string& text) {
    std::string path = (dir_ / "world.wrl").string();
    std::ofstream(path) << text;
    auto world = World::load(path);
    EXPECT_TRUE(world && world->ok()) << (world ? world->diagnostics().str() : "no world");
    return world;
  }

  RgbaImage render(World& world, RenderMethod method, float orbit = 0.0f) {
    RenderSettings settings;
    settings.width = settings.height = imageSize;
    settings.method = method;
    settings.step = method == RenderMethod::reference ? 1.0f : raycastStep;
    settings.orbitDegrees = orbit;
    RenderResult result = world.render(settings);
    EXPECT_EQ(result.error, "") << renderMethodName(method);
    return result.image;
  }

  /// Renders `text` both ways and checks the PSNR of raycast, and of cpuraycast (which
  /// samples as it does), against reference; on failure both images and their difference
  /// are kept in the test's folder.
  void expectAgreement(const std::string& text, double floorDb) {
    expectMethods(text, {{RenderMethod::raycast, floorDb}, {RenderMethod::cpuraycast, floorDb}});
  }

  /// As expectAgreement, for each GL method with its own floor; the PSNRs in their order
  /// (none when the world did not load).
  std::vector<double> expectMethods(const std::string& text,
                                    std::initializer_list<std::pair<RenderMethod, double>> floors) {
    std::vector<double> measured;
    auto world = load(text);
    if (!world || !world->ok()) return measured;
    reference_ = render(*world, RenderMethod::reference);
    const RgbaImage& reference = reference_;
    for (auto [method, floorDb] : floors) {
      std::string name(renderMethodName(method));
      RgbaImage image = render(*world, method);
      EXPECT_EQ(image.width, imageSize) << name;
      if (image.width != imageSize) continue;
      double db = psnr(image, reference);
      EXPECT_GE(db, floorDb) << name << ": images in " << dir_.string();
      RecordProperty("psnr_db_" + name, std::to_string(db));
      std::printf("  PSNR %s (step %.2f) vs reference: %.2f dB (floor %.1f)\n", name.c_str(),
                  static_cast<double>(raycastStep), db, floorDb);
      if (db < floorDb) {
        writeImage(reference, (dir_ / "reference.png").string());
        writeImage(image, (dir_ / (name + ".png")).string());
        writeImage(differenceImage(image, reference, 16.0f),
                   (dir_ / (name + "_difference.png")).string());
      }
      measured.push_back(db);
    }
    return measured;
  }

  /// As expectMethods on `styled`; then `plain`, the same world with its style turned off,
  /// drawn by each method must score at least `marginDb` under the styled image against the
  /// styled world's reference: the style is what the method draws.
  void expectStyleDrawn(const std::string& styled, const std::string& plain, double marginDb,
                        std::initializer_list<std::pair<RenderMethod, double>> floors) {
    std::vector<double> styledDb = expectMethods(styled, floors);
    ASSERT_EQ(styledDb.size(), floors.size());
    auto world = load(plain);
    ASSERT_TRUE(world && world->ok());
    size_t i = 0;
    for (auto [method, floorDb] : floors) {
      double db = psnr(render(*world, method), reference_);
      std::printf("  PSNR %s, style off, vs the styled reference: %.2f dB\n",
                  std::string(renderMethodName(method)).c_str(), db);
      EXPECT_LE(db, styledDb[i++] - marginDb) << renderMethodName(method);
    }
  }

  TestDir dir_{true};
  RgbaImage reference_;  // the last world's reference image
};

}  // namespace volscene
