#pragma once

// Line charts for the bench: one description drawn two ways, as SVG text and as a PNG
// rasterised here (lines and markers by coverage, labels through OpenImageIO's text
// rendering where it finds a font), so both files show the same points.

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "render/image.h"

namespace volscene {

/// One point of a curve; `label` (optional) is drawn beside its marker.
struct ChartPoint {
  double x = 0.0;
  double y = 0.0;
  std::string label;
};

/// One curve: its points in the order they are joined.
struct ChartSeries {
  std::string name;
  /// "#rrggbb".
  std::string colour = "#000000";
  bool dashed = false;
  std::vector<ChartPoint> points;
};

/// A chart: axes (linear or log10) and its curves. Points that a log axis cannot show
/// (zero or negative) and non-finite points are left out.
struct Chart {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  bool logX = false;
  bool logY = false;
  /// Tick values along x; empty: chosen from the data (decades on a log axis).
  std::vector<double> xTicks;
  /// The text under each of xTicks, in the same order (a category axis); empty: the values.
  std::vector<std::string> xTickLabels;
  std::vector<ChartSeries> series;
};

/// Where a chart's parts fall, in pixels from the top-left corner.
struct ChartLayout {
  double width = 640;
  double height = 420;
  double left = 70;
  double right = 150;
  double top = 40;
  double bottom = 50;
  /// The axis ranges, in log10 units on a log axis.
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  bool logX = false;
  bool logY = false;
  std::vector<double> xTicks;
  std::vector<double> yTicks;

  /// The pixel of the data point (x, y).
  glm::dvec2 toPixel(double x, double y) const;
};

/// The axis ranges and ticks that fit every showable point of `chart`.
ChartLayout layoutChart(const Chart& chart);

/// Whether a point can be drawn on `chart`'s axes.
bool chartShows(const Chart& chart, const ChartPoint& point);

/// The chart as an SVG document.
std::string chartSvg(const Chart& chart);

/// The chart rasterised, opaque, at the layout's size; `labelled` tells whether text
/// could be drawn (it needs a TrueType font).
struct ChartRaster {
  RgbaImage image;
  bool labelled = false;
};
ChartRaster rasteriseChart(const Chart& chart);

/// Writes the SVG and PNG of `chart` to `base`.svg and `base`.png; returns an error
/// message, empty on success. `labelled` (optional) tells whether the PNG has its text.
std::string writeChart(const Chart& chart, const std::string& base, bool* labelled = nullptr);

}  // namespace volscene
