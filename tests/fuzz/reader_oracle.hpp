// What the reader fuzzers (reader_fuzzer.cpp) check on every input, shared
// with the replay test: each reader of xpmc (property files, scenarios,
// profiles, FSM files, report specs, traces) returns a value or located
// errors, never throws, never crashes or hangs; a value comes with no error
// and no value with at least one; every diagnostic lies inside the text.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include "report_spec.hpp"
#include "simulate_command.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/model/diagnostic.hpp"

namespace xpmc::testing {

enum class Reader { props, scenario, profile, fsm, report_spec, trace };

inline const char* reader_name(Reader r) {
  switch (r) {
    case Reader::props: return "props";
    case Reader::scenario: return "scenario";
    case Reader::profile: return "profile";
    case Reader::fsm: return "fsm";
    case Reader::report_spec: return "report_spec";
    case Reader::trace: return "trace";
  }
  return "?";
}

/// The diagnostics' ranges lie in the text: a line that exists, an offset
/// within it.
inline std::string check_locations(const model::Diagnostics& d, std::string_view text) {
  std::uint32_t lines = 1;
  for (const char c : text) lines += c == '\n';
  for (const auto& x : d.all()) {
    const auto& b = x.range.begin;
    if (b.line == 0 || b.line > lines + 1 || b.offset > text.size()) {
      return "a diagnostic outside the text (" + x.code + " at line " + std::to_string(b.line) + ", offset " +
             std::to_string(b.offset) + "): " + x.message;
    }
  }
  return {};
}

template <class Parse>
std::string check_parse(std::string_view text, Parse parse) {
  const model::SourceFile file("fuzz.input", std::string(text));
  model::Diagnostics d;
  bool ok = false;
  try {
    ok = parse(file, d);
  } catch (const std::exception& e) {
    return std::string("an exception escaped the reader: ") + e.what();
  }
  if (ok && d.has_errors()) return "a value with errors: " + model::render(d, file);
  if (!ok && !d.has_errors()) return "no value and no error";
  return check_locations(d, text);
}

/// "" when `text` passes; otherwise what went wrong.
inline std::string check_reader_input(Reader reader, std::string_view text) {
  switch (reader) {
    case Reader::props:
      return check_parse(text, [](const model::SourceFile& f, model::Diagnostics& d) {
        explorer::parse_properties(f, d);
        return !d.has_errors();
      });
    case Reader::scenario:
      return check_parse(text, [](const model::SourceFile& f, model::Diagnostics& d) {
        return kilobot::parse_scenario(f, d).has_value();
      });
    case Reader::profile:
      return check_parse(text, [](const model::SourceFile& f, model::Diagnostics& d) {
        return kilobot::parse_profile(f, d).has_value();
      });
    case Reader::fsm:
      return check_parse(text, [](const model::SourceFile& f, model::Diagnostics& d) {
        return kilobot::parse_fsm(f, d).has_value();
      });
    case Reader::report_spec:
      return check_parse(text, [](const model::SourceFile& f, model::Diagnostics& d) {
        return cli::parse_report_spec(f, d).has_value();
      });
    case Reader::trace: {
      // a trace of the light follower, replayed: exit 0 or 2 (a run that
      // ends in an error state replays as 1), nothing else
      static const std::string path = [] {
        const auto p = std::filesystem::temp_directory_path() / ("xpmc_fuzz_trace_" + std::to_string(getpid()) + ".json");
        return p.string();
      }();
      {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
      }
      cli::SimulateOptions o;
      o.file = XPMC_SOURCE_DIR "/examples/light_follower.lulu";
      o.replay = path;
      std::ostringstream out, err;
      int code = -1;
      try {
        code = cli::run_simulate(o, out, err);
      } catch (const std::exception& e) {
        return std::string("an exception escaped the replay: ") + e.what();
      }
      if (code != 0 && code != 1 && code != 2) return "replay exit code " + std::to_string(code) + ": " + err.str();
      if (code == 2 && err.str().empty()) return "replay exit code 2 without a message";
      return {};
    }
  }
  return "unknown reader";
}

}  // namespace xpmc::testing
