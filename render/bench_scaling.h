#pragma once

// The bench's scaling charts: the cost of a frame, per method, as one thing grows (the
// volume, the image, the translucent triangles, the number of volumes). Their worlds are
// generated: the volumes into a temporary folder, the world text in memory.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "render/chart.h"
#include "render/world.h"

namespace volscene {

/// What a scaling chart varies.
enum class ScalingAxis { volumeSize, imageSize, triangles, volumes };

/// "volume-size", "image-size", "triangles", "volumes": the charts' file names.
std::string_view scalingAxisName(ScalingAxis axis);

/// The values each axis takes, and what stays fixed while another varies.
struct ScalingOptions {
  std::vector<int> volumeSizes{64, 128, 256, 512};
  std::vector<int> imageSizes{64, 128, 256, 512};
  std::vector<int> triangleCounts{10, 100, 1000, 10000, 100000};
  std::vector<int> volumeCounts{1, 2, 4, 8};
  /// The volume's edge (voxels) and the image's side (pixels) where they do not vary.
  int baseVolumeSize = 64;
  int baseImageSize = 128;
  std::vector<RenderMethod> methods{RenderMethod::reference, RenderMethod::raycast,
                                    RenderMethod::slices3d,  RenderMethod::slices2d,
                                    RenderMethod::shearwarp, RenderMethod::cpuraycast};
  /// Timed frames after one warm-up frame; the median is reported.
  int frames = 5;
  int threads = 0;
};

/// One measured point of a scaling chart.
struct ScalingRow {
  ScalingAxis axis = ScalingAxis::volumeSize;
  int value = 0;
  RenderMethod method = RenderMethod::reference;
  double medianMs = 0.0;
  /// Empty, or why there is no time (a method not built, say).
  std::string error;
};

/// The world of one configuration: a blobs volume read from `volumeUrl` (relative to the
/// world), seen from a fixed viewpoint; `triangles` adds that many translucent triangles
/// scattered through the volume's box, `volumes` draws `value` copies of the volume
/// (half size, overlapping a little) in a 2 × 2 × 2 arrangement. `value` is ignored by
/// the other two axes.
std::string scalingWorldText(ScalingAxis axis, int value, const std::string& volumeUrl);

/// Measures every axis and method; the volumes are written to a temporary folder that is
/// removed afterwards. `progress` gets one line per point.
std::vector<ScalingRow> runScaling(const ScalingOptions& options,
                                   const std::function<void(const std::string&)>& progress);

/// The chart of one axis: milliseconds per frame (log) against the axis (log), one curve
/// per method; failed points are left out.
Chart scalingChart(ScalingAxis axis, const std::vector<ScalingRow>& rows);

/// Writes DIR/scaling-<axis>.csv and its chart (.svg, .png) for each axis that has rows;
/// returns an error message, empty on success.
std::string writeScalingResults(const std::vector<ScalingRow>& rows, const std::string& dir);

}  // namespace volscene
