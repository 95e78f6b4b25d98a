// libFuzzer target: parseWorld on arbitrary bytes, urls not loaded. Any crash, sanitizer
// report, hang or huge allocation is a bug: bad input must end in diagnostics.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "parser/parser.h"
#include "parser/writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  volscene::ParseOptions options;
  options.loadUrls = false;
  // Small limits keep each run fast; they are checked the same way as the defaults.
  options.maxNodes = 100'000;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  volscene::ParseResult result = volscene::parseWorld(text, "fuzz.wrl", options);
  // The writer must cope with whatever the parser kept, errors or not.
  volscene::writeWorld(*result.scene);
  return 0;
}
