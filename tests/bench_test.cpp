#include "render/bench.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "render/chart.h"

namespace volscene {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Two decades of x with given ticks, y linear: every position below follows from the
// layout's margins (70 left, 150 right, 40 top, 50 bottom of 640 × 420).
Chart twoDecadeChart() {
  Chart chart;
  chart.title = "t";
  chart.logX = true;
  chart.xTicks = {1, 10, 100};
  ChartSeries solid{"solid", "#ff0000", false, {{1, 10, "a"}, {100, 20, "b"}}};
  ChartSeries dashed{"dashed", "#0000ff", true, {{1, 30, ""}, {100, 30, ""}}};
  chart.series = {solid, dashed};
  return chart;
}

TEST(ChartLayout, GivenLogTicksSpanTheDataWithFivePercentRoomEachEnd) {
  ChartLayout l = layoutChart(twoDecadeChart());
  // log10 spans 0..2; 5 % of it (0.1) is added at each end.
  EXPECT_DOUBLE_EQ(l.x0, -0.1);
  EXPECT_DOUBLE_EQ(l.x1, 2.1);
  double plotWidth = 640 - 70 - 150;
  EXPECT_NEAR(l.toPixel(1, 10).x, 70 + plotWidth * 0.1 / 2.2, 1e-9);
  EXPECT_NEAR(l.toPixel(10, 10).x, 70 + plotWidth * 1.1 / 2.2, 1e-9);
  EXPECT_NEAR(l.toPixel(100, 10).x, 70 + plotWidth * 2.1 / 2.2, 1e-9);
  // y from 10 to 30: a step of 5 (a fifth of the range, rounded to 1, 2 or 5 × 10^k),
  // one step of room each side.
  EXPECT_DOUBLE_EQ(l.y0, 5);
  EXPECT_DOUBLE_EQ(l.y1, 35);
  ASSERT_EQ(l.yTicks.size(), 7u);
  EXPECT_DOUBLE_EQ(l.yTicks.front(), 5);
  EXPECT_DOUBLE_EQ(l.yTicks.back(), 35);
  EXPECT_NEAR(l.toPixel(1, 35).y, 40, 1e-9);
  EXPECT_NEAR(l.toPixel(1, 5).y, 420 - 50, 1e-9);
}

TEST(ChartLayout, AutomaticLogAxisRunsOverWholeDecadesWithTwosAndFivesWhenShort) {
  Chart chart;
  chart.logX = chart.logY = true;
  chart.series = {{"s", "#000000", false, {{3, 0.02, ""}, {40, 700, ""}, {-1, 5, ""}}}};
  ChartLayout l = layoutChart(chart);
  // The negative x cannot be shown on a log axis and is left out.
  EXPECT_DOUBLE_EQ(l.x0, 0);
  EXPECT_DOUBLE_EQ(l.x1, 2);
  EXPECT_EQ(l.xTicks, (std::vector<double>{1, 2, 5, 10, 20, 50, 100}));
  EXPECT_DOUBLE_EQ(l.y0, -2);
  EXPECT_DOUBLE_EQ(l.y1, 3);
  EXPECT_EQ(l.yTicks.size(), 6u);  // five decades: no 2s and 5s
  EXPECT_FALSE(chartShows(chart, {-1, 5, ""}));
  EXPECT_FALSE(chartShows(chart, {1, std::numeric_limits<double>::quiet_NaN(), ""}));
}

TEST(ChartSvg, DrawsEachSeriesThroughItsPointsWithItsLabels) {
  Chart chart = twoDecadeChart();
  ChartLayout l = layoutChart(chart);
  std::string svg = chartSvg(chart);
  std::ostringstream points;
  for (const ChartPoint& p : chart.series[0].points) {
    glm::dvec2 at = l.toPixel(p.x, p.y);
    points << at.x << "," << at.y << " ";
  }
  EXPECT_NE(svg.find("stroke=\"#ff0000\" stroke-width=\"2\" points=\"" + points.str() + "\""),
            std::string::npos)
      << svg;
  EXPECT_NE(svg.find("stroke=\"#0000ff\" stroke-width=\"2\" stroke-dasharray=\"6 4\""),
            std::string::npos);
  EXPECT_NE(svg.find(">solid</text>"), std::string::npos);
  EXPECT_NE(svg.find(">dashed</text>"), std::string::npos);
  EXPECT_NE(svg.find(">a</text>"), std::string::npos);
  EXPECT_NE(svg.find(">100</text>"), std::string::npos);  // an x tick
}

TEST(ChartRaster, MarkersAndLinesTakeTheirSeriesColourAndDashesLeaveGaps) {
  Chart chart = twoDecadeChart();
  chart.title.clear();  // no text near the points
  for (ChartSeries& s : chart.series)
    for (ChartPoint& p : s.points) p.label.clear();
  ChartLayout l = layoutChart(chart);
  ChartRaster raster = rasteriseChart(chart);
  ASSERT_EQ(raster.image.width, 640);
  ASSERT_EQ(raster.image.height, 420);
  auto pixel = [&](glm::dvec2 at) {
    return raster.image.at(static_cast<int>(at.x), static_cast<int>(at.y));
  };
  glm::dvec2 a = l.toPixel(1, 10), b = l.toPixel(100, 20);
  EXPECT_EQ(pixel(a), glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(pixel(b), glm::vec4(1, 0, 0, 1));
  glm::vec4 middle = pixel((a + b) * 0.5);
  EXPECT_GT(middle.r, 0.9f);
  EXPECT_LT(middle.g, 0.5f);
  // Along the dashed line at y = 30: blue pixels, and gaps that show the grid line there.
  glm::dvec2 c = l.toPixel(1, 30), d = l.toPixel(100, 30);
  int blue = 0, gap = 0;
  for (int x = static_cast<int>(c.x) + 6; x < static_cast<int>(d.x) - 6; ++x) {
    glm::vec4 p = raster.image.at(x, static_cast<int>(c.y));
    blue += p == glm::vec4(0, 0, 1, 1);
    gap += p.r > 0.8f && p.g > 0.8f;
  }
  EXPECT_GT(blue, 100);
  EXPECT_GT(gap, 50);
  // Far from every line, grid and label the background is white.
  EXPECT_EQ(raster.image.at(635, 415), glm::vec4(1, 1, 1, 1));
}

TEST(ChartWrite, WritesTheSvgAndAPngOfTheLayoutsSize) {
  std::string base = testing::TempDir() + "volscene_chart";
  ASSERT_EQ(writeChart(twoDecadeChart(), base), "");
  EXPECT_EQ(readText(base + ".svg"), chartSvg(twoDecadeChart()));
  ImageReadResult png = readImage(base + ".png");
  ASSERT_EQ(png.error, "");
  EXPECT_EQ(png.image.width, 640);
  EXPECT_EQ(png.image.height, 420);
}

BenchRow row(RenderMethod method, float step, bool pre, double ms, double db) {
  BenchRow r;
  r.world = "w";
  r.method = method;
  r.step = step;
  r.preIntegrated = pre;
  r.firstMs = ms * 2;
  r.medianMs = ms;
  r.psnr = db;
  return r;
}

TEST(BenchCharts, ParetoChartHasOneCurvePerMethodAndPreIntegrationSortedByTime) {
  std::vector<BenchRow> rows{
      row(RenderMethod::reference, 1, false, 500, std::numeric_limits<double>::infinity()),
      row(RenderMethod::slices3d, 0.5f, false, 40, 50),
      row(RenderMethod::slices3d, 2, false, 10, 30),
      row(RenderMethod::slices3d, 2, true, 12, 33),
      row(RenderMethod::raycast, 1, false, 5, 45),
  };
  rows.push_back(row(RenderMethod::slices2d, 1, false, 0, 0));
  rows.back().error = "no GL";
  std::vector<const BenchRow*> pointers;
  for (const BenchRow& r : rows) pointers.push_back(&r);
  Chart chart = paretoChart("w", pointers);
  ASSERT_EQ(chart.series.size(), 3u);  // no reference, no failed method
  EXPECT_EQ(chart.series[0].name, "raycast");
  EXPECT_EQ(chart.series[1].name, "slices3d");
  EXPECT_EQ(chart.series[2].name, "slices3d pre-int");
  EXPECT_TRUE(chart.series[2].dashed);
  EXPECT_EQ(chart.series[1].colour, chart.series[2].colour);
  ASSERT_EQ(chart.series[1].points.size(), 2u);
  EXPECT_EQ(chart.series[1].points[0].x, 10);
  EXPECT_EQ(chart.series[1].points[0].y, 30);
  EXPECT_EQ(chart.series[1].points[0].label, "2.00");
  EXPECT_EQ(chart.series[1].points[1].label, "0.50");
  EXPECT_TRUE(chart.logX);
}

TEST(BenchCharts, ResultsCsvHasOneLinePerRowWithItsPreIntegration) {
  std::vector<BenchRow> rows{row(RenderMethod::slices3d, 2, true, 12.5, 33.25),
                             row(RenderMethod::raycast, 1, false, 5, 45)};
  std::string dir = testing::TempDir() + "volscene_bench_results";
  ASSERT_EQ(writeBenchResults(rows, dir), "");
  EXPECT_EQ(readText(dir + "/results.csv"),
            "world,method,preintegrated,step,first_ms,median_ms,psnr_db,error\n"
            "w,slices3d,1,2,25.00,12.50,33.25,\"\"\n"
            "w,raycast,0,1,10.00,5.00,45.00,\"\"\n");
  EXPECT_NE(readText(dir + "/results.md").find("| w | slices3d | yes | 2.00 | 25.0 | 12.5 | 33.2"),
            std::string::npos);
  EXPECT_FALSE(readImage(dir + "/w.png").image.empty());
}

}  // namespace
}  // namespace volscene
