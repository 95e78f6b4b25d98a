#pragma once

#include <functional>
#include <string>
#include <vector>

#include "render/chart.h"
#include "render/world.h"

namespace volscene {

/// What `volscene bench` measures: each world with each method over a range of steps.
struct BenchOptions {
  std::vector<std::string> worlds;
  int width = 256;
  int height = 256;
  std::vector<RenderMethod> methods{RenderMethod::raycast, RenderMethod::slices3d,
                                    RenderMethod::slices2d, RenderMethod::shearwarp,
                                    RenderMethod::cpuraycast};
  std::vector<float> steps{2.0f, 1.0f, 0.5f, 0.25f};
  /// Also measure the methods that have it pre-integrated, as curves of their own.
  bool preIntegration = true;
  /// Timed frames after one warm-up frame; the median is reported.
  int frames = 5;
  int threads = 0;
};

/// One measured configuration.
struct BenchRow {
  std::string world;
  RenderMethod method = RenderMethod::reference;
  float step = 1.0f;
  bool preIntegrated = false;
  double firstMs = 0.0;
  double medianMs = 0.0;
  /// Against the reference image of the same world and size; +inf for the reference itself.
  double psnr = 0.0;
  /// Empty, or why this configuration has no figures (a method not built, say).
  std::string error;
};

/// One configuration timed: a first frame of `renderFrame` (uploads and caches included),
/// then the median of `frames` more; the first frame's image.
struct FrameTiming {
  double firstMs = 0.0;
  double medianMs = 0.0;
  RgbaImage image;
  /// Empty, or why the frame could not be rendered.
  std::string error;
};
FrameTiming timeFrames(const std::function<RenderResult()>& renderFrame, int frames);

/// Renders every world with every method and step; `progress` gets one line per row.
std::vector<BenchRow> runBench(const BenchOptions& options,
                               const std::function<void(const std::string&)>& progress);

/// A curve's name: the method, with " pre-int" when pre-integrated.
std::string benchCurveName(RenderMethod method, bool preIntegrated);

/// A method's colour in every bench chart ("#rrggbb").
const char* benchCurveColour(RenderMethod method);

/// The speed-against-accuracy chart of one world: milliseconds per frame (log) against
/// PSNR, one curve per method and pre-integration, each point labelled with its step.
/// Rows with an error and the reference itself are left out.
Chart paretoChart(const std::string& world, const std::vector<const BenchRow*>& rows);

/// Writes DIR/results.csv, DIR/results.md and one speed-against-accuracy chart per world
/// (DIR/<world>.svg and .png, as paretoChart).
/// Returns an error message, empty on success.
std::string writeBenchResults(const std::vector<BenchRow>& rows, const std::string& dir);

}  // namespace volscene
