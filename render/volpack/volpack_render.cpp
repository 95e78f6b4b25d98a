#include "render/volpack/volpack_render.h"

#include <volpack.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace volscene {
namespace {

// The raw voxel VolPack classifies: the scalar twice, as the shading field that looks up
// the colour (VolPack's lookup shader takes a 2-byte field) and as the classified field
// that looks up the opacity.
struct RawVoxel {
  uint16_t colourIndex;
  uint8_t scalar;
};
constexpr int kColourField = 0, kScalarField = 1;

// glm is column-major (m[column][row]); VolPack's vpMatrix4 is m[row][column].
void toVolpack(const glm::dmat4& m, vpMatrix4 out) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[r][c] = m[c][r];
}

std::string volpackError(vpContext* vpc, const char* what) {
  return std::string("VolPack: ") + what + ": " + vpGetErrorString(vpGetError(vpc));
}

}  // namespace

struct VolpackRenderer::Impl {
  vpContext* vpc = nullptr;
  // What the classified volume was made from.
  std::shared_ptr<const VolumeData> data;
  TransferFunction transfer;
  glm::vec2 valueRange{0.0f};
  double voxelOpticalScale = 0.0;
  std::vector<float> opacity = std::vector<float>(256);
  std::vector<float> colour = std::vector<float>(256 * 3);
  std::vector<RawVoxel> raw;
  std::vector<uint8_t> pixels;

  ~Impl() {
    if (vpc) vpDestroyContext(vpc);
  }

  std::string classify(const VolumeInstance& v, double voxelWorld) {
    double scale = voxelWorld / std::max(static_cast<double>(v.unitDistanceWorld), 1e-30);
    if (vpc && data == v.data && transfer == v.transfer && valueRange == v.valueRange &&
        voxelOpticalScale == scale)
      return {};
    if (vpc) vpDestroyContext(vpc);
    vpc = vpCreateContext();
    // Forgotten until the classification succeeds, so that a failed one is tried again.
    data = nullptr;
    const VolumeData& d = *v.data;
    if (d.voxelCount() * sizeof(RawVoxel) > static_cast<size_t>(std::numeric_limits<int>::max()))
      return "VolPack: the volume is too large for VolPack's int sizes";
    // The data value, mapped to [0,1] as the other methods map it, quantised to a byte.
    double lo = v.valueRange.x, hi = v.valueRange.y;
    double toUnit = hi > lo ? 1.0 / (hi - lo) : 0.0;
    std::vector<uint8_t> scalars(d.voxelCount());
    size_t n = 0;
    for (int k = 0; k < d.dims.z; ++k)
      for (int j = 0; j < d.dims.y; ++j)
        for (int i = 0; i < d.dims.x; ++i) {
          double u = std::clamp((d.value(i, j, k) - lo) * toUnit, 0.0, 1.0);
          scalars[n++] = static_cast<uint8_t>(std::lround(u * 255.0));
        }
    // Opacity over one voxel's spacing, from the transfer function's over unitDistance.
    for (int b = 0; b < 256; ++b) {
      glm::vec4 c = v.transfer.evaluate(static_cast<float>(b) / 255.0f);
      double alpha = std::min(static_cast<double>(c.a), 1.0 - 1e-6);
      opacity[b] = static_cast<float>(1.0 - std::pow(1.0 - alpha, scale));
      // VolPack composites colours on the 0..255 scale of its 8-bit image.
      for (int ch = 0; ch < 3; ++ch) colour[3 * b + ch] = 255.0f * c[ch];
    }
    raw.resize(d.voxelCount());
    for (size_t i = 0; i < raw.size(); ++i) raw[i] = {scalars[i], scalars[i]};
    int stride = static_cast<int>(sizeof(RawVoxel));
    if (vpSetVolumeSize(vpc, d.dims.x, d.dims.y, d.dims.z) != VP_OK ||
        vpSetVoxelSize(vpc, stride, 2, 1, 1) != VP_OK ||
        vpSetVoxelField(vpc, kColourField, sizeof(uint16_t), offsetof(RawVoxel, colourIndex),
                        255) != VP_OK ||
        vpSetVoxelField(vpc, kScalarField, sizeof(uint8_t), offsetof(RawVoxel, scalar),
                        VP_SCALAR_MAX) != VP_OK ||
        vpSetRawVoxels(vpc, raw.data(), static_cast<int>(raw.size()) * stride, stride,
                       stride * d.dims.x, stride * d.dims.x * d.dims.y) != VP_OK)
      return volpackError(vpc, "volume layout");
    if (vpSetClassifierTable(vpc, 0, kScalarField, opacity.data(),
                             static_cast<int>(opacity.size() * sizeof(float))) != VP_OK)
      return volpackError(vpc, "classifier table");
    // Only exactly transparent voxels are skipped, as our shear-warp skips them.
    vpSetd(vpc, VP_MIN_VOXEL_OPACITY, 1e-7);
    if (vpClassifyVolume(vpc) != VP_OK) return volpackError(vpc, "classification");
    // Unlit: the colour looked up by the scalar itself (one material, so no weights).
    if (vpSetLookupShader(vpc, 3, 1, kColourField, colour.data(),
                          static_cast<int>(colour.size() * sizeof(float)), 0, nullptr, 0) != VP_OK)
      return volpackError(vpc, "shader");
    // Rays stop where our shear-warp stops them (transmittance 1e-4).
    vpSetd(vpc, VP_MAX_RAY_OPACITY, 1.0 - 1e-4);
    data = v.data;
    transfer = v.transfer;
    valueRange = v.valueRange;
    voxelOpticalScale = scale;
    return {};
  }
};

VolpackRenderer::VolpackRenderer() : impl_(std::make_unique<Impl>()) {}
VolpackRenderer::~VolpackRenderer() = default;

VolpackImage VolpackRenderer::render(const RenderList& list, int width, int height) {
  VolpackImage out;
  if (list.volumes.empty()) {
    out.error = "VolPack: the world has no volume";
    return out;
  }
  if (width <= 0 || height <= 0) {
    out.error = "VolPack: the image size must be positive";
    return out;
  }
  const VolumeInstance& v = list.volumes.front();
  const VolumeData& d = *v.data;
  glm::dmat4 indexToWorld(v.indexToWorld);
  double voxelWorld =
      std::min({glm::length(glm::dvec3(indexToWorld[0])), glm::length(glm::dvec3(indexToWorld[1])),
                glm::length(glm::dvec3(indexToWorld[2]))});
  if (std::string error = impl_->classify(v, voxelWorld); !error.empty()) {
    out.error = error;
    return out;
  }
  vpContext* vpc = impl_->vpc;
  // VolPack's object space holds the volume centred at the origin, its longest side 1:
  // voxel i's centre at (i + ½ − n/2) / max(n).
  glm::dvec3 n(d.dims);
  double longest = std::max({n.x, n.y, n.z});
  glm::dmat4 objectToIndex = glm::translate(glm::dmat4(1.0), n * 0.5 - 0.5) *
                             glm::scale(glm::dmat4(1.0), glm::dvec3(longest));
  glm::dmat4 model = indexToWorld * objectToIndex;
  const Camera& camera = list.camera;
  glm::dmat4 eye(camera.viewMatrix());
  // VolPack's viewer looks along +z (ours along -z): the same view with z turned about, so
  // that it composites the slices nearest our eye first.
  glm::dmat4 view = glm::scale(glm::dmat4(1.0), glm::dvec3(1, 1, -1)) * eye;
  // Weak perspective: the frustum's cross-section at the volume centre's eye depth.
  glm::dvec3 centre = glm::dvec3(indexToWorld * glm::dvec4((n - 1.0) * 0.5, 1.0));
  double depth = std::max(-(eye * glm::dvec4(centre, 1.0)).z, 1e-6);
  double half = depth * std::tan(0.5 * static_cast<double>(camera.fieldOfView));
  double halfW = half * (width >= height ? static_cast<double>(width) / height : 1.0);
  double halfH = half * (height > width ? static_cast<double>(height) / width : 1.0);
  double reach = depth + glm::length(glm::dvec3(indexToWorld * glm::dvec4(n, 0.0)));
  vpMatrix4 m;
  vpCurrentMatrix(vpc, VP_MODEL);
  toVolpack(model, m);
  vpSetMatrix(vpc, m);
  vpCurrentMatrix(vpc, VP_VIEW);
  toVolpack(view, m);
  vpSetMatrix(vpc, m);
  vpCurrentMatrix(vpc, VP_PROJECT);
  vpIdentityMatrix(vpc);
  if (vpWindow(vpc, VP_PARALLEL, -halfW, halfW, -halfH, halfH, -reach, reach) != VP_OK) {
    out.error = volpackError(vpc, "window");
    return out;
  }
  impl_->pixels.assign(static_cast<size_t>(width) * static_cast<size_t>(height) * 3, 0);
  if (vpSetImage(vpc, impl_->pixels.data(), width, height, width * 3, VP_RGB) != VP_OK) {
    out.error = volpackError(vpc, "image");
    return out;
  }
  if (vpRenderClassifiedVolume(vpc) != VP_OK) {
    out.error = volpackError(vpc, "render");
    return out;
  }
  // VolPack's first row is the image's bottom; ours is the top.
  out.image = RgbaImage(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const uint8_t* p =
          &impl_->pixels[(static_cast<size_t>(height - 1 - y) * static_cast<size_t>(width) +
                          static_cast<size_t>(x)) *
                         3];
      out.image.at(x, y) = glm::vec4(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, 1.0f);
    }
  return out;
}

}  // namespace volscene
