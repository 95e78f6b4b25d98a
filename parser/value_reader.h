#pragma once
// Field values from text, for both encodings: the classic encoding's tokens and the X3D XML
// encoding's attribute values. Internal to the parser.
#include <functional>
#include <memory>
#include <string>

#include "nodes/field.h"
#include "parser/diagnostics.h"
#include "parser/parser.h"
#include "parser/tokenizer.h"

namespace volscene {

/// Reads SF/MF values other than SFNode/MFNode from a token stream. In the classic
/// encoding an MF value is one value or a bracketed list; in the XML encoding an attribute
/// holds exactly one value, or an unbracketed list, and nothing after it.
class ValueReader {
 public:
  enum class Encoding : uint8_t { classic, xml };

  /// Where a token was written: its own line and column in `file` unless `locate` says
  /// otherwise (an XML attribute value is tokenized apart from the file that holds it).
  using Locate = std::function<SourceLocation(const Token&)>;
  ValueReader(Tokenizer& tokens, Diagnostics& diagnostics, std::shared_ptr<const std::string> file,
              const ParseOptions& options, Encoding encoding, Locate locate = {})
      : tokens_(tokens),
        diagnostics_(diagnostics),
        file_(std::move(file)),
        options_(options),
        encoding_(encoding),
        locate_(std::move(locate)) {}

  /// Reads a value of `type` (not SFNode/MFNode) into `out`; false after a located error.
  /// `where` names the field in messages ("Transform.translation").
  bool read(FieldValue& out, FieldType type, const std::string& where);
  bool readReal(double& out, const std::string& where);
  bool readString(std::string& out, const std::string& where);

  SourceLocation at(const Token& t) const;
  /// "string \"abc\"", "end of file", the token quoted otherwise.
  static std::string describe(const Token& t);

 private:
  struct Context {
    const std::string& where;
    FieldType type;
  };
  bool mismatch(const Context& c);
  void error(const Token& t, std::string message) { diagnostics_.error(at(t), std::move(message)); }
  bool readBool(bool& out, const Context& c);
  bool readInt(int32_t& out, const Context& c);
  template <class T>
  bool readRealAs(T& out, const Context& c);
  template <int N, class T>
  bool readVec(glm::vec<N, T>& out, const Context& c);
  template <int N, class T>
  bool readMatrix(glm::mat<N, N, T>& out, const Context& c);
  bool readStringToken(std::string& out, const Context& c);
  bool readRotation(Rotation& out, const Context& c);
  bool readImage(PixelImage& out, const Context& c);
  template <class T, class Read>
  bool readList(FieldValue& out, Read read);
  template <class T, class Read>
  bool readSingle(FieldValue& out, Read read);
  bool atListEnd();

  Tokenizer& tokens_;
  Diagnostics& diagnostics_;
  std::shared_ptr<const std::string> file_;
  const ParseOptions& options_;
  Encoding encoding_;
  Locate locate_;
};

}  // namespace volscene
