#pragma once

// Command-line value parsing shared by the subcommands.
#include <charconv>
#include <string_view>

namespace volscene {

/// The whole of `text` as a number of type T; false if it is not one.
template <class T>
bool parseNumber(std::string_view text, T& out) {
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
  return error == std::errc() && end == text.data() + text.size();
}

/// "WxH" with both sides in 1..16384.
inline bool parseSize(std::string_view text, int& width, int& height) {
  size_t x = text.find('x');
  return x != std::string_view::npos && parseNumber(text.substr(0, x), width) &&
         parseNumber(text.substr(x + 1), height) && width > 0 && height > 0 && width <= 16384 &&
         height <= 16384;
}

}  // namespace volscene
