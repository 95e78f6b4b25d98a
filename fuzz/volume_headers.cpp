// libFuzzer target over the volume header parsers and the attached-data decoders (VTK
// image data included), entirely in memory. The first byte picks the file name the reader is
// given (its extension), the rest is the file.
//
// DICOM is left out for now: Debian's GDCM 3.0 is built with its assertions on, and a
// malformed explicit-VR element (found by this target within seconds) makes
// gdcm::VR16ExplicitDataElement::ReadPreValue assert and abort the process. Until the DICOM
// reader keeps such files from GDCM, fuzzing it would only rediscover that open defect.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "runtime/volume_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* const names[] = {"f.nrrd", "f.nhdr", "f.mha",    "f.mhd",
                                      "f.nii",  "f.hdr",  "f.nii.gz", "f_2x3x4_int16.raw",
                                      "f.vti",  "f.vtk"};
  if (size == 0) return 0;
  const char* name = names[data[0] % (sizeof names / sizeof names[0])];
  volscene::VolumeReadOptions options;
  options.maxBytes = uint64_t{64} << 20;  // keep each input's allocations small
  auto bytes = std::span(reinterpret_cast<const std::byte*>(data + 1), size - 1);
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  if (text.size() >= 132 && text.substr(128, 4) == "DICM") return 0;  // GDCM: see above
  volscene::VolumeReadResult r = volscene::readVolumeFromMemory(bytes, name, options);
  if (r) {
    // The last voxel: a buffer shorter than the dims claim shows up under ASan.
    const volscene::VolumeData& v = *r.volume;
    volatile double sink = v.value(v.dims.x - 1, v.dims.y - 1, v.dims.z - 1);
    (void)sink;
    (void)volscene::describeVolume(v);
  }
  return 0;
}
