// The verification report (`xpmc report`, docs/report.md): one
// self-contained HTML page (inline CSS and SVG, no script, nothing loaded
// from anywhere) built from the commands' own JSON documents (docs/json.md):
// the `xpmc-verify` document of the properties, the `xpmc-diff` document
// of the comparison with an FSM when there is one, and the model summary
// of `xpmc check`. Reading the documents rather than the engines keeps the
// page to what the JSON schema promises, so a report can also be made
// from saved documents.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "xpmc/reports/render.hpp"

namespace xpmc::reports {

/// A picture the caller drew (the model's structure, the FSM, the diff):
/// SVG as render() made it, shown in its section.
struct Figure {
  enum class Section : std::uint8_t { model, diff };
  Section section = Section::model;
  std::string caption;
  std::string svg;
};

struct ReportInput {
  std::string title;
  std::string generated;  // when, as text (empty: left out, for reproducible pages)
  std::string version;    // "xpmc 0.1.0"
  std::vector<std::pair<std::string, std::string>> inputs;  // what was checked: ("model", path), ...
  nlohmann::json model;                   // the `summary` of `xpmc check --json`
  nlohmann::json verify;                  // an `xpmc-verify` document
  std::optional<nlohmann::json> diff;     // an `xpmc-diff` document
  std::vector<Figure> figures;
  /// A counterexample picture shows at most this many states: the first
  /// and the last ones, with the steps between them left out and counted.
  std::size_t max_trace_states = 41;
};

/// A trace document (`xpmc-trace`, `xpmc-robot-trace`, `xpmc-swarm-trace`)
/// drawn as the path of its states, its steps labelled by what arrived or
/// what was chosen, a lasso's loop drawn back to where it starts and the
/// last state marked. Throws std::invalid_argument on a document that is
/// not a trace.
Drawing trace_view(const nlohmann::json& trace, const std::string& title, std::size_t max_states = 41);

/// The page. Throws std::invalid_argument when `verify` is not an
/// `xpmc-verify` document of a version it reads, RenderError when a
/// picture cannot be drawn.
std::string html_report(const ReportInput& input);

/// Text for HTML: model::escape::html (& < > " ' escaped, control
/// characters and invalid UTF-8 in the visible notation).
std::string html_escape(std::string_view text);

}  // namespace xpmc::reports
