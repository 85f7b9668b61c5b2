#include "report_spec.hpp"

#include <algorithm>
#include <array>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "option_names.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/model/suggest.hpp"
#include "xpmc/smt/bmc.hpp"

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
        if (text(value, k, s.model)) s.model = controller(value, s.model);
      } else if (k == "properties") {
        for (auto& [node, p] : texts(value, k)) s.properties.push_back(existing(*node, p));
      } else if (k == "verify") {
        if (const auto* v = table(value, k)) read_verify(*v, s);
      } else if (k == "compare") {
        if (const auto* v = table(value, k)) read_compare(*v, s);
      } else if (k == "pictures") {
        if (const auto* v = table(value, k)) read_pictures(*v, s);
      } else {
        unknown(key, k, {"title", "model", "properties", "verify", "compare", "pictures"});
      }
    }
    check_paths();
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
        choice(value, k, model::kModeNames.names(), s.mode);
      } else if (k == "engine") {
        choice(value, k, kEngineNames.names(), s.engine);
      } else if (k == "theory") {
        choice(value, k, smt::kTheoryNames.names(), s.theory);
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
        if (text(value, k, s.profile)) s.profile = existing(value, s.profile);
      } else {
        unknown(key, k, {"mode", "engine", "theory", "depth", "induction", "max_states", "count_bound", "time_limit",
                         "profile"});
      }
    }
  }

  void read_compare(const toml::table& t, ReportSpec& s) {
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "controller") {
        if (text(value, k, s.compare)) s.compare = controller(value, s.compare);
      } else if (k == "observe") {
        if (text(value, k, s.observe)) observed(value, s.observe);
      } else if (k == "scenario") {
        if (text(value, k, s.compare_scenario)) s.compare_scenario = existing(value, s.compare_scenario);
      } else if (k == "assume") {
        for (auto& [node, a] : texts(value, k)) s.assume.push_back(a == "slow" ? a : existing(*node, a));
      } else {
        unknown(key, k, {"controller", "observe", "scenario", "assume"});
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
        unknown(key, k, {"max_trace_states", "max_nodes"});
      }
    }
  }

  // A path as written, against the spec's folder; a built-in FSM as it is.
  std::string resolve(const std::string& path) const {
    if (path.starts_with("fsm:") || std::filesystem::path(path).is_absolute() || folder_.empty()) return path;
    return (folder_ / path).lexically_normal().string();
  }
  // A file the spec names, resolved; checked once the whole spec is read
  // (check_paths), at the value that names it.
  std::string existing(const toml::node& where, const std::string& path) {
    std::string resolved = resolve(path);
    paths_.push_back({&where, path, resolved});
    return resolved;
  }
  // A controller: a built-in FSM (fsm:NAME) or a file.
  std::string controller(const toml::node& where, const std::string& spec) {
    if (!spec.starts_with("fsm:")) return existing(where, spec);
    const std::string name = spec.substr(4);
    const auto known = kilobot::builtin_fsm_names();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      error(&where, fmt::format("there is no built-in FSM '{}'{} (the built-in ones: fsm:{})", name,
                                model::did_you_mean(name, known), fmt::join(known, ", fsm:")));
    }
    return spec;
  }
  // `observe`: a comma list of led, motion and sent.
  void observed(const toml::node& where, const std::string& list) {
    constexpr std::array<std::string_view, 3> kObservable{"led", "motion", "sent"};
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = list.find(',', start);
      const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (std::find(kObservable.begin(), kObservable.end(), item) == kObservable.end()) {
        error(&where, fmt::format("'observe' is a comma list of led, motion and sent; '{}' is none of them{}", item,
                                  model::did_you_mean(item, kObservable)));
        return;
      }
      if (comma == std::string::npos) return;
      start = comma + 1;
    }
  }
  // Every file named must be there, as a file: else an error at its value,
  // with the nearest name in its folder.
  void check_paths() {
    for (const auto& p : paths_) {
      std::error_code ec;
      const std::filesystem::path path(p.resolved);
      const auto status = std::filesystem::status(path, ec);
      if (!ec && std::filesystem::is_regular_file(status)) continue;
      if (!ec && std::filesystem::exists(status)) {
        error(p.where, fmt::format("'{}' is not a file ({})", p.written, p.resolved));
        continue;
      }
      model::NearestName near(path.filename().string());
      const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
      std::size_t seen = 0;
      for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end && seen < 10000;
           it.increment(ec), ++seen) {
        near.consider(it->path().filename().string());
      }
      const std::string hint =
          near.found() ? fmt::format(": did you mean '{}'?", (std::filesystem::path(p.written).parent_path() / near.best()).string())
                       : std::string();
      error(p.where, fmt::format("no file '{}'{}{}", p.written,
                                 p.resolved == p.written ? std::string() : fmt::format(" (at {})", p.resolved), hint));
    }
  }

  model::SourceRange at(const toml::source_position& pos) const { return file_.range_at(pos.line, pos.column); }
  void error(const toml::node* node, std::string message) {
    d_.error("report-value", node ? at(node->source().begin) : model::SourceRange{}, std::move(message));
  }
  void unknown(const toml::key& at_key, std::string_view key, std::initializer_list<std::string_view> known) {
    d_.error("report-value", at(at_key.source().begin),
             fmt::format("unknown key '{}'{} (known: {})", key, model::did_you_mean(key, known),
                         fmt::join(known, ", ")));
  }
  bool text(const toml::node& n, std::string_view key, std::string& out) {
    if (auto s = n.value<std::string>(); s && !s->empty()) {
      out = *s;
      return true;
    }
    error(&n, fmt::format("'{}' must be a non-empty string", key));
    return false;
  }
  // Each string with its node.
  std::vector<std::pair<const toml::node*, std::string>> texts(const toml::node& n, std::string_view key) {
    std::vector<std::pair<const toml::node*, std::string>> out;
    if (n.value<std::string>().has_value()) {  // one string for a list of one
      std::string one;
      if (text(n, key, one)) out.emplace_back(&n, one);
      return out;
    }
    const toml::array* a = n.as_array();
    if (!a || a->empty()) {
      error(&n, fmt::format("'{}' must be a string or a non-empty array of strings", key));
      return out;
    }
    for (const auto& item : *a) {
      std::string one;
      if (text(item, key, one)) out.emplace_back(&item, one);
    }
    return out;
  }
  void choice(const toml::node& n, std::string_view key, const std::vector<std::string>& allowed,
              std::string& out) {
    std::string v;
    if (!text(n, key, v)) return;
    for (auto a : allowed) {
      if (v == a) {
        out = v;
        return;
      }
    }
    error(&n, fmt::format("'{}' must be one of {}{}", key, fmt::join(allowed, ", "), model::did_you_mean(v, allowed)));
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

  struct NamedPath {
    const toml::node* where;
    std::string written, resolved;
  };

  const model::SourceFile& file_;
  model::Diagnostics& d_;
  std::filesystem::path folder_;
  std::vector<NamedPath> paths_;
};

}  // namespace

std::optional<ReportSpec> parse_report_spec(const model::SourceFile& file, model::Diagnostics& diagnostics) {
  return SpecReader(file, diagnostics).read();
}

}  // namespace xpmc::cli
