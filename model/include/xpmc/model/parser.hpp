// The Lulu parser: recursive descent over the tokens of lexer.hpp.
//
// It accepts the language as the public Lulu simulators accept it, including
// their leniencies (programs without commas between them, a missing or extra
// comma in a list, a stray ')', stray tokens and unknown keys that Lulu
// skips). Each leniency is reported as a warning whose code starts with
// "lenient-"; docs/lulu-language.md lists them all. Where Lulu's reading of
// a file would silently drop definitions, the parser reports an error.
#pragma once

#include <optional>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/stop.hpp"

namespace xpmc::model {

/// Parses `file`. Returns the model unless a syntax error stopped the parse
/// (then `diagnostics` holds the error). A returned model may still carry
/// errors (duplicate keys, say): check `diagnostics.has_errors()`. Takes
/// about linear time in the size of the file; polls `stop` now and then
/// and throws Stopped when it says to stop.
std::optional<Model> parse(const SourceFile& file, Diagnostics& diagnostics, const StopCheck& stop = {});

}  // namespace xpmc::model
