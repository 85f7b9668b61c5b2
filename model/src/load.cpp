#include "xpmc/model/load.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "xpmc/model/parser.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::model {

LoadResult load(const SourceFile& file, const LoadOptions& options) {
  LoadResult result;
  result.model = parse(file, result.diagnostics);
  if (result.model) validate(*result.model, result.diagnostics, options.validate);
  if (options.strict) result.diagnostics.promote_warnings("lenient-");
  return result;
}

std::optional<SourceFile> read_source_file(const std::filesystem::path& path, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = fmt::format("cannot read '{}': it is a directory", path.string());
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = fmt::format("cannot read '{}': {}", path.string(), std::strerror(errno));
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    error = fmt::format("cannot read '{}': read error", path.string());
    return std::nullopt;
  }
  std::string s = std::move(text).str();
  if (s.size() > kMaxSourceBytes) {
    error = fmt::format("cannot read '{}': {} bytes is larger than the {} MiB limit", path.string(), s.size(),
                        kMaxSourceBytes >> 20);
    return std::nullopt;
  }
  return SourceFile(path.string(), std::move(s));
}

}  // namespace xpmc::model
