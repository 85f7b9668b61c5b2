#include "report_spec.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "xpmc/kilobot_abstraction/toml_text.hpp"

// toml++ header-only, without exceptions (as kilobot_abstraction reads it).
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>

namespace xpmc::cli {

namespace {

class SpecReader {
 public:
  SpecReader(const model::SourceFile& file, model::Diagnostics& d) : file_(file), d_(d) {
    folder_ = std::filesystem::path(file.name()).parent_path();
  }

  std::optional<ReportSpec> read() {
    // what toml++ 3.3 must not see (toml_text.hpp)
    if (const auto p = kilobot::toml_text_problem(file_.text())) {
      d_.error("report-syntax", file_.range_at(p->line, p->column), p->message);
      return std::nullopt;
    }
    auto parsed = toml::parse(std::string_view(file_.text()), file_.name());
    if (!parsed) {
      const auto& e = parsed.error();
      d_.error("report-syntax", at(e.source().begin), std::string(e.description()));
      return std::nullopt;
    }
    const toml::table& t = parsed.table();
    ReportSpec s;
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "title") {
        text(value, k, s.title);
      } else if (k == "model") {
        if (text(value, k, s.model)) s.model = resolve(s.model);
      } else if (k == "properties") {
        for (auto& p : texts(value, k)) s.properties.push_back(resolve(p));
      } else if (k == "verify") {
        if (const auto* v = table(value, k)) read_verify(*v, s);
      } else if (k == "compare") {
        if (const auto* v = table(value, k)) read_compare(*v, s);
      } else if (k == "pictures") {
        if (const auto* v = table(value, k)) read_pictures(*v, s);
      } else {
        unknown(value, k, "title, model, properties, [verify], [compare], [pictures]");
      }
    }
    if (s.model.empty()) d_.error("report-value", {file_.location(0), 0}, "the spec names no 'model'");
    if (s.properties.empty()) {
      d_.error("report-value", {file_.location(0), 0}, "the spec names no 'properties' (a list of property files)");
    }
    if (s.title.empty()) s.title = fmt::format("xpmc report: {}", s.model);
    if (d_.has_errors()) return std::nullopt;
    return s;
  }

 private:
  void read_verify(const toml::table& t, ReportSpec& s) {
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "mode") {
        choice(value, k, {"lulu", "formal"}, s.mode);
      } else if (k == "engine") {
        choice(value, k, {"explicit", "smt", "both"}, s.engine);
      } else if (k == "theory") {
        choice(value, k, {"int", "bv"}, s.theory);
      } else if (k == "depth") {
        if (auto n = integer(value, k, 1, 100000)) s.depth = static_cast<std::uint32_t>(*n);
      } else if (k == "induction") {
        boolean(value, k, s.induction);
      } else if (k == "max_states") {
        if (auto n = integer(value, k, 0, std::int64_t{1} << 40)) s.max_states = static_cast<std::uint64_t>(*n);
      } else if (k == "count_bound") {
        if (auto n = integer(value, k, 1, 1 << 24)) s.count_bound = static_cast<std::uint32_t>(*n);
      } else if (k == "time_limit") {
        if (auto x = value.value<double>(); x && *x >= 0) {
          s.time_limit = *x;
        } else {
          error(&value, "'time_limit' must be a number of seconds, 0 or more");
        }
      } else if (k == "profile") {
        if (text(value, k, s.profile)) s.profile = resolve(s.profile);
      } else {
        unknown(value, k, "mode, engine, theory, depth, induction, max_states, count_bound, time_limit, profile");
      }
    }
  }

  void read_compare(const toml::table& t, ReportSpec& s) {
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "controller") {
        if (text(value, k, s.compare)) s.compare = resolve(s.compare);
      } else if (k == "observe") {
        text(value, k, s.observe);
      } else if (k == "scenario") {
        if (text(value, k, s.compare_scenario)) s.compare_scenario = resolve(s.compare_scenario);
      } else if (k == "assume") {
        for (auto& a : texts(value, k)) s.assume.push_back(a == "slow" ? a : resolve(a));
      } else {
        unknown(value, k, "controller, observe, scenario, assume");
      }
    }
    if (s.compare.empty()) error(&t, "[compare] names no 'controller'");
  }

  void read_pictures(const toml::table& t, ReportSpec& s) {
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "max_trace_states") {
        if (auto n = integer(value, k, 5, 10000)) s.max_trace_states = static_cast<std::size_t>(*n);
      } else if (k == "max_nodes") {
        if (auto n = integer(value, k, 1, 100000)) s.max_nodes = static_cast<std::size_t>(*n);
      } else {
        unknown(value, k, "max_trace_states, max_nodes");
      }
    }
  }

  // A path as written, against the spec's folder; a built-in FSM as it is.
  std::string resolve(const std::string& path) const {
    if (path.starts_with("fsm:") || std::filesystem::path(path).is_absolute() || folder_.empty()) return path;
    return (folder_ / path).lexically_normal().string();
  }

  model::SourceRange at(const toml::source_position& pos) const { return file_.range_at(pos.line, pos.column); }
  void error(const toml::node* node, std::string message) {
    d_.error("report-value", node ? at(node->source().begin) : model::SourceRange{}, std::move(message));
  }
  void unknown(const toml::node& node, std::string_view key, std::string_view known) {
    error(&node, fmt::format("unknown key '{}' (known: {})", key, known));
  }
  bool text(const toml::node& n, std::string_view key, std::string& out) {
    if (auto s = n.value<std::string>(); s && !s->empty()) {
      out = *s;
      return true;
    }
    error(&n, fmt::format("'{}' must be a non-empty string", key));
    return false;
  }
  std::vector<std::string> texts(const toml::node& n, std::string_view key) {
    std::vector<std::string> out;
    if (const auto* s = n.value<std::string>().has_value() ? &n : nullptr) {  // one string for a list of one
      std::string one;
      if (text(*s, key, one)) out.push_back(one);
      return out;
    }
    const toml::array* a = n.as_array();
    if (!a || a->empty()) {
      error(&n, fmt::format("'{}' must be a string or a non-empty array of strings", key));
      return out;
    }
    for (const auto& item : *a) {
      std::string one;
      if (text(item, key, one)) out.push_back(one);
    }
    return out;
  }
  void choice(const toml::node& n, std::string_view key, std::initializer_list<std::string_view> allowed,
              std::string& out) {
    std::string v;
    if (!text(n, key, v)) return;
    for (auto a : allowed) {
      if (v == a) {
        out = v;
        return;
      }
    }
    error(&n, fmt::format("'{}' must be one of {}", key, fmt::join(allowed, ", ")));
  }
  std::optional<std::int64_t> integer(const toml::node& n, std::string_view key, std::int64_t lo, std::int64_t hi) {
    if (auto v = n.value_exact<std::int64_t>(); v && *v >= lo && *v <= hi) return v;
    error(&n, fmt::format("'{}' must be an integer from {} to {}", key, lo, hi));
    return std::nullopt;
  }
  void boolean(const toml::node& n, std::string_view key, bool& out) {
    if (auto v = n.value_exact<bool>()) {
      out = *v;
      return;
    }
    error(&n, fmt::format("'{}' must be true or false", key));
  }
  const toml::table* table(const toml::node& n, std::string_view key) {
    if (const auto* t = n.as_table()) return t;
    error(&n, fmt::format("'{}' must be a table ([{}])", key, key));
    return nullptr;
  }

  const model::SourceFile& file_;
  model::Diagnostics& d_;
  std::filesystem::path folder_;
};

}  // namespace

std::optional<ReportSpec> parse_report_spec(const model::SourceFile& file, model::Diagnostics& diagnostics) {
  return SpecReader(file, diagnostics).read();
}

}  // namespace xpmc::cli
