// Helpers shared by the volume header parsers.

#include <charconv>
#include <cmath>

#include "runtime/volume_io_detail.h"

namespace volscene::volume_detail {

Diagnostic volumeError(const std::string& path, uint32_t line, std::string message) {
  Diagnostic d;
  d.severity = Severity::error;
  d.location.file = std::make_shared<const std::string>(path);
  d.location.line = line;
  d.location.column = line > 0 ? 1 : 0;
  d.message = std::move(message);
  return d;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t' || text.front() == '\r'))
    text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  return text;
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::vector<std::string_view> splitWords(std::string_view text, bool commas) {
  std::vector<std::string_view> out;
  size_t i = 0;
  auto isSeparator = [&](char c) { return c == ' ' || c == '\t' || (commas && c == ','); };
  while (i < text.size()) {
    while (i < text.size() && isSeparator(text[i])) ++i;
    size_t start = i;
    while (i < text.size() && !isSeparator(text[i])) ++i;
    if (i > start) out.push_back(text.substr(start, i - start));
  }
  return out;
}

std::optional<double> parseDouble(std::string_view word) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);
  std::string w = lower(word);
  if (w == "nan") return std::nan("");
  if (w == "inf") return HUGE_VAL;
  if (w == "-inf") return -HUGE_VAL;
  double v = 0.0;
  auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || end != word.data() + word.size() || word.empty()) return std::nullopt;
  return v;
}

std::optional<int64_t> parseInt(std::string_view word) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);
  int64_t v = 0;
  auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || end != word.data() + word.size() || word.empty()) return std::nullopt;
  return v;
}

std::optional<Diagnostic> expandFilePattern(std::string_view pattern, int64_t first, int64_t last,
                                            int64_t step, const std::string& path, uint32_t line,
                                            std::vector<std::string>& names) {
  // Exactly one conversion %[0][width]d (or i, u); "%%" is a literal percent sign. Formatting
  // here rather than through printf keeps the file's pattern out of a format string.
  std::string prefix, suffix;
  bool zeroPad = false, found = false;
  size_t width = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    std::string& out = found ? suffix : prefix;
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    if (found)
      return volumeError(path, line,
                         "data file pattern \"" + std::string(pattern) + "\" has two conversions");
    size_t j = i + 1;
    if (j < pattern.size() && pattern[j] == '0') zeroPad = true, ++j;
    while (j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9' && width < 100)
      width = width * 10 + static_cast<size_t>(pattern[j++] - '0');
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i' && pattern[j] != 'u') ||
        width > 20)
      return volumeError(path, line,
                         "data file pattern \"" + std::string(pattern) +
                             "\" needs one %d conversion (width up to 20)");
    found = true;
    i = j;
  }
  if (!found)
    return volumeError(path, line,
                       "data file pattern \"" + std::string(pattern) + "\" has no %d conversion");
  if (step == 0 || (last - first) / step < 0)
    return volumeError(path, line,
                       "data file pattern: step " + std::to_string(step) + " does not lead from " +
                           std::to_string(first) + " to " + std::to_string(last));
  constexpr int64_t maxFiles = 100000;
  int64_t count = (last - first) / step + 1;
  if (count > maxFiles)
    return volumeError(path, line,
                       "data file pattern names " + std::to_string(count) + " files, more than " +
                           std::to_string(maxFiles));
  for (int64_t k = 0; k < count; ++k) {
    int64_t v = first + k * step;
    std::string digits = std::to_string(v < 0 ? -v : v);
    size_t digitWidth = width > (v < 0 ? 1u : 0u) ? width - (v < 0 ? 1u : 0u) : 0;
    if (digits.size() < digitWidth)
      digits = (zeroPad ? std::string(digitWidth - digits.size(), '0') : std::string()) + digits;
    std::string number = (v < 0 ? "-" : "") + digits;
    if (!zeroPad && number.size() < width)
      number = std::string(width - number.size(), ' ') + number;
    names.push_back(prefix + number + suffix);
  }
  return std::nullopt;
}

std::optional<Diagnostic> setOrientation(VolumeLayout& layout, const glm::dvec3* columns,
                                         size_t count, glm::dvec3 origin, const std::string& path,
                                         uint32_t line, std::string_view field) {
  glm::dvec3 c[3];
  for (size_t i = 0; i < count; ++i) {
    c[i] = columns[i];
    double len = glm::length(c[i]);
    if (!std::isfinite(len) || !(len > 0.0))
      return volumeError(path, line,
                         std::string(field) + ": index axis " + std::to_string(i) +
                             " has spacing " + std::to_string(len) + ", not a positive number");
  }
  // Complete a right-handed frame with unit axes for the index axes a 1D/2D file lacks.
  if (count == 1) {
    glm::dvec3 a = glm::normalize(c[0]);
    glm::dvec3 e = std::fabs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    c[1] = glm::normalize(e - glm::dot(e, a) * a);
    c[2] = glm::cross(a, c[1]);
  } else if (count == 2) {
    glm::dvec3 n = glm::cross(c[0], c[1]);
    if (glm::length(n) > 0.0) c[2] = glm::normalize(n);
  }
  if (count < 3 && glm::length(c[2]) == 0.0)
    return volumeError(path, line, std::string(field) + ": the index axes are parallel");
  double det = glm::determinant(glm::dmat3(c[0], c[1], c[2]));
  double scale = glm::length(c[0]) * glm::length(c[1]) * glm::length(c[2]);
  if (!(std::fabs(det) > 1e-9 * scale))
    return volumeError(path, line, std::string(field) + ": the index axes do not span space");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(origin[k]))
      return volumeError(path, line, std::string(field) + ": the origin is not finite");
  layout.indexToPhysical = glm::dmat4(glm::dvec4(c[0], 0.0), glm::dvec4(c[1], 0.0),
                                      glm::dvec4(c[2], 0.0), glm::dvec4(origin, 1.0));
  return std::nullopt;
}

std::optional<Diagnostic> checkLayoutSize(const VolumeLayout& layout, const std::string& path,
                                          const VolumeReadOptions& options,
                                          uint64_t& firstVolumeBytes, uint64_t& totalBytes) {
  uint64_t bytes = voxelSize(layout.type);
  bool overflow = false;
  for (int i = 0; i < 3; ++i)
    overflow |= __builtin_mul_overflow(bytes, static_cast<uint64_t>(layout.dims[i]), &bytes);
  overflow |= __builtin_mul_overflow(bytes, layout.components, &bytes);
  uint64_t total = 0;
  overflow |= __builtin_mul_overflow(bytes, layout.volumes, &total);
  std::string shape = std::to_string(layout.dims.x) + "x" + std::to_string(layout.dims.y) + "x" +
                      std::to_string(layout.dims.z);
  if (layout.components > 1) shape += " x " + std::to_string(layout.components) + " components";
  if (layout.volumes > 1) shape += " x " + std::to_string(layout.volumes) + " volumes";
  if (overflow)
    return volumeError(path, 0,
                       "dims " + shape + " of " + std::string(voxelTypeName(layout.type)) +
                           " overflow a 64-bit byte count");
  if (bytes > options.maxBytes)
    return volumeError(path, 0,
                       "dims " + shape + " of " + std::string(voxelTypeName(layout.type)) +
                           " need " + std::to_string(bytes) + " bytes, more than the limit of " +
                           std::to_string(options.maxBytes));
  firstVolumeBytes = bytes;
  totalBytes = total;
  return std::nullopt;
}

}  // namespace volscene::volume_detail
