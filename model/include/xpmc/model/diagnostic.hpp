// Compiler-style diagnostics: `file:line:col: severity: message [code]`,
// followed by the source line and a caret under the offending range.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/model/source.hpp"

namespace xpmc::model {

enum class Severity { note, warning, error };

std::string_view to_string(Severity severity) noexcept;

/// A secondary location attached to a diagnostic ("previous definition is here").
struct DiagnosticNote {
  SourceRange range;
  std::string message;
};

struct Diagnostic {
  Severity severity = Severity::error;
  /// Stable identifier of the kind of problem, e.g. "lenient-program-comma";
  /// docs/lulu-language.md lists every code.
  std::string code;
  std::string message;
  SourceRange range;
  std::vector<DiagnosticNote> notes;
  /// The file the range (and the notes) are in, when it is not the one the
  /// diagnostics are rendered against: a profile's name found wrong while
  /// a loop resolves it against its colony, say.
  std::shared_ptr<const SourceFile> file;
};

/// Collects diagnostics in the order they are found.
class Diagnostics {
 public:
  Diagnostic& report(Severity severity, std::string code, SourceRange range, std::string message);
  Diagnostic& error(std::string code, SourceRange range, std::string message) {
    return report(Severity::error, std::move(code), range, std::move(message));
  }
  Diagnostic& warning(std::string code, SourceRange range, std::string message) {
    return report(Severity::warning, std::move(code), range, std::move(message));
  }

  const std::vector<Diagnostic>& all() const noexcept { return items_; }
  std::size_t error_count() const noexcept;
  std::size_t warning_count() const noexcept;
  bool has_errors() const noexcept { return error_count() != 0; }

  /// Turns every warning whose code starts with `prefix` into an error
  /// (used by --strict for the Lulu leniencies).
  void promote_warnings(std::string_view prefix);

 private:
  std::vector<Diagnostic> items_;
};

/// Renders one diagnostic with its source line and caret, like a compiler,
/// in `file`, or in its own file when it has one.
std::string render(const Diagnostic& diagnostic, const SourceFile& file);
/// Renders all diagnostics, in order, each ending with a newline.
std::string render(const Diagnostics& diagnostics, const SourceFile& file);

}  // namespace xpmc::model
