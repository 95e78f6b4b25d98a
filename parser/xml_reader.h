#pragma once
// The X3D XML encoding (ISO/IEC 19776-1) read through expat into the shared scene builder.
// Internal to the parser.
#include <string>
#include <string_view>

#include "parser/load_context.h"

namespace volscene {

/// True when `text` is an XML document (after a byte order mark and blanks, it starts with
/// '<'), which is how a world file, an Inline or an EXTERNPROTO file is told to be X3D XML.
bool looksLikeXml(std::string_view text);

/// The containerField a node of `type` has when its element names none in a file of X3D
/// `version` (ISO/IEC 19776-1: "children" for children nodes, "geometry" for geometry,
/// "coord" for coordinates …).
std::string_view defaultContainerField(const NodeType& type, std::string_view version);

/// Parses an X3D XML document into `scene`, reporting into the context's diagnostics.
void parseXmlInto(LoadContext& context, std::string_view text, const std::string& fileName,
                  Scene& scene);

}  // namespace volscene
