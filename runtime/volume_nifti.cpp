// NIfTI-1, NIfTI-2 and Analyze 7.5 header parser. The three share one layout idea (a
// binary header whose first int is its own size, 348 or 540) and differ in field widths.

#include <cmath>
#include <cstring>

#include "runtime/volume_io_detail.h"

namespace volscene::volume_detail {
namespace {

// Reads little- or big-endian fields of a binary header.
class HeaderReader {
 public:
  HeaderReader(std::string_view bytes, bool bigEndian) : bytes_(bytes), big_(bigEndian) {}
  template <class T>
  T get(size_t offset) const {
    unsigned char b[sizeof(T)];
    std::memcpy(b, bytes_.data() + offset, sizeof(T));
    if (big_)
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }

 private:
  std::string_view bytes_;
  bool big_;
};

int32_t headerSizeField(std::string_view bytes, bool bigEndian) {
  return HeaderReader(bytes, bigEndian).get<int32_t>(0);
}

std::optional<VoxelType> niftiType(int code) {
  switch (code) {
    case 2:
      return VoxelType::uint8;
    case 4:
      return VoxelType::int16;
    case 8:
      return VoxelType::int32;
    case 16:
      return VoxelType::float32;
    case 64:
      return VoxelType::float64;
    case 256:
      return VoxelType::int8;
    case 512:
      return VoxelType::uint16;
    case 768:
      return VoxelType::uint32;
    default:
      return std::nullopt;
  }
}

const char* niftiTypeName(int code) {
  switch (code) {
    case 1:
      return "binary";
    case 32:
      return "complex64";
    case 128:
      return "RGB24";
    case 1024:
      return "int64";
    case 1280:
      return "uint64";
    case 1536:
      return "float128";
    case 1792:
      return "complex128";
    case 2048:
      return "complex256";
    case 2304:
      return "RGBA32";
    default:
      return "unknown";
  }
}

// The header fields the formats share, widened to the NIfTI-2 types.
struct Common {
  int64_t dim[8];
  double pixdim[8];
  int datatype;
  int bitpix;
  double voxOffset;
  double sclSlope, sclInter;
  int qformCode, sformCode;
  double quatern[3], qoffset[3];
  double srow[3][4];
};

}  // namespace

bool looksLikeNifti(std::string_view bytes) {
  if (bytes.size() < 4) return false;
  for (bool big : {false, true}) {
    int32_t size = headerSizeField(bytes, big);
    if (size == 348 || size == 540) return true;
  }
  return false;
}

std::optional<Diagnostic> parseNiftiHeader(std::string_view bytes, const std::string& path,
                                           VolumeLayout& layout) {
  if (bytes.size() < 4)
    return volumeError(path, 0,
                       "file of " + std::to_string(bytes.size()) +
                           " bytes is too short for a NIfTI/Analyze header");
  bool big = false;
  int32_t size = headerSizeField(bytes, false);
  if (size != 348 && size != 540) {
    big = true;
    size = headerSizeField(bytes, true);
  }
  if (size != 348 && size != 540)
    return volumeError(path, 0, "sizeof_hdr is neither 348 nor 540: not a NIfTI/Analyze header");
  if (bytes.size() < static_cast<size_t>(size))
    return volumeError(path, 0,
                       "file of " + std::to_string(bytes.size()) + " bytes is shorter than its " +
                           std::to_string(size) + "-byte header");
  HeaderReader h(bytes, big);
  Common c{};
  bool nifti = false;
  if (size == 348) {
    std::string_view magic = bytes.substr(344, 4);
    nifti = magic == std::string_view("n+1\0", 4) || magic == std::string_view("ni1\0", 4);
    layout.format = nifti ? "NIfTI-1" : "Analyze";
    for (int i = 0; i < 8; ++i) {
      c.dim[i] = h.get<int16_t>(40 + 2 * static_cast<size_t>(i));
      c.pixdim[i] = h.get<float>(76 + 4 * static_cast<size_t>(i));
    }
    c.datatype = h.get<int16_t>(70);
    c.bitpix = h.get<int16_t>(72);
    c.voxOffset = h.get<float>(108);
    if (nifti) {
      c.sclSlope = h.get<float>(112);
      c.sclInter = h.get<float>(116);
      c.qformCode = h.get<int16_t>(252);
      c.sformCode = h.get<int16_t>(254);
      for (size_t i = 0; i < 3; ++i) {
        c.quatern[i] = h.get<float>(256 + 4 * i);
        c.qoffset[i] = h.get<float>(268 + 4 * i);
        for (size_t j = 0; j < 4; ++j) c.srow[i][j] = h.get<float>(280 + 16 * i + 4 * j);
      }
    }
  } else {
    std::string_view magic = bytes.substr(4, 8);
    nifti = magic == std::string_view("n+2\0\r\n\032\n", 8) ||
            magic == std::string_view("ni2\0\r\n\032\n", 8);
    if (!nifti)
      return volumeError(path, 0, "540-byte header without the NIfTI-2 magic \"n+2\"/\"ni2\"");
    layout.format = "NIfTI-2";
    c.datatype = h.get<int16_t>(12);
    c.bitpix = h.get<int16_t>(14);
    for (int i = 0; i < 8; ++i) {
      c.dim[i] = h.get<int64_t>(16 + 8 * static_cast<size_t>(i));
      c.pixdim[i] = h.get<double>(104 + 8 * static_cast<size_t>(i));
    }
    c.voxOffset = static_cast<double>(h.get<int64_t>(168));
    c.sclSlope = h.get<double>(176);
    c.sclInter = h.get<double>(184);
    c.qformCode = h.get<int32_t>(344);
    c.sformCode = h.get<int32_t>(348);
    for (size_t i = 0; i < 3; ++i) {
      c.quatern[i] = h.get<double>(352 + 8 * i);
      c.qoffset[i] = h.get<double>(376 + 8 * i);
      for (size_t j = 0; j < 4; ++j) c.srow[i][j] = h.get<double>(400 + 32 * i + 8 * j);
    }
  }
  layout.bigEndian = big;

  if (c.dim[0] < 1 || c.dim[0] > 7)
    return volumeError(path, 0, "dim[0] is " + std::to_string(c.dim[0]) + ", not 1 to 7");
  for (int i = 1; i <= c.dim[0]; ++i) {
    if (c.dim[i] < 1 || c.dim[i] > INT32_MAX)
      return volumeError(
          path, 0,
          "dim[" + std::to_string(i) + "] is " + std::to_string(c.dim[i]) + ", not 1 to 2^31-1");
    if (i <= 3)
      layout.dims[i - 1] = static_cast<int>(c.dim[i]);
    else if (__builtin_mul_overflow(layout.volumes, static_cast<uint64_t>(c.dim[i]),
                                    &layout.volumes))
      return volumeError(path, 0, "dims 4 to 7 overflow a 64-bit volume count");
  }

  std::optional<VoxelType> type = niftiType(c.datatype);
  if (!type || (!nifti && (c.datatype == 256 || c.datatype == 512 || c.datatype == 768)))
    return volumeError(path, 0,
                       "unsupported datatype " + std::to_string(c.datatype) + " (" +
                           niftiTypeName(c.datatype) + ")");
  layout.type = *type;
  if (c.bitpix != static_cast<int>(8 * voxelSize(*type)))
    return volumeError(path, 0,
                       "bitpix " + std::to_string(c.bitpix) + " disagrees with datatype " +
                           std::to_string(c.datatype) + " (" +
                           std::to_string(8 * voxelSize(*type)) + " bits)");

  if (!std::isfinite(c.voxOffset) || c.voxOffset < 0 || c.voxOffset > 1e15)
    return volumeError(path, 0,
                       "vox_offset " + std::to_string(c.voxOffset) + " is not a valid offset");
  layout.byteSkip = static_cast<int64_t>(c.voxOffset);
  bool singleFile = bytes.substr(size == 348 ? 344 : 4, 2) == "n+";
  if (singleFile && layout.byteSkip < size)
    return volumeError(path, 0,
                       "vox_offset " + std::to_string(layout.byteSkip) + " lies inside the " +
                           std::to_string(size) + "-byte header");

  double spacing[3];
  for (int i = 0; i < 3; ++i) {
    // Unused axes of 1D/2D images often carry pixdim 0.
    spacing[i] = (i >= c.dim[0] && c.pixdim[i + 1] == 0.0) ? 1.0 : std::fabs(c.pixdim[i + 1]);
    if (!(spacing[i] > 0.0) || !std::isfinite(spacing[i]))
      return volumeError(path, 0,
                         "pixdim[" + std::to_string(i + 1) + "] is " +
                             std::to_string(c.pixdim[i + 1]) + ", not a positive spacing");
  }
  glm::dvec3 columns[3];
  glm::dvec3 origin(0.0);
  std::string_view field = "pixdim";
  if (nifti && c.sformCode > 0) {
    field = "srow";
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) columns[j][i] = c.srow[i][j];
    origin = {c.srow[0][3], c.srow[1][3], c.srow[2][3]};
  } else if (nifti && c.qformCode > 0) {
    field = "quatern";
    double b = c.quatern[0], cq = c.quatern[1], d = c.quatern[2];
    double a2 = 1.0 - (b * b + cq * cq + d * d);
    // A slightly negative a² is rounding of a 180° rotation (NIfTI-1 reference code).
    double a = a2 < 1e-7 ? 0.0 : std::sqrt(a2);
    if (a2 < 1e-7) {
      double norm = std::sqrt(b * b + cq * cq + d * d);
      if (!(norm > 0.0) || !std::isfinite(norm))
        return volumeError(path, 0, "quatern_b/c/d do not form a rotation");
      b /= norm, cq /= norm, d /= norm;
    }
    glm::dmat3 r;
    r[0] = {a * a + b * b - cq * cq - d * d, 2 * (b * cq + a * d), 2 * (b * d - a * cq)};
    r[1] = {2 * (b * cq - a * d), a * a + cq * cq - b * b - d * d, 2 * (cq * d + a * b)};
    r[2] = {2 * (b * d + a * cq), 2 * (cq * d - a * b), a * a + d * d - cq * cq - b * b};
    double qfac = c.pixdim[0] < 0.0 ? -1.0 : 1.0;
    columns[0] = r[0] * spacing[0];
    columns[1] = r[1] * spacing[1];
    columns[2] = r[2] * (spacing[2] * qfac);
    origin = {c.qoffset[0], c.qoffset[1], c.qoffset[2]};
  } else {
    for (int i = 0; i < 3; ++i) {
      columns[i] = glm::dvec3(0.0);
      columns[i][i] = spacing[i];
    }
  }
  if (auto err = setOrientation(layout, columns, 3, origin, path, 0, field)) return err;

  if (nifti && std::isfinite(c.sclSlope) && c.sclSlope != 0.0) {
    layout.valueScale = c.sclSlope;
    layout.valueOffset = std::isfinite(c.sclInter) ? c.sclInter : 0.0;
  }
  if (singleFile) {
    layout.dataOffset = 0;  // the whole file is the stream; vox_offset is the byte skip
  } else {
    // A .hdr (optionally .hdr.gz) names its .img sibling.
    std::string img = path;
    bool gz = img.size() > 3 && img.substr(img.size() - 3) == ".gz";
    if (gz) img.resize(img.size() - 3);
    size_t dot = img.find_last_of('.');
    size_t slash = img.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) dot = img.size();
    img = img.substr(0, dot) + ".img" + (gz ? ".gz" : "");
    if (gz) layout.encoding = Encoding::gzip;
    size_t nameStart = slash == std::string::npos ? 0 : slash + 1;
    layout.dataFiles.push_back(img.substr(nameStart));
    layout.dataFilesDerived = true;
  }
  return std::nullopt;
}

}  // namespace volscene::volume_detail
