#include "runtime/volume_write.h"

#include <zlib.h>

#include <cstdio>
#include <memory>
#include <sstream>

namespace volscene {
namespace {

std::string vectorText(glm::dvec3 v) {
  std::ostringstream out;
  out.precision(17);
  out << '(' << v.x << ',' << v.y << ',' << v.z << ')';
  return out.str();
}

// gzip (not zlib) framing, as NRRD's "gzip" encoding requires.
bool gzipInto(const std::byte* data, size_t size, std::string& out) {
  z_stream stream{};
  if (deflateInit2(&stream, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) !=
      Z_OK)
    return false;
  out.resize(deflateBound(&stream, static_cast<uLong>(size)) + 32);
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(data));
  stream.avail_in = static_cast<uInt>(size);
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  int status = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return status == Z_STREAM_END;
}

}  // namespace

std::string writeNrrd(const std::string& path, const VolumeData& volume, bool compress) {
  if (!volume.voxels || volume.voxels->size() < volume.voxelCount() * voxelSize(volume.type))
    return path + ": volume has fewer voxel bytes than its dims need";
  std::ostringstream header;
  header << "NRRD0004\n"
         << "type: " << voxelTypeName(volume.type) << "\n"
         << "dimension: 3\n"
         << "space dimension: 3\n"
         << "sizes: " << volume.dims.x << ' ' << volume.dims.y << ' ' << volume.dims.z << "\n"
         << "space directions: " << vectorText(volume.indexToPhysical[0]) << ' '
         << vectorText(volume.indexToPhysical[1]) << ' ' << vectorText(volume.indexToPhysical[2])
         << "\n"
         << "space origin: " << vectorText(volume.indexToPhysical[3]) << "\n"
         << "kinds: domain domain domain\n"
         << "endian: little\n"
         << "encoding: " << (compress ? "gzip" : "raw") << "\n\n";
  const size_t bytes = volume.voxelCount() * voxelSize(volume.type);
  std::string compressed;
  if (compress && !gzipInto(volume.voxels->data(), bytes, compressed))
    return path + ": gzip compression failed";
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) return path + ": cannot open for writing";
  const std::string text = header.str();
  bool ok = std::fwrite(text.data(), 1, text.size(), file.get()) == text.size();
  if (compress)
    ok =
        ok && std::fwrite(compressed.data(), 1, compressed.size(), file.get()) == compressed.size();
  else
    ok = ok && std::fwrite(volume.voxels->data(), 1, bytes, file.get()) == bytes;
  return ok ? std::string() : path + ": write failed";
}

}  // namespace volscene
