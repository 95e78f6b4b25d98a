#include "render/bench_scaling.h"

#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "render/bench.h"
#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"

namespace volscene {
namespace {

constexpr ScalingAxis kAxes[] = {ScalingAxis::volumeSize, ScalingAxis::imageSize,
                                 ScalingAxis::triangles, ScalingAxis::volumes};

std::string fixed(double v, int precision) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", precision, v);
  return text;
}

// A small deterministic generator, so that every run draws the same triangles.
class Lcg {
 public:
  double next() {
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state_ >> 11) / static_cast<double>(uint64_t{1} << 53);
  }
  double in(double lo, double hi) { return lo + (hi - lo) * next(); }

 private:
  uint64_t state_ = 0x9e3779b97f4a7c15ull;
};

// `count` translucent triangles at random places and orientations in the volume's box,
// sized so that their total area (about 8 units², a depth of about two over the box's
// face) stays the same as their number grows; corners that would leave the box are held
// at its faces.
std::string trianglesText(int count) {
  Lcg random;
  double edge = std::sqrt(2.0 * 8.0 / std::max(count, 1));
  std::ostringstream coords, indices;
  for (int t = 0; t < count; ++t) {
    double c[3] = {random.in(-0.9, 0.9), random.in(-0.9, 0.9), random.in(-0.9, 0.9)};
    for (int v = 0; v < 3; ++v) {
      for (int a = 0; a < 3; ++a)
        coords << fixed(
                      std::clamp(c[a] + (v == 0 ? 0.0 : edge * random.in(-0.7, 0.7)), -0.95, 0.95),
                      4)
               << (a < 2 ? " " : ",");
      coords << (v < 2 ? " " : "\n");
    }
    indices << 3 * t << ' ' << 3 * t + 1 << ' ' << 3 * t + 2 << " -1," << (t % 8 == 7 ? "\n" : " ");
  }
  return "Shape {\n  appearance Appearance { material Material { diffuseColor 0.9 0.8 0.2 "
         "transparency 0.6 } }\n  geometry IndexedFaceSet { solid FALSE\n    coord Coordinate "
         "{ point [\n" +
         coords.str() + "] }\n    coordIndex [\n" + indices.str() + "] }\n}\n";
}

std::string volumeShape(const std::string& url) {
  return "Shape {\n  appearance Appearance { texture TransferFunction {\n"
         "    key [ 0 0.1 0.5 1 ] color [ 0 0 0, 0.2 0.4 1, 1 0.6 0.2, 1 1 0.9 ]\n"
         "    opacity [ 0 0.05 0.4 0.9 ] unitDistance 0.1 } }\n"
         "  geometry Volume { url \"" +
         url + "\" }\n}\n";
}

std::string volumeFileName(int size) {
  return "blobs-" + std::to_string(size) + ".nrrd";
}

// A fresh temporary folder, removed when this goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "volscene-scaling-XXXXXX");
    if (mkdtemp(pattern.data())) path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

const char* axisLabel(ScalingAxis axis) {
  switch (axis) {
    case ScalingAxis::volumeSize:
      return "volume edge N (N^3 voxels)";
    case ScalingAxis::imageSize:
      return "image side N (N x N pixels)";
    case ScalingAxis::triangles:
      return "translucent triangles";
    case ScalingAxis::volumes:
      return "volumes";
  }
  return "";
}

const char* axisTitle(ScalingAxis axis) {
  switch (axis) {
    case ScalingAxis::volumeSize:
      return "cost against volume size";
    case ScalingAxis::imageSize:
      return "cost against image size";
    case ScalingAxis::triangles:
      return "cost against translucent triangles";
    case ScalingAxis::volumes:
      return "cost against number of volumes";
  }
  return "";
}

}  // namespace

std::string_view scalingAxisName(ScalingAxis axis) {
  switch (axis) {
    case ScalingAxis::volumeSize:
      return "volume-size";
    case ScalingAxis::imageSize:
      return "image-size";
    case ScalingAxis::triangles:
      return "triangles";
    case ScalingAxis::volumes:
      return "volumes";
  }
  return "";
}

std::string scalingWorldText(ScalingAxis axis, int value, const std::string& volumeUrl) {
  std::string text =
      "#VRML V2.0 utf8\n"
      "NavigationInfo { headlight TRUE }\nBackground { skyColor 0 0 0 }\n"
      "Viewpoint { position 0.4 0.5 3.4 orientation -0.6 1 0 0.2 description \"scaling\" }\n";
  if (axis == ScalingAxis::volumes) {
    for (int i = 0; i < value; ++i) {
      // The corners of a 2 × 2 × 2 arrangement, each half the box and reaching a little
      // past the middle, so that neighbours overlap.
      auto offset = [&](int bit) { return (i >> bit) & 1 ? "0.45" : "-0.45"; };
      text += std::string("Transform { translation ") + offset(0) + " " + offset(1) + " " +
              offset(2) + " scale 0.5 0.5 0.5 children\n" + volumeShape(volumeUrl) + "}\n";
    }
    return text;
  }
  text += volumeShape(volumeUrl);
  if (axis == ScalingAxis::triangles) text += trianglesText(value);
  return text;
}

std::vector<ScalingRow> runScaling(const ScalingOptions& options,
                                   const std::function<void(const std::string&)>& progress) {
  std::vector<ScalingRow> rows;
  TempDir dir;
  auto valuesOf = [&](ScalingAxis axis) -> const std::vector<int>& {
    switch (axis) {
      case ScalingAxis::volumeSize:
        return options.volumeSizes;
      case ScalingAxis::imageSize:
        return options.imageSizes;
      case ScalingAxis::triangles:
        return options.triangleCounts;
      case ScalingAxis::volumes:
        return options.volumeCounts;
    }
    return options.volumeCounts;
  };
  size_t total = 0, done = 0;
  for (ScalingAxis axis : kAxes) total += valuesOf(axis).size() * options.methods.size();
  auto fail = [&](ScalingAxis axis, int value, const std::string& error) {
    for (RenderMethod method : options.methods) rows.push_back({axis, value, method, 0.0, error});
    done += options.methods.size();
    progress("[" + std::to_string(done) + "/" + std::to_string(total) + "] scaling " +
             std::string(scalingAxisName(axis)) + " " + std::to_string(value) + ": " + error);
  };
  // Each volume file is written once, when a point first needs it.
  auto volumeFile = [&](int size) -> std::string {
    std::string name = volumeFileName(size);
    std::string path = dir.path() + "/" + name;
    if (std::filesystem::exists(path)) return {};
    auto volume = generateVolume(GeneratedVolume::blobs, glm::ivec3(size));
    return writeNrrd(path, *volume, false);
  };
  for (ScalingAxis axis : kAxes)
    for (int value : valuesOf(axis)) {
      if (dir.path().empty()) {
        fail(axis, value, "no temporary folder could be made");
        continue;
      }
      int volumeSize = axis == ScalingAxis::volumeSize ? value : options.baseVolumeSize;
      int imageSize = axis == ScalingAxis::imageSize ? value : options.baseImageSize;
      if (std::string error = volumeFile(volumeSize); !error.empty()) {
        fail(axis, value, error);
        continue;
      }
      auto world = World::parse(scalingWorldText(axis, value, volumeFileName(volumeSize)),
                                dir.path() + "/scaling.wrl");
      if (!world->ok()) {
        fail(axis, value, world->diagnostics().str());
        continue;
      }
      for (RenderMethod method : options.methods) {
        RenderSettings settings;
        settings.width = settings.height = imageSize;
        settings.method = method;
        settings.threads = options.threads;
        FrameTiming timing = timeFrames([&] { return world->render(settings); }, options.frames);
        rows.push_back({axis, value, method, timing.medianMs, timing.error});
        progress("[" + std::to_string(++done) + "/" + std::to_string(total) + "] scaling " +
                 std::string(scalingAxisName(axis)) + " " + std::to_string(value) + " " +
                 std::string(renderMethodName(method)) + ": " +
                 (timing.error.empty() ? fixed(timing.medianMs, 1) + " ms" : timing.error));
      }
      // The large volumes are not kept once their point is measured.
      if (axis == ScalingAxis::volumeSize && value != options.baseVolumeSize) {
        std::error_code ec;
        std::filesystem::remove(dir.path() + "/" + volumeFileName(value), ec);
      }
    }
  return rows;
}

Chart scalingChart(ScalingAxis axis, const std::vector<ScalingRow>& rows) {
  Chart chart;
  chart.title = axisTitle(axis);
  chart.xLabel = axisLabel(axis);
  chart.yLabel = "ms per frame (log)";
  chart.logX = chart.logY = true;
  std::map<RenderMethod, ChartSeries> curves;
  for (const ScalingRow& r : rows) {
    if (r.axis != axis) continue;
    if (std::find(chart.xTicks.begin(), chart.xTicks.end(), r.value) == chart.xTicks.end())
      chart.xTicks.push_back(r.value);
    if (!r.error.empty()) continue;
    ChartSeries& s = curves[r.method];
    s.name = renderMethodName(r.method);
    s.colour = benchCurveColour(r.method);
    s.points.push_back({static_cast<double>(r.value), r.medianMs, ""});
  }
  std::sort(chart.xTicks.begin(), chart.xTicks.end());
  for (auto& [method, series] : curves) {
    std::sort(series.points.begin(), series.points.end(),
              [](const ChartPoint& a, const ChartPoint& b) { return a.x < b.x; });
    chart.series.push_back(std::move(series));
  }
  return chart;
}

std::string writeScalingResults(const std::vector<ScalingRow>& rows, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  for (ScalingAxis axis : kAxes) {
    std::string base = dir + "/scaling-" + std::string(scalingAxisName(axis));
    std::ostringstream csv;
    csv << "axis,value,method,median_ms,error\n";
    bool any = false;
    for (const ScalingRow& r : rows)
      if (r.axis == axis) {
        any = true;
        csv << scalingAxisName(axis) << ',' << r.value << ',' << renderMethodName(r.method) << ','
            << fixed(r.medianMs, 2) << ",\"" << r.error.substr(0, r.error.find('\n')) << "\"\n";
      }
    if (!any) continue;
    std::ofstream out(base + ".csv");
    if (!(out << csv.str())) return base + ".csv: cannot write";
    if (std::string error = writeChart(scalingChart(axis, rows), base); !error.empty())
      return error;
  }
  return {};
}

}  // namespace volscene
