#pragma once

#include <string>
#include <vector>

#include "nodes/source_location.h"

namespace volscene {

/// How bad a diagnostic is.
enum class Severity { warning, error };

/// One located message, printed as `file:line:column: error|warning: message`.
struct Diagnostic {
  Severity severity = Severity::error;
  SourceLocation location;
  std::string message;

  /// The message in the `file:line:column: severity: message` form.
  std::string str() const;
};

/// Collects warnings and errors in the order they were found; never throws or exits.
class Diagnostics {
 public:
  void error(const SourceLocation& where, std::string message);
  void warning(const SourceLocation& where, std::string message);
  /// Adds a warning only the first time `key` is seen (one warning per node type, say).
  void warnOnce(const std::string& key, const SourceLocation& where, std::string message);
  void append(const Diagnostics& other);

  const std::vector<Diagnostic>& all() const { return items_; }
  size_t errorCount() const { return errors_; }
  size_t warningCount() const { return items_.size() - errors_; }
  bool hasErrors() const { return errors_ > 0; }
  /// Every diagnostic, one per line.
  std::string str() const;

 private:
  std::vector<Diagnostic> items_;
  std::vector<std::string> onceKeys_;
  size_t errors_ = 0;
};

}  // namespace volscene
