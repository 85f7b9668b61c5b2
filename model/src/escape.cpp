#include "xpmc/model/escape.hpp"

#include <cstdint>

#include <fmt/format.h>

namespace xpmc::model::escape {

namespace {

constexpr char32_t kInvalid = 0xffffffff;

bool continuation(unsigned char b) { return (b & 0xc0) == 0x80; }

// A code point that must not reach a terminal or a page as itself: the C1
// controls (0x9b is a terminal's CSI), the bidirectional marks, embeddings,
// overrides and isolates (text that reads otherwise than it is stored), and
// the line and paragraph separators.
bool hidden(char32_t cp) {
  return (cp >= 0x80 && cp <= 0x9f) || cp == 0x61c || cp == 0x200e || cp == 0x200f ||
         (cp >= 0x2028 && cp <= 0x202e) || (cp >= 0x2066 && cp <= 0x2069);
}

char32_t decode(std::string_view s, std::size_t i, std::size_t n) {
  const auto b = [&](std::size_t k) { return static_cast<char32_t>(static_cast<unsigned char>(s[i + k])); };
  switch (n) {
    case 1: return b(0);
    case 2: return ((b(0) & 0x1f) << 6) | (b(1) & 0x3f);
    case 3: return ((b(0) & 0x0f) << 12) | ((b(1) & 0x3f) << 6) | (b(2) & 0x3f);
    default: return ((b(0) & 0x07) << 18) | ((b(1) & 0x3f) << 12) | ((b(2) & 0x3f) << 6) | (b(3) & 0x3f);
  }
}

// Calls f(piece, code point) for each valid sequence of `text`, and
// f(byte, kInvalid) for each byte that starts none.
template <class F>
void each(std::string_view text, F&& f) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_length(text, i);
    if (n == 0) {
      f(text.substr(i, 1), kInvalid);
      ++i;
    } else {
      f(text.substr(i, n), decode(text, i, n));
      i += n;
    }
  }
}

// What the layout characters are.
enum class Layout {
  shown,       // tab, newline and carriage return in the visible notation
  kept,        // all three as they are
  lines_only,  // tab and newline as they are, carriage return shown
};

bool is_layout(char32_t cp) { return cp == '\t' || cp == '\n' || cp == '\r'; }

// Appends the piece, or its visible notation when it cannot stand as itself.
void visible(std::string& out, std::string_view piece, char32_t cp, Layout layout) {
  if (cp == kInvalid || cp < 0x20 || cp == 0x7f) {
    const auto byte = static_cast<unsigned char>(piece[0]);
    if (cp != kInvalid && is_layout(cp)) {
      if (layout == Layout::kept || (layout == Layout::lines_only && cp != '\r')) {
        out += piece;
        return;
      }
      out += cp == '\t' ? "\\t" : cp == '\n' ? "\\n" : "\\r";
      return;
    }
    out += fmt::format("\\x{:02x}", byte);
  } else if (hidden(cp)) {
    out += fmt::format("\\u{:04x}", static_cast<std::uint32_t>(cp));
  } else {
    out += piece;
  }
}

std::string visible(std::string_view text, Layout layout) {
  std::string out;
  out.reserve(text.size());
  each(text, [&](std::string_view piece, char32_t cp) { visible(out, piece, cp, layout); });
  return out;
}

}  // namespace

std::size_t utf8_length(std::string_view text, std::size_t i) {
  if (i >= text.size()) return 0;
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const unsigned char b = at(0);
  if (b < 0x80) return 1;
  std::size_t n = 0;
  unsigned char low = 0x80, high = 0xbf;  // the range of the second byte
  if (b >= 0xc2 && b <= 0xdf) {
    n = 2;
  } else if (b >= 0xe0 && b <= 0xef) {
    n = 3;
    if (b == 0xe0) low = 0xa0;   // overlong
    if (b == 0xed) high = 0x9f;  // surrogates
  } else if (b >= 0xf0 && b <= 0xf4) {
    n = 4;
    if (b == 0xf0) low = 0x90;   // overlong
    if (b == 0xf4) high = 0x8f;  // past U+10FFFF
  } else {
    return 0;
  }
  if (i + n > text.size() || at(1) < low || at(1) > high) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (!continuation(at(k))) return 0;
  }
  return n;
}

std::string utf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  each(text, [&](std::string_view piece, char32_t cp) { out += cp == kInvalid ? std::string_view("\xef\xbf\xbd") : piece; });
  return out;
}

std::string c_string(std::string_view text) {
  std::string out = "\"";
  for (char ch : text) {
    const auto b = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\' || ch == '?') {  // `\?`: "??/" and the other trigraphs cannot form
      out += '\\';
      out += ch;
    } else if (ch == '\n') {
      out += "\\n\"\n    \"";
    } else if (b < 0x20 || b >= 0x7f) {
      out += fmt::format("\\{:03o}", b);  // three digits: a digit after it is not read into it
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string c_comment(std::string_view text) {
  const std::string shown = visible(text, Layout::shown);
  std::string out;
  out.reserve(shown.size());
  for (char c : shown) {
    // between the two characters of `*/`, `/*` and `??`, a space
    if (!out.empty()) {
      const char last = out.back();
      if ((last == '*' && c == '/') || (last == '/' && c == '*') || (last == '?' && c == '?')) out += ' ';
    }
    out += c;
  }
  return out;
}

std::string dot_label(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : visible(text, Layout::lines_only)) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string html(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : visible(text, Layout::lines_only)) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string terminal(std::string_view text) { return visible(text, Layout::shown); }

void TerminalFilter::feed(std::string_view piece, std::string& out) {
  std::string joined;
  if (!pending_.empty()) {
    joined = pending_ + std::string(piece);
    pending_.clear();
    piece = joined;
  }
  // An unfinished sequence at the end waits for the next piece.
  std::size_t end = piece.size();
  for (std::size_t back = 1; back <= 3 && back <= piece.size(); ++back) {
    const auto b = static_cast<unsigned char>(piece[piece.size() - back]);
    if (continuation(b)) continue;
    const std::size_t needed = b >= 0xf0 && b <= 0xf4 ? 4 : b >= 0xe0 && b <= 0xef ? 3 : b >= 0xc2 && b <= 0xdf ? 2 : 1;
    if (needed > back) end = piece.size() - back;
    break;
  }
  pending_.assign(piece.substr(end));
  each(piece.substr(0, end), [&](std::string_view p, char32_t cp) { visible(out, p, cp, Layout::kept); });
}

void TerminalFilter::finish(std::string& out) {
  const std::string rest = std::move(pending_);
  pending_.clear();
  each(rest, [&](std::string_view p, char32_t cp) { visible(out, p, cp, Layout::kept); });
}

}  // namespace xpmc::model::escape
