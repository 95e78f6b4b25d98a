// The sweep CSVs read back as written, and the method table made from them names where a
// method fails by how much, spliced between the README's markers.

#include "render/method_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/bench.h"
#include "render/sweep.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

SweepRow row(double angle, RenderMethod method, double psnr) {
  SweepRow r;
  r.sweep = "angle";
  r.parameter = angle;
  r.method = method;
  r.psnr = psnr;
  r.ms = 1.5;
  return r;
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class MethodTable : public ::testing::Test {
 protected:
  void SetUp() override {
    for (double angle : {0.0, 45.0, 90.0}) {
      rows_.push_back(row(angle, RenderMethod::reference, INFINITY));
      rows_.push_back(row(angle, RenderMethod::raycast, 44.0));
    }
    rows_.push_back(row(0.0, RenderMethod::slices2d, 35.0));
    rows_.push_back(row(45.0, RenderMethod::slices2d, 26.0));
    rows_.push_back(row(90.0, RenderMethod::slices2d, 34.0));
    rows_.back().error = "no \"GL\", here";
  }
  TestDir dir_;
  std::vector<SweepRow> rows_;
};

TEST_F(MethodTable, SweepCsvReadsBackAsWritten) {
  ASSERT_EQ(writeSweepResults(rows_, dir_.string()), "");
  EXPECT_TRUE(fs::exists(dir_ / "sweep-angle.svg"));
  EXPECT_TRUE(fs::exists(dir_ / "sweep-angle.png"));
  // The chart's axis names the parameter values, evenly spaced, and marks the failed point.
  std::string svg = read(dir_ / "sweep-angle.svg");
  for (const char* tick : {">0</text>", ">45</text>", ">90</text>", ">failed</text>"})
    EXPECT_NE(svg.find(tick), std::string::npos) << tick << "\n" << svg;
  std::string error;
  std::vector<SweepRow> back = readSweepCsv((dir_ / "sweep-angle.csv").string(), error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(back.size(), rows_.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].sweep, "angle");
    EXPECT_EQ(back[i].parameter, rows_[i].parameter);
    EXPECT_EQ(back[i].method, rows_[i].method);
    EXPECT_EQ(back[i].psnr, rows_[i].psnr);
    EXPECT_EQ(back[i].ms, 1.5);
  }
  EXPECT_EQ(back.back().error, "no 'GL', here");
}

TEST_F(MethodTable, NamesTheWorstPointAgainstTheBestAndSplicesBetweenTheMarkers) {
  rows_.back().error.clear();
  fs::path bench = dir_ / "bench";
  ASSERT_EQ(writeSweepResults(rows_, bench.string()), "");
  fs::path readme = dir_ / "README.md";
  std::ofstream(readme) << "intro\n<!-- methods:begin -->\nold table\n<!-- methods:end -->\nrest\n";
  ASSERT_EQ(writeMethodTable(bench.string(), readme.string()), "");
  std::string text = read(readme);
  EXPECT_EQ(text.find("old table"), std::string::npos);
  EXPECT_EQ(text.rfind("intro\n<!-- methods:begin -->\n", 0), 0u);
  EXPECT_NE(text.find("<!-- methods:end -->\nrest\n"), std::string::npos);
  EXPECT_NE(text.find("angle: −9.0 dB at 45° (26.0 dB; best 35.0 at 0°; raycast there 44.0)"),
            std::string::npos)
      << text;
  // raycast is flat: nowhere a failure.
  EXPECT_NE(text.find("| nowhere in the sweeps |"), std::string::npos);
  // From the README, the charts are in the table's folder.
  EXPECT_NE(text.find("[angle](bench/sweep-angle.svg)"), std::string::npos) << text;
  EXPECT_NE(read(bench / "methods.md").find("[angle](sweep-angle.svg)"), std::string::npos);
}

TEST_F(MethodTable, ShowsTheBenchFiguresAtStepOneWithoutPreIntegration) {
  ASSERT_EQ(writeSweepResults(rows_, dir_.string()), "");
  auto row = [](RenderMethod method, float step, bool preIntegrated, double ms, double psnr) {
    BenchRow r;
    r.world = "blobs";
    r.method = method;
    r.step = step;
    r.preIntegrated = preIntegrated;
    r.firstMs = ms;
    r.medianMs = ms;
    r.psnr = psnr;
    return r;
  };
  std::vector<BenchRow> bench{row(RenderMethod::reference, 1.0f, false, 400.0, INFINITY),
                              row(RenderMethod::slices3d, 2.0f, false, 90.0, 40.0),
                              row(RenderMethod::slices3d, 1.0f, false, 180.0, 47.5),
                              row(RenderMethod::slices3d, 1.0f, true, 190.0, 49.0)};
  ASSERT_EQ(writeBenchResults(bench, dir_.string()), "");
  ASSERT_EQ(writeMethodTable(dir_.string(), ""), "");
  std::string table = read(dir_ / "methods.md");
  EXPECT_NE(table.find("blobs: 180.0 ms, 47.5 dB"), std::string::npos) << table;
  EXPECT_NE(table.find("blobs: 400.0 ms"), std::string::npos) << table;
  EXPECT_EQ(table.find("190.0 ms"), std::string::npos) << table;
}

TEST_F(MethodTable, AReadmeWithoutMarkersIsAnError) {
  ASSERT_EQ(writeSweepResults(rows_, dir_.string()), "");
  fs::path readme = dir_ / "README.md";
  std::ofstream(readme) << "no markers\n";
  std::string error = writeMethodTable(dir_.string(), readme.string());
  EXPECT_NE(error.find("README.md: no <!-- methods:begin -->"), std::string::npos) << error;
  EXPECT_EQ(read(readme), "no markers\n");
}

TEST_F(MethodTable, AFolderWithoutResultsIsAnError) {
  EXPECT_NE(writeMethodTable(dir_.string(), "").find("neither results.csv nor sweep-*.csv"),
            std::string::npos);
}

}  // namespace
}  // namespace volscene
