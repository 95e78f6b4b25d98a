#include "render/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

namespace volscene {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

std::string number(double v, int precision) {
  if (std::isinf(v)) return "inf";
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(precision);
  out << v;
  return out.str();
}

BenchRow measure(World& world, const std::string& name, const RenderSettings& settings, int frames,
                 const RgbaImage* reference, RgbaImage* image) {
  BenchRow row;
  row.world = name;
  row.method = settings.method;
  row.step = settings.step;
  row.preIntegrated = settings.preIntegrated;
  FrameTiming timing = timeFrames([&] { return world.render(settings); }, frames);
  row.firstMs = timing.firstMs;
  row.medianMs = timing.medianMs;
  row.error = timing.error;
  if (!row.error.empty()) return row;
  row.psnr = reference ? psnr(timing.image, *reference) : std::numeric_limits<double>::infinity();
  if (image) *image = std::move(timing.image);
  return row;
}

// The methods with a pre-integrated classification (RenderSettings::preIntegrated); the
// others warn and fall back to post-classification.
bool hasPreIntegration(RenderMethod method) {
  return method == RenderMethod::raycast || method == RenderMethod::slices3d;
}

}  // namespace

FrameTiming timeFrames(const std::function<RenderResult()>& renderFrame, int frames) {
  FrameTiming timing;
  auto start = Clock::now();
  RenderResult first = renderFrame();
  timing.firstMs = msSince(start);
  if (!first.error.empty()) {
    timing.error = first.error;
    return timing;
  }
  std::vector<double> times;
  for (int i = 0; i < frames; ++i) {
    start = Clock::now();
    renderFrame();
    times.push_back(msSince(start));
  }
  std::nth_element(times.begin(), times.begin() + static_cast<long>(times.size() / 2), times.end());
  timing.medianMs = times.empty() ? timing.firstMs : times[times.size() / 2];
  timing.image = std::move(first.image);
  return timing;
}

const char* benchCurveColour(RenderMethod method) {
  switch (method) {
    case RenderMethod::reference:
      return "#000000";
    case RenderMethod::raycast:
      return "#1f77b4";
    case RenderMethod::slices3d:
      return "#2ca02c";
    case RenderMethod::slices2d:
      return "#d62728";
    case RenderMethod::shearwarp:
      return "#9467bd";
    case RenderMethod::cpuraycast:
      return "#ff7f0e";
    case RenderMethod::automatic:
      break;  // benches name the method they measure
  }
  return "#7f7f7f";
}

std::string benchCurveName(RenderMethod method, bool preIntegrated) {
  return std::string(renderMethodName(method)) + (preIntegrated ? " pre-int" : "");
}

Chart paretoChart(const std::string& world, const std::vector<const BenchRow*>& rows) {
  Chart chart;
  chart.title = world + ": speed against accuracy";
  chart.xLabel = "ms per frame (log)";
  chart.yLabel = "PSNR against reference (dB)";
  chart.logX = true;
  std::map<std::pair<RenderMethod, bool>, std::vector<const BenchRow*>> curves;
  for (const BenchRow* r : rows)
    if (r->error.empty() && !std::isinf(r->psnr))
      curves[{r->method, r->preIntegrated}].push_back(r);
  for (auto& [key, points] : curves) {
    std::sort(points.begin(), points.end(),
              [](auto* a, auto* b) { return a->medianMs < b->medianMs; });
    ChartSeries series;
    series.name = benchCurveName(key.first, key.second);
    series.colour = benchCurveColour(key.first);
    series.dashed = key.second;
    for (const BenchRow* p : points)
      series.points.push_back({p->medianMs, p->psnr, number(p->step, 2)});
    chart.series.push_back(std::move(series));
  }
  return chart;
}

std::vector<BenchRow> runBench(const BenchOptions& options,
                               const std::function<void(const std::string&)>& progress) {
  // The configurations of one world, in the order they run: each method over its steps,
  // then again pre-integrated where the method has it.
  struct Config {
    RenderMethod method;
    float step;
    bool preIntegrated;
  };
  std::vector<Config> configs;
  for (RenderMethod method : options.methods)
    for (bool pre : {false, true}) {
      if (pre && (!options.preIntegration || !hasPreIntegration(method))) continue;
      // Shear-warp takes one sample per voxel slice: a step does not change it.
      for (float step :
           method == RenderMethod::shearwarp ? std::vector<float>{1.0f} : options.steps)
        configs.push_back({method, step, pre});
    }
  size_t total = options.worlds.size() * (configs.size() + 1), done = 0;
  auto report = [&](const std::string& line) {
    progress("[" + std::to_string(++done) + "/" + std::to_string(total) + "] " + line);
  };
  std::vector<BenchRow> rows;
  for (const std::string& path : options.worlds) {
    auto world = World::load(path);
    if (!world->ok()) {
      BenchRow row;
      row.world = stem(path);
      row.error = world->diagnostics().str();
      rows.push_back(row);
      done += configs.size();
      report(path + ": does not load");
      continue;
    }
    RenderSettings settings;
    settings.width = options.width;
    settings.height = options.height;
    settings.threads = options.threads;
    settings.method = RenderMethod::reference;
    RgbaImage reference;
    rows.push_back(
        measure(*world, stem(path), settings, std::min(options.frames, 1), nullptr, &reference));
    report(stem(path) + " reference " + number(rows.back().medianMs, 1) + " ms");
    std::optional<RenderMethod> failed;
    for (const Config& config : configs) {
      if (failed == config.method) {  // the other steps would fail the same way
        ++done;
        continue;
      }
      settings.method = config.method;
      settings.step = config.step;
      settings.preIntegrated = config.preIntegrated;
      rows.push_back(measure(*world, stem(path), settings, options.frames, &reference, nullptr));
      const BenchRow& row = rows.back();
      report(stem(path) + " " + benchCurveName(config.method, config.preIntegrated) + " step " +
             number(config.step, 2) + ": " +
             (row.error.empty() ? number(row.medianMs, 1) + " ms, " + number(row.psnr, 1) + " dB"
                                : row.error));
      if (!row.error.empty()) failed = config.method;
    }
  }
  return rows;
}

std::string writeBenchResults(const std::vector<BenchRow>& rows, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  std::ofstream csv(dir + "/results.csv"), md(dir + "/results.md");
  if (!csv || !md) return dir + ": cannot write the results";
  csv << "world,method,preintegrated,step,first_ms,median_ms,psnr_db,error\n";
  md << "| world | method | pre-integrated | step | first ms | median ms | PSNR dB |\n"
        "|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<const BenchRow*>> byWorld;
  for (const BenchRow& r : rows) {
    std::string error = r.error.substr(0, r.error.find('\n'));
    csv << r.world << ',' << renderMethodName(r.method) << ',' << (r.preIntegrated ? 1 : 0) << ','
        << r.step << ',' << number(r.firstMs, 2) << ',' << number(r.medianMs, 2) << ','
        << number(r.psnr, 2) << ",\"" << error << "\"\n";
    if (r.error.empty())
      md << "| " << r.world << " | " << renderMethodName(r.method) << " | "
         << (r.preIntegrated ? "yes" : "no") << " | " << number(r.step, 2) << " | "
         << number(r.firstMs, 1) << " | " << number(r.medianMs, 1) << " | " << number(r.psnr, 1)
         << " |\n";
    byWorld[r.world].push_back(&r);
  }
  for (const auto& [world, worldRows] : byWorld) {
    std::string error = writeChart(paretoChart(world, worldRows), dir + "/" + world);
    if (!error.empty()) return error;
  }
  return {};
}

}  // namespace volscene
