// Text with a system font: layout against the font's own advance widths and metrics,
// justification as VRML97 §6.20 places it, glyphs filled with their holes.

#include "runtime/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include <gtest/gtest.h>

#include "render/world.h"

namespace volscene {
namespace {

struct Box {
  glm::vec2 lo{1e30f}, hi{-1e30f};
};

Box bounds(const Mesh& mesh) {
  Box box;
  for (const glm::vec3& p : mesh.positions) {
    box.lo = glm::min(box.lo, glm::vec2(p));
    box.hi = glm::max(box.hi, glm::vec2(p));
  }
  return box;
}

/// The font's own figures, read with FreeType in font units.
struct FontFigures {
  double unitsPerEm = 0, ascender = 0, descender = 0;
  double advance(const std::string& text) const {
    double sum = 0;
    for (char c : text) {
      EXPECT_EQ(FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_NO_SCALE), 0);
      sum += static_cast<double>(face->glyph->advance.x);
    }
    return sum;
  }
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  explicit FontFigures(const std::string& file) {
    EXPECT_EQ(FT_Init_FreeType(&library), 0);
    EXPECT_EQ(FT_New_Face(library, file.c_str(), 0, &face), 0);
    unitsPerEm = face->units_per_EM;
    ascender = face->ascender;
    descender = face->descender;
  }
  ~FontFigures() {
    FT_Done_Face(face);
    FT_Done_FreeType(library);
  }
};

TextDesc sans(std::vector<std::string> strings, float size = 2.0f) {
  TextDesc text;
  text.string = std::move(strings);
  text.fontStyle.family = {"SANS"};
  text.fontStyle.size = size;
  return text;
}

Box layout(TextDesc text, std::vector<std::string> justify) {
  text.fontStyle.justify = std::move(justify);
  TessellationResult result = tessellate(text);
  EXPECT_TRUE(result.warnings.empty());
  EXPECT_FALSE(result.mesh.indices.empty());
  return bounds(result.mesh);
}

TEST(Text, FontsComeFromTheSystemByFamilyAndStyle) {
  std::string serif = findFontFile({"SERIF"}, "PLAIN"), sansBold = findFontFile({"SANS"}, "BOLD");
  std::string mono = findFontFile({"TYPEWRITER"}, "ITALIC");
  EXPECT_FALSE(serif.empty());
  EXPECT_NE(serif, sansBold);
  EXPECT_NE(sansBold, mono);
  EXPECT_NE(serif, findFontFile({"SERIF"}, "BOLDITALIC"));
}

TEST(Text, MajorJustificationMovesTheStringByItsAdvanceWidth) {
  TextDesc text = sans({"Hello"});
  FontFigures font(findFontFile({"SANS"}, "PLAIN"));
  const double width = font.advance("Hello") * 2.0 / font.unitsPerEm;
  Box begin = layout(text, {"BEGIN"}), middle = layout(text, {"MIDDLE"}),
      end = layout(text, {"END"}), first = layout(text, {"FIRST"});
  EXPECT_NEAR(begin.lo.x - end.lo.x, width, 1e-4);
  EXPECT_NEAR(begin.hi.x - end.hi.x, width, 1e-4);
  EXPECT_NEAR(begin.lo.x - middle.lo.x, width / 2.0, 1e-4);
  EXPECT_EQ(first.lo.x, begin.lo.x);
  // The string starts at the origin: only the first glyph's side bearing lies before it.
  EXPECT_GE(begin.lo.x, 0.0f);
  EXPECT_LT(begin.lo.x, 0.3f);
  EXPECT_LE(begin.hi.x, width);
  EXPECT_GT(begin.hi.x, width - 0.3);

  // Right to left, BEGIN ends the string at the origin.
  text.fontStyle.leftToRight = false;
  Box rtl = layout(text, {"BEGIN"});
  EXPECT_LE(rtl.hi.x, 0.0f);
  EXPECT_GE(rtl.lo.x, -width - 1e-4);
  EXPECT_LT(rtl.lo.x, -width + 0.3);
}

TEST(Text, MinorJustificationUsesTheFontsAscenderAndDescender) {
  TextDesc text = sans({"Hello", "there"});
  text.fontStyle.spacing = 1.5f;
  FontFigures font(findFontFile({"SANS"}, "PLAIN"));
  const double scale = 2.0 / font.unitsPerEm, step = 2.0 * 1.5;
  Box first = layout(text, {"BEGIN", "FIRST"}), begin = layout(text, {"BEGIN", "BEGIN"});
  Box end = layout(text, {"BEGIN", "END"}), middle = layout(text, {"BEGIN", "MIDDLE"});
  // FIRST: first baseline at y = 0, so "H" rises from 0 and "there" hangs one step lower.
  EXPECT_NEAR(first.hi.y, font.ascender * scale, 0.6);
  EXPECT_NEAR(first.lo.y, -step, 0.05);  // "there" has no descender
  EXPECT_NEAR(first.lo.y - begin.lo.y, font.ascender * scale, 1e-4);
  EXPECT_NEAR(end.lo.y - first.lo.y, step - font.descender * scale, 1e-4);
  double top = font.ascender * scale, bottom = -step + font.descender * scale;
  EXPECT_NEAR(first.lo.y - middle.lo.y, 0.5 * (top + bottom), 1e-4);
}

TEST(Text, SpacingLengthAndMaxExtent) {
  TextDesc one = sans({"H"}), two = sans({"H", "H"});
  two.fontStyle.spacing = 1.25f;
  EXPECT_NEAR(layout(one, {}).lo.y - layout(two, {}).lo.y, 2.0 * 1.25, 1e-4);

  TextDesc text = sans({"Hello"});
  FontFigures font(findFontFile({"SANS"}, "PLAIN"));
  const double width = font.advance("Hello") * 2.0 / font.unitsPerEm;
  text.length = {10.0f};
  EXPECT_NEAR(layout(text, {"BEGIN"}).lo.x - layout(text, {"END"}).lo.x, 10.0, 1e-4);
  text.length.clear();
  text.maxExtent = static_cast<float>(width / 2.0);
  EXPECT_NEAR(layout(text, {"BEGIN"}).lo.x - layout(text, {"END"}).lo.x, width / 2.0, 1e-4);
  text.maxExtent = static_cast<float>(width * 2.0);  // longer than the text: no effect
  EXPECT_NEAR(layout(text, {"BEGIN"}).lo.x - layout(text, {"END"}).lo.x, width, 1e-4);
}

TEST(Text, VerticalTextStacksGlyphsDownOneEmEach) {
  TextDesc text = sans({"HHH"});
  text.fontStyle.horizontal = false;
  Box begin = layout(text, {"BEGIN"}), end = layout(text, {"END"});
  // Three em cells of size 2 from y = 0 down; END ends them at the origin.
  EXPECT_LE(begin.hi.y, 0.0f);
  EXPECT_GT(begin.lo.y, -6.0f);
  EXPECT_NEAR(end.lo.y - begin.lo.y, 6.0, 1e-4);
}

TEST(Text, AMissingFontIsAWarningNotACrash) {
  TessellationResult result = tessellateText(sans({"Hello"}), "/nonexistent/font.ttf");
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_NE(result.warnings[0].find("/nonexistent/font.ttf"), std::string::npos);
  EXPECT_TRUE(result.mesh.indices.empty());
}

TEST(Text, HugeStringsAreCutWithAWarning) {
  TessellationResult result = tessellate(sans({std::string(70000, 'i')}));
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_EQ(result.warnings[0], "more than 65536 characters; the rest is not drawn");
  EXPECT_FALSE(result.mesh.indices.empty());
}

TEST(Text, RenderedGlyphKeepsItsHole) {
  // "O" centred on the view axis: the counter (hole) shows the background, the ring the text.
  auto world = World::parse(R"(#VRML V2.0 utf8
NavigationInfo { headlight FALSE }
Viewpoint { position 0 0 10 fieldOfView 0.5 }
Shape { appearance Appearance { material Material { emissiveColor 1 1 1 diffuseColor 0 0 0 } }
  geometry Text { string "O" fontStyle FontStyle { family "SANS" size 4 justify ["MIDDLE" "MIDDLE"] } } }
)",
                            "text.wrl");
  ASSERT_TRUE(world && world->ok()) << world->diagnostics().str();
  RenderList list = world->renderList({});
  ASSERT_EQ(list.surfaces.size(), 1u);
  Box box = bounds(*list.surfaces[0].mesh);
  RenderSettings settings;
  settings.width = settings.height = 101;
  settings.method = RenderMethod::reference;
  RenderResult result = world->render(settings);
  ASSERT_EQ(result.error, "");
  // Pixel of a world point on the z = 0 plane: 101 pixels span 2·10·tan(0.25) units.
  const float pixel = 2.0f * 10.0f * std::tan(0.25f) / 101.0f;
  auto at = [&](glm::vec2 p) {
    return result.image
        .at(static_cast<int>(50.5f + p.x / pixel), static_cast<int>(50.5f - p.y / pixel))
        .r;
  };
  glm::vec2 centre = 0.5f * (box.lo + box.hi);
  EXPECT_LT(at(centre), 0.01f);
  // The ring at the left and right, halfway up, a few per cent of its width inside.
  float inset = 0.04f * (box.hi.x - box.lo.x);
  EXPECT_GT(at({box.lo.x + inset, centre.y}), 0.99f);
  EXPECT_GT(at({box.hi.x - inset, centre.y}), 0.99f);
  EXPECT_LT(at({box.lo.x - inset, centre.y}), 0.01f);
}

}  // namespace
}  // namespace volscene
