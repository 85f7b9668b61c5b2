// Name tables: every value of a table prints and parses back, a spelling
// the table lacks parses to nothing, and the lists for help texts and
// messages are the table's names in its order.
#include <gtest/gtest.h>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/names.hpp"

namespace {

namespace xm = xpmc::model;

TEST(NameTable, EveryValueRoundTripsAndUnknownNamesParseToNothing) {
  for (const auto& e : xm::kModeNames.entries()) {
    EXPECT_EQ(xm::to_string(e.value), e.name);
    EXPECT_EQ(xm::parse_mode(e.name), e.value);
  }
  for (const auto& e : xm::kWildcardFlavourNames.entries()) {
    EXPECT_EQ(xm::to_string(e.value), e.name);
    EXPECT_EQ(xm::parse_wildcard_flavour(e.name), e.value);
  }
  EXPECT_EQ(xm::parse_wildcard_flavour("python"), xm::WildcardFlavour::every_id);  // the tools' own names
  EXPECT_EQ(xm::parse_wildcard_flavour("c"), xm::WildcardFlavour::every_other);
  EXPECT_FALSE(xm::parse_mode("Lulu"));
  EXPECT_FALSE(xm::parse_mode(""));
  EXPECT_FALSE(xm::parse_wildcard_flavour("every"));
}

TEST(NameTable, ListsAreTheNamesInTheTablesOrder) {
  enum class Colour { red, green, blue };
  constexpr xm::NameTable<Colour, 3> colours{
      {{{Colour::red, "red", "stop"}, {Colour::green, "green"}, {Colour::blue, "blue", "wait"}}}};
  EXPECT_EQ(colours.names(), (std::vector<std::string>{"red", "green", "blue"}));
  EXPECT_EQ(colours.alternatives(), "red, green or blue");
  EXPECT_EQ(colours.alternatives(true), "red (stop), green or blue (wait)");
  static_assert(colours.parse("green") == Colour::green);
  static_assert(colours.name(Colour::blue) == "blue");
  EXPECT_EQ(xm::kModeNames.alternatives(), "lulu or formal");
  constexpr xm::NameTable<Colour, 1> one{{{{Colour::red, "red"}}}};
  EXPECT_EQ(one.alternatives(), "red");
}

}  // namespace
