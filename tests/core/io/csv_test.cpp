// CSV fields as RFC 4180 quotes them and reads them back, the strict decimal numbers of the CSV
// files gainsched reads, the one reader of user-named files (read_regular_file), and the
// identifier rule for names that become paths.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/engine/io/regular_file.hpp"
#include "gainsched/error.hpp"
#include "test_folder.hpp"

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

std::vector<std::vector<std::string>> records(std::string_view text) {
  CsvReader reader(text, "t.csv");
  std::vector<std::vector<std::string>> all;
  std::vector<std::string> fields;
  while (reader.next(fields))
    all.push_back(fields);
  return all;
}

using Records = std::vector<std::vector<std::string>>;

TEST(CsvReader, ReadsBackEveryFieldCsvFieldWrites) {
  const std::vector<std::string> names{"u,1", "say \"hi\"", "two\nlines", "cr\r", "", "plain"};
  EXPECT_EQ(records(csv_row(names) + csv_row(names)), Records({names, names}));
}

TEST(CsvReader, SplitsAtCommasAndEndsRecordsAtLfOrCrlfSkippingBlankLines) {
  EXPECT_EQ(records("a,b\r\n\r\n1,\n\n,2"), Records({{"a", "b"}, {"1", ""}, {"", "2"}}));
  EXPECT_EQ(records(""), Records{});
  EXPECT_EQ(records("\n\r\n"), Records{});
}

TEST(CsvReader, CountsLinesInsideQuotedFields) {
  CsvReader reader("h\n\"a\nb\"\nnext\n", "t.csv");
  std::vector<std::string> fields;
  ASSERT_TRUE(reader.next(fields));
  EXPECT_EQ(reader.line(), 1U);
  ASSERT_TRUE(reader.next(fields));
  EXPECT_EQ(reader.line(), 2U);
  EXPECT_EQ(fields, std::vector<std::string>{"a\nb"});
  ASSERT_TRUE(reader.next(fields));
  EXPECT_EQ(reader.line(), 4U);
  EXPECT_FALSE(reader.next(fields));
}

TEST(CsvReader, RefusesMalformedQuotesWithTheLine) {
  const auto refusal = [](std::string_view text) {
    try {
      records(text);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(refusal("a\nx\"y\n"),
              ::testing::HasSubstr("t.csv:2: a '\"' inside unquoted field 1"));
  EXPECT_THAT(refusal("a\n1,\"b\"c\n"),
              ::testing::HasSubstr("t.csv:2: text after the closing quote of field 2"));
  EXPECT_THAT(refusal("a\n\n\"open\n\n"),
              ::testing::HasSubstr("t.csv:3: the quoted field that opens on this line never ends"));
}

TEST(ParseDecimal, ReadsDecimalNumbersAsGainschedWritesThem) {
  EXPECT_EQ(parse_decimal("0"), 0.0);
  EXPECT_EQ(parse_decimal("-1.5e-3"), -1.5e-3);
  EXPECT_EQ(parse_decimal("+2"), 2.0);
  EXPECT_EQ(parse_decimal(".5"), 0.5);
  EXPECT_EQ(parse_decimal("5."), 5.0);
  EXPECT_EQ(parse_decimal("1E3"), 1000.0);
  EXPECT_EQ(parse_decimal("0.30000000000000004"), 0.30000000000000004);
  EXPECT_EQ(parse_decimal("1.7976931348623157e308"), 1.7976931348623157e308);
  EXPECT_EQ(parse_decimal("1e-999"), 0.0);  // below the smallest double: its nearest, 0
}

TEST(ParseDecimal, RefusesAnythingElse) {
  for (const char* text :
       {"",   "nan", "NaN", "inf", "-inf", "infinity", "1e999", "-1e999", "0x10",  "1,5",  " 1",
        "1 ", "1e",  "e5",  "+-1", "++1",  "-",        ".",     "1.2.3",  "1e5.5", "\"1\""})
    EXPECT_EQ(parse_decimal(text), std::nullopt) << text;
}

class RegularFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = gs::testing::fresh_test_folder("regular-file"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  static std::string refusal(const std::filesystem::path& file, std::uintmax_t limit = 100) {
    try {
      read_regular_file(file, "test file", limit, "limits::test", "give the file");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(RegularFileTest, ReadsARegularFileUpToTheLimit) {
  std::ofstream(dir_ / "f") << std::string(100, 'a');
  EXPECT_EQ(read_regular_file(dir_ / "f", "test file", 100, "limits::test"), std::string(100, 'a'));
  std::ofstream(dir_ / "empty");
  EXPECT_EQ(read_regular_file(dir_ / "empty", "test file", 100, "limits::test"), "");
}

TEST_F(RegularFileTest, RefusesWhatIsNotARegularFileBeforeOpeningIt) {
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  // A FIFO without a writer: an open() would block this test forever.
  EXPECT_EQ(refusal(dir_ / "fifo"),
            "cannot read test file '" + (dir_ / "fifo").string() + "': not a regular file");
  EXPECT_EQ(refusal("/dev/zero"), "cannot read test file '/dev/zero': not a regular file");
  EXPECT_EQ(refusal(dir_),
            "cannot read test file '" + dir_.string() + "': it is a folder; give the file");
  EXPECT_EQ(refusal(dir_ / "none"),
            "cannot read test file '" + (dir_ / "none").string() + "': no such file");
}

TEST_F(RegularFileTest, RefusesAFileOverTheLimitNamingIt) {
  std::ofstream(dir_ / "f") << std::string(101, 'a');
  EXPECT_EQ(refusal(dir_ / "f"), "test file '" + (dir_ / "f").string() +
                                     "' is 101 bytes, more than the limit of 100 bytes "
                                     "(limits::test)");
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
