// DICOM through GDCM: one file (single- or multi-frame, enhanced included) or a series
// gathered from a folder or a DICOMDIR. Slices are ordered by ImagePositionPatient along
// the slice normal and spaced by those positions; ImageOrientationPatient gives the axes in
// DICOM's patient frame (LPS, as NRRD and MetaImage state theirs); RescaleSlope/Intercept
// are applied into a voxel type that holds the rescaled range. Pixel data in any transfer
// syntax GDCM decodes (JPEG baseline/lossless, JPEG-LS, JPEG 2000, RLE, deflate) is read.

#include <gdcmDataElement.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmStringFilter.h>
#include <gdcmTrace.h>
#include <gdcmUIDs.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "runtime/volume_io_detail.h"

namespace volscene::volume_detail {
namespace {

namespace fs = std::filesystem;

/// A folder holding more files than this is not scanned (a DICOM series has hundreds).
constexpr size_t maxSeriesFiles = 100000;

/// Gaps between slice positions within this share of the common spacing (plus 1 µm) are
/// regular; a gap of a whole number k >= 2 of spacings within k times it is k - 1 missing
/// slices; any other gap is refused.
constexpr double sliceGapTolerance = 0.01;

const gdcm::Tag tagSopClass(0x0008, 0x0016), tagSeries(0x0020, 0x000e), tagPosition(0x0020, 0x0032),
    tagOrientation(0x0020, 0x0037), tagRows(0x0028, 0x0010), tagColumns(0x0028, 0x0011),
    tagFrames(0x0028, 0x0008), tagPixelSpacing(0x0028, 0x0030), tagBitsAllocated(0x0028, 0x0100),
    tagSamples(0x0028, 0x0002), tagPixelData(0x7fe0, 0x0010), tagThickness(0x0018, 0x0050),
    tagBetween(0x0018, 0x0088), tagDirectoryRecords(0x0004, 0x1220),
    tagReferencedFile(0x0004, 0x1500);

/// Where a file's pixel data lies, as its value lengths say.
struct PixelDataExtent {
  bool found = false;
  /// Native pixel data (a defined length): its bytes; encapsulated: the bytes from its
  /// start to the end of the file, which bound the compressed fragments.
  uint64_t bytes = 0;
  bool native = false;
};

/// What the header of one file says, before its pixel data is read.
struct SliceHeader {
  std::string path;
  std::string sopClass, series;
  bool hasPixels = false;
  uint64_t rows = 0, columns = 0, frames = 1, bitsAllocated = 0, samples = 1;
  std::optional<glm::dvec3> position;
  std::optional<std::array<double, 6>> orientation;
  std::string orientationText, positionText;
  glm::dvec2 pixelSpacing{1.0};
  double thickness = 0.0, between = 0.0;
  double along = 0.0;  // position along the slice normal
  PixelDataExtent pixels;
};

void quietGdcm() {
  static std::once_flag once;
  std::call_once(once, [] {
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
    gdcm::Trace::SetDebug(false);
  });
}

std::vector<double> numbersOf(const std::string& text) {
  std::vector<double> out;
  std::string word;
  std::istringstream in(text);
  while (std::getline(in, word, '\\')) {
    std::optional<double> v = parseDouble(trim(word));
    if (!v) return {};
    out.push_back(*v);
  }
  return out;
}

std::string sopClassName(const std::string& uid) {
  gdcm::UIDs uids;
  if (!uid.empty() && uids.SetFromUID(uid.c_str()) && uids.GetName()) return uids.GetName();
  return uid.empty() ? "no SOP class" : uid;
}

std::string tagText(const gdcm::StringFilter& filter, const gdcm::DataSet& ds, gdcm::Tag tag) {
  if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty()) return {};
  return std::string(trim(filter.ToString(tag)));
}

// Reads one file's header (everything before the pixel data); false when it is not DICOM.
bool readHeader(std::istream& in, const std::string& path, SliceHeader& h) {
  gdcm::Reader reader;
  reader.SetStream(in);
  if (!reader.ReadUpToTag(tagPixelData)) return false;
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  gdcm::StringFilter filter;
  filter.SetFile(reader.GetFile());
  h.path = path;
  h.sopClass = tagText(filter, ds, tagSopClass);
  h.series = tagText(filter, ds, tagSeries);
  h.hasPixels = ds.FindDataElement(tagPixelData);
  auto integer = [&](gdcm::Tag tag, uint64_t fallback) {
    std::optional<int64_t> v = parseInt(tagText(filter, ds, tag));
    return v && *v >= 0 ? static_cast<uint64_t>(*v) : fallback;
  };
  h.rows = integer(tagRows, 0);
  h.columns = integer(tagColumns, 0);
  h.frames = integer(tagFrames, 1);
  h.bitsAllocated = integer(tagBitsAllocated, 0);
  h.samples = integer(tagSamples, 1);
  h.positionText = tagText(filter, ds, tagPosition);
  if (std::vector<double> p = numbersOf(h.positionText); p.size() == 3)
    h.position = glm::dvec3(p[0], p[1], p[2]);
  h.orientationText = tagText(filter, ds, tagOrientation);
  if (std::vector<double> o = numbersOf(h.orientationText); o.size() == 6)
    h.orientation = std::array<double, 6>{o[0], o[1], o[2], o[3], o[4], o[5]};
  if (std::vector<double> s = numbersOf(tagText(filter, ds, tagPixelSpacing)); s.size() == 2)
    h.pixelSpacing = {s[0], s[1]};
  if (std::vector<double> t = numbersOf(tagText(filter, ds, tagThickness)); t.size() == 1)
    h.thickness = t[0];
  if (std::vector<double> b = numbersOf(tagText(filter, ds, tagBetween)); b.size() == 1)
    h.between = b[0];
  return true;
}

// GDCM allocates what a value length claims before reading the value, so every defined
// length is checked first against the bytes that remain (and its enclosing sequence or item),
// descending into sequences, items and encapsulated pixel data. A deflated data set cannot
// be walked before GDCM inflates it; only its meta group is checked.
std::optional<std::string> checkValueLengths(std::string_view bytes, PixelDataExtent& pixels) {
  size_t pos = bytes.size() >= 132 && bytes.substr(128, 4) == "DICM" ? 132 : 0;
  auto u16 = [&](size_t at, bool big) {
    uint16_t v = uint16_t(uint8_t(bytes[at]) | uint8_t(bytes[at + 1]) << 8);
    return big ? uint16_t(v >> 8 | v << 8) : v;
  };
  auto u32 = [&](size_t at, bool big) {
    uint32_t v = uint32_t(u16(at, false)) | uint32_t(u16(at + 2, false)) << 16;
    return big ? __builtin_bswap32(v) : v;
  };
  static const std::string_view longVrs[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                             "SV", "UC", "UN", "UR", "UT", "UV"};
  std::string syntax;
  bool knownSyntax = false;
  std::vector<size_t> ends;  // where the enclosing defined-length containers end
  // Inside encapsulated pixel data the items are fragments of compressed bytes, not
  // elements.
  bool fragments = false;
  while (pos + 8 <= bytes.size()) {
    while (!ends.empty() && pos >= ends.back()) ends.pop_back();
    const bool meta = u16(pos, false) == 0x0002;
    if (!meta && !knownSyntax) {
      knownSyntax = true;
      if (syntax == "1.2.840.10008.1.2.1.99") return std::nullopt;  // deflated
    }
    const bool big = !meta && syntax == "1.2.840.10008.1.2.2";
    const uint16_t group = u16(pos, big), element = u16(pos + 2, big);
    size_t header = 8;
    uint64_t length = 0;
    if (group == 0xfffe) {  // items and delimiters: no VR
      length = u32(pos + 4, big);
    } else {
      const char c0 = bytes[pos + 4], c1 = bytes[pos + 5];
      const bool explicitVr = meta || (syntax != "1.2.840.10008.1.2" && c0 >= 'A' && c0 <= 'Z' &&
                                       c1 >= 'A' && c1 <= 'Z');
      if (explicitVr) {
        const std::string_view vr = bytes.substr(pos + 4, 2);
        if (std::find(std::begin(longVrs), std::end(longVrs), vr) != std::end(longVrs)) {
          if (pos + 12 > bytes.size()) break;
          length = u32(pos + 8, big);
          header = 12;
        } else {
          length = u16(pos + 6, big);
        }
      } else {
        length = u32(pos + 4, big);
      }
    }
    const bool pixelData = ends.empty() && group == 0x7fe0 && element == 0x0010;
    if (length == 0xffffffff) {  // undefined: a sequence, item or encapsulated pixel data
      if (pixelData) {
        pixels = {true, bytes.size() - pos - std::min(bytes.size() - pos, header), false};
        fragments = true;
      }
      pos += header;
      continue;
    }
    const size_t limit = ends.empty() ? bytes.size() : std::min(ends.back(), bytes.size());
    if (length > limit - std::min(limit, pos + header)) {
      char tag[16];
      std::snprintf(tag, sizeof tag, "(%04x,%04x)", group, element);
      return "element " + std::string(tag) + " at byte " + std::to_string(pos) + " claims " +
             std::to_string(length) + " bytes, but only " +
             std::to_string(limit - std::min(limit, pos + header)) + " follow in " +
             (ends.empty() ? "the file" : "its sequence item");
    }
    if (pixelData) pixels = {true, length, true};
    if (meta && element == 0x0010)
      syntax = std::string(trim(std::string_view(bytes.substr(pos + header, length))
                                    .substr(0, bytes.substr(pos + header, length).find('\0'))));
    const bool itemFollows =
        length >= 8 &&
        ((uint8_t(bytes[pos + header]) == 0xfe && uint8_t(bytes[pos + header + 1]) == 0xff &&
          uint8_t(bytes[pos + header + 2]) == 0x00 && uint8_t(bytes[pos + header + 3]) == 0xe0) ||
         (uint8_t(bytes[pos + header]) == 0xff && uint8_t(bytes[pos + header + 1]) == 0xfe &&
          uint8_t(bytes[pos + header + 2]) == 0xe0 && uint8_t(bytes[pos + header + 3]) == 0x00));
    if (group == 0xfffe && element == 0xe0dd) fragments = false;
    if (fragments && group == 0xfffe && element == 0xe000) {
      pos += header + size_t(length);
    } else if (group == 0xfffe && element == 0xe000) {
      ends.push_back(pos + header + size_t(length));  // an item's elements follow
      pos += header;
    } else if (itemFollows) {
      ends.push_back(pos + header + size_t(length));  // a sequence of defined length
      pos += header;
    } else {
      pos += header + size_t(length);
    }
  }
  return std::nullopt;
}

VolumeReadResult failed(Diagnostic d) {
  VolumeReadResult r;
  r.error = std::move(d);
  return r;
}

/// The pixels of one object, decoded, with the transform that makes them values.
struct DecodedImage {
  glm::uvec3 dims{0};
  gdcm::PixelFormat format;
  double slope = 1.0, intercept = 0.0;
  glm::dvec3 origin{0.0}, spacing{1.0};
  std::array<double, 6> cosines{1, 0, 0, 0, 1, 0};
};

// Decodes one object's pixel data into `out` (which must hold `expectBytes`), after checking
// the dims it claims against `expectBytes` and, for native pixel data, the bytes present.
std::optional<Diagnostic> decodeImage(std::istream& in, const std::string& path,
                                      uint64_t expectBytes, const VolumeReadOptions& options,
                                      std::byte* out, DecodedImage& image) {
  gdcm::ImageReader reader;
  reader.SetStream(in);
  if (!reader.Read()) return volumeError(path, 0, "GDCM cannot read the DICOM image");
  const gdcm::Image& img = reader.GetImage();
  image.dims = {img.GetDimension(0), img.GetDimension(1),
                img.GetNumberOfDimensions() > 2 ? img.GetDimension(2) : 1u};
  image.format = img.GetPixelFormat();
  image.slope = img.GetSlope();
  image.intercept = img.GetIntercept();
  for (unsigned i = 0; i < 3; ++i) {
    image.origin[i] = img.GetOrigin(i);
    image.spacing[i] = img.GetSpacing(i);
  }
  for (unsigned i = 0; i < 6; ++i) image.cosines[i] = img.GetDirectionCosines(i);
  const uint64_t bytesPer = image.format.GetPixelSize();
  const uint64_t claimed = uint64_t(image.dims.x) * image.dims.y * image.dims.z * bytesPer;
  if (claimed > options.maxBytes)
    return volumeError(path, 0,
                       "Rows x Columns x frames " + std::to_string(image.dims.y) + " x " +
                           std::to_string(image.dims.x) + " x " + std::to_string(image.dims.z) +
                           " need " + std::to_string(claimed) +
                           " bytes, more than the volume budget of " +
                           std::to_string(options.maxBytes));
  if (claimed != expectBytes)
    return volumeError(path, 0,
                       "pixel data decodes to " + std::to_string(claimed) +
                           " bytes, but its header promised " + std::to_string(expectBytes));
  const gdcm::DataElement& pixels = img.GetDataElement();
  if (const gdcm::ByteValue* native = pixels.GetByteValue()) {
    if (native->GetLength() < claimed)
      return volumeError(path, 0,
                         "native pixel data holds " + std::to_string(native->GetLength()) +
                             " bytes, but Rows x Columns x frames x " + std::to_string(bytesPer) +
                             " bytes need " + std::to_string(claimed));
  } else if (!pixels.GetSequenceOfFragments()) {
    return volumeError(path, 0, "DICOM object has no pixel data");
  }
  if (img.GetBufferLength() != claimed)
    return volumeError(path, 0,
                       "GDCM would decode " + std::to_string(img.GetBufferLength()) +
                           " bytes where " + std::to_string(claimed) + " are needed");
  if (!img.GetBuffer(reinterpret_cast<char*>(out)))
    return volumeError(path, 0,
                       "GDCM cannot decode the pixel data (transfer syntax " +
                           std::string(gdcm::TransferSyntax::GetTSString(img.GetTransferSyntax())) +
                           "): truncated or corrupt");
  return std::nullopt;
}

// Keeps only the BitsStored bits below HighBit+1 and sign-extends signed values: DICOM
// leaves the unused high bits undefined (dcm_qa_12bit stores garbage there).
template <class T>
void cleanBits(T* values, size_t count, const gdcm::PixelFormat& format) {
  const int allocated = int(sizeof(T) * 8);
  const int stored = std::clamp<int>(format.GetBitsStored(), 1, allocated);
  const int high = std::clamp<int>(format.GetHighBit(), stored - 1, allocated - 1);
  if (stored == allocated) return;
  using U = std::make_unsigned_t<T>;
  const int shift = high + 1 - stored;
  const U mask = static_cast<U>((U(1) << stored) - 1);
  const bool isSigned = format.GetPixelRepresentation() == 1;
  for (size_t i = 0; i < count; ++i) {
    U u = static_cast<U>(static_cast<U>(values[i]) >> shift) & mask;
    if (isSigned && (u >> (stored - 1)) & 1) u = static_cast<U>(u | ~mask);
    values[i] = static_cast<T>(u);
  }
}

std::optional<VoxelType> storedType(const gdcm::PixelFormat& f) {
  const bool s = f.GetPixelRepresentation() == 1;
  switch (f.GetBitsAllocated()) {
    case 8:
      return s ? VoxelType::int8 : VoxelType::uint8;
    case 16:
      return s ? VoxelType::int16 : VoxelType::uint16;
    case 32:
      return s ? VoxelType::int32 : VoxelType::uint32;
    default:
      return std::nullopt;
  }
}

/// One slice (or multi-frame block) placed in the volume: its file and slope/intercept.
struct Placed {
  size_t slot = 0;
  double slope = 1.0, intercept = 0.0;
  double lo = 0.0, hi = 0.0;  // stored range
};

// Converts the stored values, slice by slice with each one's slope and intercept, into
// `type`; missing slots (absent from `placed`) are interpolated from their neighbours.
template <class From, class To>
std::vector<std::byte> rescaled(const std::vector<std::byte>& stored, size_t sliceVoxels,
                                size_t slots, const std::vector<Placed>& placed) {
  std::vector<std::byte> out(sliceVoxels * slots * sizeof(To));
  const From* in = reinterpret_cast<const From*>(stored.data());
  To* to = reinterpret_cast<To*>(out.data());
  for (const Placed& p : placed)
    for (size_t i = 0; i < sliceVoxels; ++i) {
      double v = static_cast<double>(in[p.slot * sliceVoxels + i]) * p.slope + p.intercept;
      if constexpr (std::is_integral_v<To>)
        to[p.slot * sliceVoxels + i] = static_cast<To>(std::lround(v));
      else
        to[p.slot * sliceVoxels + i] = static_cast<To>(v);
    }
  for (size_t k = 0, next = 0; k < slots; ++k) {
    while (next < placed.size() && placed[next].slot < k) ++next;
    if (next < placed.size() && placed[next].slot == k) continue;
    // A missing slot lies between placed[next - 1] and placed[next].
    const size_t a = placed[next - 1].slot, b = placed[next].slot;
    const double t = double(k - a) / double(b - a);
    for (size_t i = 0; i < sliceVoxels; ++i) {
      double v = (1.0 - t) * static_cast<double>(to[a * sliceVoxels + i]) +
                 t * static_cast<double>(to[b * sliceVoxels + i]);
      if constexpr (std::is_integral_v<To>)
        to[k * sliceVoxels + i] = static_cast<To>(std::lround(v));
      else
        to[k * sliceVoxels + i] = static_cast<To>(v);
    }
  }
  return out;
}

/// The bytes of one file, or why they cannot be read.
struct FileBytes {
  std::string bytes;
  std::string error;
};
using Opener = std::function<FileBytes(const std::string&)>;

FileBytes readFile(const std::string& path) {
  FileBytes out;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out.error = "cannot read the file";
    return out;
  }
  std::ostringstream all;
  all << in.rdbuf();
  out.bytes = std::move(all).str();
  return out;
}

// The stream GDCM reads one file from, once its value lengths are checked.
std::unique_ptr<std::istream> checkedStream(const Opener& open, const std::string& path,
                                            std::optional<Diagnostic>& error,
                                            PixelDataExtent* extent = nullptr) {
  FileBytes file = open(path);
  if (!file.error.empty()) {
    error = volumeError(path, 0, "cannot read DICOM file: " + file.error);
    return nullptr;
  }
  PixelDataExtent pixels;
  if (auto bad = checkValueLengths(file.bytes, pixels)) {
    error = volumeError(path, 0, "corrupt DICOM: " + *bad);
    return nullptr;
  }
  if (extent) *extent = pixels;
  return std::make_unique<std::istringstream>(std::move(file.bytes));
}

// Reads the pixels of the ordered slices into one volume.
VolumeReadResult assemble(const std::vector<SliceHeader>& slices, const std::vector<size_t>& slotOf,
                          size_t slots, VolumeLayout layout, const std::string& path,
                          const Opener& open, const VolumeReadOptions& options,
                          std::vector<Diagnostic> warnings) {
  const SliceHeader& first = slices.front();
  const uint64_t bytesPer = (first.bitsAllocated + 7) / 8;
  const uint64_t sliceVoxels = first.rows * first.columns * first.frames;
  uint64_t total = 0;
  if (first.rows == 0 || first.columns == 0 || first.frames == 0 || bytesPer == 0 ||
      __builtin_mul_overflow(sliceVoxels * bytesPer, uint64_t(slots), &total) ||
      first.rows > INT32_MAX || first.columns > INT32_MAX || first.frames > INT32_MAX ||
      total > options.maxBytes || first.rows * first.columns > (uint64_t(1) << 40))
    return failed(volumeError(first.path, 0,
                              "Rows " + std::to_string(first.rows) + " x Columns " +
                                  std::to_string(first.columns) + " x " +
                                  std::to_string(first.frames * slots) + " frames of " +
                                  std::to_string(bytesPer) + " bytes exceed the volume budget of " +
                                  std::to_string(options.maxBytes) + " bytes"));
  std::vector<std::byte> stored(static_cast<size_t>(total));
  std::vector<Placed> placed;
  ProgressMeter meter(options, total);
  gdcm::PixelFormat format;
  DecodedImage image;
  for (size_t s = 0; s < slices.size(); ++s) {
    std::optional<Diagnostic> unreadable;
    std::unique_ptr<std::istream> in = checkedStream(open, slices[s].path, unreadable);
    if (!in) return failed(*unreadable);
    const size_t slot = slotOf[s];
    if (auto err = decodeImage(*in, slices[s].path, sliceVoxels * bytesPer, options,
                               stored.data() + slot * sliceVoxels * bytesPer, image))
      return failed(*err);
    if (s == 0) format = image.format;
    if (image.format.GetPixelRepresentation() != format.GetPixelRepresentation() ||
        image.format.GetBitsStored() != format.GetBitsStored())
      return failed(
          volumeError(slices[s].path, 0,
                      "pixel format differs from the series' first file " + slices.front().path));
    if (image.format.GetSamplesPerPixel() != 1)
      return failed(volumeError(slices[s].path, 0,
                                std::to_string(image.format.GetSamplesPerPixel()) +
                                    " samples per pixel: colour DICOM is not read as a volume"));
    Placed p;
    p.slot = slot;
    p.slope = image.slope == 0.0 ? 1.0 : image.slope;
    p.intercept = image.intercept;
    std::optional<VoxelType> type = storedType(format);
    if (!type)
      return failed(volumeError(slices[s].path, 0,
                                "BitsAllocated " + std::to_string(format.GetBitsAllocated()) +
                                    " is not read (8, 16 or 32)"));
    layout.type = *type;
    std::byte* at = stored.data() + slot * sliceVoxels * bytesPer;
    visitVoxelType(*type, [&](auto t) {
      using T = decltype(t);
      if constexpr (std::is_integral_v<T>) {
        T* values = reinterpret_cast<T*>(at);
        cleanBits(values, sliceVoxels, format);
        auto [mn, mx] = std::minmax_element(values, values + sliceVoxels);
        p.lo = double(*mn);
        p.hi = double(*mx);
      }
    });
    placed.push_back(p);
    meter.at((s + 1) * sliceVoxels * bytesPer);
  }
  if (slices.size() == 1 && first.frames > 1) {
    // A multi-frame object: GDCM places its frames (enhanced or not).
    glm::dvec3 row(image.cosines[0], image.cosines[1], image.cosines[2]);
    glm::dvec3 col(image.cosines[3], image.cosines[4], image.cosines[5]);
    glm::dvec3 columns[3] = {row * image.spacing.x, col * image.spacing.y,
                             glm::cross(row, col) * image.spacing.z};
    if (auto err = setOrientation(layout, columns, 3, image.origin, first.path, 0,
                                  "ImageOrientationPatient"))
      return failed(*err);
  }
  std::sort(placed.begin(), placed.end(),
            [](const Placed& a, const Placed& b) { return a.slot < b.slot; });
  // The rescaled range picks the voxel type: the stored one when nothing is rescaled,
  // int16 (then int32) for whole slopes and intercepts that fit, float32 otherwise.
  bool identity = true, whole = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Placed& p : placed) {
    identity = identity && p.slope == 1.0 && p.intercept == 0.0;
    whole = whole && p.slope == std::floor(p.slope) && p.intercept == std::floor(p.intercept);
    double a = p.lo * p.slope + p.intercept, b = p.hi * p.slope + p.intercept;
    lo = std::min({lo, a, b});
    hi = std::max({hi, a, b});
  }
  VoxelType to = layout.type;
  if (!identity || slots != placed.size()) {
    if (identity)
      to = layout.type;
    else if (whole && lo >= INT16_MIN && hi <= INT16_MAX)
      to = VoxelType::int16;
    else if (whole && lo >= INT32_MIN && hi <= INT32_MAX)
      to = VoxelType::int32;
    else
      to = VoxelType::float32;
    const uint64_t outBytes = sliceVoxels * slots * voxelSize(to);
    if (outBytes > options.maxBytes)
      return failed(volumeError(path, 0,
                                "rescaled values need " + std::to_string(outBytes) +
                                    " bytes, more than the volume budget of " +
                                    std::to_string(options.maxBytes)));
    std::vector<std::byte> converted;
    visitVoxelType(layout.type, [&](auto from) {
      visitVoxelType(to, [&](auto into) {
        converted = rescaled<decltype(from), decltype(into)>(stored, sliceVoxels, slots, placed);
      });
    });
    stored = std::move(converted);
    layout.type = to;
  }
  layout.dims = glm::ivec3(int(first.columns), int(first.rows), int(first.frames * slots));
  layout.bigEndian = false;
  VolumeReadResult result = volumeFromDecoded(layout, path, std::move(stored), true, options);
  if (result) result.warnings = std::move(warnings);
  return result;
}

double gapTolerance(double spacing) {
  return sliceGapTolerance * spacing + 1e-3;
}

// Orders a series' slices along their normal, checks them and reads them.
VolumeReadResult readSeries(std::vector<SliceHeader> slices, const std::string& path,
                            const Opener& open, const VolumeReadOptions& options) {
  const SliceHeader& first = slices.front();
  VolumeLayout layout;
  layout.format = "DICOM";
  for (const SliceHeader& s : slices) {
    if (s.samples != 1)
      return failed(volumeError(
          s.path, 0,
          std::to_string(s.samples) + " samples per pixel: colour DICOM is not read as a volume"));
    if (s.bitsAllocated != 8 && s.bitsAllocated != 16 && s.bitsAllocated != 32)
      return failed(volumeError(
          s.path, 0,
          "BitsAllocated " + std::to_string(s.bitsAllocated) + " is not read (8, 16 or 32)"));
    // Rows x Columns x frames against the pixel data present, before anything is allocated
    // for them. Compressed fragments are taken to expand at most 1000:1.
    const uint64_t needed = s.rows * s.columns * s.frames * (s.bitsAllocated / 8);
    if (s.pixels.found && s.pixels.native && s.pixels.bytes < needed)
      return failed(volumeError(
          s.path, 0,
          "native pixel data holds " + std::to_string(s.pixels.bytes) +
              " bytes, but Rows x Columns x frames " + std::to_string(s.rows) + " x " +
              std::to_string(s.columns) + " x " + std::to_string(s.frames) + " of " +
              std::to_string(s.bitsAllocated / 8) + " bytes need " + std::to_string(needed)));
    if (s.pixels.found && !s.pixels.native && needed / 1000 > s.pixels.bytes + (1u << 20))
      return failed(volumeError(s.path, 0,
                                "compressed pixel data of at most " +
                                    std::to_string(s.pixels.bytes) + " bytes cannot hold the " +
                                    std::to_string(needed) + " bytes Rows x Columns x frames " +
                                    std::to_string(s.rows) + " x " + std::to_string(s.columns) +
                                    " x " + std::to_string(s.frames) + " need"));
    if (s.rows != first.rows || s.columns != first.columns)
      return failed(volumeError(
          s.path, 0,
          "Rows x Columns " + std::to_string(s.rows) + " x " + std::to_string(s.columns) +
              " differ from " + std::to_string(first.rows) + " x " + std::to_string(first.columns) +
              " in " + first.path + " of the same series"));
    if (slices.size() > 1 && s.frames != 1)
      return failed(volumeError(s.path, 0,
                                "a multi-frame object (" + std::to_string(s.frames) +
                                    " frames) in a series of several files"));
  }
  if (slices.size() == 1) {
    const SliceHeader& s = first;
    std::array<double, 6> o = s.orientation.value_or(std::array<double, 6>{1, 0, 0, 0, 1, 0});
    glm::dvec3 row(o[0], o[1], o[2]), col(o[3], o[4], o[5]);
    double dz = s.between > 0 ? s.between : s.thickness > 0 ? s.thickness : 1.0;
    glm::dvec3 columns[3] = {row * s.pixelSpacing.y, col * s.pixelSpacing.x,
                             glm::cross(row, col) * dz};
    if (auto err = setOrientation(layout, columns, 3, s.position.value_or(glm::dvec3(0.0)), s.path,
                                  0, "ImageOrientationPatient"))
      return failed(*err);
    return assemble(slices, {0}, 1, layout, path, open, options, {});
  }
  for (const SliceHeader& s : slices) {
    if (!s.position || !s.orientation)
      return failed(volumeError(s.path, 0,
                                "slice without ImagePositionPatient or ImageOrientationPatient "
                                "cannot be placed in the series"));
    for (size_t i = 0; i < 6; ++i)
      if (std::abs((*s.orientation)[i] - (*first.orientation)[i]) > 1e-4)
        return failed(volumeError(s.path, 0,
                                  "ImageOrientationPatient " + s.orientationText +
                                      " differs from " + first.orientationText + " in " +
                                      first.path + " of the same series"));
  }
  const std::array<double, 6>& o = *first.orientation;
  glm::dvec3 row(o[0], o[1], o[2]), col(o[3], o[4], o[5]);
  glm::dvec3 normal = glm::cross(row, col);
  for (SliceHeader& s : slices) s.along = glm::dot(*s.position, normal);
  std::sort(slices.begin(), slices.end(),
            [](const SliceHeader& a, const SliceHeader& b) { return a.along < b.along; });
  std::vector<double> gaps;
  for (size_t i = 1; i < slices.size(); ++i) {
    double gap = slices[i].along - slices[i - 1].along;
    if (gap < 1e-4)
      return failed(volumeError(slices[i].path, 0,
                                "ImagePositionPatient " + slices[i].positionText +
                                    " is the position of " + slices[i - 1].path +
                                    " too: two slices at one place"));
    gaps.push_back(gap);
  }
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
  const double spacing = sorted[sorted.size() / 2];
  std::vector<size_t> slotOf{0};
  std::vector<Diagnostic> warnings;
  for (size_t i = 0; i < gaps.size(); ++i) {
    const double steps = std::round(gaps[i] / spacing);
    if (std::abs(gaps[i] - spacing) <= gapTolerance(spacing)) {
      slotOf.push_back(slotOf.back() + 1);
    } else if (steps >= 2 && std::abs(gaps[i] - steps * spacing) <= gapTolerance(steps * spacing)) {
      const size_t missing = size_t(steps) - 1;
      if (slotOf.back() + size_t(steps) > maxSeriesFiles)
        return failed(volumeError(slices[i + 1].path, 0, "slice gap spans too many slices"));
      warnings.push_back(volumeError(
          path, 0,
          std::to_string(missing) + " slice" + (missing > 1 ? "s" : "") + " missing between " +
              slices[i].path + " and " + slices[i + 1].path + " (gap " + std::to_string(gaps[i]) +
              " mm, spacing " + std::to_string(spacing) + " mm): filled by linear interpolation"));
      warnings.back().severity = Severity::warning;
      slotOf.push_back(slotOf.back() + size_t(steps));
    } else {
      return failed(volumeError(slices[i + 1].path, 0,
                                "irregular slice gap of " + std::to_string(gaps[i]) + " mm after " +
                                    slices[i].path + ", where the series' spacing is " +
                                    std::to_string(spacing) + " mm"));
    }
  }
  const size_t slots = slotOf.back() + 1;
  // The slice axis runs from the lowest slice's position to the highest's, so a tilted
  // gantry's shear is kept.
  const SliceHeader& lowest = slices.front();
  glm::dvec3 columns[3] = {row * lowest.pixelSpacing.y, col * lowest.pixelSpacing.x,
                           (*slices.back().position - *lowest.position) / double(slots - 1)};
  if (auto err = setOrientation(layout, columns, 3, *lowest.position, lowest.path, 0,
                                "ImagePositionPatient"))
    return failed(*err);
  return assemble(slices, slotOf, slots, layout, path, open, options, std::move(warnings));
}

// The files a DICOMDIR references, relative to its folder; they must stay inside it.
std::optional<Diagnostic> dicomdirFiles(const std::string& path, std::vector<std::string>& files) {
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read()) return volumeError(path, 0, "GDCM cannot read the DICOMDIR");
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  if (!ds.FindDataElement(tagDirectoryRecords))
    return volumeError(path, 0, "DICOMDIR has no directory records");
  gdcm::SmartPointer<gdcm::SequenceOfItems> records =
      ds.GetDataElement(tagDirectoryRecords).GetValueAsSQ();
  if (!records) return volumeError(path, 0, "DICOMDIR directory records are not a sequence");
  const fs::path dir = fs::path(path).parent_path();
  for (size_t i = 1; i <= records->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& record = records->GetItem(i).GetNestedDataSet();
    if (!record.FindDataElement(tagReferencedFile)) continue;
    const gdcm::ByteValue* id = record.GetDataElement(tagReferencedFile).GetByteValue();
    if (!id) continue;
    fs::path relative;
    std::istringstream in(std::string(id->GetPointer(), id->GetLength()));
    std::string part;
    while (std::getline(in, part, '\\')) {
      std::string name(trim(std::string_view(part).substr(0, part.find('\0'))));
      if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
        return volumeError(path, 0, "DICOMDIR references \"" + part + "\" outside its folder");
      relative /= name;
    }
    if (!relative.empty()) files.push_back((dir / relative).string());
    if (files.size() > maxSeriesFiles)
      return volumeError(
          path, 0, "DICOMDIR references more than " + std::to_string(maxSeriesFiles) + " files");
  }
  return std::nullopt;
}

// Groups the files' headers into series and reads the one asked for.
VolumeReadResult readFiles(const std::vector<std::string>& files, const std::string& path,
                           const std::string& seriesUid, const Opener& open,
                           const VolumeReadOptions& options) {
  std::map<std::string, std::vector<SliceHeader>> series;
  size_t nonImage = 0, notDicom = 0;
  std::string nonImageExample;
  for (const std::string& file : files) {
    std::optional<Diagnostic> unreadable;
    PixelDataExtent pixels;
    std::unique_ptr<std::istream> in = checkedStream(open, file, unreadable, &pixels);
    // One file named alone says what is wrong with it; in a folder it is passed over.
    if (!in && files.size() == 1) return failed(*unreadable);
    SliceHeader h;
    h.pixels = pixels;
    if (!in || !readHeader(*in, file, h)) {
      ++notDicom;
      continue;
    }
    if (!h.hasPixels || h.rows == 0 || h.columns == 0) {
      ++nonImage;
      if (nonImageExample.empty())
        nonImageExample =
            fs::path(file).filename().string() + " (" + sopClassName(h.sopClass) + ")";
      continue;
    }
    series[h.series].push_back(std::move(h));
  }
  if (series.empty()) {
    if (files.size() == 1 && nonImage == 1)
      return failed(volumeError(
          path, 0, "DICOM object is not an image: " + nonImageExample + " has no pixel data"));
    if (files.size() == 1) return failed(volumeError(path, 0, "not a DICOM file GDCM can read"));
    return failed(volumeError(path, 0,
                              "no DICOM image among " + std::to_string(files.size()) + " files (" +
                                  std::to_string(nonImage) + " non-image objects" +
                                  (nonImage ? ", such as " + nonImageExample : std::string()) +
                                  ", " + std::to_string(notDicom) + " not DICOM)"));
  }
  if (!seriesUid.empty()) {
    auto it = series.find(seriesUid);
    if (it == series.end()) {
      std::string known;
      for (const auto& [uid, s] : series) known += (known.empty() ? "" : ", ") + uid;
      return failed(
          volumeError(path, 0, "no series " + seriesUid + " here; the series are " + known));
    }
    return readSeries(std::move(it->second), path, open, options);
  }
  if (series.size() > 1) {
    std::string known;
    for (const auto& [uid, s] : series)
      known += (known.empty() ? "" : ", ") + (uid.empty() ? std::string("(no uid)") : uid) + " (" +
               std::to_string(s.size()) + " files)";
    return failed(
        volumeError(path, 0,
                    "holds " + std::to_string(series.size()) +
                        " series; pick one with url \"FOLDER/#SeriesInstanceUID\": " + known));
  }
  return readSeries(std::move(series.begin()->second), path, open, options);
}

}  // namespace

bool looksLikeDicom(std::string_view bytes) {
  return bytes.size() >= 132 && bytes.substr(128, 4) == "DICM";
}

bool isDicomPath(const std::string& path) {
  std::error_code ec;
  fs::path p(path);
  if (fs::is_directory(p, ec)) return true;
  if (p.filename() == "DICOMDIR") return true;
  std::string name = p.filename().string();
  return name.starts_with("#") && !fs::exists(p, ec) &&
         (fs::is_directory(p.parent_path(), ec) || p.parent_path().filename() == "DICOMDIR");
}

VolumeReadResult readDicom(const std::string& path, const VolumeReadOptions& options) {
  quietGdcm();
  try {
    fs::path p(path);
    std::string seriesUid;
    std::error_code ec;
    if (!fs::exists(p, ec) && p.filename().string().starts_with("#")) {
      seriesUid = p.filename().string().substr(1);
      p = p.parent_path();
    }
    std::vector<std::string> files;
    if (fs::is_directory(p, ec)) {
      for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::end(it);
           it.increment(ec)) {
        if (it->is_symlink(ec) || !it->is_regular_file(ec)) continue;
        if (it->path().filename() == "DICOMDIR") continue;
        files.push_back(it->path().string());
        if (files.size() > maxSeriesFiles)
          return failed(volumeError(
              path, 0, "folder holds more than " + std::to_string(maxSeriesFiles) + " files"));
      }
      if (ec) return failed(volumeError(path, 0, "cannot list the folder: " + ec.message()));
      std::sort(files.begin(), files.end());
    } else if (p.filename() == "DICOMDIR") {
      if (auto err = dicomdirFiles(p.string(), files)) return failed(*err);
    } else {
      files.push_back(p.string());
    }
    if (files.empty()) return failed(volumeError(path, 0, "folder holds no files"));
    return readFiles(files, path, seriesUid, readFile, options);
  } catch (const std::exception& e) {
    return failed(volumeError(path, 0, std::string("DICOM: ") + e.what()));
  }
}

VolumeReadResult readDicomFromMemory(std::string_view bytes, const std::string& path,
                                     const VolumeReadOptions& options) {
  quietGdcm();
  Opener fromMemory = [&](const std::string&) { return FileBytes{std::string(bytes), {}}; };
  try {
    return readFiles({path}, path, "", fromMemory, options);
  } catch (const std::exception& e) {
    return failed(volumeError(path, 0, std::string("DICOM: ") + e.what()));
  }
}

}  // namespace volscene::volume_detail
