// DICOM through GDCM: the corpus series and objects, series written here with shuffled
// files, an oblique orientation and missing slices, and corrupt objects.

#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "runtime/volume_io.h"
#include "tests/dicom_writer.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;
using testing::DicomSlice;
using testing::writeDicomSlice;

const std::string volumesDir = std::string(VOLSCENE_CORPUS_DIR) + "/volumes/";
const std::string pydicomDir = volumesDir + "debian-python3-pydicom/test_files/";

std::string errorOf(const VolumeReadResult& r) {
  return r.error ? r.error->str() : "";
}

#define SKIP_WITHOUT(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "corpus file absent: " << (path)

bool sameValues(const VolumeData& a, const VolumeData& b) {
  if (a.dims != b.dims) return false;
  for (int k = 0; k < a.dims.z; ++k)
    for (int j = 0; j < a.dims.y; ++j)
      for (int i = 0; i < a.dims.x; ++i)
        if (a.value(i, j, k) != b.value(i, j, k)) return false;
  return true;
}

// The oblique frame of the written series: rotated 30 degrees about z, tilted 20 about x.
constexpr double kPi = 3.14159265358979323846;
const glm::dvec3 rowDir(std::cos(kPi / 6), std::sin(kPi / 6), 0.0);
const glm::dvec3 colDir(-std::sin(kPi / 6) * std::cos(kPi / 9),
                        std::cos(kPi / 6) * std::cos(kPi / 9), std::sin(kPi / 9));
const glm::dvec3 normalDir = glm::cross(rowDir, colDir);
const glm::dvec3 firstPosition(-120.0, 35.5, 80.25);
constexpr double sliceStep = 2.5;

DicomSlice obliqueSlice(int k, double along) {
  DicomSlice s;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) s.stored.push_back(static_cast<int16_t>(100 * k + 10 * j + i));
  s.position = firstPosition + normalDir * along;
  s.orientation = {rowDir.x, rowDir.y, rowDir.z, colDir.x, colDir.y, colDir.z};
  s.pixelSpacing = {0.75, 0.5};
  s.slope = 2.0;
  s.intercept = -1000.0;
  return s;
}

// Writes slices k in `present` of a 5-slice oblique series into `dir`, file names and
// InstanceNumbers shuffled against the slice order.
void writeSeries(const fs::path& dir, const std::vector<int>& present) {
  fs::create_directories(dir);
  const std::vector<std::string> names = {"c.dcm", "a.dcm", "e.dcm", "b.dcm", "d.dcm"};
  const std::vector<int> instances = {4, 2, 5, 1, 3};
  for (int k : present) {
    DicomSlice s = obliqueSlice(k, sliceStep * k);
    s.instanceNumber = instances[size_t(k)];
    ASSERT_TRUE(writeDicomSlice((dir / names[size_t(k)]).string(), s));
  }
}

TEST(VolumeDicom, WrittenSeriesIsOrderedByPositionNotNameOrInstance) {
  TestDir dir;
  writeSeries(dir.path() / "ct", {0, 1, 2, 3, 4});
  VolumeReadResult r = readVolume((dir.path() / "ct").string() + "/");
  ASSERT_TRUE(r) << errorOf(r);
  const VolumeData& v = *r.volume;
  EXPECT_EQ(v.format, "DICOM");
  EXPECT_EQ(v.dims, glm::ivec3(4, 3, 5));
  EXPECT_EQ(v.type, VoxelType::int16);  // 2 * (0..423) - 1000 fits
  EXPECT_TRUE(r.warnings.empty());
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i)
        ASSERT_EQ(v.value(i, j, k), 2.0 * (100 * k + 10 * j + i) - 1000.0) << i << j << k;
  // Columns: the row direction times the column spacing, the column direction times the row
  // spacing, the normal times the spacing of the positions; origin at the first position.
  const glm::dvec3 expected[4] = {rowDir * 0.5, colDir * 0.75, normalDir * sliceStep,
                                  firstPosition};
  for (int c = 0; c < 4; ++c)
    for (int r2 = 0; r2 < 3; ++r2)
      EXPECT_NEAR(v.indexToPhysical[c][r2], expected[c][r2], 1e-4) << c << " " << r2;
  EXPECT_NEAR(v.spacing.z, sliceStep, 1e-6);
  EXPECT_EQ(v.valueRange, glm::dvec2(-1000.0, 2.0 * 423 - 1000.0));
}

TEST(VolumeDicom, MissingSliceIsInterpolatedWithAWarningNamingIt) {
  TestDir dir;
  writeSeries(dir.path() / "ct", {0, 1, 3, 4});
  VolumeReadResult r = readVolume((dir.path() / "ct").string());
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->dims, glm::ivec3(4, 3, 5));
  ASSERT_EQ(r.warnings.size(), 1u);
  const std::string w = r.warnings.front().str();
  EXPECT_NE(w.find("1 slice missing between"), std::string::npos) << w;
  EXPECT_NE(w.find("a.dcm and "), std::string::npos) << w;  // slice 1, then slice 3 (b.dcm)
  EXPECT_NE(w.find("b.dcm (gap 5.000000 mm, spacing 2.500000 mm)"), std::string::npos) << w;
  // The ramp is linear along k, so the interpolated slice is exact.
  EXPECT_EQ(r.volume->value(3, 2, 2), 2.0 * (200 + 20 + 3) - 1000.0);
  EXPECT_NEAR(r.volume->spacing.z, sliceStep, 1e-6);
}

TEST(VolumeDicom, IrregularGapsMixedOrientationsAndSizesAreRefused) {
  TestDir dir;
  {
    fs::create_directories(dir.path() / "gap");
    for (int k = 0; k < 4; ++k)
      ASSERT_TRUE(writeDicomSlice((dir.path() / "gap" / (std::to_string(k) + ".dcm")).string(),
                                  obliqueSlice(k, k < 3 ? sliceStep * k : 6.1)));
    VolumeReadResult r = readVolume((dir.path() / "gap").string());
    ASSERT_FALSE(r);
    EXPECT_NE(errorOf(r).find("3.dcm: error: irregular slice gap of 1.100000 mm after"),
              std::string::npos)
        << errorOf(r);
    EXPECT_NE(errorOf(r).find("spacing is 2.500000 mm"), std::string::npos) << errorOf(r);
  }
  {
    writeSeries(dir.path() / "turned", {0, 1, 2});
    DicomSlice s = obliqueSlice(3, sliceStep * 3);
    s.orientation = {1, 0, 0, 0, 1, 0};
    ASSERT_TRUE(writeDicomSlice((dir.path() / "turned" / "x.dcm").string(), s));
    VolumeReadResult r = readVolume((dir.path() / "turned").string());
    ASSERT_FALSE(r);
    EXPECT_NE(errorOf(r).find("ImageOrientationPatient 1\\0\\0\\0\\1\\0 differs from"),
              std::string::npos)
        << errorOf(r);
  }
  {
    writeSeries(dir.path() / "sizes", {0, 1, 2});
    DicomSlice s = obliqueSlice(3, sliceStep * 3);
    s.columns = 2;
    s.stored.resize(6);
    ASSERT_TRUE(writeDicomSlice((dir.path() / "sizes" / "x.dcm").string(), s));
    VolumeReadResult r = readVolume((dir.path() / "sizes").string());
    ASSERT_FALSE(r);
    EXPECT_NE(errorOf(r).find("Rows x Columns"), std::string::npos) << errorOf(r);
    EXPECT_NE(errorOf(r).find("of the same series"), std::string::npos) << errorOf(r);
  }
}

TEST(VolumeDicom, SeveralSeriesAreNamedAndOnePickedByUid) {
  TestDir dir;
  writeSeries(dir.path() / "two", {0, 1, 2});
  DicomSlice other = obliqueSlice(0, 0.0);
  other.seriesUid = "1.2.3.4.5";
  ASSERT_TRUE(writeDicomSlice((dir.path() / "two" / "other.dcm").string(), other));
  VolumeReadResult r = readVolume((dir.path() / "two").string());
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("holds 2 series"), std::string::npos) << errorOf(r);
  EXPECT_NE(errorOf(r).find("1.2.3.4.5 (1 files)"), std::string::npos) << errorOf(r);
  VolumeReadResult picked = readVolume((dir.path() / "two" / "#1.2.3.4.5").string());
  ASSERT_TRUE(picked) << errorOf(picked);
  EXPECT_EQ(picked.volume->dims, glm::ivec3(4, 3, 1));
  VolumeReadResult series =
      readVolume((dir.path() / "two" / "#1.2.826.0.1.3680043.2.1125.1").string());
  ASSERT_TRUE(series) << errorOf(series);
  EXPECT_EQ(series.volume->dims, glm::ivec3(4, 3, 3));
}

// Rewrites one element of a DICOM file through GDCM.
void rewrite(const std::string& path, const gdcm::DataElement& element) {
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  ASSERT_TRUE(reader.Read());
  reader.GetFile().GetDataSet().Replace(element);
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write());
}

TEST(VolumeDicom, CorruptObjectsGiveLocatedErrorsWithoutHugeAllocations) {
  TestDir dir;
  DicomSlice s = obliqueSlice(0, 0.0);
  s.columns = 64;
  s.rows = 64;
  s.stored.assign(64 * 64, 7);
  const std::string truncated = (dir.path() / "truncated.dcm").string();
  ASSERT_TRUE(writeDicomSlice(truncated, s));
  fs::resize_file(truncated, fs::file_size(truncated) - 3000);
  VolumeReadResult r = readVolume(truncated);
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("truncated.dcm: error:"), std::string::npos) << errorOf(r);

  const std::string rows = (dir.path() / "rows.dcm").string();
  ASSERT_TRUE(writeDicomSlice(rows, s));
  gdcm::Attribute<0x0028, 0x0010> bigRows{60000};
  rewrite(rows, bigRows.GetAsDataElement());
  r = readVolume(rows);
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("rows.dcm: error:"), std::string::npos) << errorOf(r);
  EXPECT_NE(errorOf(r).find("8192 bytes"), std::string::npos) << errorOf(r);  // what is there

  const std::string frames = (dir.path() / "frames.dcm").string();
  ASSERT_TRUE(writeDicomSlice(frames, s));
  gdcm::Attribute<0x0028, 0x0008> manyFrames{1000000000};
  rewrite(frames, manyFrames.GetAsDataElement());
  VolumeReadOptions options;
  options.maxBytes = uint64_t{1} << 30;
  r = readVolume(frames, options);
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("frames.dcm: error:"), std::string::npos) << errorOf(r);
  // Refused for the bytes present, before the budget is even asked.
  EXPECT_NE(errorOf(r).find("64 x 64 x 1000000000 of 2 bytes need 8192000000000"),
            std::string::npos)
      << errorOf(r);
  // A budget below one frame refuses a file whose pixel data is all there.
  options.maxBytes = 4096;
  const std::string plain = (dir.path() / "plain.dcm").string();
  ASSERT_TRUE(writeDicomSlice(plain, s));
  r = readVolume(plain, options);
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("exceed the volume budget of 4096 bytes"), std::string::npos)
      << errorOf(r);
}

TEST(VolumeDicom, NonImageObjectsAreRefused) {
  SKIP_WITHOUT(pydicomDir + "rtstruct.dcm");
  VolumeReadResult r = readVolume(pydicomDir + "rtstruct.dcm");
  ASSERT_FALSE(r);
  EXPECT_NE(errorOf(r).find("is not an image: rtstruct.dcm (RT Structure Set Storage)"),
            std::string::npos)
      << errorOf(r);
}

// What GDCM itself says about one file's image, for checking our reading of it.
struct HeaderFacts {
  glm::uvec3 dims;
  glm::dvec3 origin, spacing;
  double slope, intercept;
};

HeaderFacts gdcmFacts(const std::string& path) {
  gdcm::ImageReader reader;
  reader.SetFileName(path.c_str());
  EXPECT_TRUE(reader.Read()) << path;
  const gdcm::Image& img = reader.GetImage();
  HeaderFacts f;
  f.dims = {img.GetDimension(0), img.GetDimension(1),
            img.GetNumberOfDimensions() > 2 ? img.GetDimension(2) : 1u};
  for (unsigned i = 0; i < 3; ++i) {
    f.origin[i] = img.GetOrigin(i);
    f.spacing[i] = img.GetSpacing(i);
  }
  f.slope = img.GetSlope();
  f.intercept = img.GetIntercept();
  return f;
}

TEST(VolumeDicom, CorpusSeriesFoldersReadInPositionOrder) {
  for (const std::string& folder :
       {volumesDir + "github-pyvista-vtk-data/Data/DICOM_Stack/data",
        volumesDir + "github-niivue/packages/niivue/tests/images/dicom"}) {
    SCOPED_TRACE(folder);
    if (!fs::exists(folder)) GTEST_SKIP() << "corpus folder absent: " << folder;
    std::vector<HeaderFacts> facts;
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ".dcm") facts.push_back(gdcmFacts(e.path().string()));
    VolumeReadResult r = readVolume(folder);
    ASSERT_TRUE(r) << errorOf(r);
    const VolumeData& v = *r.volume;
    EXPECT_EQ(v.dims, glm::ivec3(int(facts[0].dims.x), int(facts[0].dims.y), int(facts.size())));
    EXPECT_NEAR(v.spacing.x, facts[0].spacing.x, 1e-6);
    EXPECT_NEAR(v.spacing.y, facts[0].spacing.y, 1e-6);
    // The origin is the position of the slice lowest along the normal; the slice axis spans
    // from it to the highest.
    glm::dvec3 normal = glm::normalize(glm::dvec3(v.indexToPhysical[2]));
    auto along = [&](const HeaderFacts& f) { return glm::dot(f.origin, normal); };
    auto [lo, hi] = std::minmax_element(facts.begin(), facts.end(),
                                        [&](auto& a, auto& b) { return along(a) < along(b); });
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v.indexToPhysical[3][i], lo->origin[i], 1e-4);
    EXPECT_NEAR(v.spacing.z, glm::length(hi->origin - lo->origin) / double(facts.size() - 1), 1e-4);
    EXPECT_GT(v.valueRange.y, v.valueRange.x);
  }
}

TEST(VolumeDicom, EnhancedMultiFrameReadsEveryFrame) {
  const std::string path = volumesDir + "github-niivue/packages/niivue/tests/images/enh.dcm";
  SKIP_WITHOUT(path);
  HeaderFacts f = gdcmFacts(path);
  VolumeReadResult r = readVolume(path);
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_GT(f.dims.z, 1u);
  EXPECT_EQ(r.volume->dims, glm::ivec3(f.dims));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.volume->spacing[i], f.spacing[i], 1e-6);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.volume->indexToPhysical[3][i], f.origin[i], 1e-4);
}

TEST(VolumeDicom, CompressedTransferSyntaxesMatchTheirUncompressedSiblings) {
  SKIP_WITHOUT(pydicomDir + "MR_small.dcm");
  const std::vector<std::pair<std::string, std::vector<std::string>>> siblings = {
      {"MR_small.dcm",
       {"MR_small_RLE.dcm", "MR_small_jpeg_ls_lossless.dcm", "MR_small_jp2klossless.dcm",
        "MR_small_bigendian.dcm", "MR_small_implicit.dcm", "MR_small_expb.dcm"}},
      {"rtdose.dcm", {"rtdose_rle.dcm"}},
  };
  for (const auto& [plain, others] : siblings) {
    VolumeReadResult base = readVolume(pydicomDir + plain);
    ASSERT_TRUE(base) << errorOf(base);
    HeaderFacts f = gdcmFacts(pydicomDir + plain);
    EXPECT_EQ(base.volume->dims, glm::ivec3(f.dims)) << plain;
    for (const std::string& other : others) {
      SCOPED_TRACE(other);
      VolumeReadResult r = readVolume(pydicomDir + other);
      ASSERT_TRUE(r) << errorOf(r);
      EXPECT_TRUE(sameValues(*base.volume, *r.volume));
    }
  }
  // Lossy or lone encodings: they decode to their header's dims.
  for (const char* lone : {"JPEG2000.dcm", "JPGExtended.dcm", "JPEG-lossy.dcm", "693_J2KI.dcm",
                           "CT_small.dcm", "image_dfl.dcm"}) {
    SCOPED_TRACE(lone);
    VolumeReadResult r = readVolume(pydicomDir + lone);
    ASSERT_TRUE(r) << errorOf(r);
    EXPECT_EQ(r.volume->dims, glm::ivec3(gdcmFacts(pydicomDir + lone).dims));
    EXPECT_GT(r.volume->valueRange.y, r.volume->valueRange.x);
  }
}

TEST(VolumeDicom, Dicom3toolsMrMatchesItsHeader) {
  const std::string path = volumesDir + "debian-dicom3tools/0051.dcm";
  SKIP_WITHOUT(path);
  HeaderFacts f = gdcmFacts(path);
  VolumeReadResult r = readVolume(path);
  ASSERT_TRUE(r) << errorOf(r);
  EXPECT_EQ(r.volume->dims, glm::ivec3(f.dims));
  EXPECT_NEAR(r.volume->spacing.x, f.spacing.x, 1e-6);
  EXPECT_NEAR(r.volume->spacing.y, f.spacing.y, 1e-6);
}

// dcm_qa_12bit: Siemens mosaics of 12-bit stored values with garbage in the high bits;
// dcm2niix's NIfTI holds each tile as a slice.
TEST(VolumeDicom, TwelveBitMosaicsMatchTheReferenceNifti) {
  const std::string dir = volumesDir + "github-dcm_qa_12bit/";
  SKIP_WITHOUT(dir + "In/12bitUnsigned.dcm");
  for (const auto& [dicom, nifti] : {std::pair<std::string, std::string>{"12bitUnsigned", "2"},
                                     {"12bitUnsigned_0x0F0F", "3"},
                                     {"12bitSigned_0x0F0F", "4"}}) {
    SCOPED_TRACE(dicom);
    VolumeReadResult mosaic = readVolume(dir + "In/" + dicom + ".dcm");
    VolumeReadResult ref = readVolume(dir + "Ref/" + nifti + ".nii");
    ASSERT_TRUE(mosaic && ref) << errorOf(mosaic) << errorOf(ref);
    const VolumeData& m = *mosaic.volume;
    const VolumeData& n = *ref.volume;
    ASSERT_EQ(m.dims.x % n.dims.x, 0);
    const int tiles = m.dims.x / n.dims.x;
    ASSERT_LE(n.dims.z, tiles * (m.dims.y / n.dims.y));
    // dcm2niix may flip rows; one of the two readings must match every voxel.
    for (bool flip : {false, true}) {
      bool same = true;
      for (int z = 0; z < n.dims.z && same; ++z)
        for (int y = 0; y < n.dims.y && same; ++y)
          for (int x = 0; x < n.dims.x && same; ++x) {
            int my = (z / tiles) * n.dims.y + (flip ? n.dims.y - 1 - y : y);
            same = m.value((z % tiles) * n.dims.x + x, my, 0) == n.value(x, y, z);
          }
      if (same) SUCCEED() << "flip " << flip;
      if (same) break;
      ASSERT_FALSE(flip) << "neither row order matches the reference NIfTI";
    }
    EXPECT_GE(m.valueRange.x, dicom.find("Signed") != std::string::npos ? -2048.0 : 0.0);
    EXPECT_LE(m.valueRange.y, 4095.0);
  }
}

TEST(VolumeDicom, DicomdirNamesItsSeries) {
  const std::string path = pydicomDir + "dicomdirtests/DICOMDIR";
  SKIP_WITHOUT(path);
  VolumeReadResult r = readVolume(path);
  ASSERT_FALSE(r);  // it indexes several series
  EXPECT_NE(errorOf(r).find("DICOMDIR: error: holds"), std::string::npos) << errorOf(r);
  EXPECT_NE(errorOf(r).find("series; pick one with url"), std::string::npos) << errorOf(r);
}

}  // namespace
}  // namespace volscene
