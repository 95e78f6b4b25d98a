#include "render/sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>

#include "render/bench.h"
#include "render/chart.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;

// Exact enough for coordinates near 1e7 plus a few units.
std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

/// The parameter as the charts and tables print it.
std::string label(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// A dark blue background, so that an all-black frame is a failure and not the sky.
std::string header(glm::dvec3 position, double fieldOfViewDegrees = 45.0) {
  return "#VRML V2.0 utf8\nNavigationInfo { headlight FALSE }\n"
         "Background { skyColor 0.12 0.12 0.18 }\nViewpoint { position " +
         num(position.x) + " " + num(position.y) + " " + num(position.z) + " fieldOfView " +
         num(fieldOfViewDegrees * kPi / 180.0) + " }\n";
}

// The head phantom as the bench's hybrid world classifies it: soft tissue faint, bone dense.
const std::string headShape = R"(Shape {
  appearance Appearance {
    texture TransferFunction {
      key [ 0 0.05 0.25 0.5 1 ] color [ 0 0 0, 0.3 0.3 0.4, 0.9 0.6 0.5, 1 0.9 0.8, 1 1 1 ]
      opacity [ 0 0.02 0.08 0.3 0.6 ]
      unitDistance 0.1
    }
  }
  geometry Volume { url "head.nrrd" }
}
)";

// A translucent unlit square (emissive, no lights) parallel to the volume's z slices.
std::string square(double z) {
  std::string s = num(z);
  return "Shape { appearance Appearance { material Material { diffuseColor 0 0 0 "
         "emissiveColor 0.9 0.7 0.2 transparency 0.5 } }\n  geometry IndexedFaceSet { solid "
         "FALSE coord Coordinate { point [ -0.6 -0.6 " +
         s + ", 0.6 -0.6 " + s + ", 0.6 0.6 " + s + ", -0.6 0.6 " + s +
         " ] } coordIndex [ 0 1 2 3 -1 ] } }\n";
}

// `bands` opaque shells alternating orange and blue over the value range, with empty gaps
// between them: 4·bands classification edges.
std::string bandedShape(int bands) {
  std::string key, color, opacity;
  for (int i = 0; i <= 2 * bands; ++i) {
    key += num(static_cast<double>(i) / (2 * bands)) + " ";
    color += (i % 4 == 1 ? "1 0.6 0.2, " : "0.2 0.5 1, ");
    opacity += (i % 2 ? "0.4 " : "0 ");
  }
  return "Shape { appearance Appearance { texture TransferFunction { key [ " + key + "] color [ " +
         color + "] opacity [ " + opacity + "] } }\n  geometry Volume { url \"sphere.nrrd\" } }\n";
}

std::string thinShape(int depth) {
  return R"(Shape { appearance Appearance { texture TransferFunction {
  key [ 0 0.3 1 ] color [ 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9 ] opacity [ 0 0.3 0.8 ] } }
  geometry Volume { url "thin-)" +
         std::to_string(depth) + ".nrrd\" } }\n";
}

/// One point of a sweep: the world, and the orbit that turns the camera about the world's
/// vertical axis through its centre (the viewpoint itself looks down −z).
struct SweepCase {
  std::string text;
  float orbit = 0.0f;
};

SweepCase makeCase(const std::string& sweep, double value, int side) {
  // Voxel spacing of the cubic volumes, which span [-1, 1].
  double h = 2.0 / side;
  if (sweep == "angle") return {header({0, 0, 3.5}) + headShape, static_cast<float>(value)};
  // Turned off the z axis, which slices3d and slices2d would sample alike.
  if (sweep == "inside") return {header({0.07, 0.05, value}) + headShape, 10.0f};
  if (sweep == "polygon") {
    // Offset from the centre plane of slice side/2 along z, in voxel spacings.
    double z = -1.0 + (side / 2 + 0.5 + value) * h;
    // Looking along z, so that both slicers' planes are parallel to the square.
    return {header({0, 0, 3.5}) + headShape + square(z), 0.0f};
  }
  if (sweep == "thin") return {header({0, 0, 3.5}) + thinShape(static_cast<int>(value)), 30.0f};
  if (sweep == "tf-bands")
    return {header({0, 0, 3.5}) + bandedShape(static_cast<int>(value)), 20.0f};
  if (sweep == "fov") {
    // Far enough that the volume about fills the image.
    double distance = 1.0 + 1.1 / std::tan(value * kPi / 360.0);
    return {header({0, 0, distance}, value) + headShape, 15.0f};
  }
  if (sweep == "overlap") {
    // The head and a two-band sphere, `value` apart along x.
    auto at = [&](double x, const std::string& shape) {
      return "Transform { translation " + num(x) + " 0 0 children [\n" + shape + "] }\n";
    };
    return {header({0, 0, 4.5}) + at(-value / 2, headShape) + at(value / 2, bandedShape(2)), 20.0f};
  }
  // "far": the volume and the viewer both moved by value along every axis.
  return {header({value, value, value + 3.5}) + "Transform { translation " + num(value) + " " +
              num(value) + " " + num(value) + " children [\n" + headShape + "] }\n",
          15.0f};
}

std::string writeVolumes(const fs::path& dir, int side) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return dir.string() + ": " + ec.message();
  auto write = [&](const std::string& name, GeneratedVolume kind, glm::ivec3 dims) {
    auto volume = generateVolume(kind, dims);
    if (!volume) return name + ": could not be generated";
    return writeNrrd((dir / name).string(), *volume, false);
  };
  std::string error = write("head.nrrd", GeneratedVolume::sheppLogan, glm::ivec3(side));
  if (error.empty())
    error = write("sphere.nrrd", GeneratedVolume::sphereDistance, glm::ivec3(side));
  for (double depth : findSweep("thin")->values)
    if (error.empty())
      error = write("thin-" + label(depth) + ".nrrd", GeneratedVolume::sphereDistance,
                    glm::ivec3(side, side, static_cast<int>(depth)));
  return error;
}

/// Checks a frame for NaN pixels and an all-black image.
void inspect(const RgbaImage& image, SweepRow& row) {
  bool black = !image.empty();
  for (const glm::vec4& p : image.pixels) {
    if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) || !std::isfinite(p.a))
      ++row.nonFinite;
    if (p.r > 0.5f / 255.0f || p.g > 0.5f / 255.0f || p.b > 0.5f / 255.0f) black = false;
  }
  row.black = black;
}

bool failed(const SweepRow& row) {
  return !row.error.empty() || row.nonFinite > 0 || row.black || std::isnan(row.psnr);
}

// PSNR against the parameter, the parameter's values evenly spaced (they are not evenly
// spread in most sweeps); a failed point is marked "failed" below the lowest curve.
Chart sweepChart(const SweepInfo& info, const std::vector<const SweepRow*>& rows) {
  constexpr double cap = 80.0;  // identical images (+inf) and near-identical ones
  std::vector<double> values;
  for (const SweepRow* r : rows)
    if (std::find(values.begin(), values.end(), r->parameter) == values.end())
      values.push_back(r->parameter);
  std::sort(values.begin(), values.end());
  double lowest = cap;
  for (const SweepRow* r : rows)
    if (r->method != RenderMethod::reference && !failed(*r)) lowest = std::min(lowest, r->psnr);
  Chart chart;
  chart.title = "sweep " + info.name + ": " + info.stresses;
  chart.xLabel = info.parameter;
  chart.yLabel = "PSNR against reference (dB)";
  for (size_t i = 0; i < values.size(); ++i) {
    chart.xTicks.push_back(static_cast<double>(i));
    chart.xTickLabels.push_back(label(values[i]));
  }
  std::map<RenderMethod, std::vector<const SweepRow*>> curves;
  for (const SweepRow* r : rows)
    if (r->method != RenderMethod::reference) curves[r->method].push_back(r);
  for (auto& [method, points] : curves) {
    std::sort(points.begin(), points.end(),
              [](auto* a, auto* b) { return a->parameter < b->parameter; });
    ChartSeries series;
    series.name = std::string(renderMethodName(method));
    series.colour = benchCurveColour(method);
    for (const SweepRow* p : points) {
      double x = static_cast<double>(std::find(values.begin(), values.end(), p->parameter) -
                                     values.begin());
      if (failed(*p))
        series.points.push_back({x, lowest - 5.0, "failed"});
      else
        series.points.push_back({x, std::min(p->psnr, cap), ""});
    }
    chart.series.push_back(std::move(series));
  }
  return chart;
}

std::string csvNumber(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", v);
  return text;
}

double parseNumber(const std::string& text) {
  if (text == "inf") return std::numeric_limits<double>::infinity();
  if (text == "-inf") return -std::numeric_limits<double>::infinity();
  if (text == "nan") return std::numeric_limits<double>::quiet_NaN();
  return std::strtod(text.c_str(), nullptr);
}

}  // namespace

const std::vector<SweepInfo>& sweepList() {
  static const std::vector<SweepInfo> sweeps = [] {
    std::vector<double> angles;
    for (int a = 0; a <= 90; a += 5) angles.push_back(a);
    return std::vector<SweepInfo>{
        {"angle", "view angle about the volume's y axis (degrees)",
         "object-aligned stack and principal-axis switch", angles, "°"},
        {"inside",
         "camera distance from the volume's centre (box half-width 1)",
         "the camera entering the volume",
         {3, 2, 1.5, 1.25, 1, 0.9, 0.75, 0.5, 0.25, 0},
         " from the centre"},
        {"polygon",
         "translucent square's offset from a slice's centre plane (voxels)",
         "polygons on or near slice planes",
         {0, 0.001, 0.01, 0.05, 0.1, 0.25, 0.5},
         " voxel off"},
        {"thin", "volume depth (voxels)", "very thin volumes", {1, 2, 3, 4, 8}, "-voxel slab"},
        {"tf-bands",
         "opaque bands in the transfer function",
         "high-frequency classification (undersampling)",
         {1, 2, 4, 8, 16, 32},
         "-band TF"},
        {"fov",
         "field of view (degrees)",
         "extreme fields of view",
         {5, 10, 20, 45, 90, 120, 150},
         "°"},
        {"far",
         "distance of volume and viewer from the origin (per axis)",
         "large world coordinates",
         {0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7},
         " from the origin"},
        {"overlap",
         "distance between the centres of two volumes (box width 2)",
         "two volumes sharing space",
         {2.5, 2, 1.5, 1, 0.5, 0},
         " apart"},
    };
  }();
  return sweeps;
}

const SweepInfo* findSweep(std::string_view name) {
  for (const SweepInfo& info : sweepList())
    if (info.name == name) return &info;
  return nullptr;
}

std::string sweepValue(const SweepInfo& info, double value) {
  return label(value) + info.unit;
}

std::vector<SweepRow> runSweeps(const SweepOptions& options,
                                const std::function<void(const std::string&)>& progress) {
  std::vector<SweepRow> rows;
  fs::path dir = options.workDir;
  if (dir.empty())
    dir = fs::temp_directory_path() / ("volscene-sweeps-" + std::to_string(std::random_device{}()));
  std::string error = writeVolumes(dir, options.volumeSide);
  for (const SweepInfo& info : sweepList()) {
    if (!options.only.empty() &&
        std::find(options.only.begin(), options.only.end(), info.name) == options.only.end())
      continue;
    // Points that differ only in the orbit share one world (and its GL context).
    std::string text;
    std::unique_ptr<World> world;
    for (double value : info.values) {
      SweepCase point = makeCase(info.name, value, options.volumeSide);
      if (!world || point.text != text) {
        text = point.text;
        world = World::parse(text, (dir / (info.name + ".wrl")).string());
      }
      RenderSettings settings;
      settings.width = settings.height = options.size;
      settings.threads = options.threads;
      settings.orbitDegrees = point.orbit;
      RgbaImage reference;
      std::string line = info.name + " " + label(value) + ":";
      for (size_t m = 0; m <= options.methods.size(); ++m) {
        SweepRow row;
        row.sweep = info.name;
        row.parameter = value;
        row.method = m == 0 ? RenderMethod::reference : options.methods[m - 1];
        settings.method = row.method;
        settings.step = m == 0 ? 1.0f : options.step;
        if (!error.empty()) {
          row.error = error;
        } else if (!world->ok()) {
          row.error = world->diagnostics().str();
        } else {
          auto start = Clock::now();
          RenderResult result = world->render(settings);
          row.ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
          row.error = result.error;
          if (row.error.empty() && result.image.empty()) row.error = "no image";
          if (row.error.empty()) {
            inspect(result.image, row);
            if (m == 0) {
              reference = std::move(result.image);
              row.psnr = std::numeric_limits<double>::infinity();
            } else {
              row.psnr = psnr(result.image, reference);
            }
          }
        }
        line += " " + std::string(renderMethodName(row.method)) + " " +
                (failed(row) ? std::string("FAILED") : csvNumber(row.psnr));
        rows.push_back(std::move(row));
      }
      progress(line);
    }
  }
  if (options.workDir.empty()) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  return rows;
}

std::string writeSweepResults(const std::vector<SweepRow>& rows, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  std::map<std::string, std::vector<const SweepRow*>> bySweep;
  for (const SweepRow& r : rows) bySweep[r.sweep].push_back(&r);
  for (const auto& [name, sweepRows] : bySweep) {
    const SweepInfo* info = findSweep(name);
    if (!info) return name + ": not a sweep";
    std::string base = dir + "/sweep-" + name;
    std::ofstream csv(base + ".csv");
    if (!csv) return base + ".csv: cannot be written";
    csv << "sweep,parameter,method,psnr_db,non_finite,black,ms,error\n";
    for (const SweepRow* r : sweepRows) {
      std::string error = r->error.substr(0, r->error.find('\n'));
      std::replace(error.begin(), error.end(), '"', '\'');
      csv << r->sweep << ',' << num(r->parameter) << ',' << renderMethodName(r->method) << ','
          << csvNumber(r->psnr) << ',' << r->nonFinite << ',' << (r->black ? 1 : 0) << ','
          << csvNumber(r->ms) << ",\"" << error << "\"\n";
    }
    csv.close();
    std::string error = writeChart(sweepChart(*info, sweepRows), base);
    if (!error.empty()) return error;
  }
  return {};
}

std::vector<SweepRow> readSweepCsv(const std::string& path, std::string& error) {
  std::vector<SweepRow> rows;
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot be read";
    return rows;
  }
  std::string line;
  std::getline(in, line);  // the header
  for (int lineNumber = 2; std::getline(in, line); ++lineNumber) {
    std::vector<std::string> cells;
    size_t at = 0;
    for (int c = 0; c < 7; ++c) {
      size_t comma = line.find(',', at);
      if (comma == std::string::npos) break;
      cells.push_back(line.substr(at, comma - at));
      at = comma + 1;
    }
    auto method = cells.size() == 7 ? renderMethodFromName(cells[2]) : std::nullopt;
    if (!method) {
      error = path + ":" + std::to_string(lineNumber) + ": not a sweep row";
      return {};
    }
    SweepRow row;
    row.sweep = cells[0];
    row.parameter = parseNumber(cells[1]);
    row.method = *method;
    row.psnr = parseNumber(cells[3]);
    row.nonFinite = static_cast<size_t>(parseNumber(cells[4]));
    row.black = cells[5] == "1";
    row.ms = parseNumber(cells[6]);
    std::string rest = line.substr(at);
    if (rest.size() >= 2 && rest.front() == '"') row.error = rest.substr(1, rest.size() - 2);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<SweepSummary> summariseSweeps(const std::vector<SweepRow>& rows) {
  std::vector<SweepSummary> out;
  for (const SweepRow& r : rows) {
    if (r.method == RenderMethod::reference) continue;
    auto it = std::find_if(out.begin(), out.end(), [&](const SweepSummary& s) {
      return s.sweep == r.sweep && s.method == r.method;
    });
    if (it == out.end()) {
      SweepSummary s;
      s.sweep = r.sweep;
      s.method = r.method;
      s.worstPsnr = std::numeric_limits<double>::infinity();
      s.bestPsnr = -std::numeric_limits<double>::infinity();
      out.push_back(s);
      it = out.end() - 1;
    }
    if (failed(r)) {
      ++it->failures;
      continue;
    }
    if (r.psnr > it->bestPsnr) {
      it->bestPsnr = r.psnr;
      it->bestParameter = r.parameter;
    }
    if (r.psnr < it->worstPsnr) {
      it->worstPsnr = r.psnr;
      it->worstParameter = r.parameter;
    }
  }
  return out;
}

}  // namespace volscene
