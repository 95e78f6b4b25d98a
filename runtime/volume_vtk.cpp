// VTK image data: legacy `.vtk` STRUCTURED_POINTS and XML ImageData `.vti` (the XML read
// through expat). Every size a file claims (dims, a header's byte count, a compressed
// block's size) is checked against the bytes present before anything is allocated for it.

#include <expat.h>
#include <zlib.h>

#include <bit>
#include <cstring>
#include <limits>

#include "runtime/volume_io_detail.h"

namespace volscene::volume_detail {
namespace {

std::optional<VoxelType> legacyType(std::string_view name) {
  static const std::pair<std::string_view, VoxelType> types[] = {
      {"unsigned_char", VoxelType::uint8},    {"char", VoxelType::int8},
      {"unsigned_short", VoxelType::uint16},  {"short", VoxelType::int16},
      {"unsigned_int", VoxelType::uint32},    {"int", VoxelType::int32},
      {"float", VoxelType::float32},          {"double", VoxelType::float64},
      {"vtktypeuint8", VoxelType::uint8},     {"vtktypeint8", VoxelType::int8},
      {"vtktypeuint16", VoxelType::uint16},   {"vtktypeint16", VoxelType::int16},
      {"vtktypeuint32", VoxelType::uint32},   {"vtktypeint32", VoxelType::int32},
      {"vtktypefloat32", VoxelType::float32}, {"vtktypefloat64", VoxelType::float64}};
  std::string l = lower(name);
  for (const auto& [n, t] : types)
    if (n == l) return t;
  return std::nullopt;
}

std::optional<VoxelType> xmlType(std::string_view name) {
  static const std::pair<std::string_view, VoxelType> types[] = {
      {"UInt8", VoxelType::uint8},         {"Int8", VoxelType::int8},
      {"UInt16", VoxelType::uint16},       {"Int16", VoxelType::int16},
      {"UInt32", VoxelType::uint32},       {"Int32", VoxelType::int32},
      {"Float32", VoxelType::float32},     {"Float64", VoxelType::float64},
      {"unsigned_char", VoxelType::uint8}, {"char", VoxelType::int8}};
  for (const auto& [n, t] : types)
    if (n == name) return t;
  return std::nullopt;
}

// Parses exactly `count` numbers from `text`.
std::optional<std::vector<double>> numbers(std::string_view text, size_t count) {
  std::vector<std::string_view> words = splitWords(text);
  if (words.size() != count) return std::nullopt;
  std::vector<double> out;
  for (std::string_view w : words) {
    std::optional<double> v = parseDouble(w);
    if (!v || !std::isfinite(*v)) return std::nullopt;
    out.push_back(*v);
  }
  return out;
}

}  // namespace

bool looksLikeVtkLegacy(std::string_view bytes) {
  return bytes.starts_with("# vtk DataFile");
}

bool looksLikeVtkXml(std::string_view bytes) {
  std::string_view head = bytes.substr(0, 1024);
  size_t at = head.find("<VTKFile");
  return at != std::string_view::npos && (at == 0 || head.starts_with("<?xml"));
}

std::optional<Diagnostic> parseVtkLegacyHeader(std::string_view bytes, const std::string& path,
                                               VolumeLayout& layout) {
  layout.format = "VTK legacy";
  size_t pos = 0;
  uint32_t line = 0;
  auto nextLine = [&](std::string_view& out) {
    if (pos >= bytes.size()) return false;
    size_t nl = bytes.find('\n', pos);
    size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    out = trim(bytes.substr(pos, end - pos));
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    ++line;
    return true;
  };
  std::string_view text;
  nextLine(text);  // "# vtk DataFile Version x.y"
  if (!nextLine(text)) return volumeError(path, line, "VTK file ends after its first line");
  // The second line is a free title; the next word says ASCII or BINARY (VTK skips blank
  // lines before it).
  do {
    if (!nextLine(text)) return volumeError(path, line, "VTK file ends before ASCII or BINARY");
  } while (text.empty());
  std::string mode = lower(text);
  if (mode == "binary") {
    layout.encoding = Encoding::raw;
    layout.bigEndian = true;  // VTK legacy binary is always big-endian
  } else if (mode == "ascii") {
    layout.encoding = Encoding::ascii;
  } else {
    return volumeError(path, line, "expected ASCII or BINARY, not \"" + std::string(text) + "\"");
  }
  bool haveDims = false, haveDataset = false;
  glm::dvec3 spacing(1.0), origin(0.0);
  uint32_t spacingLine = 0;
  while (nextLine(text)) {
    if (text.empty()) continue;
    std::vector<std::string_view> words = splitWords(text);
    std::string key = lower(words.front());
    if (key == "dataset") {
      if (words.size() < 2 || lower(words[1]) != "structured_points")
        return volumeError(path, line,
                           "DATASET " + std::string(words.size() > 1 ? words[1] : "") +
                               " is not image data: only STRUCTURED_POINTS is read as a volume");
      haveDataset = true;
    } else if (key == "dimensions") {
      if (words.size() != 4) return volumeError(path, line, "DIMENSIONS needs three numbers");
      for (int i = 0; i < 3; ++i) {
        std::optional<int64_t> d = parseInt(words[static_cast<size_t>(i) + 1]);
        if (!d || *d < 1 || *d > INT32_MAX)
          return volumeError(path, line,
                             "DIMENSIONS value \"" +
                                 std::string(words[static_cast<size_t>(i) + 1]) +
                                 "\" is not a positive integer");
        layout.dims[i] = static_cast<int>(*d);
      }
      haveDims = true;
    } else if (key == "spacing" || key == "aspect_ratio") {
      auto v = numbers(text.substr(words.front().size()), 3);
      if (!v) return volumeError(path, line, std::string(words.front()) + " needs three numbers");
      spacing = {(*v)[0], (*v)[1], (*v)[2]};
      spacingLine = line;
    } else if (key == "origin") {
      auto v = numbers(text.substr(words.front().size()), 3);
      if (!v) return volumeError(path, line, "ORIGIN needs three numbers");
      origin = {(*v)[0], (*v)[1], (*v)[2]};
    } else if (key == "point_data") {
      if (!haveDataset || !haveDims)
        return volumeError(path, line,
                           "POINT_DATA before DATASET STRUCTURED_POINTS and DIMENSIONS");
      std::optional<int64_t> n = words.size() == 2 ? parseInt(words[1]) : std::nullopt;
      uint64_t voxels = uint64_t(layout.dims.x) * uint64_t(layout.dims.y) * uint64_t(layout.dims.z);
      if (!n || *n < 0 || uint64_t(*n) != voxels)
        return volumeError(path, line,
                           "POINT_DATA " + std::string(words.size() > 1 ? words[1] : "") +
                               " but DIMENSIONS give " + std::to_string(voxels) + " points");
    } else if (key == "scalars") {
      if (!haveDataset || !haveDims)
        return volumeError(path, line, "SCALARS before DATASET STRUCTURED_POINTS and DIMENSIONS");
      if (words.size() < 3 || words.size() > 4)
        return volumeError(path, line, "SCALARS needs a name, a type and optionally a count");
      std::optional<VoxelType> type = legacyType(words[2]);
      if (!type)
        return volumeError(path, line,
                           "SCALARS type \"" + std::string(words[2]) + "\" is not read (" +
                               "unsigned_char, char, unsigned_short, short, unsigned_int, int, "
                               "float or double)");
      layout.type = *type;
      if (words.size() == 4) {
        std::optional<int64_t> c = parseInt(words[3]);
        if (!c || *c < 1 || *c > 4)
          return volumeError(
              path, line,
              "SCALARS component count \"" + std::string(words[3]) + "\" is not 1 to 4");
        layout.components = static_cast<uint64_t>(*c);
      }
      // LOOKUP_TABLE follows (VTK writes it; some writers leave it out).
      size_t save = pos;
      uint32_t saveLine = line;
      std::string_view next;
      if (nextLine(next) && !lower(next).starts_with("lookup_table")) {
        pos = save;
        line = saveLine;
      }
      layout.dataOffset = pos;
      glm::dvec3 columns[3] = {{spacing.x, 0, 0}, {0, spacing.y, 0}, {0, 0, spacing.z}};
      return setOrientation(layout, columns, 3, origin, path, spacingLine, "SPACING");
    } else if (key == "color_scalars" || key == "vectors" || key == "normals" || key == "tensors" ||
               key == "field" || key == "texture_coordinates" || key == "cell_data") {
      return volumeError(path, line,
                         std::string(words.front()) +
                             " before SCALARS: only a STRUCTURED_POINTS file whose first point "
                             "attribute is SCALARS is read as a volume");
    } else {
      return volumeError(path, line, "unknown VTK keyword \"" + std::string(words.front()) + "\"");
    }
  }
  return volumeError(path, line, "VTK file has no SCALARS point data");
}

namespace {

// Decodes base64 text a few bytes at a time. Whitespace is skipped and `=` padding ends a
// group, so the separately encoded header and data blocks VTK writes read as one stream.
class Base64Reader {
 public:
  explicit Base64Reader(std::string_view text) : text_(text) {}
  /// The most bytes the rest of the text can hold.
  uint64_t bound() const { return (text_.size() - pos_) / 4 * 3 + 3; }
  /// Appends `n` decoded bytes to `out`; false when the text ends first or holds a
  /// character outside base64.
  bool read(uint64_t n, std::vector<std::byte>& out) {
    uint64_t done = 0;
    while (done < n) {
      if (pos_ >= text_.size()) return false;
      char c = text_[pos_++];
      int v = value(c);
      if (c == '=') {
        bits_ = 0;
        continue;
      }
      if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
      if (v < 0) return false;
      acc_ = (acc_ << 6) | static_cast<uint32_t>(v);
      bits_ += 6;
      if (bits_ >= 8) {
        bits_ -= 8;
        out.push_back(static_cast<std::byte>((acc_ >> bits_) & 0xff));
        ++done;
      }
    }
    return true;
  }

 private:
  static int value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  }
  std::string_view text_;
  size_t pos_ = 0;
  uint32_t acc_ = 0;
  int bits_ = 0;
};

// The binary bytes of one data array: raw appended bytes or base64 text.
class ArrayBytes {
 public:
  ArrayBytes(std::string_view raw, bool base64) : raw_(raw), base64_(base64), reader_(raw) {}
  uint64_t bound() const { return base64_ ? reader_.bound() : raw_.size() - pos_; }
  bool read(uint64_t n, std::vector<std::byte>& out) {
    if (n > bound()) return false;
    if (base64_) return reader_.read(n, out);
    const std::byte* at = reinterpret_cast<const std::byte*>(raw_.data()) + pos_;
    out.insert(out.end(), at, at + n);
    pos_ += static_cast<size_t>(n);
    return true;
  }

 private:
  std::string_view raw_;
  bool base64_;
  size_t pos_ = 0;
  Base64Reader reader_;
};

struct Attribute {
  std::string name, value;
};

// What expat saw of the file, up to the appended data.
struct VtiDocument {
  std::string type, byteOrder = "LittleEndian", headerType = "UInt32", compressor;
  std::string wholeExtent, origin = "0 0 0", spacing = "1 1 1", direction;
  std::vector<std::string> pieceExtents;
  std::string scalarsName;
  bool inPointData = false, sawCellArray = false;
  // The chosen point-data array.
  bool haveArray = false, collecting = false;
  std::string arrayType, arrayFormat, arrayName, arrayOffset, arrayComponents = "1";
  uint32_t arrayLine = 0;
  std::string arrayText;
  bool appended = false;
  std::string appendedEncoding;
  uint32_t appendedLine = 0;
  XML_Parser parser = nullptr;
};

std::string attribute(const XML_Char** attrs, std::string_view name) {
  for (size_t i = 0; attrs[i]; i += 2)
    if (name == attrs[i]) return attrs[i + 1];
  return {};
}

bool hasAttribute(const XML_Char** attrs, std::string_view name) {
  for (size_t i = 0; attrs[i]; i += 2)
    if (name == attrs[i]) return true;
  return false;
}

void XMLCALL startElement(void* user, const XML_Char* name, const XML_Char** attrs) {
  VtiDocument& doc = *static_cast<VtiDocument*>(user);
  std::string_view n = name;
  if (n == "VTKFile") {
    doc.type = attribute(attrs, "type");
    if (hasAttribute(attrs, "byte_order")) doc.byteOrder = attribute(attrs, "byte_order");
    if (hasAttribute(attrs, "header_type")) doc.headerType = attribute(attrs, "header_type");
    doc.compressor = attribute(attrs, "compressor");
  } else if (n == "ImageData") {
    doc.wholeExtent = attribute(attrs, "WholeExtent");
    if (hasAttribute(attrs, "Origin")) doc.origin = attribute(attrs, "Origin");
    if (hasAttribute(attrs, "Spacing")) doc.spacing = attribute(attrs, "Spacing");
    doc.direction = attribute(attrs, "Direction");
  } else if (n == "Piece") {
    doc.pieceExtents.push_back(attribute(attrs, "Extent"));
  } else if (n == "PointData") {
    doc.inPointData = doc.pieceExtents.size() == 1;
    doc.scalarsName = attribute(attrs, "Scalars");
  } else if (n == "CellData") {
    doc.sawCellArray = true;
  } else if (n == "DataArray" && doc.inPointData) {
    std::string arrayName = attribute(attrs, "Name");
    // The array named by PointData's Scalars, else the first one.
    bool wanted = doc.scalarsName.empty() ? !doc.haveArray
                                          : arrayName == doc.scalarsName &&
                                                (!doc.haveArray || doc.arrayName != arrayName);
    if (wanted) {
      doc.haveArray = true;
      doc.collecting = true;
      doc.arrayName = arrayName;
      doc.arrayType = attribute(attrs, "type");
      doc.arrayFormat = attribute(attrs, "format");
      doc.arrayOffset = attribute(attrs, "offset");
      doc.arrayComponents =
          hasAttribute(attrs, "NumberOfComponents") ? attribute(attrs, "NumberOfComponents") : "1";
      doc.arrayLine = static_cast<uint32_t>(XML_GetCurrentLineNumber(doc.parser));
      doc.arrayText.clear();
    }
  } else if (n == "AppendedData") {
    doc.appended = true;
    doc.appendedEncoding = attribute(attrs, "encoding");
    doc.appendedLine = static_cast<uint32_t>(XML_GetCurrentLineNumber(doc.parser));
  }
}

void XMLCALL endElement(void* user, const XML_Char* name) {
  VtiDocument& doc = *static_cast<VtiDocument*>(user);
  std::string_view n = name;
  if (n == "DataArray") doc.collecting = false;
  if (n == "PointData") doc.inPointData = false;
}

void XMLCALL characters(void* user, const XML_Char* text, int length) {
  VtiDocument& doc = *static_cast<VtiDocument*>(user);
  if (doc.collecting) doc.arrayText.append(text, static_cast<size_t>(length));
}

uint64_t readWord(const std::byte* at, size_t size, bool swap) {
  uint64_t v = 0;
  if (size == 4) {
    uint32_t w;
    std::memcpy(&w, at, 4);
    v = swap ? __builtin_bswap32(w) : w;
  } else {
    std::memcpy(&v, at, 8);
    if (swap) v = __builtin_bswap64(v);
  }
  return v;
}

VolumeReadResult failed(Diagnostic d) {
  VolumeReadResult r;
  r.error = std::move(d);
  return r;
}

}  // namespace

VolumeReadResult readVtkXml(std::string_view bytes, const std::string& path,
                            const VolumeReadOptions& options) {
  // Raw appended data is not XML: expat reads up to the `_` that starts it.
  size_t xmlEnd = bytes.size();
  size_t appendedStart = std::string_view::npos;
  if (size_t tag = bytes.find("<AppendedData"); tag != std::string_view::npos) {
    size_t close = bytes.find('>', tag);
    if (close != std::string_view::npos) {
      xmlEnd = close + 1;
      size_t underscore = bytes.find('_', xmlEnd);
      if (underscore != std::string_view::npos) appendedStart = underscore + 1;
    }
  }
  VtiDocument doc;
  XML_Parser parser = XML_ParserCreate(nullptr);
  if (!parser) return failed(volumeError(path, 0, "expat could not be started"));
  doc.parser = parser;
  XML_SetUserData(parser, &doc);
  XML_SetElementHandler(parser, startElement, endElement);
  XML_SetCharacterDataHandler(parser, characters);
  const bool whole = xmlEnd == bytes.size();
  std::optional<Diagnostic> xmlError;
  if (bytes.size() > size_t(std::numeric_limits<int>::max())) {
    xmlError = volumeError(path, 0, "VTK XML file is larger than 2 GB");
  } else if (XML_Parse(parser, bytes.data(), static_cast<int>(xmlEnd), whole ? 1 : 0) ==
             XML_STATUS_ERROR) {
    Diagnostic d = volumeError(path, static_cast<uint32_t>(XML_GetCurrentLineNumber(parser)),
                               std::string("XML: ") + XML_ErrorString(XML_GetErrorCode(parser)));
    d.location.column = static_cast<uint32_t>(XML_GetCurrentColumnNumber(parser)) + 1;
    xmlError = d;
  }
  XML_ParserFree(parser);
  if (xmlError) return failed(*xmlError);

  if (doc.type != "ImageData")
    return failed(volumeError(
        path, 1,
        "VTKFile type \"" + doc.type + "\" is not ImageData: only image data is read as a volume"));
  VolumeLayout layout;
  layout.format = "VTK XML ImageData";
  auto extent = numbers(doc.wholeExtent, 6);
  if (!extent) return failed(volumeError(path, 2, "ImageData WholeExtent needs six integers"));
  glm::dvec3 first;
  for (int i = 0; i < 3; ++i) {
    double lo = (*extent)[size_t(2 * i)], hi = (*extent)[size_t(2 * i + 1)];
    if (lo != std::floor(lo) || hi != std::floor(hi) || hi < lo || hi - lo >= INT32_MAX)
      return failed(volumeError(path, 2,
                                "ImageData WholeExtent \"" + doc.wholeExtent +
                                    "\" is not an integer range on each axis"));
    layout.dims[i] = static_cast<int>(hi - lo) + 1;
    first[i] = lo;
  }
  if (doc.pieceExtents.size() != 1)
    return failed(volumeError(path, 2,
                              std::to_string(doc.pieceExtents.size()) +
                                  " Pieces: only an ImageData of one Piece is read"));
  auto piece = numbers(doc.pieceExtents.front(), 6);
  if (!piece || *piece != *extent)
    return failed(volumeError(path, 3,
                              "Piece Extent \"" + doc.pieceExtents.front() +
                                  "\" is not the WholeExtent \"" + doc.wholeExtent + "\""));
  auto origin = numbers(doc.origin, 3);
  auto spacing = numbers(doc.spacing, 3);
  if (!origin || !spacing)
    return failed(volumeError(path, 2, "ImageData Origin and Spacing need three numbers each"));
  glm::dmat3 direction(1.0);
  if (!doc.direction.empty()) {
    auto d = numbers(doc.direction, 9);
    if (!d) return failed(volumeError(path, 2, "ImageData Direction needs nine numbers"));
    // Row-major: row r, column c at 3r + c; column c is index axis c's direction.
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) direction[c][r] = (*d)[size_t(3 * r + c)];
  }
  glm::dvec3 columns[3];
  for (int i = 0; i < 3; ++i) columns[i] = direction[i] * (*spacing)[size_t(i)];
  // Origin is where index (0,0,0) lies; the extent may start elsewhere.
  glm::dvec3 corner = glm::dvec3((*origin)[0], (*origin)[1], (*origin)[2]) + columns[0] * first.x +
                      columns[1] * first.y + columns[2] * first.z;
  if (auto err = setOrientation(layout, columns, 3, corner, path, 2, "Spacing"))
    return failed(*err);

  if (!doc.haveArray)
    return failed(volumeError(path, 0,
                              doc.sawCellArray ? "ImageData has no PointData array (CellData "
                                                 "is not read as a volume)"
                                               : "ImageData has no PointData array"));
  const uint32_t line = doc.arrayLine;
  std::optional<VoxelType> type = xmlType(doc.arrayType);
  if (!type)
    return failed(volumeError(
        path, line,
        "DataArray type \"" + doc.arrayType + "\" is not read (Int8 to UInt32, Float32, Float64)"));
  layout.type = *type;
  std::optional<int64_t> components = parseInt(doc.arrayComponents);
  if (!components || *components < 1 || *components > 4)
    return failed(volumeError(
        path, line, "DataArray NumberOfComponents \"" + doc.arrayComponents + "\" is not 1 to 4"));
  layout.components = static_cast<uint64_t>(*components);
  uint64_t firstBytes = 0, totalBytes = 0;
  if (auto err = checkLayoutSize(layout, path, options, firstBytes, totalBytes))
    return failed(*err);
  const std::string claim = "WholeExtent " + doc.wholeExtent + " of " + doc.arrayType +
                            (layout.components > 1 ? " x" + doc.arrayComponents : "");

  if (doc.arrayFormat == "ascii") {
    std::vector<std::byte> values;
    ProgressMeter meter(options, totalBytes);
    if (auto err = parseAscii(doc.arrayText, layout.type, totalBytes, values, &meter))
      return failed(volumeError(path, line, "ascii DataArray " + *err + " for " + claim));
    return volumeFromDecoded(layout, path, std::move(values), true, options);
  }

  std::string_view data;
  bool base64 = true;
  if (doc.arrayFormat == "binary") {
    data = doc.arrayText;
  } else if (doc.arrayFormat == "appended") {
    if (!doc.appended || appendedStart == std::string_view::npos)
      return failed(volumeError(path, line, "appended DataArray but no AppendedData section"));
    std::optional<int64_t> offset = parseInt(doc.arrayOffset);
    if (!offset || *offset < 0 || uint64_t(*offset) > bytes.size() - appendedStart)
      return failed(volumeError(path, line,
                                "DataArray offset \"" + doc.arrayOffset + "\" lies outside the " +
                                    std::to_string(bytes.size() - appendedStart) +
                                    " bytes of AppendedData"));
    // The appended data ends where the AppendedData element does.
    size_t end = bytes.rfind("</AppendedData>");
    if (end == std::string_view::npos || end < appendedStart + static_cast<size_t>(*offset))
      end = bytes.size();
    data = bytes.substr(appendedStart + static_cast<size_t>(*offset),
                        end - appendedStart - static_cast<size_t>(*offset));
    if (doc.appendedEncoding == "raw")
      base64 = false;
    else if (doc.appendedEncoding != "base64")
      return failed(volumeError(
          path, doc.appendedLine,
          "AppendedData encoding \"" + doc.appendedEncoding + "\" is neither raw nor base64"));
  } else {
    return failed(volumeError(
        path, line,
        "DataArray format \"" + doc.arrayFormat + "\" is not ascii, binary or appended"));
  }
  size_t word = 0;
  if (doc.headerType == "UInt32")
    word = 4;
  else if (doc.headerType == "UInt64")
    word = 8;
  else
    return failed(
        volumeError(path, 1, "header_type \"" + doc.headerType + "\" is not UInt32 or UInt64"));
  if (doc.byteOrder != "LittleEndian" && doc.byteOrder != "BigEndian")
    return failed(volumeError(
        path, 1, "byte_order \"" + doc.byteOrder + "\" is not LittleEndian or BigEndian"));
  layout.bigEndian = doc.byteOrder == "BigEndian";
  const bool swap = layout.bigEndian != (std::endian::native == std::endian::big);

  ArrayBytes stream(data, base64);
  std::vector<std::byte> header;
  auto readWords = [&](uint64_t count, std::vector<uint64_t>& out, const char* what) {
    header.clear();
    if (count > stream.bound() / word || !stream.read(count * word, header))
      return std::optional<Diagnostic>(volumeError(
          path, line,
          std::string("DataArray ends inside its ") + what + " (" + std::to_string(count) +
              " words of " + std::to_string(word) + " bytes claimed, at most " +
              std::to_string(stream.bound()) + " bytes present)"));
    out.clear();
    for (uint64_t i = 0; i < count; ++i)
      out.push_back(readWord(header.data() + i * word, word, swap));
    return std::optional<Diagnostic>();
  };
  std::vector<uint64_t> words;
  std::vector<std::byte> voxels;
  if (doc.compressor.empty()) {
    if (auto err = readWords(1, words, "byte count")) return failed(*err);
    if (words[0] != totalBytes)
      return failed(volumeError(path, line,
                                "DataArray byte count " + std::to_string(words[0]) + " but " +
                                    claim + " need " + std::to_string(totalBytes)));
    if (totalBytes > stream.bound())
      return failed(volumeError(path, line,
                                "DataArray holds at most " + std::to_string(stream.bound()) +
                                    " bytes, but " + claim + " need " +
                                    std::to_string(totalBytes)));
    voxels.reserve(static_cast<size_t>(totalBytes));
    if (!stream.read(totalBytes, voxels))
      return failed(volumeError(path, line,
                                "DataArray data ends (or is not base64) before the " +
                                    std::to_string(totalBytes) + " bytes " + claim + " need"));
    if (options.progress) options.progress(0.9);
    return volumeFromDecoded(layout, path, std::move(voxels), false, options);
  }
  if (doc.compressor != "vtkZLibDataCompressor")
    return failed(volumeError(
        path, 1, "compressor \"" + doc.compressor + "\" is not read (only vtkZLibDataCompressor)"));
  // Compressed header: block count, block size, last block's size, then each block's
  // compressed size.
  if (auto err = readWords(3, words, "compression header")) return failed(*err);
  const uint64_t blocks = words[0], blockSize = words[1],
                 lastSize = words[2] == 0 ? words[1] : words[2];
  const bool sizesAgree =
      blocks == 0 ? totalBytes == 0
                  : blockSize > 0 && lastSize <= blockSize &&
                        blocks - 1 <= (totalBytes - std::min(totalBytes, lastSize)) / blockSize &&
                        (blocks - 1) * blockSize + lastSize == totalBytes;
  if (!sizesAgree) {
    std::string said =
        blocks == 0 || blockSize == 0 || blocks - 1 > UINT64_MAX / std::max<uint64_t>(blockSize, 1)
            ? std::to_string(blocks) + " blocks of " + std::to_string(blockSize)
            : std::to_string((blocks - 1) * blockSize + lastSize);
    return failed(volumeError(path, line,
                              "compression header claims " + said + " uncompressed bytes, but " +
                                  claim + " need " + std::to_string(totalBytes)));
  }
  std::vector<uint64_t> compressed;
  if (auto err = readWords(blocks, compressed, "compressed block sizes")) return failed(*err);
  uint64_t compressedTotal = 0;
  for (uint64_t c : compressed) {
    if (c > stream.bound() || compressedTotal + c > stream.bound())
      return failed(volumeError(path, line,
                                "compressed block sizes add up to more than the " +
                                    std::to_string(stream.bound()) + " bytes present"));
    compressedTotal += c;
  }
  // zlib expands at most about 1032:1, so the blocks present bound what can be produced.
  if (totalBytes / 1032 > compressedTotal + blocks * 16)
    return failed(volumeError(path, line,
                              std::to_string(compressedTotal) +
                                  " compressed bytes cannot hold the " +
                                  std::to_string(totalBytes) + " bytes " + claim + " need"));
  voxels.resize(static_cast<size_t>(totalBytes));
  std::vector<std::byte> block;
  ProgressMeter meter(options, totalBytes);
  uint64_t at = 0;
  for (uint64_t b = 0; b < blocks; ++b) {
    block.clear();
    if (!stream.read(compressed[b], block))
      return failed(volumeError(path, line,
                                "compressed block " + std::to_string(b) + " of " +
                                    std::to_string(compressed[b]) + " bytes is cut short"));
    const uint64_t expected = b + 1 == blocks ? lastSize : blockSize;
    uLongf produced = static_cast<uLongf>(expected);
    int rc =
        uncompress(reinterpret_cast<Bytef*>(voxels.data() + at), &produced,
                   reinterpret_cast<const Bytef*>(block.data()), static_cast<uLong>(block.size()));
    if (rc != Z_OK || produced != expected)
      return failed(volumeError(path, line,
                                "compressed block " + std::to_string(b) +
                                    " does not inflate to its " + std::to_string(expected) +
                                    " bytes (" +
                                    (rc == Z_OK          ? std::to_string(produced) + " bytes"
                                     : rc == Z_BUF_ERROR ? std::string("more or cut short")
                                                         : std::string("corrupt zlib data")) +
                                    ")"));
    at += expected;
    meter.at(at);
  }
  return volumeFromDecoded(layout, path, std::move(voxels), false, options);
}

}  // namespace volscene::volume_detail
