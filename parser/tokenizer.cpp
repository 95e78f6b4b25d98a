#include "parser/tokenizer.h"

#include <algorithm>
#include <array>
#include <optional>

namespace volscene {
namespace {

// Characters that end a number or identifier whatever the encoding (VRML97 §5.1's
// excluded characters other than the sign and digits).
bool isDelimiter(unsigned char c) {
  switch (c) {
    case '"':
    case '#':
    case '\'':
    case ',':
    case '.':
    case '[':
    case '\\':
    case ']':
    case '{':
    case '}':
    case 0x7f:
      return true;
    default:
      return c <= 0x20;
  }
}

bool isDigit(unsigned char c) {
  return c >= '0' && c <= '9';
}

}  // namespace

Tokenizer::Tokenizer(std::string_view text, bool x3d) : text_(text), x3d_(x3d) {}

const Token& Tokenizer::peek() {
  if (!peeked_) {
    lookahead_ = scan();
    peeked_ = true;
  }
  return lookahead_;
}

Token Tokenizer::next() {
  if (peeked_) {
    peeked_ = false;
    return lookahead_;
  }
  return scan();
}

void Tokenizer::advance() {
  unsigned char c = static_cast<unsigned char>(text_[pos_++]);
  if (c == '\n' || (c == '\r' && (pos_ >= text_.size() || text_[pos_] != '\n'))) {
    ++line_;
    column_ = 1;
  } else if ((c & 0xC0) != 0x80) {
    ++column_;  // UTF-8 continuation bytes do not start a new column
  }
}

void Tokenizer::skipBlanks() {
  while (pos_ < text_.size()) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (c == '#') {
      while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') advance();
    } else if (c <= 0x20 || c == ',') {
      advance();
    } else {
      return;
    }
  }
}

Token Tokenizer::scan() {
  skipBlanks();
  Token token;
  token.line = line_;
  token.column = column_;
  if (pos_ >= text_.size()) return token;
  const size_t start = pos_;
  const unsigned char c = static_cast<unsigned char>(text_[pos_]);
  auto single = [&](TokenKind kind) {
    advance();
    token.kind = kind;
    token.text = text_.substr(start, 1);
    return token;
  };
  switch (c) {
    case '{':
      return single(TokenKind::leftBrace);
    case '}':
      return single(TokenKind::rightBrace);
    case '[':
      return single(TokenKind::leftBracket);
    case ']':
      return single(TokenKind::rightBracket);
    case '"': {
      advance();
      while (pos_ < text_.size() && text_[pos_] != '"') {
        if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) advance();
        advance();
      }
      if (pos_ >= text_.size()) {
        token.kind = TokenKind::error;
        token.text = "unterminated string";
        return token;
      }
      token.kind = TokenKind::string;
      token.text = text_.substr(start + 1, pos_ - start - 1);
      advance();
      return token;
    }
    default:
      break;
  }
  const bool number =
      isDigit(c) || ((c == '+' || c == '-' || c == '.') && pos_ + 1 < text_.size() &&
                     (isDigit(static_cast<unsigned char>(text_[pos_ + 1])) ||
                      (text_[pos_ + 1] == '.' && c != '.')));
  if (number) {
    advance();
    // A number runs to the next delimiter; its period is part of it.
    while (pos_ < text_.size()) {
      unsigned char d = static_cast<unsigned char>(text_[pos_]);
      if (d != '.' && isDelimiter(d)) break;
      advance();
    }
    token.kind = TokenKind::number;
    token.text = text_.substr(start, pos_ - start);
    return token;
  }
  if (c == '.') return single(TokenKind::period);
  if (x3d_ && c == ':') return single(TokenKind::colon);
  if (isDelimiter(c) || c == '+' || c == '-') return single(TokenKind::error);
  while (pos_ < text_.size()) {
    unsigned char d = static_cast<unsigned char>(text_[pos_]);
    if (isDelimiter(d) || (x3d_ && d == ':')) break;
    advance();
  }
  token.kind = TokenKind::identifier;
  token.text = text_.substr(start, pos_ - start);
  return token;
}

std::string unescapeString(std::string_view raw) {
  std::string out;
  out.reserve(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '\\' && i + 1 < raw.size()) ++i;
    out += raw[i];
  }
  return out;
}

Header readHeader(std::string_view text) {
  Header header;
  if (text.starts_with("\xEF\xBB\xBF")) {
    header.bomSize = 3;
    text.remove_prefix(3);
  }
  if (text.starts_with("\xFE\xFF") || text.starts_with("\xFF\xFE") ||
      (text.size() >= 2 && (text[0] == '\0' || text[1] == '\0'))) {
    header.error = "unsupported encoding: UTF-16 (only utf8 files are read)";
    return header;
  }
  std::string_view line = text.substr(0, text.find_first_of("\r\n"));
  // The first three blank-separated words; browsers take any run of blanks between them,
  // and anything after "utf8" is a comment.
  std::array<std::string_view, 3> words;
  std::string_view tail = line;
  for (std::string_view& word : words) {
    const size_t start = std::min(tail.find_first_not_of(" \t"), tail.size());
    tail.remove_prefix(start);
    word = tail.substr(0, tail.find_first_of(" \t"));
    tail.remove_prefix(word.size());
  }
  const bool blankFirst = line.starts_with(' ') || line.starts_with('\t');
  if (!blankFirst && words[0] == "#VRML" && words[1] == "V2.0" && words[2] == "utf8") {
    header.version = "2.0";
    return header;
  }
  static constexpr std::array<std::string_view, 6> x3dVersions = {"3.0", "3.1", "3.2",
                                                                  "3.3", "4.0", "4.1"};
  for (std::string_view version : x3dVersions) {
    if (!blankFirst && words[0] == "#X3D" && words[1].size() == 4 && words[1][0] == 'V' &&
        words[1].substr(1) == version && words[2] == "utf8") {
      header.x3d = true;
      header.version = std::string(version);
      return header;
    }
  }
  const std::string shown(line.substr(0, 40));
  if (line.starts_with("#VRML") || line.starts_with("#X3D"))
    header.error = "unsupported encoding: \"" + shown +
                   "\" (expected \"#VRML V2.0 utf8\" or \"#X3D V3.0 utf8\" … \"V4.1\")";
  else
    header.error = "unsupported encoding: no \"#VRML V2.0 utf8\" or \"#X3D V3.x utf8\" header";
  return header;
}

}  // namespace volscene
