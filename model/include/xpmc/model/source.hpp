// Source text with line tables, and positions inside it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace xpmc::model {

/// A position in a source file. `line` and `column` are 1-based; `column`
/// counts bytes (a tab is one column). `offset` is the 0-based byte offset.
struct SourceLocation {
  std::uint32_t offset = 0;
  std::uint32_t line = 1;
  std::uint32_t column = 1;
  friend bool operator==(const SourceLocation&, const SourceLocation&) = default;
};

/// A half-open byte range [begin, begin + length).
struct SourceRange {
  SourceLocation begin;
  std::uint32_t length = 0;
  friend bool operator==(const SourceRange&, const SourceRange&) = default;
};

/// The text of one input, named as the user named it.
class SourceFile {
 public:
  SourceFile(std::string name, std::string text);

  const std::string& name() const noexcept { return name_; }
  const std::string& text() const noexcept { return text_; }

  /// The location of a byte offset (offsets past the end map to the end).
  SourceLocation location(std::uint32_t offset) const;
  /// Line `line` (1-based) without its line terminator.
  std::string_view line_text(std::uint32_t line) const;
  std::uint32_t line_count() const noexcept { return static_cast<std::uint32_t>(line_starts_.size()); }
  /// The one-character range at a 1-based line and a column counted in code
  /// points, as TOML and JSON parsers report them (our columns count bytes);
  /// a line past the end gives the end of the text, an empty range.
  SourceRange range_at(std::uint32_t line, std::uint32_t column_in_code_points) const;

 private:
  std::string name_;
  std::string text_;
  std::vector<std::uint32_t> line_starts_;
};

}  // namespace xpmc::model
