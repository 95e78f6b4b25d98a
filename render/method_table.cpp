#include "render/method_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include "render/sweep.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

constexpr const char* kBegin = "<!-- methods:begin -->";
constexpr const char* kEnd = "<!-- methods:end -->";
// A sweep counts as a method's failure where its worst point is this far below its best
// (smaller drops are noise between neighbouring points) and below kVisible.
constexpr double kNotableDrop = 3.0;
// About 1% RMSE: differences below it are hard to see side by side.
constexpr double kVisible = 40.0;

/// What each method is for, in the table's first column, and why it fails where it does.
struct MethodPurpose {
  RenderMethod method;
  const char* purpose;
  const char* limits;
};

constexpr MethodPurpose purposes[] = {
    {RenderMethod::reference,
     "the oracle (CPU): exact surface hits, samples every 1/8 voxel; tests and the bench", ""},
    {RenderMethod::raycast,
     "`auto` on a GPU (GL): interactive viewing with exact depth order of surfaces and samples",
     "at step 1 it undersamples a transfer function with more than one edge per voxel"},
    {RenderMethod::slices3d,
     "GL without ray casting: view-aligned 3D-texture slices, translucent polygons in the slabs",
     "looking along a volume axis its planes are the voxel-centre planes, so every pixel "
     "samples the same voxel values, as slices2d does"},
    {RenderMethod::slices2d, "GL with 2D textures only: object-aligned stacks, same interleaving",
     "samples on the voxel-centre planes of the stack nearest the view axis, seen most obliquely "
     "at 45° where the stacks switch"},
    {RenderMethod::shearwarp,
     "CPU without a GPU: Lacroute–Levoy shear-warp of run-length-encoded, pre-classified voxels",
     "classifies voxels before interpolating and takes one sample per slice; overlapping "
     "volumes are composited each whole"},
    {RenderMethod::cpuraycast,
     "CPU ray casting in the reference's exact order, a sample per voxel: raycast's speed and "
     "more than its accuracy with no GPU",
     "at step 1 it undersamples as raycast does; no pre-integration"},
};

/// One row of the bench's results.csv.
struct BenchFigure {
  std::string world;
  RenderMethod method = RenderMethod::reference;
  double step = 1.0;
  double medianMs = 0.0;
  double psnr = 0.0;
};

// Columns are found by their header names, so the table reads what the bench writes today
// (pre-integrated rows included) and older files without that column.
std::vector<BenchFigure> readBenchCsv(const std::string& path) {
  std::vector<BenchFigure> out;
  std::ifstream in(path);
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    return cells;
  };
  std::string line;
  if (!std::getline(in, line)) return out;
  const std::vector<std::string> header = split(line);
  auto column = [&](std::string_view name) {
    auto at = std::find(header.begin(), header.end(), name);
    return at == header.end() ? -1 : static_cast<int>(at - header.begin());
  };
  const int world = column("world"), method = column("method"), step = column("step"),
            median = column("median_ms"), psnr = column("psnr_db"), error = column("error"),
            preIntegrated = column("preintegrated");
  if (std::min({world, method, step, median, psnr, error}) < 0) return out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells = split(line);
    // The error is the last column and may itself hold commas.
    if (cells.size() < header.size()) continue;
    auto cell = [&](int i) { return cells[static_cast<size_t>(i)]; };
    auto name = renderMethodFromName(cell(method));
    // Failed configurations have no figures; the table shows post-classification.
    if (!name || cell(error) != "\"\"" || (preIntegrated >= 0 && cell(preIntegrated) != "0"))
      continue;
    out.push_back({cell(world), *name, std::strtod(cell(step).c_str(), nullptr),
                   std::strtod(cell(median).c_str(), nullptr),
                   cell(psnr) == "inf" ? INFINITY : std::strtod(cell(psnr).c_str(), nullptr)});
  }
  return out;
}

std::string fixed(double v, int precision) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", precision, v);
  return text;
}

/// A sweep's parameter value with its unit.
std::string value(const std::string& sweep, double v) {
  const SweepInfo* info = findSweep(sweep);
  return info ? sweepValue(*info, v) : fixed(v, 2);
}

std::string signedDb(double v) {
  return (v < 0 ? "−" : "+") + fixed(std::abs(v), 1) + " dB";
}

}  // namespace

std::string methodTableMarkdown(const std::string& dir, const std::string& linkPrefix,
                                std::string& error) {
  std::vector<BenchFigure> bench = readBenchCsv(dir + "/results.csv");
  std::vector<SweepRow> sweeps;
  for (const SweepInfo& info : sweepList()) {
    std::string path = dir + "/sweep-" + info.name + ".csv";
    if (!fs::exists(path)) continue;
    std::vector<SweepRow> rows = readSweepCsv(path, error);
    if (!error.empty()) return {};
    sweeps.insert(sweeps.end(), rows.begin(), rows.end());
  }
  if (bench.empty() && sweeps.empty()) {
    error = dir + ": neither results.csv nor sweep-*.csv holds any rows";
    return {};
  }
  std::vector<std::string> worlds;
  for (const BenchFigure& f : bench)
    if (std::find(worlds.begin(), worlds.end(), f.world) == worlds.end()) worlds.push_back(f.world);
  std::vector<SweepSummary> summaries = summariseSweeps(sweeps);

  std::ostringstream md;
  md << "Generated by `volscene bench` from `results.csv` (the bench worlds) and `sweep-*.csv` "
        "(the stability sweeps); PSNR is against `reference` at the same size.\n\n"
     << "| method | for | bench worlds at step 1: ms per frame, PSNR | where it fails: the sweeps "
        "whose worst point is under "
     << fixed(kVisible, 0) << " dB and " << fixed(kNotableDrop, 0)
     << " dB or more below the best |\n|---|---|---|---|\n";
  for (const MethodPurpose& p : purposes) {
    md << "| `" << renderMethodName(p.method) << "` | " << p.purpose << " | ";
    std::string figures;
    for (const std::string& world : worlds)
      for (const BenchFigure& f : bench)
        if (f.world == world && f.method == p.method && f.step == 1.0)
          figures += (figures.empty() ? "" : "<br>") + world + ": " + fixed(f.medianMs, 1) + " ms" +
                     (std::isinf(f.psnr) ? "" : ", " + fixed(f.psnr, 1) + " dB");
    md << (figures.empty() ? "—" : figures) << " | ";
    std::vector<const SweepSummary*> drops;
    for (const SweepSummary& s : summaries)
      if (s.method == p.method &&
          (s.failures > 0 || (s.bestPsnr - s.worstPsnr >= kNotableDrop && s.worstPsnr < kVisible)))
        drops.push_back(&s);
    std::sort(drops.begin(), drops.end(), [](auto* a, auto* b) {
      return a->worstPsnr - a->bestPsnr < b->worstPsnr - b->bestPsnr;
    });
    std::string fails;
    for (const SweepSummary* s : drops) {
      fails += (fails.empty() ? "" : "<br>") + s->sweep + ": ";
      if (s->failures > 0) fails += std::to_string(s->failures) + " failed frames; ";
      fails += signedDb(s->worstPsnr - s->bestPsnr) + " at " + value(s->sweep, s->worstParameter) +
               " (" + fixed(s->worstPsnr, 1) + " dB; best " + fixed(s->bestPsnr, 1) + " at " +
               value(s->sweep, s->bestParameter);
      // The image changes along some sweeps; raycast at the same point tells the method's
      // failure from a harder image.
      for (const SweepRow& r : sweeps)
        if (p.method != RenderMethod::raycast && r.method == RenderMethod::raycast &&
            r.sweep == s->sweep && r.parameter == s->worstParameter)
          fails += "; raycast there " + fixed(r.psnr, 1);
      fails += ")";
    }
    if (p.method == RenderMethod::reference)
      fails = "the measure of the others";
    else if (fails.empty())
      fails = sweeps.empty() ? "—" : "nowhere in the sweeps";
    else
      fails += std::string("<br>why: ") + p.limits;
    md << fails << " |\n";
  }

  if (!sweeps.empty()) {
    md << "\nEach sweep's best → worst PSNR (dB) per method, at the parameter value:\n\n| sweep |";
    std::vector<RenderMethod> methods;
    for (const SweepSummary& s : summaries)
      if (std::find(methods.begin(), methods.end(), s.method) == methods.end())
        methods.push_back(s.method);
    for (RenderMethod m : methods) md << ' ' << renderMethodName(m) << " |";
    md << "\n|---|";
    for (size_t i = 0; i < methods.size(); ++i) md << "---|";
    md << '\n';
    for (const SweepInfo& info : sweepList()) {
      bool any = false;
      std::string cells;
      for (RenderMethod m : methods)
        for (const SweepSummary& s : summaries)
          if (s.sweep == info.name && s.method == m) {
            any = true;
            cells += ' ' + fixed(s.bestPsnr, 1) + " at " + sweepValue(info, s.bestParameter) +
                     " → " + fixed(s.worstPsnr, 1) + " at " + sweepValue(info, s.worstParameter) +
                     (s.failures > 0 ? ", " + std::to_string(s.failures) + " failed" : "") + " |";
          }
      if (!any) continue;
      md << "| [" << info.name << "](" << linkPrefix << "sweep-" << info.name
         << ".svg): " << info.stresses << " |" << cells << '\n';
    }
  }
  return md.str();
}

std::string writeMethodTable(const std::string& dir, const std::string& readme) {
  std::string error;
  std::string table = methodTableMarkdown(dir, "", error);
  if (!error.empty()) return error;
  std::ofstream out(dir + "/methods.md");
  if (!out) return dir + "/methods.md: cannot write";
  out << "# Methods\n\n" << table;
  if (readme.empty()) return {};

  std::ifstream in(readme);
  if (!in) return readme + ": cannot be read";
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  size_t begin = s.find(kBegin), end = s.find(kEnd);
  if (begin == std::string::npos || end == std::string::npos || end < begin)
    return readme + ": no " + kBegin + " … " + kEnd + " lines to put the method table between";
  std::error_code ec;
  fs::path from = fs::absolute(readme).parent_path();
  std::string prefix = fs::relative(fs::absolute(dir), from, ec).generic_string();
  if (ec || prefix.empty()) return readme + ": cannot link to " + dir;
  std::string inner = methodTableMarkdown(dir, prefix + "/", error);
  if (!error.empty()) return error;
  begin += std::string(kBegin).size();
  s = s.substr(0, begin) + "\n" + inner + s.substr(end);
  std::ofstream rewrite(readme);
  if (!(rewrite << s)) return readme + ": cannot write";
  return {};
}

}  // namespace volscene
