#include "xpmc/model/diagnostic.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "xpmc/model/escape.hpp"

namespace xpmc::model {

std::string_view to_string(Severity severity) noexcept {
  switch (severity) {
    case Severity::note: return "note";
    case Severity::warning: return "warning";
    case Severity::error: return "error";
  }
  return "error";
}

Diagnostic& Diagnostics::report(Severity severity, std::string code, SourceRange range, std::string message) {
  items_.push_back(Diagnostic{severity, std::move(code), std::move(message), range, {}, nullptr});
  return items_.back();
}

std::size_t Diagnostics::error_count() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(items_.begin(), items_.end(), [](const Diagnostic& d) { return d.severity == Severity::error; }));
}

std::size_t Diagnostics::warning_count() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(items_.begin(), items_.end(), [](const Diagnostic& d) { return d.severity == Severity::warning; }));
}

void Diagnostics::promote_warnings(std::string_view prefix) {
  for (auto& d : items_) {
    if (d.severity == Severity::warning && std::string_view(d.code).starts_with(prefix)) d.severity = Severity::error;
  }
}

namespace {

using escape::utf8_length;

// The source line, then a caret line that keeps the line's tabs so the caret
// lands under the right character in any terminal. Valid UTF-8 is shown as
// is and takes one column; control characters and invalid bytes show as '?'.
void append_excerpt(std::string& out, const SourceFile& file, const SourceRange& range) {
  const std::string_view line = file.line_text(range.begin.line);
  const std::size_t caret_begin = std::min<std::size_t>(range.begin.column - 1, line.size());
  const std::size_t caret_end = std::min<std::size_t>(caret_begin + std::max<std::uint32_t>(range.length, 1), line.size());
  std::string shown, marks;
  for (std::size_t i = 0; i < line.size();) {
    const std::size_t n = utf8_length(line, i);
    const char c = line[i];
    if (n == 1 && c == '\t') {
      shown.push_back('\t');
    } else if (n == 0 || (n == 1 && (static_cast<unsigned char>(c) < 0x20 || c == 0x7f))) {
      shown.push_back('?');
    } else {
      shown.append(line.substr(i, n));
    }
    if (i < caret_begin) {
      marks.push_back(c == '\t' ? '\t' : ' ');
    } else if (i < caret_end) {
      marks.push_back(i == caret_begin ? '^' : '~');
    }
    i += n == 0 ? 1 : n;
  }
  if (caret_begin >= line.size()) marks.push_back('^');  // at the end of the line
  out += fmt::format("  {}\n  {}\n", shown, marks);
}

}  // namespace

std::string render(const Diagnostic& d, const SourceFile& in) {
  const SourceFile& file = d.file ? *d.file : in;
  std::string out = fmt::format("{}:{}:{}: {}: {}", file.name(), d.range.begin.line, d.range.begin.column,
                                to_string(d.severity), d.message);
  if (!d.code.empty()) out += fmt::format(" [{}]", d.code);
  out.push_back('\n');
  append_excerpt(out, file, d.range);
  for (const auto& note : d.notes) {
    out += fmt::format("{}:{}:{}: note: {}\n", file.name(), note.range.begin.line, note.range.begin.column,
                       note.message);
    append_excerpt(out, file, note.range);
  }
  return out;
}

std::string render(const Diagnostics& diagnostics, const SourceFile& file) {
  std::string out;
  for (const auto& d : diagnostics.all()) out += render(d, file);
  return out;
}

}  // namespace xpmc::model
