#include "render/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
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

// Times one configuration: a first frame (uploads and caches included), then the median
// of the timed frames.
BenchRow measure(World& world, const std::string& name, RenderSettings settings, int frames,
                 const RgbaImage* reference, RgbaImage* image) {
  BenchRow row;
  row.world = name;
  row.method = settings.method;
  row.step = settings.step;
  auto start = Clock::now();
  RenderResult first = world.render(settings);
  row.firstMs = msSince(start);
  if (!first.error.empty()) {
    row.error = first.error;
    return row;
  }
  std::vector<double> times;
  for (int i = 0; i < frames; ++i) {
    start = Clock::now();
    world.render(settings);
    times.push_back(msSince(start));
  }
  std::nth_element(times.begin(), times.begin() + static_cast<long>(times.size() / 2), times.end());
  row.medianMs = times.empty() ? row.firstMs : times[times.size() / 2];
  row.psnr = reference ? psnr(first.image, *reference) : std::numeric_limits<double>::infinity();
  if (image) *image = std::move(first.image);
  return row;
}

const char* curveColour(RenderMethod method) {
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
  }
  return "#7f7f7f";
}

// A Pareto chart: x = ms per frame on a log scale, y = PSNR in dB; one curve per method,
// its points labelled with their step.
std::string chartSvg(const std::string& world, const std::vector<const BenchRow*>& rows) {
  constexpr double w = 640, h = 420, left = 70, right = 20, top = 40, bottom = 50;
  double minMs = 1e30, maxMs = 0, minDb = 1e30, maxDb = 0;
  for (const BenchRow* r : rows) {
    if (!r->error.empty() || std::isinf(r->psnr)) continue;
    minMs = std::min(minMs, r->medianMs);
    maxMs = std::max(maxMs, r->medianMs);
    minDb = std::min(minDb, r->psnr);
    maxDb = std::max(maxDb, r->psnr);
  }
  if (maxMs <= 0) minMs = 1, maxMs = 10, minDb = 0, maxDb = 50;
  double x0 = std::floor(std::log10(std::max(minMs, 1e-3))),
         x1 = std::ceil(std::log10(maxMs * 1.01));
  if (x1 <= x0) x1 = x0 + 1;
  double y0 = std::floor(minDb / 5) * 5 - 5, y1 = std::ceil(maxDb / 5) * 5 + 5;
  auto px = [&](double ms) {
    return left + (std::log10(ms) - x0) / (x1 - x0) * (w - left - right);
  };
  auto py = [&](double db) { return top + (y1 - db) / (y1 - y0) * (h - top - bottom); };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n"
      << "<text x=\"" << w / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << world
      << ": speed against accuracy</text>\n";
  for (double e = x0; e <= x1; ++e) {
    double x = px(std::pow(10.0, e));
    svg << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << h - bottom
        << "\" stroke=\"#ddd\"/><text x=\"" << x << "\" y=\"" << h - bottom + 16
        << "\" text-anchor=\"middle\">" << number(std::pow(10.0, e), e < 0 ? 2 : 0) << "</text>\n";
  }
  for (double db = y0; db <= y1; db += 5) {
    double y = py(db);
    svg << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << w - right << "\" y2=\"" << y
        << "\" stroke=\"#ddd\"/><text x=\"" << left - 6 << "\" y=\"" << y + 4
        << "\" text-anchor=\"end\">" << db << "</text>\n";
  }
  svg << "<text x=\"" << w / 2 << "\" y=\"" << h - 12
      << "\" text-anchor=\"middle\">ms per frame (log)</text>\n"
      << "<text x=\"16\" y=\"" << h / 2 << "\" transform=\"rotate(-90 16 " << h / 2
      << ")\" text-anchor=\"middle\">PSNR against reference (dB)</text>\n";
  std::map<RenderMethod, std::vector<const BenchRow*>> curves;
  for (const BenchRow* r : rows)
    if (r->error.empty() && !std::isinf(r->psnr)) curves[r->method].push_back(r);
  int legend = 0;
  for (auto& [method, points] : curves) {
    std::sort(points.begin(), points.end(),
              [](auto* a, auto* b) { return a->medianMs < b->medianMs; });
    const char* colour = curveColour(method);
    svg << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (const BenchRow* p : points) svg << px(p->medianMs) << "," << py(p->psnr) << " ";
    svg << "\"/>\n";
    for (const BenchRow* p : points)
      svg << "<circle cx=\"" << px(p->medianMs) << "\" cy=\"" << py(p->psnr) << "\" r=\"4\" fill=\""
          << colour << "\"/><text x=\"" << px(p->medianMs) + 6 << "\" y=\"" << py(p->psnr) - 6
          << "\" font-size=\"10\">" << number(p->step, 2) << "</text>\n";
    svg << "<text x=\"" << w - right - 90 << "\" y=\"" << top + 16 + 16 * legend++ << "\" fill=\""
        << colour << "\">" << renderMethodName(method) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace

std::vector<BenchRow> runBench(const BenchOptions& options,
                               const std::function<void(const std::string&)>& progress) {
  std::vector<BenchRow> rows;
  for (const std::string& path : options.worlds) {
    auto world = World::load(path);
    if (!world->ok()) {
      BenchRow row;
      row.world = stem(path);
      row.error = world->diagnostics().str();
      rows.push_back(row);
      progress(path + ": does not load");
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
    progress(stem(path) + " reference " + number(rows.back().medianMs, 1) + " ms");
    for (RenderMethod method : options.methods)
      // Shear-warp takes one sample per voxel slice: a step does not change it.
      for (float step : method == RenderMethod::shearwarp ? std::vector<float>{1.0f} : options.steps) {
        settings.method = method;
        settings.step = step;
        rows.push_back(measure(*world, stem(path), settings, options.frames, &reference, nullptr));
        const BenchRow& row = rows.back();
        progress(stem(path) + " " + std::string(renderMethodName(method)) + " step " +
                 number(step, 2) + ": " +
                 (row.error.empty()
                      ? number(row.medianMs, 1) + " ms, " + number(row.psnr, 1) + " dB"
                      : row.error));
        if (!row.error.empty()) break;  // the other steps would fail the same way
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
  csv << "world,method,step,first_ms,median_ms,psnr_db,error\n";
  md << "| world | method | step | first ms | median ms | PSNR dB |\n|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<const BenchRow*>> byWorld;
  for (const BenchRow& r : rows) {
    std::string error = r.error.substr(0, r.error.find('\n'));
    csv << r.world << ',' << renderMethodName(r.method) << ',' << r.step << ','
        << number(r.firstMs, 2) << ',' << number(r.medianMs, 2) << ',' << number(r.psnr, 2) << ",\""
        << error << "\"\n";
    if (r.error.empty())
      md << "| " << r.world << " | " << renderMethodName(r.method) << " | " << number(r.step, 2)
         << " | " << number(r.firstMs, 1) << " | " << number(r.medianMs, 1) << " | "
         << number(r.psnr, 1) << " |\n";
    byWorld[r.world].push_back(&r);
  }
  for (const auto& [world, worldRows] : byWorld) {
    std::ofstream svg(dir + "/" + world + ".svg");
    if (!svg) return dir + "/" + world + ".svg: cannot write";
    svg << chartSvg(world, worldRows);
  }
  return {};
}

}  // namespace volscene
