// Problems found in a file, each at its position, reported together: config and grammar errors
// print as "file:line:column: error: message", the way compilers do, so editors jump to them.
// Header-only: the installed grammar library's errors derive from DiagnosticError.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace beckon::text {

struct Diagnostic {
  std::string file;
  int line = 0;    // 1-based; 0 when not known
  int column = 0;  // 1-based
  std::string message;

  // "file:line:column: error: message" ("file: error: message" without a position).
  std::string str() const {
    std::string out = file;
    if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
    return out + ": error: " + message;
  }
};

// Thrown with every problem found; what() is one diagnostic per line.
class DiagnosticError : public std::runtime_error {
 public:
  explicit DiagnosticError(std::vector<Diagnostic> diagnostics)
      : std::runtime_error(joined(diagnostics, "\n", true)), diagnostics_(std::move(diagnostics)) {}
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  // Every diagnostic on one line, joined by "; " (for health errors and log lines).
  std::string summary() const {
    const std::string text = joined(diagnostics_, "; ", false);
    return text.empty() ? std::string(what()) : text;
  }

 private:
  static std::string joined(const std::vector<Diagnostic>& diagnostics, const char* separator, bool trailing) {
    std::string out;
    for (const Diagnostic& d : diagnostics) out += (out.empty() || trailing ? "" : separator) + d.str() + (trailing ? separator : "");
    return out;
  }

  std::vector<Diagnostic> diagnostics_;
};

}  // namespace beckon::text
