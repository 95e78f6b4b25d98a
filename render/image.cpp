#include "render/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace volscene {

namespace {

/// Larger files are refused before their pixels are allocated (a lying header).
constexpr int64_t kMaxPixels = int64_t{1} << 26;

std::string lowerExtension(const std::string& path) {
  size_t dot = path.find_last_of('.');
  size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

uint8_t toByte(float v) {
  // NaN compares false both ways and ends up 0.
  float c = v > 0.0f ? std::min(v, 1.0f) : 0.0f;
  return static_cast<uint8_t>(std::lround(c * 255.0f));
}

/// Writes `channels` interleaved float values per pixel, rows from the top.
std::string writeChannels(const std::string& path, int width, int height, int channels,
                          const float* values, bool allowEightBit) {
  std::string ext = lowerExtension(path);
  bool eightBit = ext == "png" || ext == "tif" || ext == "tiff";
  bool isFloat = ext == "exr";
  if (!eightBit && !isFloat)
    return path + ": unsupported image extension \"" + ext + "\" (use .png, .tif, .tiff or .exr)";
  if (eightBit && !allowEightBit) {
    if (ext == "png") return path + ": depth images need a float format (.exr, .tif, .tiff)";
    isFloat = true;
    eightBit = false;
  }
  if (width <= 0 || height <= 0) return path + ": cannot write an empty image";
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return path + ": " + OIIO::geterror();
  OIIO::TypeDesc type = isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(width, height, channels, type);
  if (channels == 1) spec.channelnames = {"Z"};
  // Values are stored as given: no premultiplication by alpha on the way out.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  if (!out->open(path, spec)) return path + ": " + out->geterror();
  size_t count =
      static_cast<size_t>(width) * static_cast<size_t>(height) * static_cast<size_t>(channels);
  bool ok = false;
  if (isFloat) {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, values);
  } else {
    std::vector<uint8_t> bytes(count);
    std::transform(values, values + count, bytes.begin(), toByte);
    ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
  }
  std::string error = ok ? std::string() : path + ": " + out->geterror();
  if (!out->close() && error.empty()) error = path + ": " + out->geterror();
  return error;
}

}  // namespace

RgbaImage::RgbaImage(int w, int h, glm::vec4 fill)
    : width(std::max(w, 0)),
      height(std::max(h, 0)),
      pixels(static_cast<size_t>(std::max(w, 0)) * static_cast<size_t>(std::max(h, 0)), fill) {}

std::string writeImage(const RgbaImage& image, const std::string& path) {
  return writeChannels(path, image.width, image.height, 4,
                       reinterpret_cast<const float*>(image.pixels.data()), true);
}

std::string writeDepthImage(const DepthImage& depth, const std::string& path) {
  return writeChannels(path, depth.width, depth.height, 1, depth.depth.data(), false);
}

ImageReadResult readImage(const std::string& path) {
  ImageReadResult result;
  // Values come back as stored: no premultiplication by alpha on the way in.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) {
    result.error = path + ": " + OIIO::geterror();
    return result;
  }
  const OIIO::ImageSpec& spec = in->spec();
  int64_t pixels = int64_t{spec.width} * int64_t{spec.height};
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || pixels > kMaxPixels) {
    result.error = path + ": unsupported image size " + std::to_string(spec.width) + "x" +
                   std::to_string(spec.height) + " with " + std::to_string(spec.nchannels) +
                   " channels";
    return result;
  }
  int channels = std::min(spec.nchannels, 4);
  std::vector<float> values(static_cast<size_t>(pixels) * static_cast<size_t>(channels));
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, values.data())) {
    result.error = path + ": " + in->geterror();
    return result;
  }
  in->close();
  RgbaImage image(spec.width, spec.height);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const float* v = &values[i * static_cast<size_t>(channels)];
    glm::vec4& p = image.pixels[i];
    // 1: grey, 2: grey + alpha, 3: RGB, 4: RGBA.
    bool grey = channels <= 2;
    p.r = v[0];
    p.g = grey ? v[0] : v[1];
    p.b = grey ? v[0] : v[2];
    p.a = channels == 2 ? v[1] : channels == 4 ? v[3] : 1.0f;
  }
  result.image = std::move(image);
  result.channels = channels;
  return result;
}

double psnr(const RgbaImage& a, const RgbaImage& b) {
  if (a.width != b.width || a.height != b.height) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    glm::dvec3 d = glm::clamp(glm::dvec3(a.pixels[i]), 0.0, 1.0) -
                   glm::clamp(glm::dvec3(b.pixels[i]), 0.0, 1.0);
    sum += glm::dot(d, d);
  }
  double count = 3.0 * static_cast<double>(a.pixels.size());
  if (sum == 0.0 || count == 0.0) return std::numeric_limits<double>::infinity();
  return 20.0 * std::log10(1.0 / std::sqrt(sum / count));
}

float maxAbsDifference(const RgbaImage& a, const RgbaImage& b) {
  if (a.width != b.width || a.height != b.height) return std::numeric_limits<float>::quiet_NaN();
  float worst = 0.0f;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    glm::vec4 d = glm::abs(a.pixels[i] - b.pixels[i]);
    worst = std::max({worst, d.r, d.g, d.b, d.a});
  }
  return worst;
}

RgbaImage differenceImage(const RgbaImage& a, const RgbaImage& b, float scale) {
  if (a.width != b.width || a.height != b.height) return {};
  RgbaImage diff(a.width, a.height);
  for (size_t i = 0; i < a.pixels.size(); ++i)
    diff.pixels[i] = glm::vec4(glm::abs(glm::vec3(a.pixels[i] - b.pixels[i])) * scale, 1.0f);
  return diff;
}

}  // namespace volscene
