#pragma once

// Images as renderers produce them: linear float values, no gamma, rows from the top
// (as image files store them). Written and read through OpenImageIO; 8-bit formats store
// round(255·v) of the value clamped to [0,1], float formats store v (SPEC §5).

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace volscene {

/// An RGBA float image; pixel (0, 0) is the top-left corner. (volscene::Image is SFImage.)
struct RgbaImage {
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> pixels;

  RgbaImage() = default;
  /// A width × height image filled with `fill`.
  RgbaImage(int w, int h, glm::vec4 fill = glm::vec4(0.0f));

  glm::vec4& at(int x, int y) { return pixels[index(x, y)]; }
  const glm::vec4& at(int x, int y) const { return pixels[index(x, y)]; }
  bool empty() const { return pixels.empty(); }

 private:
  size_t index(int x, int y) const {
    return static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
  }
};

/// One float per pixel (depth, say); pixel (0, 0) is the top-left corner.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth;

  float& at(int x, int y) {
    return depth[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
  }
  float at(int x, int y) const {
    return depth[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
  }
};

/// An image read from a file, or the reason it could not be.
struct ImageReadResult {
  RgbaImage image;
  /// Channels the file holds, 1 to 4 (grey, grey + alpha, RGB, RGBA).
  int channels = 0;
  /// Empty on success; otherwise names the file and the problem.
  std::string error;
};

/// What an image file is to hold: a colour image, or one float channel (depth).
enum class ImageContent { colour, depth };

/// Writes `image` to `path` in any format OpenImageIO writes, chosen by its extension:
/// float formats (.exr, .hdr, .pfm) store v, all others 8-bit round(255·v); formats without
/// alpha (.jpg) store RGB. Returns an empty string or the error.
std::string writeImage(const RgbaImage& image, const std::string& path);

/// Writes one float channel ("Z") to .exr or .tif/.tiff. Returns an empty string or the error.
std::string writeDepthImage(const DepthImage& depth, const std::string& path);

/// Why `path` cannot take an image of `content` (a directory, an extension no format
/// writes, an 8-bit format for depth), or empty; writes nothing. For refusing a
/// command before any work.
std::string checkImageOutput(const std::string& path, ImageContent content);

/// Reads any format OpenImageIO knows as RGBA float (8-bit values become v/255; grey
/// fills R, G and B; a missing alpha is 1).
ImageReadResult readImage(const std::string& path);

/// PSNR in dB of the RGB channels of `a` against `b`, values clamped to [0,1]:
/// 20·log10(1/RMSE); +infinity for identical images, NaN when the sizes differ.
double psnr(const RgbaImage& a, const RgbaImage& b);

/// The largest absolute difference of any channel (RGBA); NaN when the sizes differ.
float maxAbsDifference(const RgbaImage& a, const RgbaImage& b);

/// |a − b| per RGB channel times `scale`, opaque; empty when the sizes differ. For
/// writing beside a failing test's images.
RgbaImage differenceImage(const RgbaImage& a, const RgbaImage& b, float scale = 1.0f);

}  // namespace volscene
