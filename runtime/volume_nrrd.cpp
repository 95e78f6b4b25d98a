// NRRD header parser (http://teem.sourceforge.net/nrrd/format.html), attached and detached.

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "runtime/volume_io_detail.h"

namespace volscene::volume_detail {
namespace {

struct Field {
  std::string_view value;
  uint32_t line = 0;
};

std::optional<VoxelType> nrrdType(std::string_view name) {
  static const std::map<std::string, VoxelType, std::less<>> types = {
      {"signed char", VoxelType::int8},
      {"int8", VoxelType::int8},
      {"int8_t", VoxelType::int8},
      {"uchar", VoxelType::uint8},
      {"unsigned char", VoxelType::uint8},
      {"uint8", VoxelType::uint8},
      {"uint8_t", VoxelType::uint8},
      {"short", VoxelType::int16},
      {"short int", VoxelType::int16},
      {"signed short", VoxelType::int16},
      {"signed short int", VoxelType::int16},
      {"int16", VoxelType::int16},
      {"int16_t", VoxelType::int16},
      {"ushort", VoxelType::uint16},
      {"unsigned short", VoxelType::uint16},
      {"unsigned short int", VoxelType::uint16},
      {"uint16", VoxelType::uint16},
      {"uint16_t", VoxelType::uint16},
      {"int", VoxelType::int32},
      {"signed int", VoxelType::int32},
      {"int32", VoxelType::int32},
      {"int32_t", VoxelType::int32},
      {"uint", VoxelType::uint32},
      {"unsigned int", VoxelType::uint32},
      {"uint32", VoxelType::uint32},
      {"uint32_t", VoxelType::uint32},
      {"float", VoxelType::float32},
      {"double", VoxelType::float64},
  };
  auto it = types.find(name);
  if (it == types.end()) return std::nullopt;
  return it->second;
}

// The standard names of 64-bit and block types, which volscene does not keep.
bool knownUnsupportedType(std::string_view name) {
  static const std::array<std::string_view, 15> names = {"longlong",
                                                         "long long",
                                                         "long long int",
                                                         "signed long long",
                                                         "signed long long int",
                                                         "int64",
                                                         "int64_t",
                                                         "ulonglong",
                                                         "unsigned long long",
                                                         "unsigned long long int",
                                                         "uint64",
                                                         "uint64_t",
                                                         "block",
                                                         "long",
                                                         "unsigned long"};
  for (std::string_view n : names)
    if (n == name) return true;
  return false;
}

// Kinds that name an index axis in space or time; every other known kind is non-spatial.
bool isNonSpatialKind(std::string_view kind) {
  std::string k = lower(kind);
  return !(k == "domain" || k == "space" || k == "time" || k == "none" || k == "???");
}

// "(1,0,0)" or "none".
std::optional<Diagnostic> parseVector(std::string_view word, const std::string& path, uint32_t line,
                                      std::string_view field, std::vector<double>& out) {
  out.clear();
  if (word.size() < 2 || word.front() != '(' || word.back() != ')')
    return volumeError(
        path, line,
        std::string(field) + ": \"" + std::string(word) + "\" is not a vector such as (1,0,0)");
  for (std::string_view part : splitWords(word.substr(1, word.size() - 2), true)) {
    std::optional<double> v = parseDouble(part);
    if (!v || !std::isfinite(*v))
      return volumeError(path, line,
                         std::string(field) + ": \"" + std::string(part) + "\" in " +
                             std::string(word) + " is not a finite number");
    out.push_back(*v);
  }
  if (out.empty() || out.size() > 3)
    return volumeError(path, line,
                       std::string(field) + ": " + std::string(word) + " has " +
                           std::to_string(out.size()) + " components, not 1 to 3");
  return std::nullopt;
}

// Vectors in "space directions" are separated by spaces but may hold spaces themselves.
std::vector<std::string_view> splitVectors(std::string_view text) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    if (i >= text.size()) break;
    size_t start = i;
    if (text[i] == '(') {
      size_t close = text.find(')', i);
      i = close == std::string_view::npos ? text.size() : close + 1;
    } else {
      while (i < text.size() && text[i] != ' ' && text[i] != '\t') ++i;
    }
    out.push_back(text.substr(start, i - start));
  }
  return out;
}

std::string compact(std::string_view word) {
  std::string out;
  for (char c : word)
    if (c != ' ' && c != '\t') out += c;
  return out;
}

}  // namespace

std::optional<Diagnostic> parseNrrdHeader(std::string_view bytes, const std::string& path,
                                          VolumeLayout& layout) {
  layout.format = "NRRD";
  size_t pos = 0;
  uint32_t lineNo = 0;
  auto nextLine = [&](std::string_view& out) {
    if (pos >= bytes.size()) return false;
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    out = bytes.substr(pos, end - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = end + 1;
    ++lineNo;
    return true;
  };
  std::string_view line;
  if (!nextLine(line) || line.size() != 8 || line.substr(0, 7) != "NRRD000" || line[7] < '1' ||
      line[7] > '9')
    return volumeError(path, 1, "not a NRRD file: the first line is not NRRD000N");

  std::map<std::string, Field> fields;
  bool ended = false;
  bool listed = false;
  while (nextLine(line)) {
    if (listed) {
      std::string_view name = trim(line);
      if (name.empty()) {
        ended = true;
        break;
      }
      layout.dataFiles.emplace_back(name);
      continue;
    }
    if (trim(line).empty()) {
      ended = true;
      break;
    }
    if (line.front() == '#') continue;
    size_t colon = line.find(':');
    if (colon == std::string_view::npos)
      return volumeError(path, lineNo, "\"" + std::string(line) + "\" is not a NRRD field");
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key/value pair
    std::string key = lower(trim(line.substr(0, colon)));
    // Old spellings from NRRD0001 headers.
    if (key == "datafile") key = "data file";
    if (key == "lineskip") key = "line skip";
    if (key == "byteskip") key = "byte skip";
    std::string_view value = trim(line.substr(colon + 1));
    fields[key] = {value, lineNo};
    if (key == "data file" && value.substr(0, 4) == "LIST") {
      layout.dataFileLine = lineNo;
      listed = true;
    }
  }
  if (ended) layout.dataOffset = pos;

  auto get = [&](const char* key) -> const Field* {
    auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  };
  auto missing = [&](const char* key) {
    return volumeError(path, 0, std::string("NRRD header has no \"") + key + "\" field");
  };

  const Field* dimension = get("dimension");
  if (!dimension) return missing("dimension");
  std::optional<int64_t> dim = parseInt(dimension->value);
  if (!dim || *dim < 1 || *dim > 16)
    return volumeError(path, dimension->line,
                       "dimension: \"" + std::string(dimension->value) + "\" is not 1 to 16");
  const size_t n = static_cast<size_t>(*dim);

  const Field* sizesField = get("sizes");
  if (!sizesField) return missing("sizes");
  std::vector<int64_t> sizes;
  for (std::string_view w : splitWords(sizesField->value)) {
    std::optional<int64_t> s = parseInt(w);
    if (!s || *s < 1)
      return volumeError(path, sizesField->line,
                         "sizes: \"" + std::string(w) + "\" is not a positive integer");
    sizes.push_back(*s);
  }
  if (sizes.size() != n)
    return volumeError(path, sizesField->line,
                       "sizes lists " + std::to_string(sizes.size()) + " axes but dimension is " +
                           std::to_string(n));

  const Field* typeField = get("type");
  if (!typeField) return missing("type");
  std::optional<VoxelType> type = nrrdType(typeField->value);
  if (!type)
    return volumeError(
        path, typeField->line,
        std::string(knownUnsupportedType(typeField->value) ? "unsupported" : "unknown") +
            " type \"" + std::string(typeField->value) + "\"");
  layout.type = *type;

  const Field* encodingField = get("encoding");
  if (!encodingField) return missing("encoding");
  std::string encoding = lower(encodingField->value);
  if (encoding == "raw")
    layout.encoding = Encoding::raw;
  else if (encoding == "txt" || encoding == "text" || encoding == "ascii")
    layout.encoding = Encoding::ascii;
  else if (encoding == "gz" || encoding == "gzip")
    layout.encoding = Encoding::gzip;
  else if (encoding == "bz2" || encoding == "bzip2")
    layout.encoding = Encoding::bzip2;
  else
    return volumeError(path, encodingField->line,
                       "unsupported encoding \"" + std::string(encodingField->value) + "\"");

  if (const Field* endian = get("endian")) {
    std::string e = lower(endian->value);
    if (e != "little" && e != "big")
      return volumeError(path, endian->line,
                         "endian: \"" + std::string(endian->value) + "\" is not little or big");
    layout.bigEndian = e == "big";
  }

  for (const char* key : {"line skip", "byte skip"}) {
    const Field* f = get(key);
    if (!f) continue;
    std::optional<int64_t> v = parseInt(f->value);
    bool isByteSkip = key[0] == 'b';
    if (!v || *v < (isByteSkip ? -1 : 0))
      return volumeError(
          path, f->line,
          std::string(key) + ": \"" + std::string(f->value) + "\" is not " +
              (isByteSkip ? "-1 or a non-negative integer" : "a non-negative integer"));
    (isByteSkip ? layout.byteSkip : layout.lineSkip) = *v;
  }

  // Which axes are in space: "none" directions and non-domain kinds are not.
  std::vector<bool> nonSpatial(n, false);
  std::vector<std::string_view> directionWords;
  const Field* directions = get("space directions");
  if (directions) {
    directionWords = splitVectors(directions->value);
    if (directionWords.size() != n)
      return volumeError(path, directions->line,
                         "space directions lists " + std::to_string(directionWords.size()) +
                             " axes but dimension is " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) nonSpatial[i] = directionWords[i] == "none";
  }
  if (const Field* kinds = get("kinds")) {
    std::vector<std::string_view> words = splitWords(kinds->value);
    if (words.size() != n)
      return volumeError(path, kinds->line,
                         "kinds lists " + std::to_string(words.size()) + " axes but dimension is " +
                             std::to_string(n));
    for (size_t i = 0; i < n; ++i) nonSpatial[i] = nonSpatial[i] || isNonSpatialKind(words[i]);
  }
  if (n == 4 && std::count(nonSpatial.begin(), nonSpatial.end(), true) == 0)
    nonSpatial[3] = true;  // an unmarked 4D array is a series of volumes
  size_t nonSpatialCount =
      static_cast<size_t>(std::count(nonSpatial.begin(), nonSpatial.end(), true));
  if (nonSpatialCount > 1 || (nonSpatialCount == 1 && !nonSpatial.front() && !nonSpatial.back()) ||
      n - nonSpatialCount > 3 || n - nonSpatialCount == 0)
    return volumeError(path, dimension->line,
                       "dimension " + std::to_string(n) + " with " +
                           std::to_string(nonSpatialCount) +
                           " non-spatial axes: volscene reads 1 to 3 spatial axes with at most "
                           "one non-spatial axis first or last");
  if (nonSpatialCount == 1 && n > 1) {
    uint64_t count = static_cast<uint64_t>(nonSpatial.front() ? sizes.front() : sizes.back());
    (nonSpatial.front() ? layout.components : layout.volumes) = count;
  }

  std::vector<size_t> spatial;
  for (size_t i = 0; i < n; ++i)
    if (!nonSpatial[i] || n == 1) spatial.push_back(i);
  for (size_t a = 0; a < spatial.size(); ++a) {
    if (sizes[spatial[a]] > INT32_MAX)
      return volumeError(path, sizesField->line,
                         "sizes: axis " + std::to_string(spatial[a]) + " has " +
                             std::to_string(sizes[spatial[a]]) + " samples, more than 2^31-1");
    layout.dims[static_cast<int>(a)] = static_cast<int>(sizes[spatial[a]]);
  }

  std::vector<glm::dvec3> columns;
  uint32_t orientationLine = 0;
  std::string_view orientationField;
  size_t spaceDim = 0;
  if (directions) {
    orientationLine = directions->line;
    orientationField = "space directions";
    for (size_t i : spatial) {
      std::vector<double> v;
      if (auto err = parseVector(compact(directionWords[i]), path, directions->line,
                                 "space directions", v))
        return err;
      if (spaceDim == 0) spaceDim = v.size();
      if (v.size() != spaceDim)
        return volumeError(path, directions->line,
                           "space directions: vectors of " + std::to_string(spaceDim) + " and " +
                               std::to_string(v.size()) + " components");
      glm::dvec3 c(0.0);
      for (size_t k = 0; k < v.size(); ++k) c[static_cast<int>(k)] = v[k];
      columns.push_back(c);
    }
  } else {
    const Field* spacings = get("spacings");
    std::vector<std::string_view> words;
    if (spacings) {
      orientationLine = spacings->line;
      words = splitWords(spacings->value);
      if (words.size() != n)
        return volumeError(path, spacings->line,
                           "spacings lists " + std::to_string(words.size()) +
                               " axes but dimension is " + std::to_string(n));
    }
    orientationField = "spacings";
    for (size_t a = 0; a < spatial.size(); ++a) {
      double s = 1.0;
      if (spacings) {
        std::optional<double> v = parseDouble(words[spatial[a]]);
        if (!v || !std::isfinite(*v) || *v <= 0.0)
          return volumeError(path, spacings->line,
                             "spacings: axis " + std::to_string(spatial[a]) + " has spacing \"" +
                                 std::string(words[spatial[a]]) + "\", not a positive number");
        s = *v;
      }
      glm::dvec3 c(0.0);
      c[static_cast<int>(a)] = s;
      columns.push_back(c);
    }
  }
  glm::dvec3 origin(0.0);
  if (const Field* originField = get("space origin")) {
    std::vector<double> v;
    if (auto err =
            parseVector(compact(originField->value), path, originField->line, "space origin", v))
      return err;
    if (spaceDim != 0 && v.size() != spaceDim)
      return volumeError(path, originField->line,
                         "space origin has " + std::to_string(v.size()) +
                             " components but space directions have " + std::to_string(spaceDim));
    for (size_t k = 0; k < v.size(); ++k) origin[static_cast<int>(k)] = v[k];
  }
  if (auto err = setOrientation(layout, columns.data(), columns.size(), origin, path,
                                orientationLine, orientationField))
    return err;

  if (const Field* dataFile = get("data file")) {
    layout.dataFileLine = dataFile->line;
    std::vector<std::string_view> words = splitWords(dataFile->value);
    if (listed) {
      if (layout.dataFiles.empty())
        return volumeError(path, dataFile->line, "data file: LIST is followed by no file names");
    } else if (dataFile->value.find('%') != std::string_view::npos && words.size() >= 4) {
      std::optional<int64_t> first = parseInt(words[1]), last = parseInt(words[2]),
                             step = parseInt(words[3]);
      if (!first || !last || !step)
        return volumeError(path, dataFile->line,
                           "data file: \"" + std::string(dataFile->value) +
                               "\" is not a pattern with integer min, max and step");
      if (auto err = expandFilePattern(words[0], *first, *last, *step, path, dataFile->line,
                                       layout.dataFiles))
        return err;
    } else {
      if (dataFile->value.empty())
        return volumeError(path, dataFile->line, "data file: no file name");
      layout.dataFiles.emplace_back(dataFile->value);
    }
  } else if (!ended) {
    return volumeError(path, lineNo,
                       "NRRD header ends without the blank line before its data and names no "
                       "data file");
  }
  return std::nullopt;
}

}  // namespace volscene::volume_detail
