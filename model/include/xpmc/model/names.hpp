// One table per enumeration: how each value is spelt on the command line,
// in JSON documents, in report specs and in messages. Parsing, printing,
// the command line's checks and help texts are all derived from the table,
// so a spelling is written once.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace xpmc::model {

template <class E>
struct Named {
  E value;
  std::string_view name;
  std::string_view help = {};  // what the value means, for a help text ("as the Lulu simulators")
};

template <class E, std::size_t N>
class NameTable {
 public:
  constexpr explicit NameTable(std::array<Named<E>, N> entries) : entries_(entries) {}

  /// The spelling of `value` ("?" for a value the table lacks, a bug).
  constexpr std::string_view name(E value) const noexcept {
    for (const auto& e : entries_) {
      if (e.value == value) return e.name;
    }
    return "?";
  }
  constexpr std::optional<E> parse(std::string_view text) const noexcept {
    for (const auto& e : entries_) {
      if (e.name == text) return e.value;
    }
    return std::nullopt;
  }
  /// Every spelling, in the table's order (for the command line's checks).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.emplace_back(e.name);
    return out;
  }
  /// "a or b", "a, b or c": the spellings for a message; with `help`,
  /// each followed by what it means ("a (its help) or b").
  std::string alternatives(bool help = false) const {
    std::string out;
    for (std::size_t i = 0; i < N; ++i) {
      out += i == 0 ? "" : i + 1 == N ? " or " : ", ";
      out += entries_[i].name;
      if (help && !entries_[i].help.empty()) {
        out += " (";
        out += entries_[i].help;
        out += ")";
      }
    }
    return out;
  }
  constexpr const std::array<Named<E>, N>& entries() const noexcept { return entries_; }

 private:
  std::array<Named<E>, N> entries_;
};

}  // namespace xpmc::model
