// What the parser fuzzer checks on every input, shared with the replay test:
// loading never crashes or hangs, and whatever loads cleanly prints to Lulu
// that loads cleanly again, without leniencies, to an equal model, and
// prints the same a second time.
#pragma once

#include <string>
#include <string_view>

#include "xpmc/model/load.hpp"
#include "xpmc/model/printer.hpp"

namespace xpmc::testing {

/// Returns an empty string when every check holds, else what failed.
inline std::string check_parser_input(std::string_view bytes) {
  const model::SourceFile file("fuzz.lulu", std::string(bytes));
  const model::LoadResult first = model::load(file);
  // Rendering exercises every diagnostic's location and caret.
  const std::string rendered = model::render(first.diagnostics, file);
  if (first.diagnostics.has_errors() && rendered.find(": error: ") == std::string::npos) {
    return "an error was reported but not rendered";
  }
  if (!first.ok()) return {};
  const std::string printed = model::print(*first.model);
  const model::SourceFile again("printed.lulu", printed);
  const model::LoadResult second = model::load(again, model::LoadOptions{.strict = true});
  if (!second.model) return "the printed model does not parse:\n" + model::render(second.diagnostics, again) + printed;
  for (const auto& d : second.diagnostics.all()) {
    if (d.code.starts_with("lenient-")) return "the printed model needs a leniency: " + d.message + "\n" + printed;
  }
  if (second.diagnostics.error_count() != 0) {
    return "the printed model has errors:\n" + model::render(second.diagnostics, again) + printed;
  }
  if (!(*second.model == *first.model)) return "the printed model differs from the parsed one:\n" + printed;
  if (model::print(*second.model) != printed) return "printing is not idempotent:\n" + printed;
  return {};
}

}  // namespace xpmc::testing
