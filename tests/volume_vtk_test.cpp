// VTK image data readers: the corpus files and .vti/.vtk files written here in every
// encoding, with their values, and headers that lie.

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "runtime/volume_io.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

const std::string volumesDir = std::string(VOLSCENE_CORPUS_DIR) + "/volumes/";

std::string errorOf(const VolumeReadResult& r) {
  return r.error ? r.error->str() : "";
}

#define SKIP_WITHOUT(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "corpus file absent: " << (path)

VolumeReadResult readText(const std::string& text, const std::string& name) {
  return readVolumeFromMemory(
      std::span(reinterpret_cast<const std::byte*>(text.data()), text.size()), name);
}

TEST(VolumeVtk, HeartVtiAndVtkAgreeVoxelForVoxel) {
  const std::string dir = volumesDir + "debian-mayavi2/";
  SKIP_WITHOUT(dir + "heart.vti");
  VolumeReadResult vti = readVolume(dir + "heart.vti");
  VolumeReadResult vtk = readVolume(dir + "heart.vtk");
  ASSERT_TRUE(vti && vtk) << errorOf(vti) << errorOf(vtk);
  for (const VolumeReadResult* r : {&vti, &vtk}) {
    const VolumeData& v = *r->volume;
    EXPECT_EQ(v.dims, glm::ivec3(32, 32, 12));
    EXPECT_EQ(v.type, VoxelType::float32);
    EXPECT_EQ(v.spacing, glm::dvec3(1.0, 1.0, 4.0));
    // The files' first values: 16 15 16 18.
    EXPECT_EQ(v.value(0, 0, 0), 16.0);
    EXPECT_EQ(v.value(1, 0, 0), 15.0);
    EXPECT_EQ(v.value(3, 0, 0), 18.0);
  }
  EXPECT_EQ(vti.volume->format, "VTK XML ImageData");
  EXPECT_EQ(vtk.volume->format, "VTK legacy");
  ASSERT_EQ(vti.volume->voxels->size(), vtk.volume->voxels->size());
  EXPECT_EQ(std::memcmp(vti.volume->voxels->data(), vtk.volume->voxels->data(),
                        vtk.volume->voxels->size()),
            0);
}

TEST(VolumeVtk, CubeVtiAppendedBase64Zlib) {
  const std::string path = volumesDir + "debian-mayavi2/cube.vti";
  SKIP_WITHOUT(path);
  VolumeReadResult r = readVolume(path);
  ASSERT_TRUE(r) << errorOf(r);
  const VolumeData& v = *r.volume;
  EXPECT_EQ(v.dims, glm::ivec3(3));
  EXPECT_EQ(v.type, VoxelType::float64);
  // Values decoded independently (Python's base64 and zlib).
  EXPECT_DOUBLE_EQ(v.value(0, 0, 0), 0.62205573549127);
  EXPECT_DOUBLE_EQ(v.value(1, 1, 1), 0.21546858664766466);
  EXPECT_DOUBLE_EQ(v.value(2, 2, 2), 0.3151097309398909);
}

TEST(VolumeVtk, HydrogenVtiInlineBinaryZlibBlocks) {
  const std::string path = volumesDir + "github-pyvista-vtk-data/Data/hydrogen/hydrogen.vti";
  SKIP_WITHOUT(path);
  VolumeReadResult r = readVolume(path);
  ASSERT_TRUE(r) << errorOf(r);
  const VolumeData& v = *r.volume;
  EXPECT_EQ(v.dims, glm::ivec3(64));
  EXPECT_EQ(v.type, VoxelType::float32);
  double sum = 0.0;
  const float* f = reinterpret_cast<const float*>(v.voxels->data());
  for (size_t i = 0; i < v.voxelCount(); ++i) sum += f[i];
  EXPECT_NEAR(sum, 4856.008970333924, 1e-3);  // 32 zlib blocks, summed by Python
  EXPECT_EQ(v.value(31, 31, 21), 1.0);
  EXPECT_EQ(v.valueRange, glm::dvec2(0.0, 1.0));
}

TEST(VolumeVtk, LegacyBinaryIsBigEndian) {
  const std::string path = volumesDir + "github-pyvista-vtk-data/Data/ironProt.vtk";
  SKIP_WITHOUT(path);
  VolumeReadResult r = readVolume(path);
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->dims, glm::ivec3(68));
  EXPECT_EQ(r.volume->type, VoxelType::uint8);
  EXPECT_GT(r.volume->valueRange.y, 0.0);
}

// A 4x3x2 int16 volume value(i,j,k) = 100k + 10j + i - 50, in VTK's XML encodings.
struct VtiCase {
  std::string name;
  bool appended, base64, compressed, bigEndian, header64;
};

std::vector<int16_t> rampValues() {
  std::vector<int16_t> v;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) v.push_back(static_cast<int16_t>(100 * k + 10 * j + i - 50));
  return v;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) n |= uint8_t(bytes[i + 2]);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[n & 63] : '=';
  }
  return out;
}

std::string word(uint64_t v, bool header64, bool bigEndian) {
  std::string out;
  const int n = header64 ? 8 : 4;
  for (int b = 0; b < n; ++b) out += char((v >> (8 * (bigEndian ? n - 1 - b : b))) & 0xff);
  return out;
}

// The array's bytes as VTK writes them: a byte count, or a block header and zlib blocks
// of 16 bytes each (so the 48 bytes make three blocks).
std::string arrayBytes(const VtiCase& c, std::string* headerOut = nullptr) {
  std::string data;
  for (int16_t v : rampValues()) {
    uint16_t u = static_cast<uint16_t>(v);
    if (c.bigEndian) u = static_cast<uint16_t>((u >> 8) | (u << 8));
    data.append(reinterpret_cast<const char*>(&u), 2);
  }
  std::string header, body;
  if (!c.compressed) {
    header = word(data.size(), c.header64, c.bigEndian);
    body = data;
  } else {
    const size_t block = 16;
    std::vector<std::string> blocks;
    for (size_t at = 0; at < data.size(); at += block) {
      std::string piece = data.substr(at, block);
      uLongf size = compressBound(static_cast<uLong>(piece.size()));
      std::string z(size, '\0');
      compress(reinterpret_cast<Bytef*>(z.data()), &size,
               reinterpret_cast<const Bytef*>(piece.data()), static_cast<uLong>(piece.size()));
      z.resize(size);
      blocks.push_back(z);
    }
    header = word(blocks.size(), c.header64, c.bigEndian) + word(block, c.header64, c.bigEndian) +
             word(0, c.header64, c.bigEndian);
    for (const std::string& b : blocks) {
      header += word(b.size(), c.header64, c.bigEndian);
      body += b;
    }
  }
  if (headerOut) *headerOut = header;
  return c.base64 ? base64(header) + base64(body) : header + body;
}

std::string vtiFile(const VtiCase& c, const std::string& array, const std::string& extent) {
  std::string attrs = std::string(" byte_order=\"") + (c.bigEndian ? "BigEndian" : "LittleEndian") +
                      "\" header_type=\"" + (c.header64 ? "UInt64" : "UInt32") + "\"" +
                      (c.compressed ? " compressor=\"vtkZLibDataCompressor\"" : "");
  std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\"" +
                     attrs + ">\n<ImageData WholeExtent=\"" + extent +
                     "\" Origin=\"10 20 30\" Spacing=\"0.5 0.25 2\">\n<Piece Extent=\"" + extent +
                     "\">\n<PointData Scalars=\"ramp\">\n"
                     "<DataArray type=\"Float32\" Name=\"other\" format=\"ascii\">1 2</DataArray>\n"
                     "<DataArray type=\"Int16\" Name=\"ramp\" format=\"";
  if (c.appended) {
    text +=
        "appended\" offset=\"0\"/>\n</PointData>\n</Piece>\n</ImageData>\n<AppendedData "
        "encoding=\"" +
        std::string(c.base64 ? "base64" : "raw") + "\">\n_" + array + "\n</AppendedData>\n";
  } else {
    text += "binary\">\n" + array + "\n</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n";
  }
  return text + "</VTKFile>\n";
}

TEST(VolumeVtk, EveryXmlEncodingReadsTheSameValues) {
  const std::vector<VtiCase> cases = {
      {"inline base64", false, true, false, false, false},
      {"inline base64 zlib", false, true, true, false, false},
      {"inline base64 zlib UInt64", false, true, true, false, true},
      {"appended raw", true, false, false, false, false},
      {"appended raw zlib big-endian", true, false, true, true, false},
      {"appended raw UInt64 big-endian", true, false, false, true, true},
      {"appended base64 zlib", true, true, true, false, false},
  };
  for (const VtiCase& c : cases) {
    SCOPED_TRACE(c.name);
    VolumeReadResult r = readText(vtiFile(c, arrayBytes(c), "0 3 0 2 0 1"), "ramp.vti");
    ASSERT_TRUE(r) << errorOf(r);
    const VolumeData& v = *r.volume;
    EXPECT_EQ(v.dims, glm::ivec3(4, 3, 2));
    EXPECT_EQ(v.type, VoxelType::int16);
    EXPECT_EQ(v.spacing, glm::dvec3(0.5, 0.25, 2.0));
    EXPECT_EQ(glm::dvec3(v.indexToPhysical[3]), glm::dvec3(10, 20, 30));
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4; ++i) ASSERT_EQ(v.value(i, j, k), 100 * k + 10 * j + i - 50);
  }
  // An extent that starts off zero moves the origin by that many spacings.
  VtiCase c = cases.front();
  VolumeReadResult shifted = readText(vtiFile(c, arrayBytes(c), "2 5 0 2 1 2"), "ramp.vti");
  ASSERT_TRUE(shifted) << errorOf(shifted);
  EXPECT_EQ(glm::dvec3(shifted.volume->indexToPhysical[3]), glm::dvec3(11, 20, 32));
}

TEST(VolumeVtk, LyingXmlHeadersAreRefusedWithBothNumbers) {
  VtiCase raw{"", true, false, false, false, false};
  // Dims larger than the byte count.
  VolumeReadResult r = readText(vtiFile(raw, arrayBytes(raw), "0 3 0 2 0 2"), "big.vti");
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("big.vti:"), std::string::npos) << errorOf(r);
  EXPECT_NE(errorOf(r).find("byte count 48 but WholeExtent 0 3 0 2 0 2 of Int16 need 72"),
            std::string::npos)
      << errorOf(r);
  // A byte count that matches dims but more than the bytes present.
  std::string header;
  std::string bytes = arrayBytes(raw, &header);
  r = readText(vtiFile(raw, bytes.substr(0, 30), "0 3 0 2 0 1"), "short.vti");
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("need 48"), std::string::npos) << errorOf(r);
  // A compression header claiming a billion blocks is refused before they are read.
  VtiCase z{"", true, false, true, false, false};
  std::string zbytes = arrayBytes(z, &header);
  std::string lying = word(1000000000, false, false) + zbytes.substr(4);
  r = readText(vtiFile(z, lying, "0 3 0 2 0 1"), "blocks.vti");
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("compression header claims 16000000000 uncompressed bytes, but "
                            "WholeExtent 0 3 0 2 0 1 of Int16 need 48"),
            std::string::npos)
      << errorOf(r);
  // A block whose compressed size claims more than the file holds.
  std::string bigBlock = zbytes.substr(0, 12) + word(1u << 30, false, false) + zbytes.substr(16);
  r = readText(vtiFile(z, bigBlock, "0 3 0 2 0 1"), "size.vti");
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("compressed block sizes add up to more than the"), std::string::npos)
      << errorOf(r);
  // Broken XML is located at its line and column.
  r = readText("<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\">\n<ImageData <\n",
               "broken.vti");
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("broken.vti:3:"), std::string::npos) << errorOf(r);
}

std::string legacy(const std::string& mode, const std::string& dims, const std::string& points,
                   const std::string& data) {
  return "# vtk DataFile Version 3.0\ntest\n" + mode + "\nDATASET STRUCTURED_POINTS\nDIMENSIONS " +
         dims + "\nASPECT_RATIO 2 3 4\nORIGIN 1 2 3\nPOINT_DATA " + points +
         "\nSCALARS s short 1\nLOOKUP_TABLE default\n" + data;
}

TEST(VolumeVtk, LegacyAsciiAndBinaryAndTheirLies) {
  std::string ascii, binary;
  for (int16_t v : rampValues()) {
    ascii += std::to_string(v) + " ";
    binary += char((uint16_t(v) >> 8) & 0xff);
    binary += char(uint16_t(v) & 0xff);
  }
  for (const auto& [mode, data] :
       {std::pair<std::string, std::string>{"ASCII", ascii}, {"BINARY", binary}}) {
    SCOPED_TRACE(mode);
    VolumeReadResult r = readText(legacy(mode, "4 3 2", "24", data), "ramp.vtk");
    ASSERT_TRUE(r) << errorOf(r);
    EXPECT_EQ(r.volume->spacing, glm::dvec3(2, 3, 4));
    EXPECT_EQ(glm::dvec3(r.volume->indexToPhysical[3]), glm::dvec3(1, 2, 3));
    EXPECT_EQ(r.volume->value(3, 2, 1), 100 + 20 + 3 - 50);
    EXPECT_EQ(r.volume->value(0, 0, 0), -50);
  }
  VolumeReadResult r = readText(legacy("BINARY", "4 3 2", "30", binary), "points.vtk");
  EXPECT_NE(errorOf(r).find("points.vtk:8:1: error: POINT_DATA 30 but DIMENSIONS give 24 points"),
            std::string::npos)
      << errorOf(r);
  r = readText(legacy("BINARY", "4 3 20", "240", binary), "short.vtk");
  EXPECT_NE(errorOf(r).find("holds 48 data bytes"), std::string::npos) << errorOf(r);
  EXPECT_NE(errorOf(r).find("need 480"), std::string::npos) << errorOf(r);
  r = readText(legacy("ASCII", "4 3 20", "240", ascii), "few.vtk");
  EXPECT_NE(errorOf(r).find("values but 240 are needed"), std::string::npos) << errorOf(r);
  r = readText("# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n", "poly.vtk");
  EXPECT_NE(errorOf(r).find("poly.vtk:4:1: error: DATASET POLYDATA is not image data"),
            std::string::npos)
      << errorOf(r);
}

TEST(VolumeVtk, ProgressRisesToOne) {
  const std::string dir = volumesDir + "github-pyvista-vtk-data/Data/hydrogen/";
  SKIP_WITHOUT(dir + "hydrogen.vti");
  std::vector<double> seen;
  VolumeReadOptions options;
  options.progress = [&](double f) { seen.push_back(f); };
  VolumeReadResult r = readVolume(dir + "hydrogen.vti", options);
  ASSERT_TRUE(r) << errorOf(r);
  ASSERT_GE(seen.size(), 10u);  // one per block at least
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_GT(seen.front(), 0.0);
  EXPECT_LT(seen.front(), 0.2);
}

}  // namespace
}  // namespace volscene
