#include "nodes/source_location.h"

namespace volscene {

std::string SourceLocation::str() const {
  std::string out = file ? *file : std::string("<input>");
  if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
  return out;
}

}  // namespace volscene
