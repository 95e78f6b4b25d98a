#pragma once

// The bench's comparison of our `shearwarp` with VolPack on the same volume and
// classification: time per frame and image difference, each also against `reference`.

#include <functional>
#include <string>
#include <vector>

namespace volscene {

/// One world compared.
struct VolpackRow {
  std::string world;
  double volpackMs = 0.0;
  double shearwarpMs = 0.0;
  /// PSNR of VolPack's image against our shear-warp's, and of each against `reference`.
  double volpackVsShearwarp = 0.0;
  double volpackVsReference = 0.0;
  double shearwarpVsReference = 0.0;
  /// Empty, or why the world was not compared.
  std::string error;
};

/// Renders each world's single unlit volume (worlds with surfaces, several volumes or a
/// lit volume are reported, not compared) with VolPack, our shear-warp and `reference`, all with
/// the parallel projection VolPack has (`perspective FALSE`); times are the median of `frames`
/// after a warm-up frame that classifies; our shear-warp and the reference run on `threads`
/// workers (VolPack on one). `progress` gets one line per world.
std::vector<VolpackRow> runVolpackComparison(
    const std::vector<std::string>& worlds, int width, int height, int frames, int threads,
    const std::function<void(const std::string&)>& progress);

/// Writes DIR/volpack.csv and DIR/volpack.md; returns an error message, empty on success.
std::string writeVolpackResults(const std::vector<VolpackRow>& rows, const std::string& dir);

}  // namespace volscene
