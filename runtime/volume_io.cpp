// Volume reading: format detection, data files, decompression, byte order and the
// checks of every header claim against the bytes present.

#include "runtime/volume_io.h"

#include <bzlib.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "runtime/volume_io_detail.h"

namespace volscene {

using namespace volume_detail;

namespace {

namespace fs = std::filesystem;

/// Text headers longer than this are rejected (real ones are a few KB).
constexpr size_t maxTextHeader = size_t{1} << 20;

/// A whole file mapped read-only.
class MappedFile {
 public:
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile() {
    if (size_ > 0) munmap(const_cast<std::byte*>(data_), size_);
  }
  static std::shared_ptr<const MappedFile> open(const std::string& path, std::string& error) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      error = std::strerror(errno);
      return nullptr;
    }
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      error = "not a regular file";
      ::close(fd);
      return nullptr;
    }
    size_t size = static_cast<size_t>(st.st_size);
    void* p = nullptr;
    if (size > 0) {
      p = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        error = std::strerror(errno);
        ::close(fd);
        return nullptr;
      }
    }
    ::close(fd);
    return std::shared_ptr<const MappedFile>(new MappedFile(static_cast<std::byte*>(p), size));
  }
  const std::byte* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  MappedFile(const std::byte* data, size_t size) : data_(data), size_(size) {}
  const std::byte* data_;
  size_t size_;
};

/// Voxels that are a region of a mapped file, used as they lie on disk.
class MappedVoxels final : public VoxelBuffer {
 public:
  MappedVoxels(std::shared_ptr<const MappedFile> file, const std::byte* data, size_t size)
      : file_(std::move(file)), data_(data), size_(size) {}
  const std::byte* data() const override { return data_; }
  size_t size() const override { return size_; }

 private:
  std::shared_ptr<const MappedFile> file_;
  const std::byte* data_;
  size_t size_;
};

/// Bytes to read from: a mapped file, or memory the caller owns (file is null).
struct Source {
  const std::byte* data = nullptr;
  size_t size = 0;
  std::shared_ptr<const MappedFile> file;
  std::string path;
  std::string_view text() const { return {reinterpret_cast<const char*>(data), size}; }
};

/// The bytes of one data piece: pointing into a Source, or owned (decompressed, parsed).
struct Piece {
  const std::byte* data = nullptr;
  size_t size = 0;
  std::vector<std::byte> owned;
  /// Values already in host byte order (parsed from text).
  bool hostOrder = false;
  /// The mapping `data` points into, when it does.
  std::shared_ptr<const MappedFile> file;
};

std::string describeClaim(const VolumeLayout& layout) {
  std::string s = std::to_string(layout.dims.x) + "x" + std::to_string(layout.dims.y) + "x" +
                  std::to_string(layout.dims.z);
  if (layout.components > 1) s += "x" + std::to_string(layout.components) + " components";
  return "dims " + s + " of " + std::string(voxelTypeName(layout.type));
}

}  // namespace

std::optional<std::string> volume_detail::decompress(Encoding encoding, const std::byte* in,
                                                     size_t inSize, uint64_t skip, uint64_t want,
                                                     std::vector<std::byte>& out,
                                                     uint64_t& produced, ProgressMeter* meter) {
  constexpr size_t chunk = size_t{1} << 16;
  std::vector<std::byte> scratch(chunk);
  out.clear();
  produced = 0;
  // zlib cannot expand more than about 1032:1, so that much output is justified up front.
  uint64_t initial = encoding == Encoding::gzip
                         ? std::min<uint64_t>(want, uint64_t(inSize) * 1032 + chunk)
                         : std::min<uint64_t>(want, uint64_t(inSize) * 8 + chunk);
  out.resize(static_cast<size_t>(initial));
  size_t filled = 0;
  auto nextOutput = [&](char*& next, size_t& avail) {
    if (skip > 0) {
      next = reinterpret_cast<char*>(scratch.data());
      avail = static_cast<size_t>(std::min<uint64_t>(skip, chunk));
      return;
    }
    if (filled == out.size()) {
      size_t grown =
          static_cast<size_t>(std::min<uint64_t>(want, std::max<uint64_t>(out.size() * 2, chunk)));
      out.resize(grown);
    }
    next = reinterpret_cast<char*>(out.data() + filled);
    avail = std::min<size_t>(out.size() - filled, std::numeric_limits<unsigned>::max());
  };
  auto account = [&](size_t written) {
    produced += written;
    if (meter) meter->at(produced);
    if (skip > 0)
      skip -= written;
    else
      filled += written;
  };
  std::optional<std::string> error;
  if (encoding == Encoding::gzip) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) return std::string("zlib initialisation failed");
    const std::byte* at = in;
    size_t left = inSize;
    while (filled < want) {
      if (zs.avail_in == 0 && left > 0) {
        size_t n = std::min<size_t>(left, std::numeric_limits<unsigned>::max());
        zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(at));
        zs.avail_in = static_cast<unsigned>(n);
        at += n;
        left -= n;
      }
      char* next;
      size_t avail;
      nextOutput(next, avail);
      zs.next_out = reinterpret_cast<Bytef*>(next);
      zs.avail_out = static_cast<unsigned>(avail);
      int rc = inflate(&zs, Z_NO_FLUSH);
      account(avail - zs.avail_out);
      if (rc == Z_STREAM_END) {
        // Concatenated gzip members continue the stream.
        if ((zs.avail_in > 0 || left > 0) && inflateReset(&zs) == Z_OK) {
          if (zs.avail_in >= 2 && zs.next_in[0] == 0x1f && zs.next_in[1] == 0x8b) continue;
        }
        break;
      }
      if (rc == Z_BUF_ERROR && zs.avail_in == 0 && left == 0) break;  // truncated stream
      if (rc != Z_OK && rc != Z_BUF_ERROR) {
        error = std::string("corrupt compressed data: ") + (zs.msg ? zs.msg : "zlib error");
        break;
      }
    }
    inflateEnd(&zs);
  } else {
    bz_stream bz{};
    if (BZ2_bzDecompressInit(&bz, 0, 0) != BZ_OK) return std::string("bzip2 initialisation failed");
    const std::byte* at = in;
    size_t left = inSize;
    while (filled < want) {
      if (bz.avail_in == 0 && left > 0) {
        size_t n = std::min<size_t>(left, std::numeric_limits<unsigned>::max());
        bz.next_in = reinterpret_cast<char*>(const_cast<std::byte*>(at));
        bz.avail_in = static_cast<unsigned>(n);
        at += n;
        left -= n;
      }
      char* next;
      size_t avail;
      nextOutput(next, avail);
      bz.next_out = next;
      bz.avail_out = static_cast<unsigned>(avail);
      int rc = BZ2_bzDecompress(&bz);
      size_t written = avail - bz.avail_out;
      account(written);
      if (rc == BZ_STREAM_END) break;
      if (rc != BZ_OK) {
        error = "corrupt bzip2 data (error " + std::to_string(rc) + ")";
        break;
      }
      if (written == 0 && bz.avail_in == 0 && left == 0) break;  // truncated stream
    }
    BZ2_bzDecompressEnd(&bz);
  }
  out.resize(filled);
  return error;
}

template <class T>
bool storeAscii(double v, std::byte* at) {
  if constexpr (std::is_integral_v<T>) {
    if (!(v >= static_cast<double>(std::numeric_limits<T>::min()) &&
          v <= static_cast<double>(std::numeric_limits<T>::max())) ||
        v != std::floor(v))
      return false;
  }
  T t = static_cast<T>(v);
  std::memcpy(at, &t, sizeof t);
  return true;
}

bool storeValue(VoxelType type, double v, std::byte* at) {
  switch (type) {
    case VoxelType::uint8:
      return storeAscii<uint8_t>(v, at);
    case VoxelType::int8:
      return storeAscii<int8_t>(v, at);
    case VoxelType::uint16:
      return storeAscii<uint16_t>(v, at);
    case VoxelType::int16:
      return storeAscii<int16_t>(v, at);
    case VoxelType::uint32:
      return storeAscii<uint32_t>(v, at);
    case VoxelType::int32:
      return storeAscii<int32_t>(v, at);
    case VoxelType::float32:
      return storeAscii<float>(v, at);
    case VoxelType::float64:
      return storeAscii<double>(v, at);
  }
  return false;
}

std::optional<std::string> volume_detail::parseAscii(std::string_view text, VoxelType type,
                                                     uint64_t want, std::vector<std::byte>& out,
                                                     ProgressMeter* meter) {
  const size_t vs = voxelSize(type);
  const uint64_t count = want / vs;
  // Each value takes at least two characters, so the text bounds what is allocated.
  if (count > text.size() / 2 + 1)
    return "holds at most " + std::to_string(text.size() / 2 + 1) + " values but " +
           std::to_string(count) + " are needed";
  out.resize(static_cast<size_t>(want));
  size_t i = 0;
  for (uint64_t k = 0; k < count; ++k) {
    if (meter && k % 4096 == 0) meter->at(k * vs);
    while (i < text.size() && (std::isspace(static_cast<unsigned char>(text[i])) || text[i] == ','))
      ++i;
    if (i >= text.size())
      return "holds " + std::to_string(k) + " values but " + std::to_string(count) + " are needed";
    size_t start = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) && text[i] != ',')
      ++i;
    std::optional<double> v = parseDouble(text.substr(start, i - start));
    if (!v || !storeValue(type, *v, out.data() + k * vs))
      return "value \"" + std::string(text.substr(start, std::min<size_t>(i - start, 40))) +
             "\" is not a " + std::string(voxelTypeName(type));
  }
  return std::nullopt;
}

namespace {

// Decodes one data piece of `pieceBytes` stored bytes from `src` starting at `start`,
// keeping its first `want` bytes. Errors name the header, and the data file when it is
// another file (`dataName`).
std::optional<Diagnostic> decodePiece(const Source& src, size_t start, const VolumeLayout& layout,
                                      uint64_t pieceBytes, uint64_t want,
                                      const VolumeReadOptions& options,
                                      const std::string& headerPath, const std::string& dataName,
                                      Piece& piece) {
  auto located = [&](std::string message) {
    return volumeError(
        headerPath, dataName.empty() ? 0 : layout.dataFileLine,
        (dataName.empty() ? std::string() : "data file \"" + dataName + "\" ") + message);
  };
  size_t pos = std::min(start, src.size);
  for (int64_t skipped = 0; skipped < layout.lineSkip; ++skipped) {
    const std::byte* nl =
        static_cast<const std::byte*>(std::memchr(src.data + pos, '\n', src.size - pos));
    if (!nl)
      return located("line skip " + std::to_string(layout.lineSkip) + ": the data has only " +
                     std::to_string(skipped) + " lines");
    pos = static_cast<size_t>(nl - src.data) + 1;
  }
  size_t end = src.size;
  if (layout.compressedSize > 0) {
    if (layout.compressedSize > src.size - pos)
      return located("CompressedDataSize " + std::to_string(layout.compressedSize) + " but only " +
                     std::to_string(src.size - pos) + " bytes follow the header");
    end = pos + static_cast<size_t>(layout.compressedSize);
  }
  const size_t available = end - pos;
  const std::string claim = describeClaim(layout);

  if (layout.encoding == Encoding::raw) {
    uint64_t offset = 0;
    if (layout.byteSkip < 0) {
      if (available < pieceBytes)
        return located("holds " + std::to_string(available) + " data bytes, but " + claim +
                       " need " + std::to_string(pieceBytes) + " (byte skip -1)");
      offset = available - pieceBytes;
    } else {
      offset = static_cast<uint64_t>(layout.byteSkip);
      if (offset > available)
        return located("ends at byte " + std::to_string(end) + ", before its data at byte " +
                       std::to_string(pos + offset));
      if (available - offset < pieceBytes)
        return located("holds " + std::to_string(available - offset) + " data bytes after byte " +
                       std::to_string(pos + offset) + ", but " + claim + " need " +
                       std::to_string(pieceBytes));
    }
    piece.data = src.data + pos + offset;
    piece.size = static_cast<size_t>(want);
    piece.file = src.file;
    return std::nullopt;
  }
  if (layout.encoding == Encoding::ascii) {
    ProgressMeter meter(options, want);
    if (auto err =
            parseAscii(src.text().substr(pos, available), layout.type, want, piece.owned, &meter))
      return located("ascii data " + *err + " for " + claim);
    piece.data = piece.owned.data();
    piece.size = piece.owned.size();
    piece.hostOrder = true;
    return std::nullopt;
  }
  // Compressed: the byte skip counts decompressed bytes. With -1 the data ends the stream, so
  // all of it is decompressed, up to the limit.
  bool tail = layout.byteSkip < 0;
  uint64_t skip = tail ? 0 : static_cast<uint64_t>(layout.byteSkip);
  // Without a tail only the bytes used are decompressed (the first volume of a series).
  // When the whole piece is wanted, one byte more shows a stream longer than the header says.
  const bool exact = !tail && want == pieceBytes;
  uint64_t limit = tail ? options.maxBytes : want + (exact ? 1 : 0);
  uint64_t produced = 0;
  ProgressMeter meter(options, skip + want);
  std::optional<std::string> err = decompress(layout.encoding, src.data + pos, available, skip,
                                              limit, piece.owned, produced, &meter);
  const char* kind = layout.encoding == Encoding::gzip ? "gzip" : "bzip2";
  if (err) return located(std::string(kind) + ": " + *err);
  if (tail) {
    if (piece.owned.size() >= limit)
      return located(std::string(kind) + " data reaches the limit of " + std::to_string(limit) +
                     " bytes");
    if (piece.owned.size() < pieceBytes)
      return located(std::string(kind) + " data holds " + std::to_string(piece.owned.size()) +
                     " bytes, but " + claim + " need " + std::to_string(pieceBytes) +
                     " (byte skip -1)");
    piece.owned.erase(piece.owned.begin(), piece.owned.end() - static_cast<ptrdiff_t>(pieceBytes));
  } else if (piece.owned.size() < want) {
    std::string bound = layout.compressedSize > 0
                            ? " in the CompressedDataSize of " +
                                  std::to_string(layout.compressedSize) + " of the " +
                                  std::to_string(src.size - pos) + " bytes present"
                            : std::string();
    return located(std::string(kind) + " data ends after " + std::to_string(produced) + " bytes" +
                   bound + ", but " + claim + " need " + std::to_string(want) +
                   " after a skip of " + std::to_string(skip));
  } else if (exact && piece.owned.size() > want) {
    return located(std::string(kind) + " data holds more than the " + std::to_string(want) +
                   " bytes " + claim + " need after a skip of " + std::to_string(skip));
  }
  piece.owned.resize(static_cast<size_t>(want));
  piece.data = piece.owned.data();
  piece.size = piece.owned.size();
  return std::nullopt;
}

// Minimum and maximum stored value of `count` voxels; +inf, -inf when none is finite.
template <class T>
void rangeOf(const std::byte* data, size_t count, double& lo, double& hi) {
  T mn = std::numeric_limits<T>::max(), mx = std::numeric_limits<T>::lowest();
  bool any = false;
  for (size_t i = 0; i < count; ++i) {
    T v;
    std::memcpy(&v, data + i * sizeof(T), sizeof(T));
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v)) continue;
    }
    any = true;
    mn = std::min(mn, v);
    mx = std::max(mx, v);
  }
  lo = any ? static_cast<double>(mn) : std::numeric_limits<double>::infinity();
  hi = any ? static_cast<double>(mx) : -std::numeric_limits<double>::infinity();
}

// The scaled value range, scanned in chunks; `meter` hears the bytes scanned (the first
// touch of mapped data, which is when it is read from disk).
glm::dvec2 valueRangeOf(const VolumeData& v, ProgressMeter* meter) {
  constexpr size_t chunkVoxels = size_t{1} << 22;
  const size_t vs = voxelSize(v.type);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t first = 0; first < v.voxelCount(); first += chunkVoxels) {
    const size_t n = std::min(chunkVoxels, v.voxelCount() - first);
    double partLo = 0.0, partHi = 0.0;
    visitVoxelType(v.type, [&](auto t) {
      rangeOf<decltype(t)>(v.voxels->data() + first * vs, n, partLo, partHi);
    });
    lo = std::min(lo, partLo);
    hi = std::max(hi, partHi);
    if (meter) meter->at((first + n) * vs);
  }
  if (lo > hi) return glm::dvec2(0.0);
  double a = lo * v.valueScale + v.valueOffset, b = hi * v.valueScale + v.valueOffset;
  return {std::min(a, b), std::max(a, b)};
}

// Copies the first component of each voxel, swapping bytes when the file's order differs.
std::vector<std::byte> hostVoxels(const std::byte* data, uint64_t voxels, size_t vs,
                                  uint64_t components, bool swap) {
  std::vector<std::byte> out(static_cast<size_t>(voxels * vs));
  const size_t stride = static_cast<size_t>(components) * vs;
  if (!swap && components == 1) {
    std::memcpy(out.data(), data, out.size());
    return out;
  }
  for (size_t i = 0; i < voxels; ++i) {
    const std::byte* from = data + i * stride;
    std::byte* to = out.data() + i * vs;
    if (swap)
      for (size_t b = 0; b < vs; ++b) to[b] = from[vs - 1 - b];
    else
      std::memcpy(to, from, vs);
  }
  return out;
}

std::optional<Diagnostic> resolveDataFile(const std::string& headerPath, const std::string& name,
                                          uint32_t line, bool derived, std::string& resolved) {
  std::error_code ec;
  fs::path header = fs::weakly_canonical(fs::absolute(headerPath, ec), ec);
  fs::path dir = header.parent_path();
  fs::path p(name);
  fs::path full = fs::weakly_canonical(p.is_absolute() ? p : dir / p, ec);
  if (ec) return volumeError(headerPath, line, "data file \"" + name + "\": " + ec.message());
  if (full == header)
    return volumeError(headerPath, line, "data file \"" + name + "\" names the header itself");
  if (!derived) {
    auto [d, f] = std::mismatch(dir.begin(), dir.end(), full.begin(), full.end());
    if (d != dir.end())
      return volumeError(
          headerPath, line,
          "data file \"" + name + "\" lies outside the header's folder " + dir.string());
  }
  resolved = full.string();
  return std::nullopt;
}

VolumeReadResult buildVolume(const VolumeLayout& layout, const std::string& path,
                             std::vector<Piece>& pieces, uint64_t firstBytes,
                             const VolumeReadOptions& options);

// Reads the voxels a parsed header describes and builds the volume.
VolumeReadResult loadVolume(const VolumeLayout& layout, const Source& header, bool fromMemory,
                            const VolumeReadOptions& options) {
  VolumeReadResult result;
  uint64_t firstBytes = 0, totalBytes = 0;
  if (auto err = checkLayoutSize(layout, header.path, options, firstBytes, totalBytes)) {
    result.error = err;
    return result;
  }
  std::vector<Piece> pieces;
  if (layout.dataFiles.empty()) {
    Piece p;
    if (auto err = decodePiece(header, static_cast<size_t>(layout.dataOffset), layout, totalBytes,
                               firstBytes, options, header.path, "", p)) {
      result.error = err;
      return result;
    }
    pieces.push_back(std::move(p));
  } else {
    if (fromMemory) {
      result.error =
          volumeError(header.path, layout.dataFileLine,
                      "data file \"" + layout.dataFiles.front() + "\" is not read from memory");
      return result;
    }
    const uint64_t files = layout.dataFiles.size();
    if (totalBytes % files != 0) {
      result.error = volumeError(header.path, layout.dataFileLine,
                                 std::to_string(files) + " data files cannot split the " +
                                     std::to_string(totalBytes) + " bytes of " +
                                     describeClaim(layout) + " evenly");
      return result;
    }
    const uint64_t pieceBytes = totalBytes / files;
    uint64_t have = 0;
    for (const std::string& name : layout.dataFiles) {
      if (have >= firstBytes) break;
      std::string resolved;
      if (auto err = resolveDataFile(header.path, name, layout.dataFileLine,
                                     layout.dataFilesDerived, resolved)) {
        result.error = err;
        return result;
      }
      std::string why;
      Source data;
      data.file = MappedFile::open(resolved, why);
      if (!data.file) {
        result.error = volumeError(header.path, layout.dataFileLine,
                                   "cannot read data file \"" + name + "\": " + why);
        return result;
      }
      data.data = data.file->data();
      data.size = data.file->size();
      data.path = resolved;
      Piece p;
      if (auto err =
              decodePiece(data, 0, layout, pieceBytes, std::min(pieceBytes, firstBytes - have),
                          options, header.path, name, p)) {
        result.error = err;
        return result;
      }
      have += p.size;
      pieces.push_back(std::move(p));
    }
  }

  return buildVolume(layout, header.path, pieces, firstBytes, options);
}

}  // namespace

VolumeReadResult volume_detail::volumeFromDecoded(const VolumeLayout& layout,
                                                  const std::string& path,
                                                  std::vector<std::byte> bytes, bool hostOrder,
                                                  const VolumeReadOptions& options) {
  std::vector<Piece> pieces(1);
  pieces.front().owned = std::move(bytes);
  pieces.front().data = pieces.front().owned.data();
  pieces.front().size = pieces.front().owned.size();
  pieces.front().hostOrder = hostOrder;
  return buildVolume(layout, path, pieces, pieces.front().size, options);
}

namespace {

// Builds the volume from its decoded pieces: byte order, the first component, value range.
VolumeReadResult buildVolume(const VolumeLayout& layout, const std::string& path,
                             std::vector<Piece>& pieces, uint64_t firstBytes,
                             const VolumeReadOptions& options) {
  VolumeReadResult result;
  const size_t vs = voxelSize(layout.type);
  auto volume = std::make_shared<VolumeData>();
  volume->dims = layout.dims;
  volume->type = layout.type;
  volume->indexToPhysical = layout.indexToPhysical;
  for (int i = 0; i < 3; ++i)
    volume->spacing[i] = glm::length(glm::dvec3(layout.indexToPhysical[i]));
  volume->valueScale = layout.valueScale;
  volume->valueOffset = layout.valueOffset;
  volume->format = layout.format;
  volume->path = path;

  const bool swap = vs > 1 && !pieces.front().hostOrder &&
                    layout.bigEndian != (std::endian::native == std::endian::big);
  const uint64_t voxels = volume->voxelCount();
  if (pieces.size() == 1 && pieces.front().file && !swap && layout.components == 1) {
    volume->voxels = std::make_shared<MappedVoxels>(pieces.front().file, pieces.front().data,
                                                    pieces.front().size);
  } else if (pieces.size() == 1) {
    Piece& p = pieces.front();
    if (!swap && layout.components == 1 && !p.owned.empty())
      volume->voxels = makeOwnedVoxels(std::move(p.owned));
    else
      volume->voxels = makeOwnedVoxels(hostVoxels(p.data, voxels, vs, layout.components, swap));
  } else {
    std::vector<std::byte> joined;
    joined.reserve(static_cast<size_t>(firstBytes));
    for (const Piece& p : pieces) joined.insert(joined.end(), p.data, p.data + p.size);
    if (!swap && layout.components == 1)
      volume->voxels = makeOwnedVoxels(std::move(joined));
    else
      volume->voxels =
          makeOwnedVoxels(hostVoxels(joined.data(), voxels, vs, layout.components, swap));
  }
  // Mapped voxels are read as they are first touched, by the range scan.
  const bool mapped = pieces.size() == 1 && pieces.front().file && !swap && layout.components == 1;
  ProgressMeter meter(options, mapped ? firstBytes : 0);
  volume->valueRange = valueRangeOf(*volume, &meter);
  if (options.progress) options.progress(1.0);
  result.volume = std::move(volume);
  return result;
}

std::string extensionOf(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  std::string l = lower(name);
  for (const char* ext : {".nii.gz", ".hdr.gz", ".img.gz"})
    if (l.size() > std::strlen(ext) && l.substr(l.size() - std::strlen(ext)) == ext) return ext;
  return lower(fs::path(path).extension().string());
}

VolumeReadResult fail(Diagnostic d) {
  VolumeReadResult r;
  r.error = std::move(d);
  return r;
}

// An Analyze/NIfTI .img is read through its .hdr.
VolumeReadResult readPairedImage(const std::string& path, const std::string& ext,
                                 const VolumeReadOptions& options) {
  std::string hdr = path.substr(0, path.size() - ext.size()) + (ext == ".img" ? ".hdr" : ".hdr.gz");
  std::error_code ec;
  if (!fs::exists(hdr, ec))
    return fail(volumeError(
        path, 0, "Analyze/NIfTI image without its header " + fs::path(hdr).filename().string()));
  return readVolume(hdr, options);
}

// Chooses the format from the content (then the name) and reads the volume.
VolumeReadResult readSource(const Source& src, bool fromMemory, const VolumeReadOptions& options) {
  const std::string& path = src.path;
  std::string_view text = src.text();
  VolumeLayout layout;
  glm::ivec3 rawDims;
  VoxelType rawType;
  // A shape-named raw file is raw whatever its first bytes happen to look like.
  if (parseRawVolumeName(path, rawDims, rawType)) {
    layout.format = "raw";
    layout.dims = rawDims;
    layout.type = rawType;
    uint64_t firstBytes = 0, totalBytes = 0;
    if (auto err = checkLayoutSize(layout, path, options, firstBytes, totalBytes))
      return fail(*err);
    if (src.size != firstBytes)
      return fail(volumeError(path, 0,
                              "file holds " + std::to_string(src.size) + " bytes, but " +
                                  describeClaim(layout) + " in its name need " +
                                  std::to_string(firstBytes)));
    return loadVolume(layout, src, fromMemory, options);
  }
  if (text.substr(0, 4) == "NRRD") {
    if (auto err =
            parseNrrdHeader(text.substr(0, std::min(text.size(), maxTextHeader)), path, layout))
      return fail(*err);
    return loadVolume(layout, src, fromMemory, options);
  }
  if (text.size() >= 2 && static_cast<unsigned char>(text[0]) == 0x1f &&
      static_cast<unsigned char>(text[1]) == 0x8b) {
    std::vector<std::byte> head;
    uint64_t produced = 0;
    if (auto err = decompress(Encoding::gzip, src.data, src.size, 0, 540, head, produced))
      return fail(volumeError(path, 0, "gzip: " + *err));
    std::string_view headText(reinterpret_cast<const char*>(head.data()), head.size());
    if (!looksLikeNifti(headText) && !fromMemory && extensionOf(path) == ".img.gz")
      return readPairedImage(path, ".img.gz", options);
    if (!looksLikeNifti(headText))
      return fail(volumeError(path, 0, "gzip file does not hold a NIfTI or Analyze header"));
    if (auto err = parseNiftiHeader(headText, path, layout)) return fail(*err);
    if (layout.dataFiles.empty()) layout.encoding = Encoding::gzip;
    return loadVolume(layout, src, fromMemory, options);
  }
  if (looksLikeNifti(text)) {
    if (auto err = parseNiftiHeader(text, path, layout)) return fail(*err);
    return loadVolume(layout, src, fromMemory, options);
  }
  if (looksLikeDicom(text) || extensionOf(path) == ".dcm")
    return fromMemory ? readDicomFromMemory(text, path, options) : readDicom(path, options);
  if (looksLikeVtkLegacy(text)) {
    if (auto err = parseVtkLegacyHeader(text.substr(0, std::min(text.size(), maxTextHeader)), path,
                                        layout))
      return fail(*err);
    return loadVolume(layout, src, fromMemory, options);
  }
  if (looksLikeVtkXml(text)) return readVtkXml(text, path, options);
  if (looksLikeMetaImage(text)) {
    if (auto err = parseMetaImageHeader(text.substr(0, std::min(text.size(), maxTextHeader)), path,
                                        layout))
      return fail(*err);
    return loadVolume(layout, src, fromMemory, options);
  }
  std::string ext = extensionOf(path);
  if (ext == ".raw")
    return fail(
        volumeError(path, 0, "raw file name does not carry its shape as name_XxYxZ_type.raw"));
  if (ext == ".img" && !fromMemory) return readPairedImage(path, ext, options);
  return fail(volumeError(path, 0,
                          "unrecognised volume format (not NRRD, MetaImage, NIfTI, Analyze, "
                          "VTK image data, DICOM or shape-named raw)"));
}

}  // namespace

bool parseRawVolumeName(const std::string& path, glm::ivec3& dims, VoxelType& type) {
  std::string name = fs::path(path).filename().string();
  if (lower(fs::path(name).extension().string()) != ".raw") return false;
  name.resize(name.size() - 4);
  size_t typeSep = name.rfind('_');
  if (typeSep == std::string::npos) return false;
  std::string typeName = lower(name.substr(typeSep + 1));
  bool found = false;
  for (int t = 0; t <= static_cast<int>(VoxelType::float64); ++t)
    if (voxelTypeName(static_cast<VoxelType>(t)) == typeName) {
      type = static_cast<VoxelType>(t);
      found = true;
    }
  if (!found) return false;
  size_t dimSep = name.rfind('_', typeSep - 1);
  if (dimSep == std::string::npos || typeSep == 0) return false;
  std::vector<std::string_view> parts;
  std::string_view shape = std::string_view(name).substr(dimSep + 1, typeSep - dimSep - 1);
  size_t start = 0;
  for (size_t i = 0; i <= shape.size(); ++i)
    if (i == shape.size() || shape[i] == 'x') {
      parts.push_back(shape.substr(start, i - start));
      start = i + 1;
    }
  if (parts.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    std::optional<int64_t> d = parseInt(parts[static_cast<size_t>(i)]);
    if (!d || *d < 1 || *d > INT32_MAX) return false;
    dims[i] = static_cast<int>(*d);
  }
  return true;
}

VolumeReadResult readVolume(const std::string& path, const VolumeReadOptions& options) {
  if (isDicomPath(path)) return readDicom(path, options);
  std::string why;
  Source src;
  src.path = path;
  src.file = MappedFile::open(path, why);
  if (!src.file) return fail(volumeError(path, 0, "cannot read volume file: " + why));
  src.data = src.file->data();
  src.size = src.file->size();
  return readSource(src, false, options);
}

VolumeReadResult readRawVolume(const std::string& path, glm::ivec3 dims, VoxelType type,
                               const VolumeReadOptions& options) {
  std::string why;
  Source src;
  src.path = path;
  src.file = MappedFile::open(path, why);
  if (!src.file) return fail(volumeError(path, 0, "cannot read volume file: " + why));
  src.data = src.file->data();
  src.size = src.file->size();
  VolumeLayout layout;
  layout.format = "raw";
  layout.type = type;
  for (int i = 0; i < 3; ++i)
    if (dims[i] < 1)
      return fail(
          volumeError(path, 0, "raw dims must be positive, not " + std::to_string(dims[i])));
  layout.dims = dims;
  uint64_t firstBytes = 0, totalBytes = 0;
  if (auto err = checkLayoutSize(layout, path, options, firstBytes, totalBytes)) return fail(*err);
  if (src.size != firstBytes)
    return fail(volumeError(path, 0,
                            "file holds " + std::to_string(src.size) + " bytes, but " +
                                describeClaim(layout) + " need " + std::to_string(firstBytes)));
  return loadVolume(layout, src, false, options);
}

VolumeReadResult readVolumeFromMemory(std::span<const std::byte> bytes, const std::string& name,
                                      const VolumeReadOptions& options) {
  Source src;
  src.data = bytes.data();
  src.size = bytes.size();
  src.path = name;
  return readSource(src, true, options);
}

std::string describeVolume(const VolumeData& volume) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s %dx%dx%d %s spacing %g %g %g range %g..%g",
                volume.format.c_str(), volume.dims.x, volume.dims.y, volume.dims.z,
                std::string(voxelTypeName(volume.type)).c_str(), volume.spacing.x, volume.spacing.y,
                volume.spacing.z, volume.valueRange.x, volume.valueRange.y);
  return buf;
}

}  // namespace volscene
