// The worlds in docs/ are read by the parser as a user would paste them.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "parser/parser.h"
#include "render/world.h"

namespace volscene {
namespace {

/// One ```vrml block of a Markdown file: its text and the line it starts on.
struct CodeBlock {
  std::string text;
  int line = 0;
};

std::vector<CodeBlock> vrmlBlocks(const std::string& path) {
  std::ifstream in(path);
  std::vector<CodeBlock> blocks;
  std::string line;
  bool inside = false;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!inside && line == "```vrml") {
      inside = true;
      blocks.push_back({"", number + 1});
    } else if (inside && line == "```") {
      inside = false;
    } else if (inside) {
      blocks.back().text += line + "\n";
    }
  }
  EXPECT_FALSE(inside) << path << ": a ```vrml block is not closed";
  return blocks;
}

TEST(DocsNodes, EveryExampleWorldParses) {
  const std::string path = VOLSCENE_SOURCE_DIR "/docs/nodes.md";
  std::vector<CodeBlock> blocks = vrmlBlocks(path);
  ASSERT_FALSE(blocks.empty()) << path << " has no ```vrml blocks";
  std::set<std::string> types;
  for (const CodeBlock& block : blocks) {
    ParseResult result = parseWorld(block.text, path + ":" + std::to_string(block.line));
    EXPECT_EQ(result.diagnostics.errorCount(), 0u)
        << "the world at " << path << ":" << block.line << "\n"
        << result.diagnostics.str();
    EXPECT_EQ(result.diagnostics.warningCount(), 0u) << result.diagnostics.str();
    std::istringstream words(block.text);
    for (std::string word; words >> word;) types.insert(word);
  }
  // Each node the page describes is shown in a world.
  for (const char* type :
       {"Volume", "TransferFunction", "IsoSurface", "VolumeLOD", "Clip", "MultiVolume",
        "SegmentalReplacer", "VolumeData", "SegmentedVolumeData", "IsoSurfaceVolumeData",
        "OpacityMapVolumeStyle", "ProjectionVolumeStyle", "ShadedVolumeStyle",
        "BoundaryEnhancementVolumeStyle", "EdgeEnhancementVolumeStyle",
        "SilhouetteEnhancementVolumeStyle", "ToneMappedVolumeStyle", "CartoonVolumeStyle",
        "ComposedVolumeStyle", "BlendedVolumeStyle"})
    EXPECT_TRUE(types.count(type)) << type << " has no example world in " << path;
}

TEST(DocsMethods, TheTableSaysWhatEachMethodHas) {
  const std::string path = VOLSCENE_SOURCE_DIR "/docs/methods.md";
  std::ifstream in(path);
  std::set<RenderMethod> listed;
  for (std::string line; std::getline(in, line);) {
    // | `name` | runs on | depth | pre-integration |
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, '|');)
      cells.push_back(cell.substr(cell.find_first_not_of(' ') == std::string::npos
                                      ? 0
                                      : cell.find_first_not_of(' ')));
    if (cells.size() != 5 || cells[1].size() < 3 || cells[1][0] != '`') continue;
    auto method = renderMethodFromName(cells[1].substr(1, cells[1].find('`', 1) - 1));
    if (!method) continue;
    listed.insert(*method);
    EXPECT_EQ(cells[3].starts_with("yes"), methodWritesDepth(*method)) << line;
    EXPECT_EQ(cells[4].starts_with("yes"), methodHasPreIntegration(*method)) << line;
  }
  for (RenderMethod method : renderMethods())
    EXPECT_TRUE(listed.count(method)) << renderMethodName(method) << " is not in " << path;
}

}  // namespace
}  // namespace volscene
