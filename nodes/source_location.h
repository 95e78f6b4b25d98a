#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace volscene {

/// A position in a source file: the file's name as given, 1-based line and column.
struct SourceLocation {
  std::shared_ptr<const std::string> file;
  uint32_t line = 0;
  uint32_t column = 0;

  /// "file:line:column", or "file" when the line is unknown.
  std::string str() const;
};

}  // namespace volscene
