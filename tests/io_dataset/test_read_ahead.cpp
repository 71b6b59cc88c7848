// read_ahead(): every event in order on the calling thread, early stop, and errors from either side.
#include <gtest/gtest.h>

#include <thread>

#include "slict/io/read_ahead.hpp"

namespace slict::io {
namespace {

/// A source of `n` IMU events stamped 0..n-1 ms; fails after `fail_after` events when that is set.
class CountingSource final : public SensorSource {
 public:
  CountingSource(int n, int fail_after = -1) : n_(n), fail_after_(fail_after) {}
  const SourceInfo& info() const override { return info_; }
  const SourceStats& stats() const override { return stats_; }
  Status read(const SensorEventCallback& fn) override {
    reader_thread = std::this_thread::get_id();
    for (int i = 0; i < n_; ++i) {
      if (i == fail_after_) return make_error(ErrorCode::kCorrupt, "record " + std::to_string(i) + " is corrupt");
      SensorEvent e;
      ImuSample s;
      s.stamp = Time::from_ns(static_cast<int64_t>(i) * 1000000);
      e.data = s;
      e.stamp = s.stamp;
      ++delivered;
      SLICT_ASSIGN_OR_RETURN(const bool go_on, fn(e));
      if (!go_on) return ok_status();
    }
    return ok_status();
  }
  std::thread::id reader_thread;
  int delivered = 0;

 private:
  int n_, fail_after_;
  SourceInfo info_;
  SourceStats stats_;
};

TEST(ReadAhead, DeliversEveryEventInOrderOnTheCallingThread) {
  for (size_t capacity : {size_t{0}, size_t{1}, size_t{3}, size_t{1000}}) {
    CountingSource source(500);
    std::vector<int64_t> seen;
    bool on_caller = true;
    const auto caller = std::this_thread::get_id();
    const Status s = read_ahead(source, capacity, [&](SensorEvent& e) -> Result<bool> {
      on_caller = on_caller && std::this_thread::get_id() == caller;
      seen.push_back(e.imu().stamp.ns());
      return true;
    });
    ASSERT_TRUE(s.ok()) << s.error().to_string();
    ASSERT_EQ(seen.size(), 500u);
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<int64_t>(i) * 1000000);
    EXPECT_TRUE(on_caller);
    EXPECT_NE(source.reader_thread, caller);
  }
}

TEST(ReadAhead, StopsTheReaderWhenTheConsumerStops) {
  CountingSource source(100000);
  int consumed = 0;
  const Status s = read_ahead(source, 4, [&](SensorEvent&) -> Result<bool> { return ++consumed < 10; });
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(consumed, 10);
  // The reader ran at most a queue's worth (plus the one it was pushing) ahead.
  EXPECT_LE(source.delivered, 10 + 4 + 1);
}

TEST(ReadAhead, ReturnsTheSourceErrorAfterTheEventsBeforeIt) {
  CountingSource source(100, 37);
  int consumed = 0;
  const Status s = read_ahead(source, 8, [&](SensorEvent&) -> Result<bool> {
    ++consumed;
    return true;
  });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().to_string().find("record 37 is corrupt"), std::string::npos);
  EXPECT_EQ(consumed, 37);
}

TEST(ReadAhead, ReturnsTheConsumerError) {
  CountingSource source(100000);
  const Status s = read_ahead(source, 2, [&](SensorEvent& e) -> Result<bool> {
    if (e.imu().stamp.ns() == 5000000) return make_error(ErrorCode::kInvalidArgument, "bundle out of order");
    return true;
  });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().to_string().find("bundle out of order"), std::string::npos);
  EXPECT_LE(source.delivered, 6 + 2 + 1);
}

}  // namespace
}  // namespace slict::io
