#include "xpmc/model/wildcard.hpp"

#include <cctype>
#include <string>

namespace xpmc::model {

std::uint8_t wildcard_forms(std::string_view name) noexcept {
  std::uint8_t forms = kWildcardNone;
  if (name.find('*') != std::string_view::npos) forms |= kWildcardStar;
  if (name.find("%id") != std::string_view::npos) forms |= kWildcardId;
  if (name.find("_W_ALL") != std::string_view::npos) forms |= kWildcardWAll;
  if (name.find("_W_ID") != std::string_view::npos) forms |= kWildcardWId;
  return forms;
}

std::string wildcard_shape(std::string_view name) {
  std::string out;
  out.reserve(name.size());
  auto mark = [&] {
    if (out.empty() || out.back() != '#') out.push_back('#');
  };
  for (std::size_t i = 0; i < name.size();) {
    if (name[i] == '*') {
      mark();
      ++i;
    } else if (name.substr(i, 3) == "%id") {
      mark();
      i += 3;
    } else if (name.substr(i, 6) == "_W_ALL") {
      out.push_back('_');
      mark();
      i += 6;
    } else if (name.substr(i, 5) == "_W_ID") {
      out.push_back('_');
      mark();
      i += 5;
    } else if (std::isdigit(static_cast<unsigned char>(name[i]))) {
      mark();
      ++i;
    } else {
      out.push_back(name[i]);
      ++i;
    }
  }
  return out;
}

bool may_denote_same(std::string_view a, std::string_view b) {
  if (a == b) return true;
  if (wildcard_forms(a) == kWildcardNone && wildcard_forms(b) == kWildcardNone) return false;
  return wildcard_shape(a) == wildcard_shape(b);
}

}  // namespace xpmc::model
