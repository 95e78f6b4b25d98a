#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "nodes/registry.h"
#include "nodes/scene.h"
#include "parser/diagnostics.h"

namespace volscene {

/// Limits and switches for reading worlds; every limit breached is a located error.
struct ParseOptions {
  /// Nodes inside nodes (and brackets inside fields) deeper than this.
  size_t maxNestingDepth = 100;
  /// PROTO instances expanded inside PROTO instances deeper than this.
  size_t maxProtoDepth = 64;
  /// Nodes created in total, PROTO expansions, Inlines and EXTERNPROTO files included.
  size_t maxNodes = 4'000'000;
  /// Bytes of a world file as stored.
  size_t maxFileSize = size_t{256} << 20;
  /// Bytes of a gzip-compressed world once decompressed.
  size_t maxDecompressedSize = size_t{1} << 30;
  /// Inlines inside Inlines (and EXTERNPROTO files naming further files) deeper than this.
  size_t maxInlineDepth = 32;
  /// Read the files that Inline and EXTERNPROTO urls name.
  bool loadUrls = true;
  /// Make node types the registry does not know errors instead of skipped warnings.
  bool unknownNodesAreErrors = false;
  /// The node types to read; null means NodeRegistry::builtin().
  const NodeRegistry* registry = nullptr;
};

/// A parsed world and what was found wrong with it. The scene is always there, holding
/// whatever could be read when there are errors.
struct ParseResult {
  std::unique_ptr<Scene> scene;
  Diagnostics diagnostics;
  bool ok() const { return !diagnostics.hasErrors(); }
};

/// Parses a world from memory. `fileName` names it in diagnostics and is the base of
/// relative Inline and EXTERNPROTO urls.
ParseResult parseWorld(std::string_view text, std::string fileName,
                       const ParseOptions& options = {});

/// Reads a world file (gzip-compressed or not, whatever its extension) and parses it.
ParseResult loadWorld(const std::string& path, const ParseOptions& options = {});

}  // namespace volscene
