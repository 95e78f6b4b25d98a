#include "parser/diagnostics.h"

#include <algorithm>

namespace volscene {

std::string Diagnostic::str() const {
  std::string where = location.str();
  return where + (where.empty() ? "" : ": ") +
         (severity == Severity::error ? "error: " : "warning: ") + message;
}

void Diagnostics::error(const SourceLocation& where, std::string message) {
  items_.push_back({Severity::error, where, std::move(message)});
  ++errors_;
}

void Diagnostics::warning(const SourceLocation& where, std::string message) {
  items_.push_back({Severity::warning, where, std::move(message)});
}

void Diagnostics::warnOnce(const std::string& key, const SourceLocation& where,
                           std::string message) {
  if (std::find(onceKeys_.begin(), onceKeys_.end(), key) != onceKeys_.end()) return;
  onceKeys_.push_back(key);
  warning(where, std::move(message));
}

void Diagnostics::append(const Diagnostics& other) {
  for (const Diagnostic& d : other.items_) {
    items_.push_back(d);
    if (d.severity == Severity::error) ++errors_;
  }
}

std::string Diagnostics::str() const {
  std::string out;
  for (const Diagnostic& d : items_) out += d.str() + "\n";
  return out;
}

}  // namespace volscene
