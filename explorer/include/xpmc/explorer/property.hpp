// The property language (docs/properties.md): state formulas over atoms
// that a transition system resolves, CTL with step bounds, and the named
// checks and latency queries of a property file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::explorer {

enum class Op : std::uint8_t {
  // leaves
  integer,  // `value`
  truth,    // `true` (value 1) or `false` (value 0)
  name,     // an identifier the system resolves: `halted`, `error`, `status`, a status value, later `led`...;
            // `text` holds it as written (dotted paths and `[k]` indices included, e.g. `robot[3].led`)
  count,    // `WHERE[PATTERN]`: the number of objects matching `pattern` (`*` allowed) in `where`
            // (an agent, `COLONY.AGENT`, `env`, `COLONY.env`, `global_env`, `in_global_env`, `out_global_env`)
  // integer arithmetic: args[0] op args[1]
  add,
  sub,
  // comparisons of integer terms: args[0] op args[1]
  eq,
  ne,
  lt,
  le,
  gt,
  ge,
  // boolean connectives
  not_,     // args[0]
  and_,     // args[0], args[1]
  or_,
  implies,  // right associative
  iff,
  // CTL; `bound` set for the step-bounded forms `EF[<=k]`, `AF[<=k]`, `EG[<=k]`, `AG[<=k]`,
  // `E [ p U[<=k] q ]`, `A [ p U[<=k] q ]`
  EX,  // args[0]
  AX,
  EF,
  AF,
  EG,
  AG,
  EU,  // args[0] U args[1]
  AU,
};
std::string_view to_string(Op op) noexcept;
/// A CTL operator (EX, AX, EF, AF, EG, AG, EU, AU).
bool is_temporal(Op op) noexcept;

/// A formula or term. Integer terms used where a formula is expected mean
/// "> 0" (so `AG_1[c_R]` reads "AG_1 holds a c_R").
struct Expr {
  Op op = Op::truth;
  model::SourceRange range;           // the whole sub-expression in its source
  std::int64_t value = 0;             // integer, truth
  std::string text;                   // name: as written; count: the `where` part
  std::string pattern;                // count: the object pattern
  std::optional<std::uint64_t> bound; // temporal operators: the k of `[<=k]`
  std::vector<Expr> args;
  friend bool operator==(const Expr&, const Expr&) = default;
};

enum class PropertyKind : std::uint8_t {
  deadlock_free,  // no reachable halted state
  no_error,       // no reachable error state (Lulu's conflicts)
  counts_fit,     // every environment count of every reachable state <= limit
  reachable,      // some reachable state satisfies `formula` (EF)
  invariant,      // every reachable state satisfies `formula` (AG)
  ctl,            // `formula` holds in every initial state
  latency,        // `formula` ~> `target`, optionally `<= limit`
};
std::string_view to_string(PropertyKind kind) noexcept;

struct Property {
  PropertyKind kind = PropertyKind::ctl;
  std::string name;                   // `NAME:` before the property, else empty
  std::string text;                   // the property as written (whitespace as in the source)
  model::SourceRange range;
  Expr formula;                       // reachable, invariant, ctl; latency: the P side
  Expr target;                        // latency: the Q side
  std::optional<std::uint64_t> limit; // counts_fit: the limit (required); latency: `<= k` (optional)
};

/// Parses a property file (or one property given on the command line, read
/// as a file of its own). Errors go to `diagnostics` with their location;
/// the properties that parsed are returned either way.
std::vector<Property> parse_properties(const model::SourceFile& file, model::Diagnostics& diagnostics);

/// Whether an object name matches a count's pattern: `*` matches any run
/// of characters (possibly empty), everything else itself (`c_*`, `*`).
bool pattern_matches(std::string_view pattern, std::string_view name);

/// A directive line of a property file: `%WORD ARGUMENT`, alone on its line
/// (`%robot`, `%scenario scenarios/only_red.toml`, `%colony`). The checker
/// does not read them; `xpmc verify` does (docs/properties.md).
struct Directive {
  std::uint32_t line = 0, column = 0;  // of the '%'
  std::string word, argument;
};

/// Takes the directive lines out of `text`, replacing them by spaces so
/// that the properties keep their lines and columns, and returns them in
/// order.
std::vector<Directive> take_directives(std::string& text);

/// Canonical text of a formula, fully parenthesised where precedence needs
/// it; parsing it again gives an equal Expr (ranges aside).
std::string print(const Expr& expr);
std::string print(const Property& property);

}  // namespace xpmc::explorer
