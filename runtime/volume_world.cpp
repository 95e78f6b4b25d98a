#include "runtime/volume_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

namespace volscene {

bool isVolumePath(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  std::string name = fs::path(path).filename().string();
  if (name == "DICOMDIR") return true;
  std::string lowerName;
  for (char c : name) lowerName += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* ext : {".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".nii.gz", ".hdr", ".hdr.gz",
                          ".img", ".img.gz", ".raw", ".vti", ".vtk", ".dcm"})
    if (lowerName.size() > std::strlen(ext) && lowerName.ends_with(ext)) return true;
  return false;
}

glm::dvec2 robustValueRange(const VolumeData& volume) {
  const size_t count = volume.voxelCount();
  const size_t limit = size_t{1} << 20;
  const size_t stride = std::max<size_t>(1, (count + limit - 1) / limit);
  std::vector<double> sample;
  sample.reserve(std::min(count, limit));
  visitVoxelType(volume.type, [&](auto t) {
    using T = decltype(t);
    const std::byte* data = volume.voxels->data();
    for (size_t i = 0; i < count; i += stride) {
      T stored;
      std::memcpy(&stored, data + i * sizeof(T), sizeof(T));
      double v = static_cast<double>(stored) * volume.valueScale + volume.valueOffset;
      if (std::isfinite(v)) sample.push_back(v);
    }
  });
  if (sample.empty()) return volume.valueRange;
  auto at = [&](double share) {
    size_t k = std::min(sample.size() - 1, static_cast<size_t>(share * double(sample.size() - 1)));
    std::nth_element(sample.begin(), sample.begin() + static_cast<ptrdiff_t>(k), sample.end());
    return sample[k];
  };
  glm::dvec2 range(at(0.01), at(0.995));
  if (range.y <= range.x) range = volume.valueRange;
  if (range.y <= range.x) range.y = range.x + 1.0;
  return range;
}

std::string volumeWorldText(const VolumeData& volume, const std::string& url,
                            const std::string& title) {
  // The box's corners in the Volume's local frame (centred at the origin).
  const glm::dmat4 toLocal = volume.indexToLocal();
  double radius = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    glm::dvec3 index((corner & 1) ? volume.dims.x - 0.5 : -0.5,
                     (corner & 2) ? volume.dims.y - 0.5 : -0.5,
                     (corner & 4) ? volume.dims.z - 0.5 : -0.5);
    radius = std::max(radius, glm::length(glm::dvec3(toLocal * glm::dvec4(index, 1.0))));
  }
  radius = std::max(radius, 1e-6);
  double thinnest = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
    thinnest = std::min(thinnest, glm::length(glm::dvec3(toLocal[axis])) * volume.dims[axis]);
  const double fieldOfView = 0.785398;
  const double distance = radius / std::sin(fieldOfView / 2.0);
  const glm::dvec2 range = robustValueRange(volume);
  auto quoted = [](const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  };
  char numbers[512];
  std::snprintf(numbers, sizeof numbers,
                "DEF Front Viewpoint {\n  position 0 0 %.9g\n  fieldOfView %.6g\n"
                "  description \"front\"\n}\n",
                distance, fieldOfView);
  std::string text = "#VRML V2.0 utf8\n# Opened directly: " + title + "\n\n";
  text += "WorldInfo { title " + quoted(title) + " }\n";
  text += "NavigationInfo { type [ \"EXAMINE\" \"ANY\" ] headlight TRUE }\n";
  text += numbers;
  std::snprintf(numbers, sizeof numbers,
                "    texture TransferFunction {\n      key [ 0 1 ]\n"
                "      color [ 0 0 0, 1 1 1 ]\n      opacity [ 0 0.5 ]\n"
                "      unitDistance %.9g\n    }\n",
                std::max(thinnest, 1e-6) / 4.0);
  text += "DEF Scan Shape {\n  appearance Appearance {\n";
  text += numbers;
  std::snprintf(numbers, sizeof numbers, " valueRange %.9g %.9g }\n}\n", range.x, range.y);
  text += "  }\n  geometry Volume { url " + quoted(url) + numbers;
  return text;
}

ParseResult openVolumeAsWorld(const std::string& path, VolumeCache& cache,
                              const std::string& worldPath, const ParseOptions& options) {
  namespace fs = std::filesystem;
  fs::path volume = fs::path(path).lexically_normal();
  if (!volume.has_filename()) volume = volume.parent_path();  // "ct/"
  const std::string anchor = worldPath.empty() ? volume.string() + ".wrl" : worldPath;
  VolumeReadResult read = cache.get(volume.string());
  if (!read) {
    ParseResult empty = parseWorld("#VRML V2.0 utf8\n", anchor, options);
    empty.diagnostics.error(read.error->location, read.error->message);
    return empty;
  }
  std::error_code ec;
  fs::path base = fs::absolute(fs::path(anchor), ec).parent_path();
  fs::path url = fs::absolute(volume, ec).lexically_relative(base);
  if (url.empty()) url = fs::absolute(volume, ec);
  std::string urlText = url.generic_string();
  if (fs::is_directory(volume, ec)) urlText += "/";
  ParseResult world = parseWorld(volumeWorldText(*read.volume, urlText, volume.filename().string()),
                                 anchor, options);
  for (const Diagnostic& warning : read.warnings)
    world.diagnostics.warning(warning.location, warning.message);
  return world;
}

}  // namespace volscene
