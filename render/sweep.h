#pragma once

// The stability sweeps of `volscene bench --sweeps`: small generated worlds along one
// parameter each (view angle, camera depth into the volume, a polygon's offset from a
// slice plane, volume thickness, transfer-function frequency, field of view, distance from
// the world origin), rendered with every method and measured against `reference` at the
// same size, to show where each method fails and by how much.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "render/world.h"

namespace volscene {

/// One sweep: what it varies and its values.
struct SweepInfo {
  std::string name;
  /// The parameter with its unit, as the chart's axis names it.
  std::string parameter;
  /// What the sweep stresses, in a few words.
  std::string stresses;
  std::vector<double> values;
  /// Printed after a value ("°", " voxels").
  std::string unit;
};

/// Every sweep, in the order they run.
const std::vector<SweepInfo>& sweepList();
/// The sweep called `name`, or null.
const SweepInfo* findSweep(std::string_view name);
/// A value with the sweep's unit, as the tables print it ("45°").
std::string sweepValue(const SweepInfo& info, double value);

/// How `runSweeps` renders.
struct SweepOptions {
  /// Square image side in pixels.
  int size = 64;
  /// Side of the cubic sweep volumes in voxels.
  int volumeSide = 32;
  /// Sample step of every method, in voxel spacings (the reference keeps its 1/8).
  float step = 1.0f;
  int threads = 0;
  std::vector<RenderMethod> methods{RenderMethod::raycast, RenderMethod::slices3d,
                                    RenderMethod::slices2d, RenderMethod::shearwarp,
                                    RenderMethod::cpuraycast};
  /// Sweep names to run; empty: all.
  std::vector<std::string> only;
  /// Where the sweep volumes are written (created, and removed afterwards); empty: a new
  /// folder under the system's temporary directory.
  std::string workDir;
};

/// One method at one point of a sweep.
struct SweepRow {
  std::string sweep;
  double parameter = 0.0;
  RenderMethod method = RenderMethod::reference;
  /// Against the reference at the same size; +inf for the reference itself.
  double psnr = 0.0;
  /// Pixels with a NaN or infinite channel.
  size_t nonFinite = 0;
  /// Every pixel black (the sweep worlds' background is not).
  bool black = false;
  double ms = 0.0;
  /// Empty, or why there is no image (the world did not load, the method failed).
  std::string error;
};

/// Runs the sweeps; `progress` gets one line per point.
std::vector<SweepRow> runSweeps(const SweepOptions& options,
                                const std::function<void(const std::string&)>& progress);

/// Writes DIR/sweep-<name>.csv and its chart, DIR/sweep-<name>.svg and .png (PSNR against
/// the parameter, one curve per method), for each sweep in `rows`. Returns an error
/// message, empty on success.
std::string writeSweepResults(const std::vector<SweepRow>& rows, const std::string& dir);

/// Reads back one DIR/sweep-<name>.csv as writeSweepResults wrote it; empty rows and the
/// reason when it cannot.
std::vector<SweepRow> readSweepCsv(const std::string& path, std::string& error);

/// Where one method does best and worst in one sweep.
struct SweepSummary {
  std::string sweep;
  RenderMethod method = RenderMethod::reference;
  double bestPsnr = 0.0;
  double bestParameter = 0.0;
  double worstPsnr = 0.0;
  double worstParameter = 0.0;
  /// Rows that failed: an error, NaN pixels or an all-black frame.
  int failures = 0;
};

/// The best and worst points of each method in each sweep of `rows` (methods other than reference).
std::vector<SweepSummary> summariseSweeps(const std::vector<SweepRow>& rows);

}  // namespace volscene
