#include "parser/tokenizer.h"

#include <gtest/gtest.h>

#include <vector>

namespace volscene {
namespace {

std::vector<Token> tokenize(std::string_view text, bool x3d = false) {
  Tokenizer tokenizer(text, x3d);
  std::vector<Token> out;
  for (Token t = tokenizer.next(); t.kind != TokenKind::end; t = tokenizer.next()) out.push_back(t);
  return out;
}

TEST(Tokenizer, CommentsAndCommasAreBlank) {
  auto tokens = tokenize("#VRML V2.0 utf8\nDEF a,b # comment { }\n  [ ]");
  ASSERT_EQ(tokens.size(), 5u);
  EXPECT_EQ(tokens[0].text, "DEF");
  EXPECT_EQ(tokens[0].line, 2u);
  EXPECT_EQ(tokens[0].column, 1u);
  EXPECT_EQ(tokens[2].text, "b");
  EXPECT_EQ(tokens[2].column, 7u);
  EXPECT_EQ(tokens[3].kind, TokenKind::leftBracket);
  EXPECT_EQ(tokens[3].line, 3u);
  EXPECT_EQ(tokens[3].column, 3u);
}

TEST(Tokenizer, NumbersOfEveryForm) {
  auto tokens = tokenize("1 -2 +3.5 .25 -.5 1e-3 6.02E+23 0x1F");
  ASSERT_EQ(tokens.size(), 8u);
  for (const Token& t : tokens) EXPECT_EQ(t.kind, TokenKind::number) << t.text;
  EXPECT_EQ(tokens[3].text, ".25");
  EXPECT_EQ(tokens[6].text, "6.02E+23");
  EXPECT_EQ(tokens[7].text, "0x1F");
}

TEST(Tokenizer, IdentifiersFollowTheStandard) {
  // UTF-8, '-' and '+' inside, ':' in VRML97 but not in X3D; '.' always splits.
  auto tokens = tokenize("Ärger FROM-NODE.val_changed a+b:c");
  ASSERT_EQ(tokens.size(), 5u);
  EXPECT_EQ(tokens[0].text, "Ärger");
  EXPECT_EQ(tokens[1].text, "FROM-NODE");
  EXPECT_EQ(tokens[2].kind, TokenKind::period);
  EXPECT_EQ(tokens[2].column, 16u);  // "Ärger" is five characters, six bytes
  EXPECT_EQ(tokens[4].text, "a+b:c");
  auto x3d = tokenize("Grouping:2", true);
  ASSERT_EQ(x3d.size(), 3u);
  EXPECT_EQ(x3d[1].kind, TokenKind::colon);
}

TEST(Tokenizer, StringsKeepEscapesUntilUnescaped) {
  auto tokens = tokenize(R"("say \"hi\" \\ now" "")");
  ASSERT_EQ(tokens.size(), 2u);
  EXPECT_EQ(tokens[0].kind, TokenKind::string);
  EXPECT_EQ(unescapeString(tokens[0].text), R"(say "hi" \ now)");
  EXPECT_EQ(tokens[1].text, "");
  auto open = tokenize("\"never closed");
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].kind, TokenKind::error);
}

TEST(Tokenizer, CrlfCountsOneLine) {
  auto tokens = tokenize("a\r\nb\rc\n\nd");
  ASSERT_EQ(tokens.size(), 4u);
  EXPECT_EQ(tokens[1].line, 2u);
  EXPECT_EQ(tokens[2].line, 3u);
  EXPECT_EQ(tokens[3].line, 5u);
}

TEST(Tokenizer, BadCharactersAreErrorTokens) {
  auto tokens = tokenize("a 'b \\");
  ASSERT_EQ(tokens.size(), 4u);
  EXPECT_EQ(tokens[1].kind, TokenKind::error);
  EXPECT_EQ(tokens[1].text, "'");
  EXPECT_EQ(tokens[3].kind, TokenKind::error);
}

TEST(TokenizerHeader, AcceptsTheStandardForms) {
  EXPECT_EQ(readHeader("#VRML V2.0 utf8\n").error, "");
  EXPECT_EQ(readHeader("#VRML V2.0 utf8   \r\nGroup {}").error, "");
  EXPECT_EQ(readHeader("#VRML V2.0 utf8 made by hand\n").error, "");
  Header bom = readHeader("\xEF\xBB\xBF#X3D V3.3 utf8\n");
  EXPECT_EQ(bom.error, "");
  EXPECT_TRUE(bom.x3d);
  EXPECT_EQ(bom.version, "3.3");
  EXPECT_EQ(bom.bomSize, 3u);
  EXPECT_EQ(readHeader("#X3D V4.1 utf8").version, "4.1");
}

TEST(TokenizerHeader, RejectsOtherEncodings) {
  for (std::string_view text :
       {std::string_view("#VRML V1.0 ascii\n"), std::string_view("#X3D V3.0 utf16\n"),
        std::string_view("#X3D V5.0 utf8\n"), std::string_view("\xFF\xFE#\0V\0", 6),
        std::string_view("Group {}\n")}) {
    Header h = readHeader(text);
    EXPECT_TRUE(h.error.starts_with("unsupported encoding")) << text << ": " << h.error;
  }
}

}  // namespace
}  // namespace volscene
