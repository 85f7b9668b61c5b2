// Reading a Lulu file: parse, validate, apply --strict.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/stop.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::model {

struct LoadOptions {
  /// Turn every Lulu leniency (warning code "lenient-*") into an error.
  bool strict = false;
  /// What validation assumes about the world outside the colony; by default
  /// the Lulu Kilobot firmware's input layer.
  ValidateOptions validate{kilobot_input_layer(), {}};
  /// Polled now and then while parsing and validating; when it says to
  /// stop, load throws Stopped (a time limit that covers loading).
  StopCheck stop = {};
};

struct LoadResult {
  std::optional<Model> model;  // absent when a syntax error stopped the parse
  Diagnostics diagnostics;
  bool ok() const noexcept { return model.has_value() && !diagnostics.has_errors(); }
};

/// Parses and validates `file`, in about linear time in its size.
LoadResult load(const SourceFile& file, const LoadOptions& options = {});

/// Largest input read, in bytes: positions are 32-bit.
inline constexpr std::uintmax_t kMaxSourceBytes = 64u << 20;

/// Reads a file into a SourceFile named `path` as given. On failure returns
/// nothing and sets `error` to a one-line reason.
std::optional<SourceFile> read_source_file(const std::filesystem::path& path, std::string& error);

}  // namespace xpmc::model
