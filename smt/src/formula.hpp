// State formulas of the property language as Z3 expressions over one
// encoded state, and the shapes of property the engine checks.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <z3++.h>

#include "system.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/model/diagnostic.hpp"

namespace xpmc::smt::detail {

/// A state formula (no CTL operator) on `s`. Reports what does not resolve
/// into `diagnostics` when given, and returns nothing then.
std::optional<z3::expr> state_formula(const Symbolic& sys, const explorer::Expr& e, const Sym& s,
                                      model::Diagnostics* diagnostics);

bool is_state_formula(const explorer::Expr& e);

/// What a property asks of the paths from the initial configuration.
struct Query {
  enum class Kind : std::uint8_t {
    invariant,  // `good` in every reachable state (within `bound` steps when set)
    reach,      // `good` in some reachable state (within `bound` steps when set)
    initial,    // `good` in the initial state
    response,   // from every reachable `trigger` state (only the initial one when `from_initial`),
                // every path meets `good` within `bound` steps; without a bound, sooner or
                // later (a path that avoids it forever returns to a configuration, or ends)
  };
  Kind kind = Kind::invariant;
  const explorer::Expr* good = nullptr;     // nullptr: the property's built-in condition (below)
  const explorer::Expr* trigger = nullptr;  // response: nullptr means every state
  std::optional<std::uint64_t> bound;
  bool from_initial = false;
  enum class Builtin : std::uint8_t { none, not_halted, not_error, counts_fit } builtin = Builtin::none;
  std::uint64_t limit = 0;  // counts_fit
};

/// The query of a property, or why the engine cannot check it.
std::optional<Query> query_of(const explorer::Property& p, std::string* why);

}  // namespace xpmc::smt::detail
