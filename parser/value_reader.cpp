#include "parser/value_reader.h"

#include <algorithm>
#include <charconv>

namespace volscene {

using enum FieldType;

namespace {

std::string inQuotes(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}

}  // namespace

std::string ValueReader::describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::end:
      return "end of file";
    case TokenKind::string:
      return "string \"" + std::string(t.text.substr(0, 40)) + "\"";
    case TokenKind::error:
      return t.text.size() == 1 ? inQuotes(t.text) : std::string(t.text);
    default:
      return inQuotes(t.text.substr(0, 60));
  }
}

SourceLocation ValueReader::at(const Token& t) const {
  if (locate_) return locate_(t);
  return {file_, t.line, t.column};
}

bool ValueReader::mismatch(const Context& c) {
  const Token& t = tokens_.peek();
  std::string got = describe(t);
  if (t.kind == TokenKind::end && encoding_ == Encoding::xml) got = "the end of the attribute";
  error(t, c.where + ": expected " + std::string(fieldTypeName(c.type)) + ", got " + got);
  return false;
}

bool ValueReader::readBool(bool& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind == TokenKind::identifier) {
    // Each encoding has its own spelling; the other one is read with a warning.
    const bool xml = encoding_ == Encoding::xml;
    const std::string_view own = xml ? "true" : "TRUE";
    const std::string_view ownFalse = xml ? "false" : "FALSE";
    const std::string_view other = xml ? "TRUE" : "true";
    const std::string_view otherFalse = xml ? "FALSE" : "false";
    if (t.text == own || t.text == ownFalse) {
      out = t.text == own;
      tokens_.next();
      return true;
    }
    if (t.text == other || t.text == otherFalse) {
      const bool value = t.text == other;
      diagnostics_.warning(at(t),
                           c.where + ": " + inQuotes(t.text) + " read as " +
                               std::string(value ? own : ownFalse) +
                               (xml ? " (the XML encoding spells booleans in lower case)"
                                    : " (the classic encoding spells booleans in capitals)"));
      out = value;
      tokens_.next();
      return true;
    }
  }
  return mismatch(c);
}

bool ValueReader::readInt(int32_t& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::number) return mismatch(c);
  std::string_view s = t.text;
  bool negative = false;
  if (s[0] == '+' || s[0] == '-') {
    negative = s[0] == '-';
    s.remove_prefix(1);
  }
  const bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  if (hex) s.remove_prefix(2);
  uint64_t magnitude = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), magnitude, hex ? 16 : 10);
  // Hex spells bit patterns (0xFFFFFFFF is -1); decimal must fit an int32.
  const uint64_t limit = hex ? 0xFFFFFFFFull : (negative ? 0x80000000ull : 0x7FFFFFFFull);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || magnitude > limit)
    return mismatch(c);
  int64_t value = hex ? static_cast<int64_t>(static_cast<int32_t>(static_cast<uint32_t>(magnitude)))
                      : static_cast<int64_t>(magnitude);
  out = static_cast<int32_t>(negative ? -value : value);
  tokens_.next();
  return true;
}

template <class T>
bool ValueReader::readRealAs(T& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::number) return mismatch(c);
  std::string_view s = t.text;
  if (s[0] == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec != std::errc() || end != s.data() + s.size()) return mismatch(c);
  tokens_.next();
  return true;
}

bool ValueReader::readReal(double& out, const std::string& where) {
  return readRealAs(out, {where, SFDouble});
}

template <int N, class T>
bool ValueReader::readVec(glm::vec<N, T>& out, const Context& c) {
  for (int i = 0; i < N; ++i)
    if (!readRealAs(out[i], c)) return false;
  return true;
}

template <int N, class T>
bool ValueReader::readMatrix(glm::mat<N, N, T>& out, const Context& c) {
  // Written row by row; glm indexes columns first.
  for (int row = 0; row < N; ++row)
    for (int col = 0; col < N; ++col)
      if (!readRealAs(out[col][row], c)) return false;
  return true;
}

bool ValueReader::readStringToken(std::string& out, const Context& c) {
  const Token& t = tokens_.peek();
  if (t.kind != TokenKind::string) return mismatch(c);
  out = unescapeString(t.text);
  tokens_.next();
  return true;
}

bool ValueReader::readString(std::string& out, const std::string& where) {
  return readStringToken(out, {where, SFString});
}

bool ValueReader::readRotation(Rotation& out, const Context& c) {
  return readVec(out.axis, c) && readRealAs(out.angle, c);
}

bool ValueReader::readImage(PixelImage& out, const Context& c) {
  const Token first = tokens_.peek();
  if (!readInt(out.width, c) || !readInt(out.height, c) || !readInt(out.components, c))
    return false;
  if (out.width < 0 || out.height < 0 || out.components < 0 || out.components > 4) {
    error(first, c.where + ": SFImage " + std::to_string(out.width) + "x" +
                     std::to_string(out.height) + " with " + std::to_string(out.components) +
                     " components is not a valid image");
    return false;
  }
  const uint64_t count = static_cast<uint64_t>(out.width) * static_cast<uint64_t>(out.height);
  // Every pixel takes at least two bytes of text, so a larger count is a lie.
  if (count > options_.maxDecompressedSize / 2) {
    error(first, c.where + ": SFImage claims " + std::to_string(count) +
                     " pixels, more than the file can hold");
    return false;
  }
  out.pixels.clear();
  out.pixels.reserve(static_cast<size_t>(std::min<uint64_t>(count, 1u << 20)));
  for (uint64_t i = 0; i < count; ++i) {
    int32_t pixel = 0;
    if (!readInt(pixel, c)) return false;
    out.pixels.push_back(static_cast<uint32_t>(pixel));
  }
  return true;
}

template <class T, class Read>
bool ValueReader::readSingle(FieldValue& out, Read read) {
  T value{};
  if (!read(value)) return false;
  out = std::move(value);
  return true;
}

bool ValueReader::atListEnd() {
  return tokens_.peek().kind ==
         (encoding_ == Encoding::xml ? TokenKind::end : TokenKind::rightBracket);
}

template <class T, class Read>
bool ValueReader::readList(FieldValue& out, Read read) {
  std::vector<T> values;
  if (encoding_ == Encoding::classic && tokens_.peek().kind != TokenKind::leftBracket) {
    T value{};
    if (!read(value)) return false;
    values.push_back(std::move(value));
    out = std::move(values);
    return true;
  }
  if (encoding_ == Encoding::classic) tokens_.next();
  while (!atListEnd()) {
    T value{};
    if (!read(value)) {
      // Drop the rest of the list: the value is reported, and what follows it is no field.
      for (int level = 1; encoding_ == Encoding::classic && level > 0;) {
        Token t = tokens_.next();
        if (t.kind == TokenKind::end) break;
        if (t.kind == TokenKind::leftBracket || t.kind == TokenKind::leftBrace) ++level;
        if (t.kind == TokenKind::rightBracket || t.kind == TokenKind::rightBrace) --level;
      }
      return false;
    }
    values.push_back(std::move(value));
  }
  tokens_.next();
  out = std::move(values);
  return true;
}

bool ValueReader::read(FieldValue& out, FieldType type, const std::string& where) {
  const Context c{where, type};
  auto real = [&](auto& v) { return readRealAs(v, c); };
  auto vec = [&](auto& v) { return readVec(v, c); };
  auto matrix = [&](auto& v) { return readMatrix(v, c); };
  auto boolean = [&](bool& v) { return readBool(v, c); };
  auto integer = [&](int32_t& v) { return readInt(v, c); };
  auto string = [&](std::string& v) { return readStringToken(v, c); };
  auto rotation = [&](Rotation& v) { return readRotation(v, c); };
  auto image = [&](PixelImage& v) { return readImage(v, c); };
  const bool ok = [&] {
    switch (type) {
      case SFBool:
        return readSingle<bool>(out, boolean);
      case SFInt32:
        return readSingle<int32_t>(out, integer);
      case SFFloat:
        return readSingle<float>(out, real);
      case SFDouble:
      case SFTime:
        return readSingle<double>(out, real);
      case SFString:
        return readSingle<std::string>(out, string);
      case SFVec2f:
        return readSingle<glm::vec2>(out, vec);
      case SFVec2d:
        return readSingle<glm::dvec2>(out, vec);
      case SFVec3f:
      case SFColor:
        return readSingle<glm::vec3>(out, vec);
      case SFVec3d:
        return readSingle<glm::dvec3>(out, vec);
      case SFVec4f:
      case SFColorRGBA:
        return readSingle<glm::vec4>(out, vec);
      case SFVec4d:
        return readSingle<glm::dvec4>(out, vec);
      case SFRotation:
        return readSingle<Rotation>(out, rotation);
      case SFImage:
        return readSingle<PixelImage>(out, image);
      case SFMatrix3f:
        return readSingle<glm::mat3>(out, matrix);
      case SFMatrix3d:
        return readSingle<glm::dmat3>(out, matrix);
      case SFMatrix4f:
        return readSingle<glm::mat4>(out, matrix);
      case SFMatrix4d:
        return readSingle<glm::dmat4>(out, matrix);
      case MFBool:
        return readList<bool>(out, boolean);
      case MFInt32:
        return readList<int32_t>(out, integer);
      case MFFloat:
        return readList<float>(out, real);
      case MFDouble:
      case MFTime:
        return readList<double>(out, real);
      case MFString:
        return readList<std::string>(out, string);
      case MFVec2f:
        return readList<glm::vec2>(out, vec);
      case MFVec2d:
        return readList<glm::dvec2>(out, vec);
      case MFVec3f:
      case MFColor:
        return readList<glm::vec3>(out, vec);
      case MFVec3d:
        return readList<glm::dvec3>(out, vec);
      case MFVec4f:
      case MFColorRGBA:
        return readList<glm::vec4>(out, vec);
      case MFVec4d:
        return readList<glm::dvec4>(out, vec);
      case MFRotation:
        return readList<Rotation>(out, rotation);
      case MFImage:
        return readList<PixelImage>(out, image);
      case MFMatrix3f:
        return readList<glm::mat3>(out, matrix);
      case MFMatrix3d:
        return readList<glm::dmat3>(out, matrix);
      case MFMatrix4f:
        return readList<glm::mat4>(out, matrix);
      case MFMatrix4d:
        return readList<glm::dmat4>(out, matrix);
      case SFNode:
      case MFNode:
        break;
    }
    error(tokens_.peek(),
          where + ": " + std::string(fieldTypeName(type)) + " values are nodes, not text");
    return false;
  }();
  if (ok && encoding_ == Encoding::xml && tokens_.peek().kind != TokenKind::end) {
    error(tokens_.peek(), where + ": unexpected " + describe(tokens_.peek()) + " after the " +
                              std::string(fieldTypeName(type)) + " value");
    return false;
  }
  return ok;
}

}  // namespace volscene
