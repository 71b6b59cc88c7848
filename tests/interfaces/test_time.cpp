#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict {
namespace {

TEST(Time, ArithmeticIsExactInNanoseconds) {
  const Time t = Time::from_sec_nsec(1317042272, 349659964);
  EXPECT_EQ(t.ns(), 1317042272349659964LL);
  EXPECT_EQ(t.sec_part(), 1317042272);
  EXPECT_EQ(t.nsec_part(), 349659964);
  const Time u = t + Duration::milliseconds(100);
  EXPECT_EQ((u - t).ns(), 100000000);
  EXPECT_LT(t, u);
  EXPECT_EQ(t.to_string(), "1317042272.349659964");
}

TEST(Time, NegativeTimesPrintAndSplit) {
  const Time t = Time::from_ns(-1500000000);
  EXPECT_EQ(t.sec_part(), -2);
  EXPECT_EQ(t.nsec_part(), 500000000);
  EXPECT_EQ(t.to_string(), "-1.500000000");
}

// fuzz_cloud_decode: a cloud stamped 298 ns above INT64_MIN made to_string() overflow (UBSan, in sec_part():
// -ns + 999999999) while the decoder's error message printed the stamp. It prints every int64 exactly now.
TEST(Time, ExtremeStampsPrintWithoutOverflow) {
  const int64_t lo = std::numeric_limits<int64_t>::min(), hi = std::numeric_limits<int64_t>::max();
  EXPECT_EQ(Time::from_ns(lo).to_string(), "-9223372036.854775808");
  EXPECT_EQ(Time::from_ns(lo + 298).to_string(), "-9223372036.854775510");
  EXPECT_EQ(Time::from_ns(hi).to_string(), "9223372036.854775807");
  EXPECT_EQ(Time::from_ns(-500000000).to_string(), "-0.500000000");
  EXPECT_EQ(Time::from_ns(-2000000000).to_string(), "-2.000000000");
  EXPECT_EQ(Time::from_ns(0).to_string(), "0.000000000");
}

// The split into (sec, nsec) is a floor division over the whole int64 range, nsec in [0, 1e9): near INT64_MIN
// both the negation in the old sec_part() and nsec_part()'s sec * 1e9 overflowed.
TEST(Time, ExtremeStampsSplitWithoutOverflow) {
  const int64_t lo = std::numeric_limits<int64_t>::min(), hi = std::numeric_limits<int64_t>::max();
  struct Split {
    int64_t ns, sec, nsec;
  };
  // Expected values: Python's floor division and modulo, which are exact on big integers.
  const Split cases[] = {
      {lo, -9223372037, 145224192},
      {lo + 1, -9223372037, 145224193},
      {lo + 298, -9223372037, 145224490},
      {lo + 854775808, -9223372036, 0},
      {int64_t{-1000000001}, -2, 999999999},
      {int64_t{-1000000000}, -1, 0},
      {int64_t{-999999999}, -1, 1},
      {int64_t{-1}, -1, 999999999},
      {int64_t{0}, 0, 0},
      {int64_t{1}, 0, 1},
      {int64_t{999999999}, 0, 999999999},
      {int64_t{1000000000}, 1, 0},
      {hi - 1, 9223372036, 854775806},
      {hi, 9223372036, 854775807}};
  for (const Split& c : cases) {
    const Time t = Time::from_ns(c.ns);
    EXPECT_EQ(t.sec_part(), c.sec) << c.ns;
    EXPECT_EQ(t.nsec_part(), c.nsec) << c.ns;
  }
}

TEST(Time, FromSecondsKeepsMicrosecondsOfUnixTimes) {
  const Time t = Time::from_seconds(1630577758.569490);
  EXPECT_NEAR(static_cast<double>(t.ns() - 1630577758569490000LL), 0.0, 1000.0);
  EXPECT_EQ(Duration::seconds(0.1).ns(), 100000000);
  EXPECT_EQ(Duration::seconds(-0.25).ns(), -250000000);
}

TEST(Status, CarriesValueOrError) {
  Result<int> good(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  Result<int> bad(make_error(ErrorCode::kCorrupt, "bad op 0x09"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().to_string(), "corrupt: bad op 0x09");
  EXPECT_EQ(bad.error().wrap("chunk at offset 4096").message, "chunk at offset 4096: bad op 0x09");
}

Result<int> twice(Result<int> in) {
  SLICT_ASSIGN_OR_RETURN(const int x, std::move(in));
  return 2 * x;
}

TEST(Status, MacrosPropagate) {
  EXPECT_EQ(*twice(4), 8);
  const auto r = twice(make_error(ErrorCode::kTruncated, "short"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
}

}  // namespace
}  // namespace slict
