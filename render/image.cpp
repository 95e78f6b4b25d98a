#include "render/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string_view>

namespace volscene {

namespace {

/// Larger files are refused before their pixels are allocated (a lying header).
constexpr int64_t kMaxPixels = int64_t{1} << 26;

// Formats whose pixels are floats: they store v. Every other format stores 8-bit
// round(255·v), TIFF included (it can hold floats, and does for depth images).
bool storesFloat(std::string_view format) {
  return format == "openexr" || format == "hdr" || format == "pfm";
}

// Formats that hold one float channel, for depth images.
bool holdsFloatChannel(std::string_view format) {
  return format == "openexr" || format == "tiff";
}

uint8_t toByte(float v) {
  // NaN compares false both ways and ends up 0.
  float c = v > 0.0f ? std::min(v, 1.0f) : 0.0f;
  return static_cast<uint8_t>(std::lround(c * 255.0f));
}

std::string extensionOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  return ext.empty() ? "no extension" : "\"" + ext + "\"";
}

// The writer for `path`'s format, or null with `error` saying why there is none.
std::unique_ptr<OIIO::ImageOutput> outputFor(const std::string& path, ImageContent content,
                                             std::string& error) {
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) {
    error = path + ": is a directory, not an image file";
    return nullptr;
  }
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    OIIO::geterror();  // the message is ours; clears OIIO's
    error = path + ": no image format is written with " + extensionOf(path) +
            " (use .png, .jpg, .tif, .exr or another extension OpenImageIO writes)";
    return nullptr;
  }
  if (content == ImageContent::depth && !holdsFloatChannel(out->format_name())) {
    error = path + ": depth images need a float format (.exr, .tif, .tiff)";
    return nullptr;
  }
  return out;
}

/// Writes `channels` interleaved float values per pixel, rows from the top.
std::string writeChannels(const std::string& path, int width, int height, int channels,
                          const float* values, ImageContent content) {
  std::string error;
  auto out = outputFor(path, content, error);
  if (!out) return error;
  if (width <= 0 || height <= 0) return path + ": cannot write an empty image";
  const bool isFloat = content == ImageContent::depth || storesFloat(out->format_name());
  // Formats without alpha (JPEG, HDR) get the colour alone.
  const int written = channels == 4 && !out->supports("alpha") ? 3 : channels;
  OIIO::ImageSpec spec(width, height, written,
                       isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (channels == 1) spec.channelnames = {"Z"};
  // Values are stored as given: no premultiplication by alpha on the way out.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  if (!out->open(path, spec)) return path + ": " + out->geterror();
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  std::vector<float> kept;
  if (written != channels) {
    kept.resize(pixels * static_cast<size_t>(written));
    for (size_t i = 0; i < pixels; ++i)
      std::copy_n(values + i * static_cast<size_t>(channels), written,
                  kept.begin() + static_cast<std::ptrdiff_t>(i * static_cast<size_t>(written)));
    values = kept.data();
  }
  const size_t count = pixels * static_cast<size_t>(written);
  bool ok = false;
  if (isFloat) {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, values);
  } else {
    std::vector<uint8_t> bytes(count);
    std::transform(values, values + count, bytes.begin(), toByte);
    ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
  }
  if (!ok) error = path + ": " + out->geterror();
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
                       reinterpret_cast<const float*>(image.pixels.data()), ImageContent::colour);
}

std::string writeDepthImage(const DepthImage& depth, const std::string& path) {
  return writeChannels(path, depth.width, depth.height, 1, depth.depth.data(), ImageContent::depth);
}

std::string checkImageOutput(const std::string& path, ImageContent content) {
  std::string error;
  outputFor(path, content, error);
  return error;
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
