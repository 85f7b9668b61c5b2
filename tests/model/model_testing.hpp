// Helpers shared by the model library's unit tests: parse or load Lulu
// text given inline, and look diagnostics up by code.
#pragma once

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/lexer.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/parser.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::testing {

using namespace xpmc::model;

/// The result of parsing inline text; the SourceFile is kept alive because
/// tokens view into it.
struct Parsed {
  std::unique_ptr<SourceFile> file;
  Diagnostics diagnostics;
  std::optional<Model> model;
};

inline Parsed parse_text(std::string text) {
  Parsed p;
  p.file = std::make_unique<SourceFile>("test.lulu", std::move(text));
  p.model = parse(*p.file, p.diagnostics);
  return p;
}

struct Lexed {
  std::unique_ptr<SourceFile> file;
  Diagnostics diagnostics;
  std::vector<Token> tokens;
};

inline Lexed lex_text(std::string text) {
  Lexed l;
  l.file = std::make_unique<SourceFile>("test.lulu", std::move(text));
  l.tokens = lex(*l.file, l.diagnostics);
  return l;
}

struct Loaded {
  std::unique_ptr<SourceFile> file;
  LoadResult result;
};

inline Loaded load_text(std::string text, const LoadOptions& options = {}) {
  Loaded l;
  l.file = std::make_unique<SourceFile>("test.lulu", std::move(text));
  l.result = load(*l.file, options);
  return l;
}

/// Parses then validates `text` with `options` (no external inputs by default).
inline Parsed validate_text(std::string text, const ValidateOptions& options = {}) {
  Parsed p = parse_text(std::move(text));
  if (p.model) validate(*p.model, p.diagnostics, options);
  return p;
}

inline std::vector<std::string> codes(const Diagnostics& diagnostics) {
  std::vector<std::string> out;
  for (const auto& d : diagnostics.all()) out.push_back(d.code);
  return out;
}

inline std::vector<const Diagnostic*> with_code(const Diagnostics& diagnostics, std::string_view code) {
  std::vector<const Diagnostic*> out;
  for (const auto& d : diagnostics.all()) {
    if (d.code == code) out.push_back(&d);
  }
  return out;
}

inline std::size_t count_code(const Diagnostics& diagnostics, std::string_view code) {
  return with_code(diagnostics, code).size();
}

/// Every diagnostic, one per line, for failure messages.
inline std::string dump(const Diagnostics& diagnostics) {
  std::string out;
  for (const auto& d : diagnostics.all()) {
    out += std::string(to_string(d.severity)) + " [" + d.code + "] " + std::to_string(d.range.begin.line) + ":" +
           std::to_string(d.range.begin.column) + " " + d.message + "\n";
  }
  return out;
}

inline SourceLocation loc(std::uint32_t offset, std::uint32_t line, std::uint32_t column) {
  return SourceLocation{offset, line, column};
}

/// The text a range covers.
inline std::string_view text_of(const SourceFile& file, const SourceRange& range) {
  return std::string_view(file.text()).substr(range.begin.offset, range.length);
}

/// Program counts of the agents of `colony`, in definition order.
inline std::vector<std::size_t> program_counts(const Colony& colony) {
  std::vector<std::size_t> out;
  for (const auto& a : colony.agents) out.push_back(a.programs.size());
  return out;
}

inline std::vector<std::string> values(const std::vector<Name>& names) {
  std::vector<std::string> out;
  for (const auto& n : names) out.push_back(n.value);
  return out;
}

inline std::vector<std::string> agent_names(const Colony& colony) {
  std::vector<std::string> out;
  for (const auto& a : colony.agents) out.push_back(a.name.value);
  return out;
}

}  // namespace xpmc::testing
