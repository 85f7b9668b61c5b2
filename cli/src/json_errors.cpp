#include "json_errors.hpp"

#include <ostream>
#include <regex>
#include <sstream>
#include <streambuf>
#include <string>

#include <fmt/format.h>

#include "exit_codes.hpp"
#include "xpmc/model/heap.hpp"
#include "output_file.hpp"

namespace xpmc::cli {

namespace {

// Writes to two buffers: the real stderr and a copy.
class TeeBuffer : public std::streambuf {
 public:
  TeeBuffer(std::streambuf* a, std::streambuf* b) : a_(a), b_(b) {}

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    const auto ch = traits_type::to_char_type(c);
    const bool ok = a_->sputc(ch) != traits_type::eof();
    b_->sputc(ch);
    return ok ? c : traits_type::eof();
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    const std::streamsize written = a_->sputn(s, n);
    b_->sputn(s, n);
    return written;
  }
  int sync() override { return a_->pubsync(); }

 private:
  std::streambuf* a_;
  std::streambuf* b_;
};

}  // namespace

int run_within_memory(const std::function<int(std::ostream& out, std::ostream& err)>& run, std::ostream& out,
                      std::ostream& err) {
  try {
    return run(out, err);
  } catch (const model::heap::LimitReached&) {
    // What no phase of the command caught: the run stops here.
    err << "xpmc: stopped: the --max-memory limit was reached: inconclusive\n";
  } catch (const std::bad_alloc&) {
    err << "xpmc: stopped: out of memory: inconclusive\n";
  }
  return kExitInconclusive;
}

nlohmann::json diagnostics_of(std::string_view text) {
  static const std::regex located(R"(^(.*):([0-9]+):([0-9]+): (error|warning|note): (.*)$)");
  static const std::regex plain(R"(^xpmc: (error|warning|internal error|stopped): (.*)$)");
  nlohmann::json out = nlohmann::json::array();
  std::istringstream lines{std::string(text)};
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_match(line, m, located)) {
      out.push_back({{"severity", m[4].str()},
                     {"message", m[5].str()},
                     {"file", m[1].str()},
                     {"line", std::stoul(m[2].str())},
                     {"column", std::stoul(m[3].str())}});
    } else if (std::regex_match(line, m, plain)) {
      const std::string kind = m[1].str();
      out.push_back({{"severity", kind == "warning" ? "warning" : kind == "stopped" ? "note" : "error"},
                     {"message", m[2].str()},
                     {"file", nullptr},
                     {"line", nullptr},
                     {"column", nullptr}});
    }
  }
  if (out.empty() && !text.empty()) {  // a message of another shape: kept whole
    out.push_back({{"severity", "error"}, {"message", std::string(text)}, {"file", nullptr}, {"line", nullptr},
                   {"column", nullptr}});
  }
  return out;
}

nlohmann::json error_document(std::string_view format, int version, nlohmann::json diagnostics,
                              std::string_view result) {
  return {{"format", std::string(format)},
          {"version", version},
          {"result", std::string(result)},
          {"diagnostics", std::move(diagnostics)}};
}

int run_with_json_errors(bool json, std::string_view format, int version,
                         const std::function<int(std::ostream& out, std::ostream& err)>& run, std::ostream& out,
                         std::ostream& err) {
  if (!json) return run_within_memory(run, out, err);
  std::ostringstream held, copy;
  TeeBuffer tee(err.rdbuf(), copy.rdbuf());
  std::ostream both(&tee);
  bool stopped_inside = false;  // by an allocation: what it wrote may be part of a document
  const int code = run_within_memory(
      [&](std::ostream& o, std::ostream& e) {
        try {
          return run(o, e);
        } catch (const std::bad_alloc&) {
          stopped_inside = true;
          throw;
        }
      },
      held, both);
  both.flush();
  const std::string document = held.str();
  const bool none = stopped_inside || document.find_first_not_of(" \t\r\n") == std::string::npos;
  if (none && (code == kExitBadInput || code == kExitInconclusive)) {
    out << json_document(error_document(format, version, diagnostics_of(copy.str()),
                                        code == kExitBadInput ? "error" : "stopped"));
  } else {
    out << document;
  }
  return code;
}

}  // namespace xpmc::cli
