// CSV fields as RFC 4180 quotes them, and the identifier rule for names that become paths.

#include <gtest/gtest.h>

#include "gainsched/csv.hpp"
#include "gainsched/identifier.hpp"

namespace gs {
namespace {

TEST(Csv, PlainFieldsAreWrittenAsTheyAre) {
  EXPECT_EQ(csv_field("kp_x"), "kp_x");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a b"), "a b");
}

TEST(Csv, FieldsWithACommaQuoteOrLineBreakAreQuotedAndTheirQuotesDoubled) {
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
}

TEST(Csv, ARowJoinsItsFieldsAndEndsTheLine) {
  EXPECT_EQ(csv_row({"time", "a,b", "x"}), "time,\"a,b\",x\n");
  EXPECT_EQ(csv_row({}), "\n");
}

TEST(Identifier, AcceptsNamesThatStayInsideAFolder) {
  for (const char* name : {"p1", "cirl_dist", "a,b", "with space", "Tc", "réacteur", "x.y", "a-b"})
    EXPECT_EQ(identifier_problem(name), "") << name;
}

TEST(Identifier, SaysWhatIsWrongWithANameThatIsNot) {
  EXPECT_EQ(identifier_problem(""), "is empty");
  EXPECT_EQ(identifier_problem(".."), "starts with '.'");
  EXPECT_EQ(identifier_problem(".hidden"), "starts with '.'");
  EXPECT_EQ(identifier_problem("-rf"), "starts with '-'");
  EXPECT_EQ(identifier_problem("a/b"), "contains '/'");
  EXPECT_EQ(identifier_problem("a\\b"), "contains '\\'");
  EXPECT_EQ(identifier_problem("x..y"), "contains '..'");
  EXPECT_EQ(identifier_problem("a`b"), "contains '`'");
  EXPECT_EQ(identifier_problem("a'b"), "contains '''");
  EXPECT_EQ(identifier_problem("a\nb"), "contains the control character U+000A");
  EXPECT_EQ(identifier_problem("a\x7f"), "contains the control character U+007F");
  EXPECT_EQ(identifier_problem("a\xc2\x85"), "contains the control character U+0085");
  EXPECT_EQ(identifier_problem("b\xe4se"), "is not valid UTF-8 (byte 0xe4 at offset 1)");
  EXPECT_EQ(identifier_problem("\xed\xa0\x80"), "is not valid UTF-8 (byte 0xed at offset 0)");
  EXPECT_EQ(identifier_problem(std::string(101, 'a')),
            "is 101 bytes long, more than the limit of 100 (limits::identifier_bytes)");
}

}  // namespace
}  // namespace gs
