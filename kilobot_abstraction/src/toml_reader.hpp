// Reading the project's TOML files (profiles, scenarios): every value is
// checked for its type, and every problem is reported at the value's line
// and column in the file. Internal to kilobot_abstraction.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

// toml++ header-only: nothing to link or export.
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>

#include "xpmc/kilobot_abstraction/toml_text.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::kilobot {

class TomlReader {
 protected:
  TomlReader(const model::SourceFile& file, model::Diagnostics& d, std::string code)
      : file_(file), d_(d), code_(std::move(code)) {}

  model::SourceRange at(const toml::source_position& pos) const { return file_.range_at(pos.line, pos.column); }
  /// The text passes toml_text.hpp's check (what toml++ must not see);
  /// else an error of `syntax_code` at the problem.
  bool text_ok(const char* syntax_code) {
    if (const auto p = toml_text_problem(file_.text())) {
      d_.error(syntax_code, file_.range_at(p->line, p->column), p->message);
      return false;
    }
    return true;
  }
  // The value's whole extent when it stays on one line, else its start.
  model::SourceRange range_of(const toml::source_region& region) const {
    model::SourceRange r = at(region.begin);
    const model::SourceRange end = at(region.end);
    if (end.begin.line == r.begin.line && end.begin.offset > r.begin.offset) {
      r.length = end.begin.offset - r.begin.offset;
    }
    return r;
  }
  model::SourceRange range_of(const toml::node& n) const { return range_of(n.source()); }
  model::SourceRange range_of(const toml::key& k) const { return range_of(k.source()); }
  void error(const toml::node* node, std::string message) {
    d_.error(code_, node ? at(node->source().begin) : model::SourceRange{}, std::move(message));
  }
  std::string string_or(const toml::table& t, std::string_view key, std::string fallback) {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    if (auto s = n->value<std::string>()) return *s;
    error(n, fmt::format("'{}' must be a string", key));
    return fallback;
  }
  std::optional<std::string> string_value(const toml::node& n, std::string_view what) {
    if (auto s = n.value<std::string>()) {
      if (!s->empty()) return s;
    }
    error(&n, fmt::format("'{}' must be a non-empty string", what));
    return std::nullopt;
  }
  std::optional<std::int64_t> integer_value(const toml::node& n, std::string_view what, std::int64_t lo,
                                            std::int64_t hi) {
    if (auto v = n.value_exact<std::int64_t>()) {
      if (*v >= lo && *v <= hi) return v;
    }
    error(&n, fmt::format("'{}' must be an integer from {} to {}", what, lo, hi));
    return std::nullopt;
  }
  std::vector<std::string> strings(const toml::node& n, std::string_view what) {
    std::vector<std::string> out;
    const toml::array* a = n.as_array();
    if (!a || a->empty()) {
      error(&n, fmt::format("'{}' must be a non-empty array of strings", what));
      return out;
    }
    for (const auto& item : *a) {
      if (auto s = string_value(item, what)) out.push_back(*s);
    }
    return out;
  }


  const model::SourceFile& file_;
  model::Diagnostics& d_;
  std::string code_;
};

}  // namespace xpmc::kilobot
