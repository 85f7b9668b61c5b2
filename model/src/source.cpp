#include "xpmc/model/source.hpp"

#include <algorithm>

namespace xpmc::model {

SourceFile::SourceFile(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {
  line_starts_.push_back(0);
  for (std::uint32_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }
}

SourceLocation SourceFile::location(std::uint32_t offset) const {
  offset = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(text_.size()));
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  const auto line = static_cast<std::uint32_t>(it - line_starts_.begin());
  return SourceLocation{offset, line, offset - line_starts_[line - 1] + 1};
}

SourceRange SourceFile::range_at(std::uint32_t line, std::uint32_t column_in_code_points) const {
  line = std::max<std::uint32_t>(line, 1);
  if (line > line_count()) return {location(static_cast<std::uint32_t>(text_.size())), 0};
  const std::string_view text = line_text(line);
  std::uint32_t byte = 0;
  for (std::uint32_t col = 1; col < column_in_code_points && byte < text.size(); ++col) {
    ++byte;
    while (byte < text.size() && (static_cast<unsigned char>(text[byte]) & 0xc0) == 0x80) ++byte;
  }
  const auto offset = static_cast<std::uint32_t>(text.data() - text_.data()) + byte;
  return {location(offset), byte < text.size() ? 1u : 0u};
}

std::string_view SourceFile::line_text(std::uint32_t line) const {
  if (line == 0 || line > line_starts_.size()) return {};
  const std::uint32_t begin = line_starts_[line - 1];
  std::uint32_t end = line < line_starts_.size() ? line_starts_[line] : static_cast<std::uint32_t>(text_.size());
  std::string_view view(text_);
  view = view.substr(begin, end - begin);
  while (!view.empty() && (view.back() == '\n' || view.back() == '\r')) view.remove_suffix(1);
  return view;
}

}  // namespace xpmc::model
