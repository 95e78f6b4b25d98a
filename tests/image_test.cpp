#include "render/image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace volscene {
namespace {

std::string tempPath(const std::string& name) {
  return testing::TempDir() + "volscene_" + name;
}

RgbaImage gradientImage() {
  RgbaImage image(7, 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      image.at(x, y) =
          glm::vec4(0.013f * static_cast<float>(x * 11 + y), 0.5f / static_cast<float>(x + 1),
                    1.0f - 0.1f * static_cast<float>(y), 0.25f + 0.1f * static_cast<float>(x));
  // Out of range values are clamped in 8-bit files.
  image.at(0, 0) = glm::vec4(-0.2f, 1.7f, 0.998f, 1.0f);
  return image;
}

void expectEightBitRoundTrip(const std::string& ext) {
  RgbaImage image = gradientImage();
  std::string path = tempPath("roundtrip." + ext);
  ASSERT_EQ(writeImage(image, path), "");
  ImageReadResult read = readImage(path);
  ASSERT_EQ(read.error, "");
  ASSERT_EQ(read.image.width, image.width);
  ASSERT_EQ(read.image.height, image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 4; ++c) {
        float v = std::clamp(image.at(x, y)[c], 0.0f, 1.0f);
        float stored = std::round(255.0f * v);
        EXPECT_FLOAT_EQ(read.image.at(x, y)[c] * 255.0f, stored)
            << ext << " " << x << "," << y << " c" << c;
      }
}

TEST(ReferenceImageIO, PngStoresRoundedBytesWithoutGamma) {
  expectEightBitRoundTrip("png");
}

TEST(ReferenceImageIO, TiffStoresRoundedBytesWithoutGamma) {
  expectEightBitRoundTrip("tif");
}

TEST(ReferenceImageIO, ExrStoresFloats) {
  RgbaImage image = gradientImage();
  std::string path = tempPath("roundtrip.exr");
  ASSERT_EQ(writeImage(image, path), "");
  ImageReadResult read = readImage(path);
  ASSERT_EQ(read.error, "");
  EXPECT_EQ(maxAbsDifference(read.image, image), 0.0f);
}

TEST(ReferenceImageIO, JpegStoresTheColourWithoutAlpha) {
  // A flat colour, which JPEG's blocks keep to within a step of 8 bits.
  RgbaImage image(16, 16, glm::vec4(0.2f, 0.5f, 0.8f, 0.4f));
  std::string path = tempPath("flat.jpg");
  ASSERT_EQ(writeImage(image, path), "");
  ImageReadResult read = readImage(path);
  ASSERT_EQ(read.error, "");
  EXPECT_EQ(read.channels, 3);
  for (const glm::vec4& p : read.image.pixels) {
    EXPECT_NEAR(p.r * 255.0f, std::round(0.2f * 255.0f), 1.5f);
    EXPECT_NEAR(p.g * 255.0f, std::round(0.5f * 255.0f), 1.5f);
    EXPECT_NEAR(p.b * 255.0f, std::round(0.8f * 255.0f), 1.5f);
    EXPECT_EQ(p.a, 1.0f);
  }
}

TEST(ReferenceImageIO, HdrStoresFloatsAboveOne) {
  // Radiance RGBE: a shared exponent, 8 bits of mantissa; values above 1 are kept.
  RgbaImage image(2, 1, glm::vec4(3.0f, 0.5f, 0.125f, 1.0f));
  std::string path = tempPath("float.hdr");
  ASSERT_EQ(writeImage(image, path), "");
  ImageReadResult read = readImage(path);
  ASSERT_EQ(read.error, "");
  EXPECT_NEAR(read.image.at(1, 0).r, 3.0f, 3.0f / 128.0f);
  EXPECT_NEAR(read.image.at(1, 0).g, 0.5f, 3.0f / 128.0f);
}

TEST(ReferenceImageIO, CheckImageOutputRefusesWhatCannotBeWritten) {
  EXPECT_NE(checkImageOutput(testing::TempDir(), ImageContent::colour).find("is a directory"),
            std::string::npos);
  std::string unknown = tempPath("image.nope");
  EXPECT_EQ(checkImageOutput(unknown, ImageContent::colour),
            unknown +
                ": no image format is written with \".nope\" (use .png, .jpg, .tif, .exr "
                "or another extension OpenImageIO writes)");
  EXPECT_NE(checkImageOutput(tempPath("depth.jpg"), ImageContent::depth).find("float format"),
            std::string::npos);
  std::string fine = tempPath("checked.png");
  std::remove(fine.c_str());
  EXPECT_EQ(checkImageOutput(fine, ImageContent::colour), "");
  EXPECT_EQ(checkImageOutput(tempPath("checked.exr"), ImageContent::depth), "");
  EXPECT_FALSE(std::ifstream(fine).good()) << "a check writes nothing";
}

TEST(ReferenceImageIO, DepthWritesOneFloatChannel) {
  DepthImage depth{2, 1, {1.5f, 1e9f}};
  std::string path = tempPath("depth.exr");
  ASSERT_EQ(writeDepthImage(depth, path), "");
  ImageReadResult read = readImage(path);
  ASSERT_EQ(read.error, "");
  EXPECT_EQ(read.image.at(0, 0).r, 1.5f);
  EXPECT_EQ(read.image.at(1, 0).g, 1e9f);
  EXPECT_NE(writeDepthImage(depth, tempPath("depth.png")).find("float format"), std::string::npos);
}

TEST(ReferenceImageIO, ErrorsNameTheFile) {
  RgbaImage image(2, 2);
  std::string bad = tempPath("image.bmpx");
  EXPECT_NE(writeImage(image, bad).find(bad), std::string::npos);
  std::string missing = tempPath("does_not_exist.png");
  ImageReadResult read = readImage(missing);
  EXPECT_NE(read.error.find(missing), std::string::npos);
  EXPECT_TRUE(read.image.empty());
}

TEST(ReferenceImageIO, PsnrOfAKnownError) {
  RgbaImage a(4, 4, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  RgbaImage b = a;
  EXPECT_TRUE(std::isinf(psnr(a, b)));
  // Every RGB value off by 0.1: RMSE 0.1, PSNR 20 dB; alpha does not count.
  for (auto& p : b.pixels) p = glm::vec4(0.6f, 0.4f, 0.6f, 0.0f);
  EXPECT_NEAR(psnr(a, b), 20.0, 1e-4);
  EXPECT_NEAR(maxAbsDifference(a, b), 1.0f, 1e-6f);
  RgbaImage diff = differenceImage(a, b, 2.0f);
  EXPECT_NEAR(diff.at(3, 3).g, 0.2f, 1e-6f);
  EXPECT_EQ(diff.at(3, 3).a, 1.0f);
  EXPECT_TRUE(std::isnan(psnr(a, RgbaImage(3, 4))));
}

}  // namespace
}  // namespace volscene
