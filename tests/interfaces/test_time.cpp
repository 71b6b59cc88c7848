#include <gtest/gtest.h>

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
