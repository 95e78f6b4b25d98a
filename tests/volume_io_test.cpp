#include "runtime/volume_io.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "runtime/volume_cache.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

const std::string volumesDir = std::string(VOLSCENE_CORPUS_DIR) + "/volumes/";

std::string errorOf(const VolumeReadResult& r) {
  return r.error ? r.error->str() : "";
}

// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("volscene_volume_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_ / "sub");
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  fs::path path() const { return path_; }

 private:
  fs::path path_;
};

std::string gzipped(const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, data.size()) + 32, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

template <class T>
std::string bytesOf(const std::vector<T>& values, bool bigEndian = false) {
  std::string out(values.size() * sizeof(T), '\0');
  std::memcpy(out.data(), values.data(), out.size());
  if (bigEndian)
    for (size_t i = 0; i < out.size(); i += sizeof(T))
      std::reverse(out.begin() + static_cast<ptrdiff_t>(i),
                   out.begin() + static_cast<ptrdiff_t>(i + sizeof(T)));
  return out;
}

// A NIfTI-1 single-file header (348 bytes + 4 extension bytes) with the fields tests vary.
struct NiftiFields {
  int16_t dim[8] = {3, 2, 3, 4, 1, 1, 1, 1};
  int16_t datatype = 4;
  int16_t bitpix = 16;
  float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  float voxOffset = 352;
  float slope = 0, inter = 0;
  int16_t sformCode = 0;
  float srow[12] = {};
  bool bigEndian = false;
};

std::string niftiHeader(const NiftiFields& f) {
  std::string h(352, '\0');
  auto put = [&](size_t at, auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    if (f.bigEndian) std::reverse(b, b + sizeof v);
    std::memcpy(h.data() + at, b, sizeof v);
  };
  put(0, int32_t{348});
  for (size_t i = 0; i < 8; ++i) put(40 + 2 * i, f.dim[i]);
  put(70, f.datatype);
  put(72, f.bitpix);
  for (size_t i = 0; i < 8; ++i) put(76 + 4 * i, f.pixdim[i]);
  put(108, f.voxOffset);
  put(112, f.slope);
  put(116, f.inter);
  put(254, f.sformCode);
  for (size_t i = 0; i < 12; ++i) put(280 + 4 * i, f.srow[i]);
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h;
}

std::span<const std::byte> span(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

// --- The corpus -------------------------------------------------------------------------

TEST(VolumeCorpus, PynrrdBallIsTheSameInEveryFormatAndEncoding) {
  const std::string dir = volumesDir + "github-pynrrd/nrrd/tests/data/";
  VolumeReadResult reference =
      readRawVolume(dir + "BallBinary30x30x30.raw", {30, 30, 30}, VoxelType::int16);
  ASSERT_TRUE(reference) << errorOf(reference);
  const VolumeData& ref = *reference.volume;
  EXPECT_EQ(ref.valueRange, glm::dvec2(0.0, 257.0));
  for (const char* name :
       {"BallBinary30x30x30.nrrd", "BallBinary30x30x30.nhdr", "BallBinary30x30x30.nii.gz",
        "BallBinary30x30x30_bz2.nrrd", "BallBinary30x30x30_gz.nrrd",
        "BallBinary30x30x30_gz_lineskip.nrrd", "BallBinary30x30x30_gz_byteskip_minus_one.nrrd",
        "BallBinary30x30x30_byteskip_minus_one.nhdr",
        "BallBinary30x30x30_byteskip_minus_one_nifti.nhdr"}) {
    VolumeReadResult r = readVolume(dir + name);
    ASSERT_TRUE(r) << name << ": " << errorOf(r);
    const VolumeData& v = *r.volume;
    EXPECT_EQ(v.dims, glm::ivec3(30)) << name;
    EXPECT_EQ(v.type, VoxelType::int16) << name;
    ASSERT_EQ(v.voxels->size(), ref.voxels->size()) << name;
    EXPECT_EQ(std::memcmp(v.voxels->data(), ref.voxels->data(), ref.voxels->size()), 0) << name;
    EXPECT_EQ(v.valueRange, ref.valueRange) << name;
  }
}

TEST(VolumeCorpus, NiftiOrientationsAgreeInTheCentredLocalFrame) {
  // The 48 files hold one brain with its axes permuted and flipped, each with an sform that
  // maps it onto the same RAS box. The local frame is that box with its centre at the origin,
  // so a local point must sample the same voxel value in every file.
  const std::string dir = volumesDir + "github-niivue/packages/niivue/tests/images/nifti_space/";
  VolumeReadResult rasRead = readVolume(dir + "RAS.nii.gz");
  ASSERT_TRUE(rasRead) << errorOf(rasRead);
  const VolumeData& ras = *rasRead.volume;
  ASSERT_EQ(ras.dims, glm::ivec3(64, 79, 67));
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    VolumeReadResult r = readVolume(entry.path().string());
    ASSERT_TRUE(r) << errorOf(r);
    const VolumeData& v = *r.volume;
    ++files;
    glm::dmat4 toIndex = glm::inverse(v.indexToLocal());
    size_t compared = 0, nonZero = 0;
    for (int k = 0; k < ras.dims.z; k += 3)
      for (int j = 0; j < ras.dims.y; j += 3)
        for (int i = 0; i < ras.dims.x; i += 3) {
          glm::dvec4 local = ras.indexToLocal() * glm::dvec4(i, j, k, 1.0);
          glm::dvec3 index = glm::dvec3(toIndex * local);
          glm::ivec3 n(glm::round(index));
          ASSERT_LT(glm::length(index - glm::dvec3(n)), 1e-3) << entry.path();
          ASSERT_TRUE(n.x >= 0 && n.y >= 0 && n.z >= 0 && n.x < v.dims.x && n.y < v.dims.y &&
                      n.z < v.dims.z)
              << entry.path();
          double expected = ras.value(i, j, k);
          ASSERT_EQ(v.value(n.x, n.y, n.z), expected)
              << entry.path() << " at " << i << " " << j << " " << k;
          ++compared;
          nonZero += expected != 0.0;
        }
    EXPECT_GT(nonZero, compared / 10);  // the grid crosses the brain, not just background
  }
  EXPECT_EQ(files, 48u);
}

TEST(VolumeCorpus, ItkRotatedMetaImageAndNrrdAgree) {
  const std::string dir = volumesDir + "debian-insighttoolkit5-examples/Data/";
  VolumeReadResult mhd = readVolume(dir + "BrainProtonDensitySliceBorder20DirectionPlus30.mhd");
  VolumeReadResult nhdr = readVolume(dir + "BrainProtonDensitySliceBorder20DirectionPlus30.nhdr");
  VolumeReadResult minus = readVolume(dir + "BrainProtonDensitySliceBorder20DirectionMinus30.mhd");
  ASSERT_TRUE(mhd && nhdr && minus) << errorOf(mhd) << errorOf(nhdr) << errorOf(minus);
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  // Both files state index axis 0 along (cos 30°, sin 30°) and axis 1 along (-sin, cos).
  for (const VolumeData* v : {mhd.volume.get(), nhdr.volume.get()}) {
    EXPECT_EQ(v->dims, glm::ivec3(221, 257, 1));
    EXPECT_NEAR(v->indexToPhysical[0].x, c, 1e-6);
    EXPECT_NEAR(v->indexToPhysical[0].y, s, 1e-6);
    EXPECT_NEAR(v->indexToPhysical[1].x, -s, 1e-6);
    EXPECT_NEAR(v->indexToPhysical[1].y, c, 1e-6);
    EXPECT_EQ(v->indexToPhysical[2], glm::dvec4(0, 0, 1, 0));
  }
  EXPECT_NEAR(minus.volume->indexToPhysical[0].y, -s, 1e-6);
  // The compressed .zraw and the raw file hold the same slice.
  ASSERT_EQ(mhd.volume->voxels->size(), nhdr.volume->voxels->size());
  EXPECT_EQ(std::memcmp(mhd.volume->voxels->data(), nhdr.volume->voxels->data(),
                        nhdr.volume->voxels->size()),
            0);
}

TEST(VolumeCorpus, FlairNrrdInLpsMatchesFlairNiftiInRas) {
  const std::string dir = volumesDir + "github-niivue/packages/niivue/demos/images/";
  VolumeReadResult nrrd = readVolume(dir + "FLAIR.nrrd");
  VolumeReadResult nifti = readVolume(dir + "FLAIR.nii.gz");
  ASSERT_TRUE(nrrd && nifti) << errorOf(nrrd) << errorOf(nifti);
  ASSERT_EQ(nrrd.volume->voxels->size(), nifti.volume->voxels->size());
  EXPECT_EQ(std::memcmp(nrrd.volume->voxels->data(), nifti.volume->voxels->data(),
                        nifti.volume->voxels->size()),
            0);
  // LPS to RAS negates x and y.
  glm::dmat4 lpsToRas = glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, -1, 0, 0),
                                   glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1));
  glm::dmat4 fromNrrd = lpsToRas * nrrd.volume->indexToPhysical;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR(fromNrrd[c][r], nifti.volume->indexToPhysical[c][r], 1e-3) << c << " " << r;
}

TEST(VolumeCorpus, NiftiScalingAndFirstVolumeOfSeries) {
  VolumeReadResult f = readVolume(volumesDir + "debian-python3-nibabel/tests/data/functional.nii");
  ASSERT_TRUE(f) << errorOf(f);
  EXPECT_EQ(f.volume->dims, glm::ivec3(17, 21, 3));  // first of 20 volumes
  EXPECT_FLOAT_EQ(static_cast<float>(f.volume->valueScale), 0.07540696859359741f);
  EXPECT_FLOAT_EQ(static_cast<float>(f.volume->valueOffset), 3100.76171875f);
  // sform: x flipped, 4 4 8 mm voxels.
  EXPECT_EQ(f.volume->indexToPhysical[0], glm::dvec4(-4, 0, 0, 0));
  EXPECT_EQ(f.volume->spacing, glm::dvec3(4, 4, 8));
}

// Every corpus file of the formats volscene reads loads, or fails with the error it
// deserves, as tests/volume_expectations.txt says; a file added to or removed from the
// corpus fails the test until the list says what it should do.
TEST(VolumeCorpus, EveryFileMeetsItsExpectation) {
  std::ifstream list(std::string(VOLSCENE_SOURCE_DIR) + "/tests/volume_expectations.txt");
  ASSERT_TRUE(list) << "tests/volume_expectations.txt is missing";
  std::map<std::string, std::string> expected;
  std::string line;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    size_t a = line.find('\t'), b = line.find('\t', a + 1);
    ASSERT_TRUE(a != std::string::npos && b != std::string::npos) << "malformed: " << line;
    ASSERT_GT(line.size(), b + 1) << "no reason given: " << line;
    expected[line.substr(0, a)] = line.substr(a + 1, b - a - 1);
  }
  std::set<std::string> found;
  const std::vector<std::string> extensions = {".nrrd",   ".nhdr",   ".mha",   ".mhd",
                                               ".nii",    ".hdr",    ".img",   ".raw",
                                               ".nii.gz", ".hdr.gz", ".img.gz"};
  for (const auto& entry : fs::recursive_directory_iterator(volumesDir)) {
    if (!entry.is_regular_file()) continue;
    std::string name = entry.path().filename().string();
    for (const std::string& ext : extensions)
      if (name.size() > ext.size() &&
          name.compare(name.size() - ext.size(), ext.size(), ext) == 0) {
        found.insert(fs::relative(entry.path(), volumesDir).string());
        break;
      }
  }
  for (const std::string& f : found) EXPECT_TRUE(expected.count(f)) << "not listed: " << f;
  for (const auto& [f, e] : expected) EXPECT_TRUE(found.count(f)) << "listed but absent: " << f;
  for (const auto& [f, e] : expected) {
    if (!found.count(f)) continue;
    VolumeReadResult r = readVolume(volumesDir + f);
    if (e == "ok") {
      EXPECT_TRUE(r) << f << ": " << errorOf(r);
      if (r) {
        EXPECT_GT(r.volume->voxelCount(), 0u);
        EXPECT_EQ(r.volume->voxels->size(), r.volume->voxelCount() * voxelSize(r.volume->type));
      }
    } else {
      EXPECT_FALSE(r) << f << " loaded but should fail with \"" << e << "\"";
      EXPECT_NE(errorOf(r).find(e), std::string::npos) << f << ": " << errorOf(r);
    }
  }
}

// --- Formats from generated files ---------------------------------------------------------

TEST(VolumeFormats, NrrdBigEndianAsciiAndComponents) {
  std::string be =
      "NRRD0004\ntype: unsigned short\ndimension: 3\nsizes: 2 2 1\nendian: big\n"
      "encoding: raw\nspacings: 0.5 2 3\n\n" +
      bytesOf<uint16_t>({1, 2, 300, 65535}, true);
  VolumeReadResult r = readVolumeFromMemory(span(be), "be.nrrd");
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->value(0, 1, 0), 300.0);
  EXPECT_EQ(r.volume->valueRange, glm::dvec2(1, 65535));
  EXPECT_EQ(r.volume->spacing, glm::dvec3(0.5, 2, 3));

  // A leading RGB axis keeps its first component; a 2D image is a one-slice volume.
  std::string rgb =
      "NRRD0005\ntype: uchar\ndimension: 3\nsizes: 3 2 2\nkinds: RGB-color domain "
      "domain\nencoding: ascii\n\n10 11 12  20 21 22\n30 31 32  40 41 42\n";
  r = readVolumeFromMemory(span(rgb), "rgb.nrrd");
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->dims, glm::ivec3(2, 2, 1));
  EXPECT_EQ(r.volume->value(1, 1, 0), 40.0);

  // A 4D file with a leading non-spatial axis (space directions "none").
  std::string four =
      "NRRD0005\ntype: int8\ndimension: 4\nsizes: 2 1 1 2\nspace: RAS\nspace "
      "directions: none (2,0,0) (0,3,0) (0,0,4)\nencoding: ascii\n\n-1 5 -7 9\n";
  r = readVolumeFromMemory(span(four), "four.nrrd");
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->dims, glm::ivec3(1, 1, 2));
  EXPECT_EQ(r.volume->value(0, 0, 1), -7.0);
  EXPECT_EQ(r.volume->spacing, glm::dvec3(2, 3, 4));

  std::string bad = "NRRD0004\ntype: uchar\ndimension: 1\nsizes: 2\nencoding: ascii\n\n1 300\n";
  EXPECT_NE(errorOf(readVolumeFromMemory(span(bad), "bad.nrrd")).find("\"300\" is not a uint8"),
            std::string::npos);
}

TEST(VolumeFormats, NrrdDetachedListAndPattern) {
  TempDir dir;
  dir.write("a.raw", bytesOf<int16_t>({1, 2, 3, 4}));
  dir.write("b.raw", bytesOf<int16_t>({5, 6, 7, 8}));
  std::string common =
      "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nendian: little\n"
      "encoding: raw\n";
  VolumeReadResult r =
      readVolume(dir.write("list.nhdr", common + "data file: LIST\na.raw\nb.raw\n"));
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->value(1, 1, 1), 8.0);
  dir.write("s01.raw", bytesOf<int16_t>({1, 2, 3, 4}));
  dir.write("s03.raw", bytesOf<int16_t>({9, 9, 9, 10}));
  r = readVolume(dir.write("pattern.nhdr", common + "data file: s%02d.raw 1 3 2\n"));
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->value(1, 1, 1), 10.0);
}

TEST(VolumeFormats, MetaImageChannelsOrderAndSeries) {
  std::string mha =
      "ObjectType = Image\nNDims = 4\nDimSize = 2 1 1 3\nElementType = MET_SHORT\n"
      "ElementByteOrderMSB = True\nElementNumberOfChannels = 2\n"
      "TransformMatrix = 0 1 0 0 -1 0 0 0 0 0 1 0 0 0 0 1\nOffset = 5 6 7 0\n"
      "ElementSpacing = 2 3 4 1\nElementDataFile = LOCAL\n" +
      bytesOf<int16_t>({-300, 1, 700, 2, 0, 0, 0, 0, 0, 0, 0, 0}, true);
  VolumeReadResult r = readVolumeFromMemory(span(mha), "x.mha");
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->dims, glm::ivec3(2, 1, 1));
  EXPECT_EQ(r.volume->value(0, 0, 0), -300.0);
  EXPECT_EQ(r.volume->value(1, 0, 0), 700.0);
  EXPECT_EQ(r.volume->indexToPhysical[0], glm::dvec4(0, 2, 0, 0));
  EXPECT_EQ(r.volume->indexToPhysical[1], glm::dvec4(-3, 0, 0, 0));
  EXPECT_EQ(r.volume->indexToPhysical[3], glm::dvec4(5, 6, 7, 1));

  std::string z = gzipped(bytesOf<float>({1.5f, -2.5f}));
  std::string compressed =
      "NDims = 3\nDimSize = 2 1 1\nElementType = MET_FLOAT\nCompressedData = "
      "True\nCompressedDataSize = " +
      std::to_string(z.size()) + "\nElementDataFile = LOCAL\n" + z;
  r = readVolumeFromMemory(span(compressed), "z.mha");
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->valueRange, glm::dvec2(-2.5, 1.5));
}

TEST(VolumeFormats, NiftiAndAnalyzeInBothByteOrders) {
  for (bool big : {false, true}) {
    NiftiFields f;
    f.bigEndian = big;
    f.slope = 2;
    f.inter = -1;
    f.sformCode = 1;
    float srow[12] = {0, -3, 0, 10, 2, 0, 0, 20, 0, 0, 4, 30};
    std::memcpy(f.srow, srow, sizeof srow);
    std::vector<int16_t> values(24);
    for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<int16_t>(i * 10 - 50);
    std::string file = niftiHeader(f) + bytesOf(values, big);
    VolumeReadResult r = readVolumeFromMemory(span(file), "x.nii");
    ASSERT_TRUE(r) << errorOf(r);
    EXPECT_EQ(r.volume->format, "NIfTI-1");
    EXPECT_EQ(r.volume->value(1, 2, 3), ((1 + 2 * 2 + 3 * 6) * 10 - 50) * 2.0 - 1.0);
    EXPECT_EQ(r.volume->valueRange, glm::dvec2(-101, (23 * 10 - 50) * 2 - 1));
    EXPECT_EQ(r.volume->indexToPhysical[1], glm::dvec4(-3, 0, 0, 0));
    EXPECT_EQ(r.volume->indexToPhysical[3], glm::dvec4(10, 20, 30, 1));
    EXPECT_EQ(r.volume->spacing, glm::dvec3(2, 3, 4));

    // Without the magic the same header is Analyze 7.5 (pixdim spacing, no scaling), its
    // data in the .img beside the .hdr.
    TempDir dir;
    std::string hdr = niftiHeader(f).substr(0, 348);
    std::memset(hdr.data() + 344, 0, 4);
    std::memset(hdr.data() + 108, 0, 4);  // vox_offset 0
    dir.write("a.img", bytesOf(values, big));
    r = readVolume(dir.write("a.hdr", hdr));
    ASSERT_TRUE(r) << errorOf(r);
    EXPECT_EQ(r.volume->format, "Analyze");
    EXPECT_EQ(r.volume->value(1, 2, 3), (1 + 2 * 2 + 3 * 6) * 10 - 50);
    EXPECT_EQ(r.volume->indexToPhysical, glm::dmat4(1.0));
  }
  NiftiFields rgb;
  rgb.datatype = 128;
  rgb.bitpix = 24;
  std::string file = niftiHeader(rgb) + std::string(72, '\0');
  EXPECT_NE(errorOf(readVolumeFromMemory(span(file), "rgb.nii")).find("unsupported datatype 128"),
            std::string::npos);
}

TEST(VolumeFormats, ShapeNamedRawAndDescription) {
  TempDir dir;
  std::string p = dir.write("head_2x2x2_uint16.raw", bytesOf<uint16_t>({0, 1, 2, 3, 4, 5, 6, 700}));
  VolumeReadResult r = readVolume(p);
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->value(1, 1, 1), 700.0);
  EXPECT_EQ(describeVolume(*r.volume), "raw 2x2x2 uint16 spacing 1 1 1 range 0..700");
  std::string shortFile = dir.write("cut_4x4x4_float32.raw", std::string(100, '\0'));
  EXPECT_NE(errorOf(readVolume(shortFile)).find("holds 100 bytes, but dims 4x4x4 of float32"),
            std::string::npos);
}

// --- Hostile files --------------------------------------------------------------------------

TEST(VolumeHostile, HeadersThatLieAboutTheirData) {
  TempDir dir;
  struct Case {
    std::string name, bytes, error;
  };
  const std::string nrrd = "NRRD0004\ndimension: 3\nencoding: raw\n";
  const std::vector<Case> cases = {
      {"truncated.nrrd", nrrd + "type: uint16\nsizes: 10 10 10\n\n" + std::string(100, 'x'),
       "holds 100 data bytes after byte 66, but dims 10x10x10 of uint16 need 2000"},
      {"overflow.nrrd", nrrd + "type: double\nsizes: 2147483647 2147483647 2147483647\n\n",
       "overflow a 64-bit byte count"},
      {"huge.nrrd", nrrd + "type: double\nsizes: 100000 100000 1000\n\n", "more than the limit"},
      {"negative.nrrd", nrrd + "type: uchar\nsizes: 1 1 1\nspacings: 1 -2 1\n\nx",
       "spacings: axis 1 has spacing \"-2\", not a positive number"},
      {"nan.nrrd", nrrd + "type: uchar\nsizes: 1 1 1\nspacings: nan 1 1\n\nx",
       "spacings: axis 0 has spacing \"nan\""},
      {"zero.mha",
       "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\nElementSpacing = 1 0 1\n"
       "ElementDataFile = LOCAL\nx",
       "ElementSpacing: axis 1 has spacing 0"},
      {"flat.nrrd",
       nrrd + "type: uchar\nsizes: 1 1 1\nspace directions: (1,0,0) (2,0,0) (0,0,1)\n\nx",
       "do not span space"},
      {"outside.nhdr", nrrd + "type: uchar\nsizes: 1 1 1\ndata file: ../secret.raw\n",
       "lies outside the header's folder"},
      {"absolute.nhdr", nrrd + "type: uchar\nsizes: 1 1 1\ndata file: /etc/passwd\n",
       "lies outside the header's folder"},
      {"self.nhdr", nrrd + "type: uchar\nsizes: 1 1 1\ndata file: ./sub/../self.nhdr\n",
       "names the header itself"},
      {"skip.nrrd", nrrd + "type: uchar\nsizes: 1 1 1\nbyte skip: -2\n\nx",
       "byte skip: \"-2\" is not -1"},
      {"pattern.nhdr", nrrd + "type: uchar\nsizes: 1 1 1\ndata file: %s%n 1 1 1\n",
       "needs one %d conversion"},
      {"hex.nrrd", "NRRD0004\ndimension: 1\nencoding: hex\ntype: uchar\nsizes: 1\n\n00",
       "unsupported encoding \"hex\""},
      {"int64.nrrd", nrrd + "type: int64\nsizes: 1 1 1\n\n12345678", "unsupported type \"int64\""},
      {"bigdim.mha",
       "NDims = 3\nDimSize = 1 1 3000000000\nElementType = MET_UCHAR\n"
       "ElementDataFile = LOCAL\n",
       "not an integer from 1 to 2^31-1"},
      {"short.mha",
       "NDims = 3\nDimSize = 2 1 1\nElementType = MET_UCHAR\nCompressedData = True\n"
       "CompressedDataSize = 1000\nElementDataFile = LOCAL\nxx",
       "CompressedDataSize 1000 but only 2 bytes follow the header"},
  };
  dir.write("secret.raw", "x");
  for (const Case& c : cases) {
    std::string p = dir.write(c.name, c.bytes);
    VolumeReadResult r = readVolume(p);
    ASSERT_FALSE(r) << c.name;
    EXPECT_NE(errorOf(r).find(c.error), std::string::npos) << c.name << ": " << errorOf(r);
    EXPECT_EQ(errorOf(r).rfind(p, 0), 0u) << "the error names the file: " << errorOf(r);
  }
}

TEST(VolumeHostile, CompressedStreamsAreBoundedByTheClaimAndTheData) {
  TempDir dir;
  // A gzip bomb: 16 MiB of zeros in about 16 KiB, under a header claiming 1 GiB. Reading
  // stops where the stream ends; the claim alone allocates nothing.
  std::string zeros(size_t{16} << 20, '\0');
  std::string bomb = gzipped(zeros);
  std::string p = dir.write("bomb.nrrd",
                            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1024 1024 "
                            "1024\nencoding: gzip\n\n" +
                                bomb);
  EXPECT_NE(errorOf(readVolume(p))
                .find("gzip data ends after 16777216 bytes, but dims "
                      "1024x1024x1024 of uint8 need 1073741824"),
            std::string::npos)
      << errorOf(readVolume(p));
  VolumeReadOptions small;
  small.maxBytes = 1 << 20;
  EXPECT_NE(errorOf(readVolume(p, small)).find("more than the limit of 1048576"),
            std::string::npos);

  // A NIfTI .nii.gz cut in half, and one whose stream is corrupt.
  NiftiFields f;
  f.dim[1] = f.dim[2] = f.dim[3] = 64;
  std::vector<int16_t> ramp(64 * 64 * 64);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<int16_t>(i * 7919);
  std::string whole = gzipped(niftiHeader(f) + bytesOf(ramp));
  p = dir.write("cut.nii.gz", whole.substr(0, whole.size() / 2));
  EXPECT_NE(errorOf(readVolume(p)).find("gzip data ends after"), std::string::npos)
      << errorOf(readVolume(p));
  std::string corrupt = whole;
  for (size_t i = 400; i < 600; ++i) corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5a);
  p = dir.write("corrupt.nii.gz", corrupt);
  EXPECT_NE(errorOf(readVolume(p)).find("corrupt compressed data"), std::string::npos)
      << errorOf(readVolume(p));
  p = dir.write("whole.nii.gz", whole);
  VolumeReadResult ok = readVolume(p);
  ASSERT_TRUE(ok) << errorOf(ok);
  EXPECT_EQ(ok.volume->value(5, 6, 7), static_cast<int16_t>((5 + 6 * 64 + 7 * 64 * 64) * 7919));
}

TEST(VolumeHostile, NiftiHeadersOutOfRange) {
  NiftiFields f;
  std::string data(48, '\0');
  struct Case {
    std::function<void(NiftiFields&)> change;
    std::string error;
  };
  const std::vector<Case> cases = {
      {[](NiftiFields& h) { h.dim[2] = -5; }, "dim[2] is -5"},
      {[](NiftiFields& h) { h.dim[0] = 9; }, "dim[0] is 9"},
      {[](NiftiFields& h) { h.pixdim[3] = std::nanf(""); }, "pixdim[3] is nan"},
      {[](NiftiFields& h) { h.bitpix = 8; }, "bitpix 8 disagrees with datatype 4"},
      {[](NiftiFields& h) { h.voxOffset = 100; }, "lies inside the 348-byte header"},
      {[](NiftiFields& h) { h.voxOffset = 1000; },
       "ends at byte 400, before its data at byte 1000"},
      {[](NiftiFields& h) { h.dim[3] = 400; },
       "holds 48 data bytes after byte 352, but dims 2x3x400 of int16 need 4800"},
      {[](NiftiFields& h) { h.datatype = 32, h.bitpix = 64; },
       "unsupported datatype 32 (complex64)"},
  };
  for (const Case& c : cases) {
    NiftiFields h = f;
    c.change(h);
    std::string file = niftiHeader(h) + data;
    VolumeReadResult r = readVolumeFromMemory(span(file), "x.nii");
    EXPECT_NE(errorOf(r).find(c.error), std::string::npos) << c.error << " / " << errorOf(r);
  }
}

// --- The cache ------------------------------------------------------------------------------

TEST(VolumeCache, ReadsAPathOnceAndEvictsWhatNoOneHolds) {
  TempDir dir;
  std::string a = dir.write("a_4x4x4_uint8.raw", std::string(64, 'a'));
  std::string b = dir.write("b_4x4x4_uint16.raw", std::string(128, 'b'));
  VolumeCache cache(150);
  VolumeReadResult first = cache.get(a);
  // The same file by another spelling of its path.
  VolumeReadResult second = cache.get((dir.path() / "sub" / ".." / "a_4x4x4_uint8.raw").string());
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first.volume, second.volume);
  EXPECT_EQ(cache.readCount(), 1u);
  EXPECT_FALSE(cache.get(dir.path().string() + "/missing_1x1x1_uint8.raw"));
  EXPECT_EQ(cache.readCount(), 2u);  // failures are read again next time
  EXPECT_EQ(cache.size(), 1u);

  // Over budget, but a is still held: both stay.
  VolumeReadResult bRead = cache.get(b);
  ASSERT_TRUE(bRead);
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.bytesHeld(), 192u);
  // Once a is released, the next insertion evicts it (least recently used, unheld).
  first = {};
  second = {};
  bRead = {};
  VolumeReadResult raw = cache.getRaw(b, {8, 4, 4}, VoxelType::uint8);
  ASSERT_TRUE(raw) << errorOf(raw);
  EXPECT_EQ(cache.readCount(), 4u);
  EXPECT_LE(cache.bytesHeld(), 150u);
  EXPECT_EQ(cache.size(), 1u);
  cache.get(b);
  EXPECT_EQ(cache.readCount(), 5u);  // b was evicted too, so it is read again
}

}  // namespace
}  // namespace volscene
