// The command line's own enumerations (the engines of verify, the views
// and layouts of render) as name tables (model/names.hpp), and the check
// of an option against a table. The library's tables (modes, wildcard
// flavours, search orders, theories) live beside their enums.
#pragma once

#include <optional>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/names.hpp"

namespace xpmc::cli {

enum class Engine : std::uint8_t { explicit_state, smt, both };
inline constexpr model::NameTable<Engine, 3> kEngineNames{
    {{{Engine::explicit_state, "explicit", "enumerate every state"},
      {Engine::smt, "smt", "Z3: bounded model checking, k-induction"},
      {Engine::both, "both", "and fail loudly when their verdicts disagree"}}}};

enum class View : std::uint8_t { structure, fsm, states, quotient, diff };
inline constexpr model::NameTable<View, 5> kViewNames{
    {{{View::structure, "structure"}, {View::fsm, "fsm"}, {View::states, "states"}, {View::quotient, "quotient"},
      {View::diff, "diff"}}}};

enum class Layout : std::uint8_t { dot, neato, sfdp };
inline constexpr model::NameTable<Layout, 3> kLayoutNames{
    {{{Layout::dot, "dot"}, {Layout::neato, "neato"}, {Layout::sfdp, "sfdp"}}}};

/// The check of an option whose value must be one of `table`'s names.
template <class Table>
CLI::Validator one_of(const Table& table) {
  return CLI::IsMember(table.names());
}

/// The value of a --mode option, or nothing (with the message on `err`).
inline std::optional<model::Mode> mode_option(const std::string& text, std::ostream& err) {
  const auto mode = model::parse_mode(text);
  if (!mode) err << fmt::format("xpmc: error: unknown mode '{}'\n", text);
  return mode;
}

}  // namespace xpmc::cli
