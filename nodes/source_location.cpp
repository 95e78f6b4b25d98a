#include "nodes/source_location.h"

namespace volscene {

std::string SourceLocation::str() const {
  // Without a file (a world parsed from a string with no name) the line still locates it.
  std::string out = file ? *file : std::string();
  if (line > 0) out += (file ? ":" : "line ") + std::to_string(line) + ":" + std::to_string(column);
  return out;
}

}  // namespace volscene
