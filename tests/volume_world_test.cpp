// Opening a volume file directly: the world built around it renders the volume framed,
// `volscene world`'s file re-reads to the same image, --view-all frames any world, and
// every reader reports its progress.

#include "runtime/volume_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "parser/writer.h"
#include "render/world.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

const std::string volumesDir = std::string(VOLSCENE_CORPUS_DIR) + "/volumes/";

// One file of each format the readers know.
const std::vector<std::string> formatSamples = {
    "github-niivue/packages/niivue/demos/images/FLAIR.nrrd",
    "github-niivue/packages/niivue/demos/images/mha.mha",
    "github-niivue/packages/niivue/demos/images/FLAIR.nii.gz",
    "github-niivue/packages/niivue/demos/images/ras.hdr",
    "debian-mayavi2/heart.vti",
    "debian-mayavi2/heart.vtk",
    "github-pyvista-vtk-data/Data/DICOM_Stack/data/",
    "github-niivue/packages/niivue/tests/images/enh.dcm",
};

// The pixels where something was drawn (brighter than 2 % over the black background), as a
// share of the frame, and the
// share of the frame's width and height their bounding rectangle spans.
struct Coverage {
  double drawn = 0.0;
  double width = 0.0, height = 0.0;
};

Coverage coverageOf(const RgbaImage& image) {
  Coverage c;
  int minX = image.width, maxX = -1, minY = image.height, maxY = -1;
  size_t drawn = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (std::max({image.at(x, y).r, image.at(x, y).g, image.at(x, y).b}) > 0.02f) {
        ++drawn;
        minX = std::min(minX, x);
        maxX = std::max(maxX, x);
        minY = std::min(minY, y);
        maxY = std::max(maxY, y);
      }
  c.drawn = double(drawn) / double(image.width * image.height);
  if (maxX >= 0) {
    c.width = double(maxX - minX + 1) / image.width;
    c.height = double(maxY - minY + 1) / image.height;
  }
  return c;
}

RenderSettings smallFrame() {
  RenderSettings settings;
  settings.width = 64;
  settings.height = 64;
  settings.method = RenderMethod::cpuraycast;
  settings.threads = 1;
  return settings;
}

double largestDifference(const RgbaImage& a, const RgbaImage& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, double(std::abs(a.pixels[i][c] - b.pixels[i][c])));
  return d;
}

TEST(VolumeWorld, EachFormatOpensFramedAndItsWorldFileRendersTheSame) {
  TestDir dir;
  for (const std::string& sample : formatSamples) {
    SCOPED_TRACE(sample);
    const std::string path = volumesDir + sample;
    if (!fs::exists(path)) GTEST_SKIP() << "corpus file absent: " << path;
    ASSERT_TRUE(isVolumePath(path));
    std::unique_ptr<World> world = World::load(path);
    ASSERT_TRUE(world->ok()) << world->diagnostics().str();
    RenderResult direct = world->render(smallFrame());
    ASSERT_TRUE(direct.error.empty()) << direct.error;
    // Something is drawn (the content may fill little of its box: DICOM_Stack's MR).
    EXPECT_GT(coverageOf(direct.image).drawn, 0.005);
    // The Viewpoint holds the box's bounding sphere: with every voxel made opaque, the box
    // spans at least half the frame's larger side and stays inside the frame.
    VolumeReadResult read = readVolume(path);
    ASSERT_TRUE(read) << read.error->str();
    std::string opaque = volumeWorldText(*read.volume, path, "opaque");
    opaque.replace(opaque.find("color [ 0 0 0, 1 1 1 ]"), 22, "color [ 1 1 1, 1 1 1 ]");
    opaque.replace(opaque.find("opacity [ 0 0.5 ]"), 17, "opacity [ 1 1 ]");
    std::unique_ptr<World> box = World::parse(opaque, path + ".wrl");
    ASSERT_TRUE(box->ok()) << box->diagnostics().str();
    Coverage c = coverageOf(box->render(smallFrame()).image);
    EXPECT_GE(std::max(c.width, c.height), 0.5) << c.width << " x " << c.height;
    EXPECT_LT(std::max(c.width, c.height), 1.0) << c.width << " x " << c.height;

    // `volscene world` writes the same world with the url relative to its own folder.
    const std::string out =
        (dir.path() / (fs::path(sample).parent_path().filename().string() + "-" +
                       std::to_string(&sample - formatSamples.data()) + ".wrl"))
            .string();
    VolumeCache cache;
    ParseResult written = openVolumeAsWorld(path, cache, out);
    ASSERT_TRUE(written.ok()) << written.diagnostics.str();
    std::ofstream(out) << writeWorld(*written.scene);
    std::unique_ptr<World> reread = World::load(out);
    ASSERT_TRUE(reread->ok()) << reread->diagnostics().str();
    RenderResult again = reread->render(smallFrame());
    ASSERT_TRUE(again.error.empty()) << again.error;
    EXPECT_EQ(largestDifference(direct.image, again.image), 0.0);
  }
}

TEST(VolumeWorld, RobustRangeIgnoresOutliers) {
  VolumeData v;
  v.dims = {1000, 1, 1};
  v.type = VoxelType::float32;
  std::vector<std::byte> bytes(1000 * sizeof(float));
  for (int i = 0; i < 1000; ++i) {
    float f = i < 5 ? 1e6f : static_cast<float>(i);  // five hot voxels
    std::memcpy(bytes.data() + size_t(i) * sizeof(float), &f, sizeof f);
  }
  v.voxels = makeOwnedVoxels(std::move(bytes));
  v.valueRange = {5.0, 1e6};
  glm::dvec2 range = robustValueRange(v);
  // The 1st percentile of 5, 6 … 999 (and the outliers) is ~14, the 99.5th ~999.
  EXPECT_NEAR(range.x, 14.0, 1.0);
  EXPECT_NEAR(range.y, 999.0, 1.0);
}

TEST(VolumeWorld, ViewAllFramesAWorldWhoseCameraSitsInsideTheVolume) {
  const std::string path = volumesDir + "debian-mayavi2/heart.vti";
  if (!fs::exists(path)) GTEST_SKIP() << "corpus file absent: " << path;
  // The direct open's world without its Viewpoint: the default camera at (0 0 10) sits
  // inside the 32 x 32 x 48 box.
  VolumeReadResult read = readVolume(path);
  ASSERT_TRUE(read) << read.error->str();
  std::string text = volumeWorldText(*read.volume, path, "heart");
  const size_t from = text.find("DEF Front Viewpoint");
  ASSERT_NE(from, std::string::npos);
  text.erase(from, text.find("}\n", from) + 2 - from);
  std::unique_ptr<World> inside = World::parse(text, "inside.wrl");
  ASSERT_TRUE(inside->ok()) << inside->diagnostics().str();
  RenderResult unframed = inside->render(smallFrame());
  RenderSettings settings = smallFrame();
  settings.viewAll = true;
  RenderResult framed = inside->render(settings);
  ASSERT_TRUE(framed.error.empty()) << framed.error;
  Coverage c = coverageOf(framed.image);
  EXPECT_GE(std::max(c.width, c.height), 0.3);
  EXPECT_LT(std::max(c.width, c.height), 1.0);
  EXPECT_GT(largestDifference(unframed.image, framed.image), 0.1);
  // For an axis-aligned box the bounds' sphere is the box's, so --view-all sees what the
  // direct open's Viewpoint sees.
  RenderResult direct = World::load(path)->render(smallFrame());
  EXPECT_LT(largestDifference(direct.image, framed.image), 1e-3);
}

TEST(VolumeWorld, EveryReaderReportsRisingProgressEndingAtOne) {
  for (const std::string& sample :
       {formatSamples[0], formatSamples[1], formatSamples[2], formatSamples[4], formatSamples[5],
        formatSamples[6], std::string("github-niivue/packages/niivue/demos/images/ras.hdr")}) {
    SCOPED_TRACE(sample);
    const std::string path = volumesDir + sample;
    if (!fs::exists(path)) GTEST_SKIP() << "corpus file absent: " << path;
    std::vector<double> seen;
    VolumeReadOptions options;
    options.progress = [&](double share) { seen.push_back(share); };
    VolumeReadResult r = readVolume(path, options);
    ASSERT_TRUE(r) << (r.error ? r.error->str() : "");
    ASSERT_FALSE(seen.empty());
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_EQ(seen.back(), 1.0);
    EXPECT_GE(seen.front(), 0.0);
    EXPECT_LE(seen.size(), 1100u);
  }
}

}  // namespace
}  // namespace volscene
