// MetaImage (.mha/.mhd) header parser, as ITK's MetaIO writes it.

#include <cmath>
#include <map>

#include "runtime/volume_io_detail.h"

namespace volscene::volume_detail {
namespace {

struct Field {
  std::string_view value;
  uint32_t line = 0;
};

std::optional<VoxelType> metaType(std::string_view name) {
  static const std::map<std::string, VoxelType, std::less<>> types = {
      {"MET_CHAR", VoxelType::int8},     {"MET_UCHAR", VoxelType::uint8},
      {"MET_SHORT", VoxelType::int16},   {"MET_USHORT", VoxelType::uint16},
      {"MET_INT", VoxelType::int32},     {"MET_UINT", VoxelType::uint32},
      {"MET_LONG", VoxelType::int32},    {"MET_ULONG", VoxelType::uint32},  // 4 bytes in MetaIO
      {"MET_FLOAT", VoxelType::float32}, {"MET_DOUBLE", VoxelType::float64},
  };
  if (name.size() > 6 && name.substr(name.size() - 6) == "_ARRAY") name.remove_suffix(6);
  auto it = types.find(name);
  if (it == types.end()) return std::nullopt;
  return it->second;
}

std::optional<bool> parseBool(std::string_view word) {
  std::string w = lower(word);
  if (w == "true" || w == "1") return true;
  if (w == "false" || w == "0") return false;
  return std::nullopt;
}

// The keys volscene reads, in lower case; ITK files use the camel-case spelling.
const char* const knownKeys[] = {"objecttype",      "ndims",          "dimsize",   "elementtype",
                                 "elementdatafile", "elementspacing", "binarydata"};

}  // namespace

bool looksLikeMetaImage(std::string_view bytes) {
  size_t end = bytes.find('\n');
  std::string_view first = bytes.substr(0, end == std::string_view::npos ? bytes.size() : end);
  size_t eq = first.find('=');
  if (eq == std::string_view::npos) return false;
  std::string key = lower(trim(first.substr(0, eq)));
  for (const char* k : knownKeys)
    if (key == k) return true;
  return false;
}

std::optional<Diagnostic> parseMetaImageHeader(std::string_view bytes, const std::string& path,
                                               VolumeLayout& layout) {
  layout.format = "MetaImage";
  std::map<std::string, Field> fields;
  size_t pos = 0;
  uint32_t lineNo = 0;
  bool sawDataFile = false;
  bool listed = false;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    ++lineNo;
    if (listed) {
      std::string_view name = trim(line);
      if (name.empty()) break;
      layout.dataFiles.emplace_back(name);
      continue;
    }
    if (trim(line).empty()) continue;
    size_t eq = line.find('=');
    if (eq == std::string_view::npos)
      return volumeError(path, lineNo,
                         "\"" + std::string(line.substr(0, 60)) + "\" is not a MetaImage field");
    std::string key = lower(trim(line.substr(0, eq)));
    std::string_view value = trim(line.substr(eq + 1));
    fields[key] = {value, lineNo};
    if (key == "elementdatafile") {
      // ElementDataFile is the last field; LOCAL data starts on the next line.
      sawDataFile = true;
      layout.dataFileLine = lineNo;
      layout.dataOffset = std::min(pos, bytes.size());
      if (splitWords(value).size() >= 1 && splitWords(value)[0] == "LIST") {
        listed = true;
        continue;
      }
      break;
    }
  }
  if (!sawDataFile)
    return volumeError(path, lineNo, "MetaImage header has no ElementDataFile field");

  auto get = [&](const char* key) -> const Field* {
    auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  };
  auto numbers = [&](const Field* f, const char* name, size_t count,
                     std::vector<double>& out) -> std::optional<Diagnostic> {
    out.clear();
    for (std::string_view w : splitWords(f->value)) {
      std::optional<double> v = parseDouble(w);
      if (!v || !std::isfinite(*v))
        return volumeError(path, f->line,
                           std::string(name) + ": \"" + std::string(w) + "\" is not a number");
      out.push_back(*v);
    }
    // MetaIO writers pad ElementSpacing to three values for 2D images.
    if (out.size() < count)
      return volumeError(path, f->line,
                         std::string(name) + " lists " + std::to_string(out.size()) +
                             " values but NDims needs " + std::to_string(count));
    out.resize(count);
    return std::nullopt;
  };

  const Field* ndimsField = get("ndims");
  if (!ndimsField) return volumeError(path, 0, "MetaImage header has no NDims field");
  std::optional<int64_t> ndims = parseInt(ndimsField->value);
  if (!ndims || *ndims < 1 || *ndims > 4)
    return volumeError(path, ndimsField->line,
                       "NDims: \"" + std::string(ndimsField->value) + "\" is not 1 to 4");
  const size_t n = static_cast<size_t>(*ndims);
  const size_t spatialAxes = std::min<size_t>(n, 3);

  const Field* dimField = get("dimsize");
  if (!dimField) return volumeError(path, 0, "MetaImage header has no DimSize field");
  std::vector<std::string_view> dimWords = splitWords(dimField->value);
  if (dimWords.size() != n)
    return volumeError(path, dimField->line,
                       "DimSize lists " + std::to_string(dimWords.size()) +
                           " values but NDims is " + std::to_string(n));
  for (size_t i = 0; i < n; ++i) {
    std::optional<int64_t> d = parseInt(dimWords[i]);
    if (!d || *d < 1 || *d > INT32_MAX)
      return volumeError(
          path, dimField->line,
          "DimSize: \"" + std::string(dimWords[i]) + "\" is not an integer from 1 to 2^31-1");
    if (i < 3)
      layout.dims[static_cast<int>(i)] = static_cast<int>(*d);
    else
      layout.volumes = static_cast<uint64_t>(*d);
  }

  const Field* typeField = get("elementtype");
  if (!typeField) return volumeError(path, 0, "MetaImage header has no ElementType field");
  std::optional<VoxelType> type = metaType(typeField->value);
  if (!type)
    return volumeError(path, typeField->line,
                       "unsupported type \"" + std::string(typeField->value) + "\"");
  layout.type = *type;

  if (const Field* channels = get("elementnumberofchannels")) {
    std::optional<int64_t> c = parseInt(channels->value);
    if (!c || *c < 1 || *c > 65536)
      return volumeError(
          path, channels->line,
          "ElementNumberOfChannels: \"" + std::string(channels->value) + "\" is not 1 to 65536");
    layout.components = static_cast<uint64_t>(*c);
  }

  for (const char* key : {"elementbyteordermsb", "binarydatabyteordermsb"}) {
    if (const Field* f = get(key)) {
      std::optional<bool> msb = parseBool(f->value);
      if (!msb)
        return volumeError(path, f->line,
                           "byte order: \"" + std::string(f->value) + "\" is not True or False");
      layout.bigEndian = *msb;
    }
  }

  if (const Field* binary = get("binarydata")) {
    std::optional<bool> b = parseBool(binary->value);
    if (!b)
      return volumeError(path, binary->line,
                         "BinaryData: \"" + std::string(binary->value) + "\" is not True or False");
    if (!*b) layout.encoding = Encoding::ascii;
  }
  if (const Field* compressed = get("compresseddata")) {
    std::optional<bool> c = parseBool(compressed->value);
    if (!c)
      return volumeError(
          path, compressed->line,
          "CompressedData: \"" + std::string(compressed->value) + "\" is not True or False");
    if (*c) layout.encoding = Encoding::gzip;
  }
  if (const Field* size = get("compresseddatasize")) {
    std::optional<int64_t> s = parseInt(size->value);
    if (!s || *s < 1)
      return volumeError(
          path, size->line,
          "CompressedDataSize: \"" + std::string(size->value) + "\" is not a positive integer");
    layout.compressedSize = static_cast<uint64_t>(*s);
  }
  if (const Field* headerSize = get("headersize")) {
    std::optional<int64_t> s = parseInt(headerSize->value);
    if (!s || *s < -1)
      return volumeError(path, headerSize->line,
                         "HeaderSize: \"" + std::string(headerSize->value) +
                             "\" is not -1 or a non-negative integer");
    layout.byteSkip = *s;
  }

  std::vector<double> spacing(n, 1.0);
  const Field* spacingField = get("elementspacing");
  if (!spacingField) spacingField = get("elementsize");
  if (spacingField) {
    if (auto err = numbers(spacingField, "ElementSpacing", n, spacing)) return err;
    for (size_t i = 0; i < spatialAxes; ++i)
      if (!(spacing[i] > 0.0))
        return volumeError(path, spacingField->line,
                           "ElementSpacing: axis " + std::to_string(i) + " has spacing " +
                               std::to_string(spacing[i]) + ", not a positive number");
  }
  glm::dvec3 columns[3] = {glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
  for (size_t i = 0; i < spatialAxes; ++i) columns[i][static_cast<int>(i)] = 1.0;
  const Field* matrix = get("transformmatrix");
  if (!matrix) matrix = get("rotation");
  if (!matrix) matrix = get("orientation");
  if (matrix) {
    std::vector<double> m;
    if (auto err = numbers(matrix, "TransformMatrix", n * n, m)) return err;
    // Each group of n values is the direction of one index axis.
    for (size_t i = 0; i < spatialAxes; ++i)
      for (size_t k = 0; k < spatialAxes; ++k) columns[i][static_cast<int>(k)] = m[i * n + k];
  }
  for (size_t i = 0; i < spatialAxes; ++i) columns[i] *= spacing[i];
  glm::dvec3 origin(0.0);
  const Field* offset = get("offset");
  if (!offset) offset = get("position");
  if (!offset) offset = get("origin");
  if (offset) {
    std::vector<double> o;
    if (auto err = numbers(offset, "Offset", n, o)) return err;
    for (size_t k = 0; k < spatialAxes; ++k) origin[static_cast<int>(k)] = o[k];
  }
  if (auto err = setOrientation(layout, columns, spatialAxes, origin, path,
                                matrix ? matrix->line : (spacingField ? spacingField->line : 0),
                                matrix ? "TransformMatrix" : "ElementSpacing"))
    return err;

  const Field* dataFile = get("elementdatafile");
  std::vector<std::string_view> words = splitWords(dataFile->value);
  if (words.empty()) return volumeError(path, dataFile->line, "ElementDataFile: no file name");
  if (listed) {
    if (layout.dataFiles.empty())
      return volumeError(path, dataFile->line,
                         "ElementDataFile: LIST is followed by no file names");
  } else if (words.size() >= 4 && dataFile->value.find('%') != std::string_view::npos) {
    std::optional<int64_t> first = parseInt(words[1]), last = parseInt(words[2]),
                           step = parseInt(words[3]);
    if (!first || !last || !step)
      return volumeError(path, dataFile->line,
                         "ElementDataFile: \"" + std::string(dataFile->value) +
                             "\" is not a pattern with integer min, max and step");
    if (auto err = expandFilePattern(words[0], *first, *last, *step, path, dataFile->line,
                                     layout.dataFiles))
      return err;
  } else if (dataFile->value != "LOCAL") {
    layout.dataFiles.emplace_back(dataFile->value);
  }
  return std::nullopt;
}

}  // namespace volscene::volume_detail
