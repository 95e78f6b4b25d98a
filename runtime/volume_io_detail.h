#pragma once

// Shared by the volume format readers: what a header says about where its voxels are and
// how they are stored, and the helpers every text header needs. Not a public interface.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "parser/diagnostics.h"
#include "runtime/volume_data.h"
#include "runtime/volume_io.h"

namespace volscene::volume_detail {

/// How the stored voxel bytes are encoded.
enum class Encoding : uint8_t { raw, gzip, bzip2, ascii };

/// Everything a header says about its voxels; the loader checks it against the bytes.
struct VolumeLayout {
  std::string format;
  glm::ivec3 dims{1};
  VoxelType type = VoxelType::uint8;
  bool bigEndian = false;
  Encoding encoding = Encoding::raw;
  /// Values stored per voxel, interleaved (a leading non-spatial axis); the first is kept.
  uint64_t components = 1;
  /// Volumes stored one after the other (a trailing non-spatial axis); the first is kept.
  uint64_t volumes = 1;
  /// Data files named by the header, in order, relative to its folder; empty: the data
  /// follows the header in the same file, at `dataOffset`.
  std::vector<std::string> dataFiles;
  /// Line of the header field naming the data files (for errors).
  uint32_t dataFileLine = 0;
  /// True for files the reader derives itself (Analyze/NIfTI .img), which need no check
  /// against the header's folder tree.
  bool dataFilesDerived = false;
  uint64_t dataOffset = 0;
  /// Lines skipped before the data (before decompression).
  int64_t lineSkip = 0;
  /// Bytes skipped before the data (after decompression); -1: the data ends the stream.
  int64_t byteSkip = 0;
  /// Compressed bytes in the stream (MetaImage CompressedDataSize); 0: to the end.
  uint64_t compressedSize = 0;
  glm::dmat4 indexToPhysical{1.0};
  double valueScale = 1.0;
  double valueOffset = 0.0;
};

/// An error located in `path` (line 0: no line).
Diagnostic volumeError(const std::string& path, uint32_t line, std::string message);

/// Checks dims, components and volumes against overflow and `options.maxBytes`; the stored
/// size of the first volume (all components) goes to `firstVolumeBytes`.
std::optional<Diagnostic> checkLayoutSize(const VolumeLayout& layout, const std::string& path,
                                          const VolumeReadOptions& options,
                                          uint64_t& firstVolumeBytes, uint64_t& totalBytes);

/// Builds indexToPhysical from the direction columns (each including its spacing) of the
/// first `count` index axes and an origin; missing axes get unit columns completing a
/// right-handed frame. Checks that every column is finite with a positive length and that
/// together they span space.
std::optional<Diagnostic> setOrientation(VolumeLayout& layout, const glm::dvec3* columns,
                                         size_t count, glm::dvec3 origin, const std::string& path,
                                         uint32_t line, std::string_view field);

/// Splits `text` at spaces/tabs (and commas when `commas`).
std::vector<std::string_view> splitWords(std::string_view text, bool commas = false);
/// Parses a whole word as a number; nullopt when it is not one.
std::optional<double> parseDouble(std::string_view word);
std::optional<int64_t> parseInt(std::string_view word);
std::string_view trim(std::string_view text);
/// Lower-cases ASCII.
std::string lower(std::string_view text);

/// Expands a printf-style data file pattern (`name.%03d min max step`) into names.
std::optional<Diagnostic> expandFilePattern(std::string_view pattern, int64_t first, int64_t last,
                                            int64_t step, const std::string& path, uint32_t line,
                                            std::vector<std::string>& names);

/// Header parsers over the start of a file (`bytes` may hold the whole file or, for a
/// detached header, all of it). Attached data starts at layout.dataOffset within `bytes`.
std::optional<Diagnostic> parseNrrdHeader(std::string_view bytes, const std::string& path,
                                          VolumeLayout& layout);
std::optional<Diagnostic> parseMetaImageHeader(std::string_view bytes, const std::string& path,
                                               VolumeLayout& layout);
/// NIfTI-1/2 and Analyze 7.5; `bytes` is the (decompressed) start of the file, at least the
/// header; a .hdr names its .img sibling as the data file.
std::optional<Diagnostic> parseNiftiHeader(std::string_view bytes, const std::string& path,
                                           VolumeLayout& layout);

/// Reports a read's progress through VolumeReadOptions::progress: `done` of `total` bytes,
/// passed on only when the share has grown by 1/500 since the last report.
class ProgressMeter {
 public:
  ProgressMeter(const VolumeReadOptions& options, uint64_t total)
      : report_(options.progress ? &options.progress : nullptr), total_(total) {}
  void at(uint64_t done) {
    if (!report_ || total_ == 0) return;
    double share = std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
    if (share < last_ + 0.002 && share < 1.0) return;
    if (share <= last_) return;
    last_ = share;
    (*report_)(share);
  }

 private:
  const std::function<void(double)>* report_;
  uint64_t total_;
  double last_ = -1.0;
};

/// Decompresses `in` (gzip/zlib or bzip2), discarding the first `skip` output bytes and
/// keeping at most `want`; stops at the stream's end. Allocates only as output arrives.
/// `meter`, when given, hears the bytes produced.
std::optional<std::string> decompress(Encoding encoding, const std::byte* in, size_t inSize,
                                      uint64_t skip, uint64_t want, std::vector<std::byte>& out,
                                      uint64_t& produced, ProgressMeter* meter = nullptr);

/// Parses `want` bytes' worth of whitespace- or comma-separated values of `type` into host
/// order; an error says how many values were found or which one is not a `type`.
std::optional<std::string> parseAscii(std::string_view text, VoxelType type, uint64_t want,
                                      std::vector<std::byte>& out, ProgressMeter* meter = nullptr);

/// Builds the volume from the first volume's stored bytes (all components interleaved, in
/// the layout's byte order unless `hostOrder`) decoded by a format's own reader.
VolumeReadResult volumeFromDecoded(const VolumeLayout& layout, const std::string& path,
                                   std::vector<std::byte> bytes, bool hostOrder,
                                   const VolumeReadOptions& options);

/// VTK legacy STRUCTURED_POINTS (`# vtk DataFile`): fills the layout; the data (ASCII, or
/// big-endian BINARY) follows the header in the same file.
std::optional<Diagnostic> parseVtkLegacyHeader(std::string_view bytes, const std::string& path,
                                               VolumeLayout& layout);
/// True when the bytes start like a VTK legacy file.
bool looksLikeVtkLegacy(std::string_view bytes);
/// True when the bytes start like a VTK XML file (`<VTKFile`, after an optional XML
/// declaration).
bool looksLikeVtkXml(std::string_view bytes);
/// Reads a VTK XML ImageData file (.vti) held whole in `bytes`.
VolumeReadResult readVtkXml(std::string_view bytes, const std::string& path,
                            const VolumeReadOptions& options);

/// True when the bytes hold DICOM's preamble and `DICM` magic.
bool looksLikeDicom(std::string_view bytes);
/// True when `path` names a DICOM folder, a DICOMDIR or `FOLDER/#SeriesInstanceUID`.
bool isDicomPath(const std::string& path);
/// Reads a DICOM file, or the one series of a folder or DICOMDIR (or the series named
/// after `/#`), through GDCM.
VolumeReadResult readDicom(const std::string& path, const VolumeReadOptions& options);
/// Reads one DICOM object held in memory.
VolumeReadResult readDicomFromMemory(std::string_view bytes, const std::string& path,
                                     const VolumeReadOptions& options);

/// True when the bytes start like a NIfTI-1/2 or Analyze header (size field 348 or 540 in
/// either byte order).
bool looksLikeNifti(std::string_view bytes);
/// True when the text starts like a MetaImage header (`Key = value` with a MetaImage key).
bool looksLikeMetaImage(std::string_view bytes);

}  // namespace volscene::volume_detail
