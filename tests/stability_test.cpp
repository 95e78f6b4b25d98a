// The stability sweeps of render/sweep.h at a small size: every method renders every point
// without an error, NaN or an all-black frame, and stays above the floor it promises.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "render/sweep.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

// Tiny under the sanitizers (GCC defines the first, clang has the second), where the
// renderers run many times slower.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kImageSize = 16;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr int kImageSize = 16;
#else
constexpr int kImageSize = 32;
#endif
#else
constexpr int kImageSize = 32;
#endif

// The floors, in dB against reference, each about 3 dB below the lowest PSNR measured over
// the sweeps at 32 and 16 pixels (llvmpipe, Mesa 22.3), so that another rasteriser or image
// size does not trip them while a real regression does (the GL methods far from the origin
// gave 29 dB at 1e4 and 8 dB at 1e7). Measured minima at 32 px: raycast 40.8 (inside at
// 1.25), slices3d 33.0 (angle at 90°), slices2d 29.9 (inside at 2), shear-warp 18.3 (inside
// at 2); shear-warp composites overlapping volumes each whole, which costs it about 4 dB in
// the overlap sweep, above its floor.
double floorFor(RenderMethod method, const SweepRow& row) {
  // More than one classification edge per voxel (the sphere's value falls 1/16 per voxel,
  // 4 edges per band): every method at step 1 undersamples, the reference at 1/8 does not.
  // Measured there: 24.4 to 25.9 dB at 32 bands.
  bool undersampled = row.sweep == "tf-bands" && row.parameter > 4;
  switch (method) {
    case RenderMethod::raycast:
    case RenderMethod::cpuraycast:
      return undersampled ? 21.0 : 36.0;
    case RenderMethod::slices3d:
    case RenderMethod::slices2d:
      return undersampled ? 21.0 : 26.0;
    case RenderMethod::shearwarp:
      // With the camera at the volume's face or inside it: 22.4 dB and more; its base plane
      // at one pixel per voxel, a voxel from the eye, gave 15.5 dB at the face.
      if (row.sweep == "inside" && row.parameter <= 1.0) return 19.0;
      // Pre-classified voxels and one sample per slice: about 22 dB on the head phantom.
      return 16.0;
    case RenderMethod::reference:
    case RenderMethod::automatic:  // sweeps name the method they measure
      break;
  }
  return INFINITY;
}

// One test per sweep, so that ctest runs them side by side: every method renders every
// point without an error, NaN pixels or an all-black frame, and stays above its floor.
class Stability : public ::testing::TestWithParam<std::string> {};

TEST_P(Stability, EveryMethodRendersEveryPointAboveItsFloor) {
  SweepOptions options;
  options.size = kImageSize;
  options.threads = 2;
  options.only = {GetParam()};
  options.workDir = (fs::temp_directory_path() / ("volscene-stability-" + GetParam())).string();
  std::vector<SweepRow> rows =
      runSweeps(options, [](const std::string& line) { std::printf("  %s\n", line.c_str()); });
  const SweepInfo* info = nullptr;
  for (const SweepInfo& s : sweepList())
    if (s.name == GetParam()) info = &s;
  ASSERT_NE(info, nullptr);
  ASSERT_EQ(rows.size(), info->values.size() * (options.methods.size() + 1));
  for (const SweepRow& r : rows) {
    std::string where =
        std::string(renderMethodName(r.method)) + " at " + std::to_string(r.parameter);
    EXPECT_EQ(r.error, "") << where;
    EXPECT_EQ(r.nonFinite, 0u) << where;
    EXPECT_FALSE(r.black) << where;
    if (r.method != RenderMethod::reference) {
      EXPECT_GE(r.psnr, floorFor(r.method, r)) << where;
    }
  }
}

std::vector<std::string> sweepNames() {
  std::vector<std::string> names;
  for (const SweepInfo& s : sweepList()) names.push_back(s.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Sweeps, Stability, ::testing::ValuesIn(sweepNames()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace volscene
