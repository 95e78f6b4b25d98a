#include "runtime/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_OUTLINE_H
#include <fontconfig/fontconfig.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

namespace volscene {

namespace {

// A world file's strings can be megabytes long: past this many glyphs the text is cut.
constexpr size_t kMaxGlyphs = 1 << 16;

// FreeType faces by file, shared by every Text; FreeType objects are not thread-safe, so
// every use holds the mutex.
struct FontLibrary {
  std::mutex mutex;
  FT_Library library = nullptr;
  std::map<std::string, FT_Face> faces;

  FontLibrary() {
    if (FT_Init_FreeType(&library) != 0) library = nullptr;
  }
  ~FontLibrary() {
    for (auto& [path, face] : faces)
      if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
  /// Null when the file is not a font FreeType reads.
  FT_Face face(const std::string& path) {
    auto [it, inserted] = faces.try_emplace(path, nullptr);
    if (inserted && library && FT_New_Face(library, path.c_str(), 0, &it->second) != 0)
      it->second = nullptr;
    return it->second;
  }
};

FontLibrary& fontLibrary() {
  static FontLibrary library;
  return library;
}

// Code points of a UTF-8 string; a malformed byte stands for itself.
std::vector<char32_t> codePoints(const std::string& text) {
  std::vector<char32_t> out;
  for (size_t i = 0; i < text.size();) {
    auto byte = static_cast<unsigned char>(text[i]);
    int extra = byte >= 0xF0 ? 3 : byte >= 0xE0 ? 2 : byte >= 0xC0 ? 1 : 0;
    char32_t c = extra == 0 ? byte : byte & (0x3F >> extra);
    bool ok = i + static_cast<size_t>(extra) < text.size();
    for (int k = 1; ok && k <= extra; ++k) {
      auto next = static_cast<unsigned char>(text[i + static_cast<size_t>(k)]);
      ok = (next & 0xC0) == 0x80;
      c = (c << 6) | (next & 0x3F);
    }
    if (!ok) {
      c = byte;
      extra = 0;
    }
    out.push_back(c);
    i += static_cast<size_t>(extra) + 1;
  }
  return out;
}

using Contour = std::vector<glm::dvec2>;

// Flattens an outline (font units) into closed polylines.
struct Flattener {
  std::vector<Contour> contours;
  glm::dvec2 last{0.0};
  double tolerance = 1.0;

  static glm::dvec2 point(const FT_Vector* v) {
    return {static_cast<double>(v->x), static_cast<double>(v->y)};
  }
  // Pieces for a curve whose control polygon is `length` long.
  int pieces(double length) const {
    return std::clamp(static_cast<int>(std::ceil(std::sqrt(length / tolerance))), 1, 32);
  }
  static int moveTo(const FT_Vector* to, void* user) {
    auto* f = static_cast<Flattener*>(user);
    f->contours.emplace_back();
    f->last = point(to);
    f->contours.back().push_back(f->last);
    return 0;
  }
  static int lineTo(const FT_Vector* to, void* user) {
    auto* f = static_cast<Flattener*>(user);
    if (f->contours.empty()) f->contours.emplace_back();
    f->last = point(to);
    f->contours.back().push_back(f->last);
    return 0;
  }
  static int conicTo(const FT_Vector* control, const FT_Vector* to, void* user) {
    auto* f = static_cast<Flattener*>(user);
    if (f->contours.empty()) f->contours.emplace_back();
    glm::dvec2 p0 = f->last, p1 = point(control), p2 = point(to);
    int n = f->pieces(glm::length(p1 - p0) + glm::length(p2 - p1));
    for (int k = 1; k <= n; ++k) {
      double t = static_cast<double>(k) / n, s = 1.0 - t;
      f->contours.back().push_back(s * s * p0 + 2.0 * s * t * p1 + t * t * p2);
    }
    f->last = p2;
    return 0;
  }
  static int cubicTo(const FT_Vector* c1, const FT_Vector* c2, const FT_Vector* to, void* user) {
    auto* f = static_cast<Flattener*>(user);
    if (f->contours.empty()) f->contours.emplace_back();
    glm::dvec2 p0 = f->last, p1 = point(c1), p2 = point(c2), p3 = point(to);
    int n = f->pieces(glm::length(p1 - p0) + glm::length(p2 - p1) + glm::length(p3 - p2));
    for (int k = 1; k <= n; ++k) {
      double t = static_cast<double>(k) / n, s = 1.0 - t;
      f->contours.back().push_back(s * s * s * p0 + 3.0 * s * s * t * p1 + 3.0 * s * t * t * p2 +
                                   t * t * t * p3);
    }
    f->last = p3;
    return 0;
  }
};

// Fills closed contours by the non-zero winding rule: between consecutive vertex heights
// every span where the winding number is not zero becomes a trapezoid (two triangles,
// counter-clockwise). Exact for polygons, whatever their holes and overlaps.
void fillContours(const std::vector<Contour>& contours, std::vector<glm::dvec2>& triangles) {
  struct Edge {
    glm::dvec2 a, b;  // a.y < b.y
    int winding;
  };
  std::vector<Edge> edges;
  std::vector<double> heights;
  for (const Contour& c : contours)
    for (size_t i = 0; i < c.size(); ++i) {
      glm::dvec2 p = c[i], q = c[(i + 1) % c.size()];
      heights.push_back(p.y);
      if (p.y == q.y) continue;
      edges.push_back(p.y < q.y ? Edge{p, q, 1} : Edge{q, p, -1});
    }
  std::sort(heights.begin(), heights.end());
  heights.erase(std::unique(heights.begin(), heights.end()), heights.end());
  struct Crossing {
    double xLow, xHigh, xMid;
    int winding;
  };
  std::vector<Crossing> crossings;
  auto xAt = [](const Edge& e, double y) {
    return e.a.x + (e.b.x - e.a.x) * (y - e.a.y) / (e.b.y - e.a.y);
  };
  for (size_t h = 0; h + 1 < heights.size(); ++h) {
    double lo = heights[h], hi = heights[h + 1], mid = 0.5 * (lo + hi);
    crossings.clear();
    for (const Edge& e : edges)
      if (e.a.y <= lo && e.b.y >= hi)
        crossings.push_back({xAt(e, lo), xAt(e, hi), xAt(e, mid), e.winding});
    std::sort(crossings.begin(), crossings.end(),
              [](const Crossing& x, const Crossing& y) { return x.xMid < y.xMid; });
    int winding = 0;
    const Crossing* left = nullptr;
    for (const Crossing& c : crossings) {
      int before = winding;
      winding += c.winding;
      if (before == 0 && winding != 0) left = &c;
      if (before != 0 && winding == 0 && left) {
        glm::dvec2 p0(left->xLow, lo), p1(c.xLow, lo), p2(c.xHigh, hi), p3(left->xHigh, hi);
        if (p1.x > p0.x) triangles.insert(triangles.end(), {p0, p1, p2});
        if (p2.x > p3.x) triangles.insert(triangles.end(), {p0, p2, p3});
      }
    }
  }
}

struct Glyph {
  std::vector<glm::dvec2> triangles;  // font units, origin on the baseline
  double advance = 0.0;               // font units
};

}  // namespace

std::string findFontFile(const std::vector<std::string>& family, const std::string& style) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  if (!FcInit()) return {};
  FcPattern* pattern = FcPatternCreate();
  if (!pattern) return {};
  for (const std::string& name : family.empty() ? std::vector<std::string>{"SERIF"} : family) {
    std::string generic = name == "SERIF"        ? "serif"
                          : name == "SANS"       ? "sans-serif"
                          : name == "TYPEWRITER" ? "monospace"
                                                 : name;
    FcPatternAddString(pattern, FC_FAMILY, reinterpret_cast<const FcChar8*>(generic.c_str()));
  }
  if (style == "BOLD" || style == "BOLDITALIC")
    FcPatternAddInteger(pattern, FC_WEIGHT, FC_WEIGHT_BOLD);
  if (style == "ITALIC" || style == "BOLDITALIC")
    FcPatternAddInteger(pattern, FC_SLANT, FC_SLANT_ITALIC);
  FcPatternAddBool(pattern, FC_SCALABLE, FcTrue);
  FcConfigSubstitute(nullptr, pattern, FcMatchPattern);
  FcDefaultSubstitute(pattern);
  FcResult result = FcResultNoMatch;
  FcPattern* match = FcFontMatch(nullptr, pattern, &result);
  std::string path;
  FcChar8* file = nullptr;
  if (match && FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch && file)
    path = reinterpret_cast<const char*>(file);
  if (match) FcPatternDestroy(match);
  FcPatternDestroy(pattern);
  return path;
}

TessellationResult tessellate(const TextDesc& text) {
  std::string file = findFontFile(text.fontStyle.family, text.fontStyle.style);
  if (file.empty()) {
    TessellationResult result;
    result.warnings.push_back("no system font matches the FontStyle; the text is not drawn");
    return result;
  }
  return tessellateText(text, file);
}

TessellationResult tessellateText(const TextDesc& text, const std::string& fontFile) {
  TessellationResult result;
  const FontStyleDesc& style = text.fontStyle;
  FontLibrary& library = fontLibrary();
  std::lock_guard lock(library.mutex);
  FT_Face face = library.face(fontFile);
  if (!face || !FT_IS_SCALABLE(face) || face->units_per_EM == 0) {
    result.warnings.push_back("the font \"" + fontFile +
                              "\" cannot be read as an outline font; the text is not drawn");
    return result;
  }
  const double em = face->units_per_EM;
  const double size = style.size > 0.0f && std::isfinite(style.size) ? style.size : 1.0;
  const double scale = size / em;
  const double lineStep = size * (std::isfinite(style.spacing) ? style.spacing : 1.0);
  const double ascender = face->ascender * scale, descender = face->descender * scale;

  // Glyph outlines by character, filled once each.
  std::map<char32_t, Glyph> glyphs;
  auto glyphOf = [&](char32_t c) -> const Glyph& {
    auto [it, inserted] = glyphs.try_emplace(c);
    if (!inserted) return it->second;
    FT_UInt index = FT_Get_Char_Index(face, c);
    if (FT_Load_Glyph(face, index, FT_LOAD_NO_SCALE | FT_LOAD_NO_BITMAP) != 0) return it->second;
    it->second.advance = static_cast<double>(face->glyph->advance.x);
    if (face->glyph->format != FT_GLYPH_FORMAT_OUTLINE) return it->second;
    Flattener flattener;
    flattener.tolerance = em / 512.0;
    FT_Outline_Funcs funcs{};
    funcs.move_to = &Flattener::moveTo;
    funcs.line_to = &Flattener::lineTo;
    funcs.conic_to = &Flattener::conicTo;
    funcs.cubic_to = &Flattener::cubicTo;
    FT_Outline_Decompose(&face->glyph->outline, &funcs, &flattener);
    fillContours(flattener.contours, it->second.triangles);
    return it->second;
  };

  // Along the major direction: +1 when glyphs advance toward +x (horizontal) or +y.
  const bool horizontal = style.horizontal;
  const double direction =
      horizontal ? (style.leftToRight ? 1.0 : -1.0) : (style.topToBottom ? -1.0 : 1.0);
  const std::string major = style.justify.empty() ? "BEGIN" : style.justify[0];
  const std::string minor = style.justify.size() > 1 ? style.justify[1] : "FIRST";

  struct Line {
    std::vector<char32_t> chars;
    double natural = 0.0;  // local units along the major direction
    double factor = 1.0;   // length / maxExtent compression
  };
  std::vector<Line> lines;
  double longest = 0.0;
  size_t glyphCount = 0;
  for (size_t i = 0; i < text.string.size() && glyphCount < kMaxGlyphs; ++i) {
    Line line;
    line.chars = codePoints(text.string[i]);
    if (glyphCount + line.chars.size() > kMaxGlyphs) {
      line.chars.resize(kMaxGlyphs - glyphCount);
      result.warnings.push_back("more than " + std::to_string(kMaxGlyphs) +
                                " characters; the rest is not drawn");
    }
    glyphCount += line.chars.size();
    for (char32_t c : line.chars) line.natural += horizontal ? glyphOf(c).advance * scale : size;
    if (i < text.length.size() && text.length[i] > 0.0f && line.natural > 0.0)
      line.factor = text.length[i] / line.natural;
    longest = std::max(longest, line.natural * line.factor);
    lines.push_back(std::move(line));
  }
  if (text.maxExtent > 0.0f && longest > text.maxExtent)
    for (Line& line : lines) line.factor *= text.maxExtent / longest;

  // Line i's baseline (horizontal) or column (vertical) position across the major direction.
  const double across = horizontal ? (style.topToBottom ? -lineStep : lineStep)
                                   : (style.leftToRight ? lineStep : -lineStep);
  double minorShift = 0.0;
  if (!lines.empty()) {
    double first = 0.0, last = across * static_cast<double>(lines.size() - 1);
    // The text block across the major direction: ascender to descender of the outer lines
    // (horizontal), the outer columns' em-wide cells (vertical).
    double lo = horizontal ? std::min(first, last) + descender : std::min(first, last) - 0.5 * size;
    double hi = horizontal ? std::max(first, last) + ascender : std::max(first, last) + 0.5 * size;
    bool firstAtHigh = across < 0.0;  // the first line is the top (or left-most) one
    if (minor == "BEGIN") minorShift = firstAtHigh ? -hi : -lo;
    if (minor == "END") minorShift = firstAtHigh ? -lo : -hi;
    if (minor == "MIDDLE") minorShift = -0.5 * (lo + hi);
  }

  Mesh& mesh = result.mesh;
  mesh.solid = text.solid;
  glm::dvec2 textureOrigin(0.0);
  for (size_t i = 0; i < lines.size(); ++i) {
    const Line& line = lines[i];
    double extent = line.natural * line.factor;
    double start = major == "MIDDLE" ? -0.5 * direction * extent
                   : major == "END"  ? -direction * extent
                                     : 0.0;
    double offset = across * static_cast<double>(i) + minorShift;
    if (i == 0) textureOrigin = horizontal ? glm::dvec2(start, offset) : glm::dvec2(offset, start);
    double pen = 0.0;  // along the major direction, before the factor
    for (char32_t c : line.chars) {
      const Glyph& glyph = glyphOf(c);
      double advance = horizontal ? glyph.advance * scale : size;
      // Right to left and top to bottom, the glyph's cell lies before the pen.
      double cellLow = direction > 0.0 ? pen : -(pen + advance);
      for (const glm::dvec2& g : glyph.triangles) {
        glm::dvec2 p = g * scale;
        // Vertical text: each glyph centred on its column, its em cell stacked along y.
        glm::dvec2 local = horizontal
                               ? glm::dvec2(start + (cellLow + p.x) * line.factor, offset + p.y)
                               : glm::dvec2(offset + p.x - 0.5 * glyph.advance * scale,
                                            start + (cellLow - descender + p.y) * line.factor);
        mesh.positions.emplace_back(glm::vec3(glm::vec2(local), 0.0f));
        mesh.normals.emplace_back(0.0f, 0.0f, 1.0f);
        mesh.texCoords.emplace_back(glm::vec2((local - textureOrigin) / size));
        mesh.indices.push_back(static_cast<uint32_t>(mesh.indices.size()));
      }
      pen += advance;
    }
  }
  return result;
}

}  // namespace volscene
