// Every `--json` run writes one JSON document, also when the command stops
// on bad input: the document it would have written is then replaced by an
// error document of the same format,
//   {"format": F, "version": V, "result": "error", "diagnostics": [...]},
// whose diagnostics are what the command printed on stderr (still printed
// there), each located where stderr located it (docs/json.md).
#pragma once

#include <functional>
#include <iosfwd>
#include <string_view>

#include <nlohmann/json.hpp>

namespace xpmc::cli {

/// The diagnostics of a command's stderr text: each `FILE:LINE:COL:
/// SEVERITY: MESSAGE` or `xpmc: SEVERITY: MESSAGE` line (or a CLI usage
/// message) as {severity, message, file, line, column}; the source lines
/// and carets under a located one are left out.
nlohmann::json diagnostics_of(std::string_view text);

/// Runs `run(out, err)`; an allocation it does not catch (the --max-memory
/// limit, or no memory left) stops it with a message, exit 3.
int run_within_memory(const std::function<int(std::ostream& out, std::ostream& err)>& run, std::ostream& out,
                      std::ostream& err);

/// Runs `run(out, err)` as run_within_memory does. Without `json`, that is all. With it, stdout is
/// held until the command returns: when it exits 2 without having written
/// a document, the error document of `format` and `version` is written
/// instead, and so it is (result "stopped") when a limit stops it (exit 3)
/// before it wrote one or while it wrote one (an allocation refused: what
/// it wrote may be a part); otherwise what it wrote goes out unchanged.
int run_with_json_errors(bool json, std::string_view format, int version,
                         const std::function<int(std::ostream& out, std::ostream& err)>& run, std::ostream& out,
                         std::ostream& err);

/// The error document for diagnostics already gathered (a usage error
/// found before any command ran).
nlohmann::json error_document(std::string_view format, int version, nlohmann::json diagnostics,
                              std::string_view result = "error");

}  // namespace xpmc::cli
