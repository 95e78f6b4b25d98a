#pragma once

// VRML97 Text and FontStyle (ISO/IEC 14772-1 §6.47, §6.20) with a font from the system:
// fontconfig picks the font file, FreeType reads its glyph outlines, which are flattened
// (quadratic and cubic curves) and filled by the non-zero winding rule, holes included,
// as flat triangles in the local z = 0 plane facing +z.

#include <string>
#include <vector>

#include "runtime/tessellate.h"

namespace volscene {

/// VRML97 FontStyle.
struct FontStyleDesc {
  std::vector<std::string> family{"SERIF"};
  bool horizontal = true;
  std::vector<std::string> justify{"BEGIN"};
  std::string language;
  bool leftToRight = true;
  float size = 1.0f;
  float spacing = 1.0f;
  std::string style = "PLAIN";
  bool topToBottom = true;
};

/// VRML97 Text (X3D adds `solid`).
struct TextDesc {
  std::vector<std::string> string;
  std::vector<float> length;
  float maxExtent = 0.0f;
  FontStyleDesc fontStyle;
  bool solid = false;
};

/// The font file fontconfig matches for a FontStyle's family list (SERIF, SANS and
/// TYPEWRITER are the generic serif, sans-serif and monospace fonts; other names are
/// family names) and style (PLAIN, BOLD, ITALIC, BOLDITALIC); empty when none is found.
std::string findFontFile(const std::vector<std::string>& family, const std::string& style);

/// Lays out and fills the text with the font that findFontFile picks. Glyph advances are
/// the font's (no kerning); one line of text is `size` tall (the em square), lines are
/// size × spacing apart. Major justification BEGIN and FIRST put the string's start at the
/// origin, MIDDLE its centre, END its end; minor FIRST puts the first baseline at the
/// origin, BEGIN the first line's top (ascender), END the last line's bottom (descender),
/// MIDDLE the centre between them. `length` and `maxExtent` scale strings along the major
/// direction. Texture coordinates: (0, 0) at the first string's origin, 1 unit = size.
TessellationResult tessellate(const TextDesc& text);
/// The same with the font at `fontFile`; a warning, and no mesh, when it cannot be read.
TessellationResult tessellateText(const TextDesc& text, const std::string& fontFile);

}  // namespace volscene
