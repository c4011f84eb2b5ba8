// io/csv_field.hpp: RFC 4180 quoting of one CSV field.
#include <gtest/gtest.h>

#include <synergy/io/csv_field.hpp>

namespace synergy::io {
namespace {

TEST(CsvField, OrdinaryFieldsAreWrittenAsTheyAre) {
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("SC"), "SC");
  EXPECT_EQ(csv_field("MA-phiB"), "MA-phiB");
  EXPECT_EQ(csv_field("P01_trial1_target1"), "P01_trial1_target1");
  EXPECT_EQ(csv_field("0.0123456789"), "0.0123456789");
  EXPECT_EQ(csv_field("a b;c\t'd'"), "a b;c\t'd'");
}

TEST(CsvField, CommasQuotesAndLineBreaksAreQuotedWithInnerQuotesDoubled) {
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("\""), "\"\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\rhere"), "\"cr\rhere\"");
  EXPECT_EQ(csv_field(","), "\",\"");
}

}  // namespace
}  // namespace synergy::io
