// ActionTable, LtsBuilder, reachable_part and the Aldebaran (.aut) reader
// and writer.
#include "xpmc/fsm_export/lts.hpp"

#include <algorithm>
#include <charconv>
#include <deque>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <boost/iterator/transform_iterator.hpp>
#include <fmt/format.h>

namespace xpmc::fsm_export {

ActionTable::ActionTable() {
  names_.emplace_back("tau");
  ids_.emplace("tau", kTau);
}

ActionId ActionTable::intern(std::string_view name) {
  std::string key(name);
  if (const auto it = ids_.find(key); it != ids_.end()) return it->second;
  const auto id = static_cast<ActionId>(names_.size());
  if (id == kNone) throw std::length_error("ActionTable: too many actions");
  names_.push_back(key);
  ids_.emplace(std::move(key), id);
  return id;
}

ActionId ActionTable::find(std::string_view name) const {
  const auto it = ids_.find(std::string(name));
  return it == ids_.end() ? kNone : it->second;
}

void LtsBuilder::add_transition(StateId from, ActionId action, StateId to) {
  if (action >= actions_.size()) {
    throw std::out_of_range(fmt::format("LtsBuilder: action {} is not in the action table ({} actions)", action,
                                        actions_.size()));
  }
  if (from == std::numeric_limits<StateId>::max() || to == std::numeric_limits<StateId>::max()) {
    throw std::out_of_range("LtsBuilder: state number too large");
  }
  reserve_states(std::max(from, to) + 1);
  edges_.push_back(Edge{from, action, to});
}

namespace {

// Views of the builder's edges as the (source, target) pairs and the edge
// properties that the sorted-edges constructor of the CSR graph reads, so
// the edges are not copied once more.
struct EdgeEnds {
  template <class E>
  std::pair<StateId, StateId> operator()(const E& e) const {
    return {e.from, e.to};
  }
};
struct EdgeLabel {
  template <class E>
  Transition operator()(const E& e) const {
    return Transition{e.action};
  }
};

}  // namespace

Lts LtsBuilder::build() {
  // An LTS always has its initial state.
  reserve_states(initial_ + 1);
  // Sorted by (from, action, to): grouped by source (which the CSR
  // constructor needs), each state's transitions by action (which the
  // algorithms use to find all transitions with one label together), and
  // duplicates next to each other. Most producers (reachable_part,
  // quotient, the subset construction, the unions) add the transitions
  // source by source: then sorting each source's few transitions is enough,
  // several times faster than sorting them all.
  const auto by_action = [](const Edge& x, const Edge& y) {
    return x.action != y.action ? x.action < y.action : x.to < y.to;
  };
  const bool grouped =
      std::is_sorted(edges_.begin(), edges_.end(), [](const Edge& x, const Edge& y) { return x.from < y.from; });
  if (grouped) {
    for (auto first = edges_.begin(); first != edges_.end();) {
      auto last = first;
      while (last != edges_.end() && last->from == first->from) ++last;
      std::sort(first, last, by_action);
      first = last;
    }
  } else {
    std::sort(edges_.begin(), edges_.end(),
              [&](const Edge& x, const Edge& y) { return x.from != y.from ? x.from < y.from : by_action(x, y); });
  }
  edges_.erase(std::unique(edges_.begin(), edges_.end(),
                           [](const Edge& x, const Edge& y) {
                             return x.from == y.from && x.action == y.action && x.to == y.to;
                           }),
               edges_.end());
  const auto ends_begin = boost::make_transform_iterator(edges_.cbegin(), EdgeEnds{});
  const auto ends_end = boost::make_transform_iterator(edges_.cend(), EdgeEnds{});
  const auto labels = boost::make_transform_iterator(edges_.cbegin(), EdgeLabel{});
  LtsGraph graph(boost::edges_are_sorted, ends_begin, ends_end, labels, states_, edges_.size());
  Lts lts(std::move(graph), std::move(actions_), initial_);
  actions_ = ActionTable();
  states_ = 0;
  initial_ = 0;
  std::vector<Edge>().swap(edges_);
  return lts;
}

Lts reachable_part(const Lts& lts) {
  const auto n = static_cast<StateId>(lts.state_count());
  LtsBuilder builder(lts.actions());
  if (n == 0) return builder.build();
  constexpr StateId kUnseen = std::numeric_limits<StateId>::max();
  std::vector<StateId> renumber(n, kUnseen), order;
  order.reserve(n);
  renumber[lts.initial()] = 0;
  order.push_back(lts.initial());
  for (std::size_t i = 0; i < order.size(); ++i) {
    lts.for_each_out(order[i], [&](ActionId, StateId t) {
      if (renumber[t] == kUnseen) {
        renumber[t] = static_cast<StateId>(order.size());
        order.push_back(t);
      }
    });
  }
  builder.reserve_states(static_cast<StateId>(order.size()));
  builder.reserve_transitions(lts.transition_count());
  builder.set_initial(0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    lts.for_each_out(order[i], [&](ActionId a, StateId t) {
      builder.add_transition(static_cast<StateId>(i), a, renumber[t]);
    });
  }
  return builder.build();
}

void write_aut(std::ostream& out, const Lts& lts) {
  for (const auto& name : lts.actions().names()) {
    if (name.find_first_of("\n\r") != std::string::npos) {
      throw std::invalid_argument(
          fmt::format("write_aut: the action name \"{}\" holds a line break, which the .aut format cannot hold", name));
    }
  }
  fmt::memory_buffer buffer;
  fmt::format_to(std::back_inserter(buffer), "des ({},{},{})\n", lts.initial(), lts.transition_count(),
                 lts.state_count());
  const auto& names = lts.actions().names();
  const auto n = static_cast<StateId>(lts.state_count());
  for (StateId s = 0; s < n; ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId t) {
      fmt::format_to(std::back_inserter(buffer), "({},\"{}\",{})\n", s, names[a], t);
    });
    if (buffer.size() > (1u << 16)) {
      out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

namespace {

// A hand-written reader: the files are large (a line per transition), so it
// walks the text once with std::from_chars and keeps the labels it has seen
// as views into the text.
class AutReader {
 public:
  AutReader(const model::SourceFile& file, model::Diagnostics& diagnostics)
      : file_(file), text_(file.text()), diagnostics_(diagnostics) {}

  std::optional<Lts> read() {
    if (text_.size() >= std::numeric_limits<std::uint32_t>::max()) {
      error(0, 0, "the file is too large (4 GiB at most)");
      return std::nullopt;
    }
    if (!header()) return std::nullopt;
    std::uint64_t lines = 0;
    while (errors_ < kMaxErrors) {
      skip_blank_lines();
      if (pos_ >= text_.size()) break;
      ++lines;
      transition();
    }
    if (errors_ == 0 && lines != declared_transitions_) {
      error(header_begin_, header_length_,
            fmt::format("the header declares {} transitions but the file has {}", declared_transitions_, lines));
    }
    if (errors_ != 0) return std::nullopt;
    return builder_.build();
  }

 private:
  static constexpr std::size_t kMaxErrors = 20;

  void error(std::size_t offset, std::size_t length, std::string message) {
    if (errors_ == kMaxErrors) return;
    const auto begin = file_.location(static_cast<std::uint32_t>(offset));
    diagnostics_.error("aut-syntax", model::SourceRange{begin, static_cast<std::uint32_t>(std::max<std::size_t>(length, 1))},
                       std::move(message));
    if (++errors_ == kMaxErrors) {
      diagnostics_.report(model::Severity::note, "aut-syntax", model::SourceRange{begin, 1},
                          fmt::format("stopped reading after {} errors", kMaxErrors));
    }
  }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

  void skip_spaces() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  void skip_blank_lines() {
    while (pos_ < text_.size() && (is_space(text_[pos_]) || text_[pos_] == '\n')) ++pos_;
  }
  std::size_t line_end(std::size_t from) const {
    const auto end = text_.find('\n', from);
    return end == std::string_view::npos ? text_.size() : end;
  }
  // The length of the token at `at` for a caret (up to a delimiter).
  std::size_t token_length(std::size_t at, std::size_t end) const {
    std::size_t i = at;
    while (i < end && !is_space(text_[i]) && text_[i] != ',' && text_[i] != ')' && text_[i] != '(') ++i;
    return std::max<std::size_t>(i - at, 1);
  }

  bool expect(char c, std::size_t end, const char* what) {
    skip_spaces();
    if (pos_ < end && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    error(pos_, pos_ < end ? token_length(pos_, end) : 1,
          pos_ < end ? fmt::format("expected '{}' {}", c, what) : fmt::format("expected '{}' {}, found the end of the line", c, what));
    return false;
  }

  template <class T>
  bool number(std::size_t end, T& value, const char* what) {
    skip_spaces();
    const char* first = text_.data() + pos_;
    const char* last = text_.data() + end;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range) {
      error(pos_, static_cast<std::size_t>(ptr - first), fmt::format("{} is too large", what));
      return false;
    }
    if (ec != std::errc() || (first != last && *first == '-')) {
      error(pos_, pos_ < end ? token_length(pos_, end) : 1, fmt::format("expected {} (a number)", what));
      return false;
    }
    pos_ += static_cast<std::size_t>(ptr - first);
    return true;
  }

  bool header() {
    skip_blank_lines();
    header_begin_ = pos_;
    const std::size_t end = line_end(pos_);
    header_length_ = end - pos_;
    if (text_.compare(pos_, 3, "des") != 0) {
      error(pos_, pos_ < end ? token_length(pos_, end) : 1,
            "expected the header 'des (initial, transitions, states)'");
      return false;
    }
    pos_ += 3;
    std::uint64_t initial = 0, states = 0;
    if (!expect('(', end, "after 'des'") || !number(end, initial, "the initial state") ||
        !expect(',', end, "after the initial state") || !number(end, declared_transitions_, "the number of transitions") ||
        !expect(',', end, "after the number of transitions") || !number(end, states, "the number of states") ||
        !expect(')', end, "after the number of states")) {
      return false;
    }
    skip_spaces();
    if (pos_ < end) {
      error(pos_, end - pos_, "unexpected text after the header");
      return false;
    }
    if (states == 0) {
      error(header_begin_, header_length_, "an LTS has at least one state (its initial state)");
      return false;
    }
    if (states >= std::numeric_limits<StateId>::max()) {
      error(header_begin_, header_length_, fmt::format("{} states is more than this tool handles", states));
      return false;
    }
    if (initial >= states) {
      error(header_begin_, header_length_,
            fmt::format("the initial state {} is not one of the {} states (0..{})", initial, states, states - 1));
      return false;
    }
    states_ = static_cast<StateId>(states);
    builder_.reserve_states(states_);
    // A transition line takes 7 bytes at least: no more room than the file
    // can fill, whatever the header says.
    builder_.reserve_transitions(static_cast<std::size_t>(std::min<std::uint64_t>(declared_transitions_, text_.size() / 7)));
    builder_.set_initial(static_cast<StateId>(initial));
    pos_ = end;
    return true;
  }

  bool state(std::size_t end, StateId& s, const char* what) {
    skip_spaces();
    const std::size_t at = pos_;
    std::uint64_t value = 0;
    if (!number(end, value, what)) return false;
    if (value >= states_) {
      error(at, pos_ - at, fmt::format("{} {} is not one of the {} states declared in the header", what, value, states_));
      return false;
    }
    s = static_cast<StateId>(value);
    return true;
  }

  // One line `(from, label, to)`; on an error the rest of the line is
  // skipped.
  void transition() {
    const std::size_t end = line_end(pos_);
    parse_transition(end);
    pos_ = end;
  }

  void parse_transition(std::size_t end) {
    StateId from = 0, to = 0;
    if (!expect('(', end, "at the start of a transition") || !state(end, from, "the source state") ||
        !expect(',', end, "after the source state")) {
      return;
    }
    // The label runs to the last comma of the line: everything after it is
    // the target state and the closing parenthesis.
    const std::size_t last_comma = text_.rfind(',', end == 0 ? 0 : end - 1);
    if (last_comma == std::string_view::npos || last_comma < pos_) {
      error(pos_, end > pos_ ? end - pos_ : 1, "expected a label and the target state ('label, to)')");
      return;
    }
    std::size_t label_begin = pos_, label_end = last_comma;
    while (label_begin < label_end && is_space(text_[label_begin])) ++label_begin;
    while (label_end > label_begin && is_space(text_[label_end - 1])) --label_end;
    std::string_view label = text_.substr(label_begin, label_end - label_begin);
    if (label.empty()) {
      error(label_begin, 1, "expected a label");
      return;
    }
    if (label.front() == '"') {
      if (label.size() < 2 || label.back() != '"') {
        error(label_begin, label.size(), "a quoted label must end with '\"' before the last comma of the line");
        return;
      }
      label = label.substr(1, label.size() - 2);
      if (label.empty()) {
        error(label_begin, 2, "the label is empty");
        return;
      }
    } else if (const auto comma = label.find(','); comma != std::string_view::npos) {
      error(label_begin + comma, 1, "an unquoted label cannot hold a comma (quote it with double quotes)");
      return;
    }
    pos_ = last_comma + 1;
    if (!state(end, to, "the target state") || !expect(')', end, "after the target state")) return;
    skip_spaces();
    if (pos_ < end) {
      error(pos_, end - pos_, "unexpected text after the transition");
      return;
    }
    builder_.add_transition(from, action(label), to);
  }

  ActionId action(std::string_view label) {
    if (const auto it = seen_.find(label); it != seen_.end()) return it->second;
    const ActionId id = builder_.actions().intern(label);
    seen_.emplace(label, id);
    return id;
  }

  const model::SourceFile& file_;
  std::string_view text_;
  model::Diagnostics& diagnostics_;
  std::size_t pos_ = 0, errors_ = 0;
  std::size_t header_begin_ = 0, header_length_ = 0;
  std::uint64_t declared_transitions_ = 0;
  StateId states_ = 0;
  LtsBuilder builder_;
  std::unordered_map<std::string_view, ActionId> seen_;
};

}  // namespace

std::optional<Lts> read_aut(const model::SourceFile& file, model::Diagnostics& diagnostics) {
  return AutReader(file, diagnostics).read();
}

}  // namespace xpmc::fsm_export
