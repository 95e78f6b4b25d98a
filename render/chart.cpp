#include "render/chart.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace volscene {
namespace {

constexpr double kLineHalfWidth = 1.0;
constexpr double kMarkerRadius = 4.0;
constexpr double kDashOn = 6.0, kDashOff = 4.0;
constexpr int kLegendLine = 18;

std::string tickText(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

glm::vec3 parseColour(const std::string& hex) {
  unsigned r = 0, g = 0, b = 0;
  if (hex.size() != 7 || std::sscanf(hex.c_str(), "#%2x%2x%2x", &r, &g, &b) != 3)
    return glm::vec3(0.0f);
  return glm::vec3(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)) / 255.0f;
}

// 1, 2 or 5 times a power of ten, near `raw`.
double niceStep(double raw) {
  double p = std::pow(10.0, std::floor(std::log10(raw)));
  double m = raw / p;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

// The range [lo, hi] (log10 units on a log axis) and its ticks in data units.
void axis(double min, double max, bool log, double& lo, double& hi, std::vector<double>& ticks) {
  if (log) {
    lo = std::floor(std::log10(min));
    hi = std::ceil(std::log10(max));
    if (hi <= lo) hi = lo + 1;
    for (double e = lo; e <= hi; ++e) {
      double decade = std::pow(10.0, e);
      ticks.push_back(decade);
      // Two decades or fewer read better with the 2s and 5s between.
      if (hi - lo <= 2 && e < hi)
        for (double m : {2.0, 5.0}) ticks.push_back(m * decade);
    }
    return;
  }
  double range = max - min;
  if (range <= 0) range = std::max(std::abs(max), 1.0);
  double step = niceStep(range / 5);
  lo = std::floor(min / step) * step - step;
  hi = std::ceil(max / step) * step + step;
  for (double v = lo; v <= hi + step * 1e-6; v += step) ticks.push_back(v);
}

// Coverage-blended drawing into an opaque image.
class Raster {
 public:
  explicit Raster(RgbaImage& image) : image_(image) {}

  void blend(int x, int y, glm::vec3 colour, double coverage) {
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height || coverage <= 0) return;
    glm::vec4& p = image_.at(x, y);
    float c = static_cast<float>(std::min(coverage, 1.0));
    p = glm::vec4(glm::mix(glm::vec3(p), colour, c), 1.0f);
  }

  void segment(glm::dvec2 a, glm::dvec2 b, glm::vec3 colour, double halfWidth) {
    glm::dvec2 lo = glm::min(a, b) - (halfWidth + 1), hi = glm::max(a, b) + (halfWidth + 1);
    glm::dvec2 ab = b - a;
    double len2 = glm::dot(ab, ab);
    for (int y = static_cast<int>(std::floor(lo.y)); y <= static_cast<int>(hi.y); ++y)
      for (int x = static_cast<int>(std::floor(lo.x)); x <= static_cast<int>(hi.x); ++x) {
        glm::dvec2 p(x + 0.5, y + 0.5);
        double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
        double d = glm::length(p - (a + t * ab));
        blend(x, y, colour, halfWidth + 0.5 - d);
      }
  }

  // A dashed polyline keeps its dash phase across its corners.
  void dashed(const std::vector<glm::dvec2>& points, glm::vec3 colour, double halfWidth) {
    double phase = 0;
    for (size_t i = 1; i < points.size(); ++i) {
      glm::dvec2 a = points[i - 1], d = points[i] - a;
      double len = glm::length(d);
      double s = 0;
      while (s < len) {
        double period = std::fmod(phase + s, kDashOn + kDashOff);
        double run = period < kDashOn ? kDashOn - period : kDashOn + kDashOff - period;
        double e = std::min(len, s + run);
        if (period < kDashOn) segment(a + d * (s / len), a + d * (e / len), colour, halfWidth);
        s = e;
      }
      phase += len;
    }
  }

  void disc(glm::dvec2 c, double radius, glm::vec3 colour) {
    for (int y = static_cast<int>(c.y - radius - 1); y <= static_cast<int>(c.y + radius + 1); ++y)
      for (int x = static_cast<int>(c.x - radius - 1); x <= static_cast<int>(c.x + radius + 1); ++x)
        blend(x, y, colour, radius + 0.5 - glm::length(glm::dvec2(x + 0.5, y + 0.5) - c));
  }

 private:
  RgbaImage& image_;
};

// A TrueType font OpenImageIO can render with, or empty.
std::string findFont() {
  for (const char* path :
       {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
    if (std::filesystem::exists(path)) return path;
  return {};
}

struct Label {
  glm::dvec2 at;
  std::string text;
  int size = 12;
  OIIO::ImageBufAlgo::TextAlignX align = OIIO::ImageBufAlgo::TextAlignX::Left;
  glm::vec3 colour{0.0f};
};

// The text of the chart, laid out once for both writers.
struct Labels {
  std::vector<Label> labels;
  /// The y axis's label, drawn rotated a quarter turn anticlockwise about `at`.
  Label yAxis;
};

Labels chartLabels(const Chart& chart, const ChartLayout& l) {
  using Align = OIIO::ImageBufAlgo::TextAlignX;
  Labels out;
  out.labels.push_back({{l.width / 2, 22}, chart.title, 15, Align::Center});
  const bool named =
      chart.xTickLabels.size() == chart.xTicks.size() && l.xTicks.size() == chart.xTicks.size();
  for (size_t i = 0; i < l.xTicks.size(); ++i)
    out.labels.push_back(
        {{l.toPixel(l.xTicks[i], l.logY ? std::pow(10.0, l.y0) : l.y0).x, l.height - l.bottom + 16},
         named ? chart.xTickLabels[i] : tickText(l.xTicks[i]),
         12,
         Align::Center});
  for (double t : l.yTicks)
    out.labels.push_back({{l.left - 6, l.toPixel(l.logX ? std::pow(10.0, l.x0) : l.x0, t).y + 4},
                          tickText(t),
                          12,
                          Align::Right});
  out.labels.push_back({{l.left + (l.width - l.left - l.right) / 2, l.height - 12},
                        chart.xLabel,
                        12,
                        Align::Center});
  out.yAxis = {{16, l.top + (l.height - l.top - l.bottom) / 2}, chart.yLabel, 12, Align::Center};
  int row = 0;
  for (const ChartSeries& s : chart.series) {
    glm::vec3 colour = parseColour(s.colour);
    out.labels.push_back({{l.width - l.right + 12 + kLegendLine + 6, l.top + 16 + 16.0 * row++},
                          s.name,
                          12,
                          Align::Left,
                          colour});
    for (const ChartPoint& p : s.points)
      if (!p.label.empty() && chartShows(chart, p)) {
        glm::dvec2 at = l.toPixel(p.x, p.y);
        out.labels.push_back({{at.x + 6, at.y - 6}, p.label, 10, Align::Left, colour});
      }
  }
  return out;
}

std::vector<glm::dvec2> seriesPixels(const Chart& chart, const ChartLayout& l,
                                     const ChartSeries& s) {
  std::vector<glm::dvec2> pixels;
  for (const ChartPoint& p : s.points)
    if (chartShows(chart, p)) pixels.push_back(l.toPixel(p.x, p.y));
  return pixels;
}

}  // namespace

glm::dvec2 ChartLayout::toPixel(double x, double y) const {
  double u = logX ? std::log10(x) : x, v = logY ? std::log10(y) : y;
  return {left + (u - x0) / (x1 - x0) * (width - left - right),
          top + (y1 - v) / (y1 - y0) * (height - top - bottom)};
}

bool chartShows(const Chart& chart, const ChartPoint& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && (!chart.logX || p.x > 0) &&
         (!chart.logY || p.y > 0);
}

ChartLayout layoutChart(const Chart& chart) {
  ChartLayout l;
  l.logX = chart.logX;
  l.logY = chart.logY;
  double minX = 1e300, maxX = -1e300, minY = 1e300, maxY = -1e300;
  for (const ChartSeries& s : chart.series)
    for (const ChartPoint& p : s.points)
      if (chartShows(chart, p)) {
        minX = std::min(minX, p.x), maxX = std::max(maxX, p.x);
        minY = std::min(minY, p.y), maxY = std::max(maxY, p.y);
      }
  for (double t : chart.xTicks)
    if (std::isfinite(t) && (!chart.logX || t > 0))
      minX = std::min(minX, t), maxX = std::max(maxX, t);
  if (minX > maxX) minX = 1, maxX = 10;
  if (minY > maxY) minY = 1, maxY = 10;
  axis(minY, maxY, chart.logY, l.y0, l.y1, l.yTicks);
  if (chart.xTicks.empty()) {
    axis(minX, maxX, chart.logX, l.x0, l.x1, l.xTicks);
  } else {
    // Given ticks: the axis spans them and the data, with a little room at each end.
    double lo = chart.logX ? std::log10(minX) : minX, hi = chart.logX ? std::log10(maxX) : maxX;
    double pad = hi > lo ? (hi - lo) * 0.05 : 0.5;
    l.x0 = lo - pad;
    l.x1 = hi + pad;
    for (double t : chart.xTicks)
      if (std::isfinite(t) && (!chart.logX || t > 0)) l.xTicks.push_back(t);
  }
  return l;
}

std::string chartSvg(const Chart& chart) {
  ChartLayout l = layoutChart(chart);
  Labels labels = chartLabels(chart, l);
  glm::dvec2 corner0 = {l.left, l.top}, corner1 = {l.width - l.right, l.height - l.bottom};
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << l.width << "\" height=\""
      << l.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (double t : l.xTicks) {
    double x = l.toPixel(t, l.logY ? 1.0 : 0.0).x;
    svg << "<line x1=\"" << x << "\" y1=\"" << corner0.y << "\" x2=\"" << x << "\" y2=\""
        << corner1.y << "\" stroke=\"#ddd\"/>\n";
  }
  for (double t : l.yTicks) {
    double y = l.toPixel(l.logX ? 1.0 : 0.0, t).y;
    svg << "<line x1=\"" << corner0.x << "\" y1=\"" << y << "\" x2=\"" << corner1.x << "\" y2=\""
        << y << "\" stroke=\"#ddd\"/>\n";
  }
  svg << "<rect x=\"" << corner0.x << "\" y=\"" << corner0.y << "\" width=\""
      << corner1.x - corner0.x << "\" height=\"" << corner1.y - corner0.y
      << "\" fill=\"none\" stroke=\"#000\"/>\n";
  int row = 0;
  for (const ChartSeries& s : chart.series) {
    std::vector<glm::dvec2> pixels = seriesPixels(chart, l, s);
    svg << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\""
        << 2 * kLineHalfWidth << "\"" << (s.dashed ? " stroke-dasharray=\"6 4\"" : "")
        << " points=\"";
    for (glm::dvec2 p : pixels) svg << p.x << "," << p.y << " ";
    svg << "\"/>\n";
    for (glm::dvec2 p : pixels)
      svg << "<circle cx=\"" << p.x << "\" cy=\"" << p.y << "\" r=\"" << kMarkerRadius
          << "\" fill=\"" << s.colour << "\"/>\n";
    double y = l.top + 16.0 * row++ + 12;
    svg << "<line x1=\"" << l.width - l.right + 12 << "\" y1=\"" << y << "\" x2=\""
        << l.width - l.right + 12 + kLegendLine << "\" y2=\"" << y << "\" stroke=\"" << s.colour
        << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"6 4\"" : "") << "/>\n";
  }
  auto anchor = [](OIIO::ImageBufAlgo::TextAlignX a) {
    return a == OIIO::ImageBufAlgo::TextAlignX::Center  ? "middle"
           : a == OIIO::ImageBufAlgo::TextAlignX::Right ? "end"
                                                        : "start";
  };
  auto colour = [](glm::vec3 c) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "#%02x%02x%02x", static_cast<int>(std::lround(c.r * 255)),
                  static_cast<int>(std::lround(c.g * 255)),
                  static_cast<int>(std::lround(c.b * 255)));
    return std::string(hex);
  };
  for (const Label& t : labels.labels)
    svg << "<text x=\"" << t.at.x << "\" y=\"" << t.at.y << "\" text-anchor=\"" << anchor(t.align)
        << "\" font-size=\"" << t.size << "\" fill=\"" << colour(t.colour) << "\">"
        << escapeXml(t.text) << "</text>\n";
  const Label& y = labels.yAxis;
  svg << "<text x=\"" << y.at.x << "\" y=\"" << y.at.y << "\" transform=\"rotate(-90 " << y.at.x
      << " " << y.at.y << ")\" text-anchor=\"middle\">" << escapeXml(y.text) << "</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

ChartRaster rasteriseChart(const Chart& chart) {
  ChartLayout l = layoutChart(chart);
  ChartRaster out;
  out.image = RgbaImage(static_cast<int>(l.width), static_cast<int>(l.height), glm::vec4(1.0f));
  Raster raster(out.image);
  glm::dvec2 c0 = {l.left, l.top}, c1 = {l.width - l.right, l.height - l.bottom};
  glm::vec3 grid(0xdd / 255.0f), black(0.0f);
  // Grid and frame lines sit on pixel centres so that they stay one pixel sharp.
  auto sharp = [](double v) { return std::floor(v) + 0.5; };
  for (double t : l.xTicks) {
    double x = sharp(l.toPixel(t, l.logY ? 1.0 : 0.0).x);
    raster.segment({x, c0.y}, {x, c1.y}, grid, 0.5);
  }
  for (double t : l.yTicks) {
    double y = sharp(l.toPixel(l.logX ? 1.0 : 0.0, t).y);
    raster.segment({c0.x, y}, {c1.x, y}, grid, 0.5);
  }
  glm::dvec2 f0(sharp(c0.x), sharp(c0.y)), f1(sharp(c1.x), sharp(c1.y));
  raster.segment(f0, {f1.x, f0.y}, black, 0.5);
  raster.segment({f1.x, f0.y}, f1, black, 0.5);
  raster.segment(f1, {f0.x, f1.y}, black, 0.5);
  raster.segment({f0.x, f1.y}, f0, black, 0.5);
  int row = 0;
  for (const ChartSeries& s : chart.series) {
    glm::vec3 colour = parseColour(s.colour);
    std::vector<glm::dvec2> pixels = seriesPixels(chart, l, s);
    if (s.dashed)
      raster.dashed(pixels, colour, kLineHalfWidth);
    else
      for (size_t i = 1; i < pixels.size(); ++i)
        raster.segment(pixels[i - 1], pixels[i], colour, kLineHalfWidth);
    for (glm::dvec2 p : pixels) raster.disc(p, kMarkerRadius, colour);
    double y = l.top + 16.0 * row++ + 12;
    std::vector<glm::dvec2> key{{l.width - l.right + 12, y},
                                {l.width - l.right + 12 + kLegendLine, y}};
    if (s.dashed)
      raster.dashed(key, colour, kLineHalfWidth);
    else
      raster.segment(key[0], key[1], colour, kLineHalfWidth);
  }

  std::string font = findFont();
  if (font.empty()) return out;
  Labels labels = chartLabels(chart, l);
  OIIO::ImageBuf buffer(
      OIIO::ImageSpec(out.image.width, out.image.height, 4, OIIO::TypeDesc::FLOAT),
      out.image.pixels.data());
  bool ok = true;
  for (const Label& t : labels.labels) {
    float colour[4] = {t.colour.r, t.colour.g, t.colour.b, 1.0f};
    if (!t.text.empty())
      ok = OIIO::ImageBufAlgo::render_text(buffer, static_cast<int>(t.at.x),
                                           static_cast<int>(t.at.y), t.text, t.size, font, colour,
                                           t.align) &&
           ok;
  }
  // The y label is drawn level into a strip of its own, turned, and pasted in.
  const Label& y = labels.yAxis;
  int length = static_cast<int>(l.height - l.top - l.bottom);
  if (!y.text.empty() && length > 0) {
    OIIO::ImageBuf strip(OIIO::ImageSpec(length, 20, 4, OIIO::TypeDesc::FLOAT));
    float white[4] = {1, 1, 1, 1}, black4[4] = {0, 0, 0, 1};
    OIIO::ImageBufAlgo::fill(strip, white);
    ok = OIIO::ImageBufAlgo::render_text(strip, length / 2, 15, y.text, y.size, font, black4,
                                         OIIO::ImageBufAlgo::TextAlignX::Center) &&
         ok;
    OIIO::ImageBuf turned = OIIO::ImageBufAlgo::rotate270(strip);
    ok = OIIO::ImageBufAlgo::paste(buffer, static_cast<int>(y.at.x) - 14, static_cast<int>(l.top),
                                   0, 0, turned) &&
         ok;
  }
  out.labelled = ok;
  return out;
}

std::string writeChart(const Chart& chart, const std::string& base, bool* labelled) {
  {
    std::ofstream svg(base + ".svg");
    if (!svg) return base + ".svg: cannot write";
    svg << chartSvg(chart);
    if (!svg) return base + ".svg: cannot write";
  }
  ChartRaster raster = rasteriseChart(chart);
  if (labelled) *labelled = raster.labelled;
  return writeImage(raster.image, base + ".png");
}

}  // namespace volscene
