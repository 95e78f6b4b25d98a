// libFuzzer target: the X3D XML reader on arbitrary documents, urls not loaded, and the XML
// writer on whatever it kept. Any crash, sanitizer report, hang or huge allocation is a bug:
// bad input must end in diagnostics.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "parser/parser.h"
#include "parser/writer.h"
#include "parser/xml_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // Other inputs go to the classic parser, which fuzz_parse_world covers.
  if (!volscene::looksLikeXml(text)) return 0;
  volscene::ParseOptions options;
  options.loadUrls = false;
  // Small limits keep each run fast; they are checked the same way as the defaults.
  options.maxNodes = 100'000;
  volscene::ParseResult result = volscene::parseWorld(text, "fuzz.x3d", options);
  volscene::writeWorldXml(*result.scene);
  return 0;
}
