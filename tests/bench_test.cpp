#include "render/bench.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "render/bench_scaling.h"
#include "render/chart.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"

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

// The render list of a scaling world, its volume an 8³ blobs file beside it.
RenderList scalingList(ScalingAxis axis, int value) {
  std::string dir = testing::TempDir();
  EXPECT_EQ(writeNrrd(dir + "volscene_scaling_blobs.nrrd",
                      *generateVolume(GeneratedVolume::blobs, glm::ivec3(8)), false),
            "");
  auto world = World::parse(scalingWorldText(axis, value, "volscene_scaling_blobs.nrrd"),
                            dir + "volscene_scaling.wrl");
  EXPECT_TRUE(world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  EXPECT_TRUE(world->ok()) << world->diagnostics().str();
  return list;
}

size_t translucentTriangles(const RenderList& list) {
  size_t count = 0;
  for (const SurfaceBatch& s : list.surfaces)
    if (s.translucent() && s.mesh->primitive == Primitive::triangles)
      count += s.mesh->indices.size() / 3;
  return count;
}

TEST(BenchScaling, TriangleWorldsHoldTheStatedNumberOfTranslucentTrianglesInTheBox) {
  for (int count : {10, 100000}) {
    RenderList list = scalingList(ScalingAxis::triangles, count);
    EXPECT_EQ(translucentTriangles(list), static_cast<size_t>(count));
    ASSERT_EQ(list.volumes.size(), 1u);
    Bounds box = list.bounds();
    EXPECT_GE(box.min.x, -1.0f);
    EXPECT_LE(box.max.z, 1.0f);
  }
  EXPECT_EQ(translucentTriangles(scalingList(ScalingAxis::volumeSize, 0)), 0u);
}

TEST(BenchScaling, VolumeWorldsHoldTheStatedNumberOfVolumesAtDistinctPlaces) {
  for (int count : {1, 3, 8}) {
    RenderList list = scalingList(ScalingAxis::volumes, count);
    ASSERT_EQ(list.volumes.size(), static_cast<size_t>(count));
    EXPECT_TRUE(list.surfaces.empty());
    std::vector<glm::vec3> centres;
    for (const VolumeInstance& v : list.volumes) {
      glm::vec3 centre = glm::vec3(v.indexToWorld * glm::vec4(3.5f, 3.5f, 3.5f, 1.0f));
      for (glm::vec3 other : centres) EXPECT_GT(glm::length(centre - other), 0.8f);
      centres.push_back(centre);
      // Half the box: 8 voxels span 1 unit.
      EXPECT_NEAR(glm::length(glm::vec3(v.indexToWorld[0])), 0.125f, 1e-5f);
    }
  }
}

TEST(BenchScaling, ChartHasACurvePerMethodOverTheAxisValuesLeavingOutFailures) {
  std::vector<ScalingRow> rows{{ScalingAxis::triangles, 1000, RenderMethod::raycast, 30, ""},
                               {ScalingAxis::triangles, 10, RenderMethod::raycast, 3, ""},
                               {ScalingAxis::triangles, 10, RenderMethod::slices2d, 0, "no GL"},
                               {ScalingAxis::volumes, 2, RenderMethod::raycast, 9, ""}};
  Chart chart = scalingChart(ScalingAxis::triangles, rows);
  EXPECT_EQ(chart.xTicks, (std::vector<double>{10, 1000}));
  ASSERT_EQ(chart.series.size(), 1u);
  EXPECT_EQ(chart.series[0].name, "raycast");
  ASSERT_EQ(chart.series[0].points.size(), 2u);
  EXPECT_EQ(chart.series[0].points[0].x, 10);
  EXPECT_EQ(chart.series[0].points[0].y, 3);
  EXPECT_EQ(chart.series[0].points[1].y, 30);
  std::string dir = testing::TempDir() + "volscene_scaling_results";
  ASSERT_EQ(writeScalingResults(rows, dir), "");
  EXPECT_EQ(readText(dir + "/scaling-triangles.csv"),
            "axis,value,method,median_ms,error\n"
            "triangles,1000,raycast,30.00,\"\"\n"
            "triangles,10,raycast,3.00,\"\"\n"
            "triangles,10,slices2d,0.00,\"no GL\"\n");
  EXPECT_EQ(readText(dir + "/scaling-volumes.csv"),
            "axis,value,method,median_ms,error\nvolumes,2,raycast,9.00,\"\"\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/scaling-image-size.csv"));
}

}  // namespace
}  // namespace volscene
