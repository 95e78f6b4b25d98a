#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace volscene {

/// What a token is. Keywords (DEF, PROTO, TRUE …) are identifiers compared by text.
enum class TokenKind : uint8_t {
  end,
  identifier,
  number,  ///< anything that starts like a number; value parsing decides if it is one
  string,  ///< text between the quotes, escapes still in place
  leftBrace,
  rightBrace,
  leftBracket,
  rightBracket,
  period,
  colon,  ///< only in X3D files, where ':' cannot be part of an identifier
  error,  ///< a character that cannot start a token, or an unterminated string
};

/// One token: a view into the tokenizer's buffer with its 1-based line and column
/// (columns count UTF-8 characters).
struct Token {
  TokenKind kind = TokenKind::end;
  std::string_view text;
  uint32_t line = 0;
  uint32_t column = 0;
};

/// Splits a VRML97 / X3D classic-encoding buffer into tokens, treating commas as white
/// space and `#` comments (the header line included) as nothing.
class Tokenizer {
 public:
  /// `x3d` selects X3D's identifier rule, which excludes ':'.
  explicit Tokenizer(std::string_view text, bool x3d = false);

  Token next();
  const Token& peek();

 private:
  Token scan();
  void skipBlanks();
  void advance();

  std::string_view text_;
  size_t pos_ = 0;
  uint32_t line_ = 1;
  uint32_t column_ = 1;
  bool x3d_;
  bool peeked_ = false;
  Token lookahead_;
};

/// The string a string token stands for: `\"` and `\\` replaced (a backslash before any
/// other character is dropped, as VRML97 §5.9 says).
std::string unescapeString(std::string_view raw);

/// What the first line of a world file declares.
struct Header {
  bool x3d = false;
  std::string version;  ///< "2.0", or "3.0" … "4.1"
  /// Set when the file cannot be read: "unsupported encoding: …" or a missing header.
  std::string error;
  /// Bytes to skip before tokenizing (a UTF-8 byte order mark).
  size_t bomSize = 0;
};

/// Checks the header line: `#VRML V2.0 utf8` or `#X3D V3.0 utf8` … `V4.1`, after an
/// optional UTF-8 BOM, with any blanks or comment after it and LF or CRLF endings.
Header readHeader(std::string_view text);

}  // namespace volscene
