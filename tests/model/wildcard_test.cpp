// wildcard_forms and may_denote_same.
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "xpmc/model/wildcard.hpp"

namespace {

using namespace xpmc::model;

TEST(WildcardTest, FormsOfPlainNames) {
  EXPECT_EQ(wildcard_forms("a"), kWildcardNone);
  EXPECT_EQ(wildcard_forms("S_12"), kWildcardNone);
  EXPECT_EQ(wildcard_forms(""), kWildcardNone);
  EXPECT_EQ(wildcard_forms("W_ALL"), kWildcardNone);  // no leading '_'
  EXPECT_EQ(wildcard_forms("s_%i"), kWildcardNone);   // '%i' is not '%id'
  EXPECT_EQ(wildcard_forms("_W_AL"), kWildcardNone);
}

TEST(WildcardTest, EachForm) {
  EXPECT_EQ(wildcard_forms("S_*"), kWildcardStar);
  EXPECT_EQ(wildcard_forms("*"), kWildcardStar);
  EXPECT_EQ(wildcard_forms("s_from_%id"), kWildcardId);
  EXPECT_EQ(wildcard_forms("%id"), kWildcardId);
  EXPECT_EQ(wildcard_forms("B_W_ALL"), kWildcardWAll);
  EXPECT_EQ(wildcard_forms("_W_ALL"), kWildcardWAll);
  EXPECT_EQ(wildcard_forms("B_W_ID"), kWildcardWId);
  EXPECT_EQ(wildcard_forms("_W_ID"), kWildcardWId);
}

TEST(WildcardTest, SeveralForms) {
  EXPECT_EQ(wildcard_forms("ID_*_%id"), kWildcardStar | kWildcardId);
  EXPECT_EQ(wildcard_forms("m_W_ALL_W_ID"), kWildcardWAll | kWildcardWId);
  EXPECT_EQ(wildcard_forms("x_*_W_ALL%id_W_ID"), kWildcardStar | kWildcardId | kWildcardWAll | kWildcardWId);
  EXPECT_EQ(wildcard_forms("a**"), kWildcardStar);
}

TEST(WildcardTest, MayDenoteSameExactNames) {
  EXPECT_TRUE(may_denote_same("a", "a"));
  EXPECT_FALSE(may_denote_same("a", "b"));
  EXPECT_FALSE(may_denote_same("B_0", "B_1"));  // no wildcard: exact comparison
  EXPECT_FALSE(may_denote_same("S_all", "S_0"));
  EXPECT_TRUE(may_denote_same("S_*", "S_*"));
}

TEST(WildcardTest, MayDenoteSameWithWildcards) {
  const std::vector<std::pair<std::string, std::string>> same{
      {"B_*", "B_0"},       {"B_*", "B_12"},      {"B_%id", "B_3"},       {"B_W_ALL", "B_4"},  {"B_W_ID", "B_4"},
      {"B_*", "B_%id"},     {"B_*", "B_W_ALL"},   {"B_W_ALL", "B_W_ID"},  {"*", "7"},          {"x*y", "x12y"},
      {"B_*_*", "B_1_2"},   {"s_from_%id", "s_from_0"}, {"ID_*", "ID_%id"}, {"_W_ALL", "_3"},
  };
  for (const auto& [a, b] : same) {
    EXPECT_TRUE(may_denote_same(a, b)) << a << " ~ " << b;
    EXPECT_TRUE(may_denote_same(b, a)) << b << " ~ " << a;
  }
}

TEST(WildcardTest, MayNotDenoteSame) {
  const std::vector<std::pair<std::string, std::string>> different{
      {"B_*", "B_x"},   {"B_*", "C_0"},     {"B_*", "B_all"},  {"S_*", "S_"},      {"x*y", "xy"},
      {"B_%id", "S_1"}, {"B_W_ALL", "C_1"}, {"B_*", "B_0_1"},  {"s_from_%id", "s_to_0"}, {"ID_*", "IDX_1"},
      {"B_*", "B"},     {"*", "a"},
  };
  for (const auto& [a, b] : different) {
    EXPECT_FALSE(may_denote_same(a, b)) << a << " ~ " << b;
    EXPECT_FALSE(may_denote_same(b, a)) << b << " ~ " << a;
  }
}

}  // namespace
