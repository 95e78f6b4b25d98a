#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/scene.h"
#include "parser/parser.h"

namespace volscene {

/// State shared by every file read for one world: the top file, its Inlines and the files
/// its EXTERNPROTOs name. Internal to the parser.
struct LoadContext {
  const ParseOptions& options;
  const NodeRegistry& registry;
  Diagnostics& diagnostics;
  size_t nodeCount = 0;
  bool nodeLimitHit = false;
  /// Canonical paths of the files being parsed, outermost first (for cycle checks).
  std::vector<std::string> fileStack;
  /// Files already read, by canonical path, so that a file named twice is read once.
  std::map<std::string, Scene*> loaded;
};

/// Parses `text` into `scene`, reporting into the context's diagnostics.
void parseInto(LoadContext& context, std::string_view text, const std::string& fileName,
               Scene& scene);

/// Reads a world file, decompressing it when it starts with the gzip magic bytes. Reports
/// why at `where` and returns nothing when it cannot.
std::optional<std::string> readWorldFile(const std::string& path, const ParseOptions& options,
                                         Diagnostics& diagnostics, const SourceLocation& where);

/// Tries `urls` in order, relative to `baseFile`: skips remote ones with a warning, reads
/// each local world (once per file; the scene is owned by `owner`) and returns the first
/// that `accept` takes, given the url's `#fragment`. `what` names the asker in messages.
/// A file that is being parsed already is a cycle: an error when `cycleIsError`.
Scene* loadFromUrls(LoadContext& context, Scene& owner, const std::vector<std::string>& urls,
                    const std::string& baseFile, const SourceLocation& where,
                    const std::string& what, bool cycleIsError,
                    const std::function<bool(Scene&, std::string_view fragment)>& accept);

}  // namespace volscene
