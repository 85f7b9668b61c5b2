// The check of TOML text before toml++ (toml_text.hpp): the inputs on which
// Debian 12's toml++ 3.3.0 fails an assertion or reaches unreachable code
// (found by the mutation test and by fuzzing toml++ alone, issue 20) are
// refused at the right place, and every TOML file the project ships passes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/kilobot_abstraction/toml_text.hpp"

namespace {

using xpmc::kilobot::toml_text_problem;

TEST(TomlText, InputsThatBreakTomlPlusPlusAreRefusedWhereTheyGoWrong) {
  struct Case {
    const char* text;
    unsigned line, column;
    const char* message;
  };
  const Case cases[] = {
      // a non-ASCII character outside strings and comments (unreachable code in toml++)
      {"x = 1 \xc3\xa9\n", 1, 7, "outside ASCII"},
      {"\xc3\xa9 = 1\n", 1, 1, "outside ASCII"},
      {"a = [1 \xc3\xa9]\n", 1, 8, "outside ASCII"},
      {"properties = [\xc3\xa9\"p.props\"]\n", 1, 15, "outside ASCII"},
      {"per = { at_most = 1, per =\xc3\xa9 2 }\n", 1, 27, "outside ASCII"},
      // a table header without its key (an assertion in toml++'s parse_key)
      {"[[[robot]]\nrole = \"leader\"\n", 1, 3, "a table header needs a key after its '[', not '['"},
      {"name = \"x\"\n\n[ # comment\n", 3, 3, "a table header needs a key"},
      {"[{robot]]\n", 1, 2, "not '{'"},
      {"[\n[robot]]\n", 1, 2, "a table header needs a key after its '['"},
      {"[[)robot]]\n", 1, 3, "not ')'"},
      // '}' where an array wants a value (an assertion in toml++'s parse_value)
      {"a = [}]\n", 1, 6, "'}' where the array expects"},
      {"a = [1,}]\n", 1, 8, "'}' where the array expects"},
      {"a = [ # c\n } ]\n", 2, 2, "'}' where the array expects"},
      {"links = [\n  [0, 3],\n  [}\n]\n", 3, 4, "'}' where the array expects"},
      // in a string: toml++ asks its whitespace table after a backslash and when it looks ahead
      {"s = \"\"\"\\\\\\\xef\xbb\x9f]\"\"\"\n", 1, 11, "U+FEDF in a string"},
      {"s = \"\"\"a \\\n  \xc3\xa9\"\"\"\n", 2, 3, "write it as \\u00E9"},
      {"x = \"\xc3\xa9\"\n", 1, 6, "U+00E9 in a string"},
      {"x = '\xef\xb3\xbf'\n", 1, 6, "U+FCFF in a string"},
  };
  for (const auto& c : cases) {
    const auto p = toml_text_problem(c.text);
    ASSERT_TRUE(p) << c.text;
    EXPECT_EQ(p->line, c.line) << c.text;
    EXPECT_EQ(p->column, c.column) << c.text;
    EXPECT_NE(p->message.find(c.message), std::string::npos) << c.text << ": " << p->message;
  }
}

TEST(TomlText, ValidTomlIsLeftToTheParser) {
  for (const char* ok : {
           "x = \"\\u00e9 \xe4\xb8\xad \xd7\xa9\"\n", "x = '\xe4\xb8\xad'\n", "# \xc3\xa9 \xef\xb3\xbf\n", "\"\xe4\xb8\xad\" = 1\n", "x = \"\"\"\n\xe4\xb8\xad \\\" ]\n\"\"\"\n",
           "x = '''\n\xe4\xb8\xad [[[\n'''\n", "\xef\xbb\xbfx = 1\n", "[a]\n[[b.c]]\n[ \"q\" ]\n['lit']\n[]\n",
           "links = [[0, 3], [0, 4],\n  [1, 4], # c\n]\n", "a = [1, 2,]\nb = { c = [ ], d = { } }\n",
           "s = \"a\\\"b]}\"\nt = 'c\\'\n[u]\n", "x = \"\"\"a\"\"\"\"\n[y]\n",
       }) {
    const auto p = toml_text_problem(ok);
    EXPECT_FALSE(p) << ok << ": " << (p ? p->message : "");
  }
  // every TOML file the project ships
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(XPMC_SOURCE_DIR)) {
    const auto path = entry.path();
    if (path.extension() != ".toml" || path.string().find("/build") != std::string::npos ||
        path.string().find("/fuzz-work/") != std::string::npos ||  // scripts/fuzz.sh's corpora: mutated inputs
        path.string().find("/bench-work/") != std::string::npos ||
        path.string().find("/tests/fuzz/regressions/") != std::string::npos) {  // bad on purpose
      continue;
    }
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const auto p = toml_text_problem(text.str());
    EXPECT_FALSE(p) << path << ":" << (p ? p->line : 0) << ":" << (p ? p->column : 0) << ": "
                    << (p ? p->message : "");
    ++files;
  }
  EXPECT_GT(files, 10u);
}

// The readers run the check first: a located syntax error, and toml++ never
// sees the text (under the sanitizers, it would abort the test).
TEST(TomlText, EveryTomlReaderReportsItAsASyntaxError) {
  using xpmc::model::Diagnostics;
  using xpmc::model::SourceFile;
  for (const char* text : {"name = \"x\"\n[[[robot]]\n", "a = [}]\n", "x = 1 \xc3\xa9\n", "s = \"\"\"\\\xef\xbb\x9f\"\"\"\n"}) {
    const SourceFile file("t.toml", text);
    Diagnostics a, b, c;
    EXPECT_FALSE(xpmc::kilobot::parse_scenario(file, a));
    EXPECT_FALSE(xpmc::kilobot::parse_profile(file, b));
    EXPECT_FALSE(xpmc::kilobot::parse_fsm(file, c));
    for (const auto* d : {&a, &b, &c}) {
      ASSERT_EQ(d->all().size(), 1u) << text;
      const auto& x = d->all()[0];
      EXPECT_NE(x.code.find("-syntax"), std::string::npos) << x.code;
      EXPECT_EQ(x.range.begin.line, xpmc::kilobot::toml_text_problem(text)->line);
    }
  }
}

}  // namespace
