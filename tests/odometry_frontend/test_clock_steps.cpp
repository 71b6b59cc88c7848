// ClockSteps (odometry/node/src/clock_steps.hpp): steps of a sensor clock taken out of the stamps, gaps left as
// they are. Streams as slict_odometry has them: 0 the IMU at 200 Hz, 1 a lidar at 10 Hz, fed in arrival order.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "clock_steps.hpp"
#include "publication_order.hpp"

namespace slict::odometry::detail {
namespace {

struct Sample {
  size_t stream = 0;
  Time stamp;  // as given; restamped to the internal timeline
};

const Duration kImu = Duration::milliseconds(5), kLidar = Duration::milliseconds(100);
using Kind = ClockSteps<Sample>::Kind;

class ClockStepsTest : public ::testing::Test {
 protected:
  ClockSteps<Sample> clock{{kImu, kLidar}, Duration::seconds(5), Duration::seconds(2)};
  std::vector<Sample> out;  // what went on, in order, with internal stamps
  std::vector<ClockSteps<Sample>::Step> steps;

  void add(size_t stream, double t) {
    const Time stamp = Time::from_seconds(t);
    clock.add(stream, Sample{stream, stamp}, stamp, [](Sample& s, Time internal) { s.stamp = internal; },
              [this](Sample s) { out.push_back(s); }, [this](const ClockSteps<Sample>::Step& s) { steps.push_back(s); });
  }
  /// Both streams from `from` to `to` (seconds, IMU every 5 ms, a scan every 100 ms), `shift` added to the
  /// stamps of `shifted` streams (bit 0 the IMU, bit 1 the lidar); a scan arrives after the IMU of its time.
  void run(double from, double to, double shift = 0, int shifted = 3, bool imu = true, bool lidar = true) {
    for (long k = std::lround(from * 200); k < std::lround(to * 200); ++k) {
      const double t = static_cast<double>(k) / 200.0;
      if (imu) add(0, t + ((shifted & 1) ? shift : 0));
      if (lidar && k % 20 == 0) add(1, t + ((shifted & 2) ? shift : 0));
    }
  }
  std::vector<double> internal(size_t stream) const {
    std::vector<double> v;
    for (const Sample& s : out) {
      if (s.stream == stream) v.push_back(s.stamp.seconds());
    }
    return v;
  }
  /// Largest step between consecutive internal stamps of a stream.
  double largest_step(size_t stream) const {
    const auto v = internal(stream);
    double m = 0;
    for (size_t i = 1; i < v.size(); ++i) m = std::max(m, std::abs(v[i] - v[i - 1]));
    return m;
  }
};

TEST_F(ClockStepsTest, AForwardStepOfEveryStreamIsTakenOutAndMappedBack) {
  run(0, 5);
  run(5, 10, 10.0);
  ASSERT_EQ(steps.size(), 2u);
  for (const auto& s : steps) {
    EXPECT_EQ(s.kind, Kind::kClock);
    EXPECT_EQ(s.offset, Duration::seconds(10));
  }
  EXPECT_EQ(out.size(), 2000u + 100u);
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
  EXPECT_NEAR(largest_step(1), 0.1, 1e-9);
  EXPECT_EQ(clock.held(), 0u);
  // The lidar's internal 7.3 s was given as 17.3 s; its 4.9 s as 4.9 s.
  EXPECT_EQ(clock.received(1, Time::from_seconds(7.3)), Time::from_seconds(17.3));
  EXPECT_EQ(clock.received(1, Time::from_seconds(4.9)), Time::from_seconds(4.9));
}

TEST_F(ClockStepsTest, ABackwardStepIsTakenOutSoNothingLiesInThePast) {
  run(0, 6);
  run(6, 10, -10.0);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].offset, Duration::seconds(-10));
  EXPECT_EQ(steps[1].offset, Duration::seconds(-10));
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
  EXPECT_NEAR(largest_step(1), 0.1, 1e-9);
}

TEST_F(ClockStepsTest, TheStreamsOfOneClockTakeTheSameOffsetThoughTheirStepsDiffer) {
  run(0, 5);
  run(5, 10, 10.0 + 0.003);  // jittered lidar stamps would make the lidar's own estimate differ by ms
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].offset, steps[1].offset);
}

TEST_F(ClockStepsTest, AStepOfTheImuClockAloneLeavesTheLidarAsItIsAndALaterLidarStopIsStillAGap) {
  run(0, 5);
  run(5, 10, 10.0, 1);  // the IMU's clock steps, the lidar's (another clock) does not
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].stream, 0u);
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
  EXPECT_NEAR(largest_step(1), 0.1, 1e-9);
  // 10 s on, a lidar stop of the IMU's step's size: the lidar's next scan overtakes the IMU of those 10 s.
  add(1, 20.0);
  run(10, 20, 10.0, 1, true, false);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[1].kind, Kind::kGap);
  EXPECT_EQ(internal(1).back(), 20.0);
}

TEST_F(ClockStepsTest, ALidarThatStopsWhileTheImuGoesOnIsAGapNotAClockStep) {
  run(0, 5);
  run(5, 15, 0, 3, true, false);  // 10 s of IMU only
  run(15, 20);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, Kind::kGap);
  EXPECT_EQ(steps[0].stream, 1u);
  EXPECT_NEAR(largest_step(1), 10.1, 1e-9);  // left as it is: the lidar gap
  EXPECT_EQ(clock.received(1, Time::from_seconds(16)), Time::from_seconds(16));
}

TEST_F(ClockStepsTest, AnImuOutageWhileTheLidarGoesOnIsAGap) {
  run(0, 5);
  run(5, 15, 0, 3, false, true);
  run(15, 20);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, Kind::kGap);
  EXPECT_EQ(steps[0].stream, 0u);
  EXPECT_NEAR(largest_step(0), 10.005, 1e-9);
}

TEST_F(ClockStepsTest, ALidarScanThatArrivesBeforeTheImuIsHeldUntilTheImuDecides) {
  run(0, 5);
  // The lidar's first stepped scans arrive before any stepped IMU sample: clock step or lidar stop, it cannot
  // tell yet.
  add(1, 15.0);
  add(1, 15.1);
  EXPECT_EQ(clock.held(), 2u);
  EXPECT_TRUE(steps.empty());
  run(5, 5.2, 10.0, 1, true, false);  // the IMU steps as well: a clock step
  run(5.2, 10, 10.0);                 // and both go on on the new timeline
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].kind, Kind::kClock);
  EXPECT_EQ(steps[1].kind, Kind::kClock);
  EXPECT_EQ(clock.held(), 0u);
  EXPECT_EQ(internal(1)[50], 5.0);
  EXPECT_EQ(internal(1)[51], 5.1);
}

TEST_F(ClockStepsTest, AHeldScanIsAGapWhenTheImuGoesOnWithoutAStep) {
  run(0, 5);
  add(1, 15.0);  // a lidar stop of 10 s whose next scan overtook the IMU samples of those 10 s
  run(5, 15, 0, 3, true, false);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, Kind::kGap);
  EXPECT_EQ(clock.held(), 0u);
  EXPECT_EQ(internal(1).back(), 15.0);
}

TEST_F(ClockStepsTest, ASecondImuPublisherOnItsOwnClockIsDroppedAndNeverTakenForAStep) {
  // Samples 1.0 + 0.05 i s interleaved, at 20 Hz, with the IMU's own at 200 Hz stamped from 1000 s: each
  // stray is followed by a sample on the stream's clock.
  int stray = 0;
  for (long k = 0; k < 2000; ++k) {
    const double t = 1000.0 + static_cast<double>(k) / 200.0;
    add(0, t);
    if (k % 20 == 0) add(1, t);
    if (k % 10 == 5) add(0, 1.0 + 0.05 * stray++);
  }
  ASSERT_EQ(steps.size(), static_cast<size_t>(stray));
  for (const auto& s : steps) {
    EXPECT_EQ(s.kind, Kind::kStray);
    EXPECT_EQ(s.dropped, 1u);
    EXPECT_EQ(s.offset, Duration());
  }
  EXPECT_EQ(internal(0).size(), 2000u);  // every sample of the stream's own, none of the strays
  EXPECT_EQ(internal(1).size(), 100u);
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
  EXPECT_EQ(clock.held(), 0u);
}

TEST_F(ClockStepsTest, ASecondImuPublisherThatStartedBeforeTheDataIsDroppedAndMakesNoGap) {
  // The stray publisher's samples come first, alone, then the data's IMU, then its first scan (at the end of
  // its sweep): the scan's stamp tells the IMU's clock, and the strays before it are dropped as strays, not
  // passed on as the start of a 1000 s IMU gap; from then on each stray is dropped as it comes.
  int stray = 0;
  for (int i = 0; i < 60; ++i) add(0, 1.0 + 0.05 * stray++);
  EXPECT_EQ(clock.held(), 60u);  // nothing tells the IMU's clock yet
  EXPECT_TRUE(out.empty());
  for (long k = 0; k < 400; ++k) {
    const double t = 1000.0 + static_cast<double>(k) / 200.0;
    add(0, t);
    if (k % 20 == 19) add(1, t);
    if (k % 10 == 5) add(0, 1.0 + 0.05 * stray++);
  }
  size_t dropped = 0;
  for (const auto& s : steps) {
    EXPECT_EQ(s.kind, Kind::kStray);
    EXPECT_EQ(s.offset, Duration());
    dropped += s.dropped;
  }
  EXPECT_EQ(dropped, static_cast<size_t>(stray));  // every stray, and nothing else
  const auto imu = internal(0);
  ASSERT_EQ(imu.size(), 400u);
  EXPECT_EQ(imu.front(), 1000.0);
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
  EXPECT_EQ(imu.back(), 1000.0 + 399.0 / 200.0);  // the data keeps its stamps
  EXPECT_EQ(internal(1).back(), 1000.0 + 399.0 / 200.0);
  EXPECT_EQ(clock.held(), 0u);
}

TEST_F(ClockStepsTest, WhatTheFirstStreamDeliveredAloneGoesOnAsItIsWhenNoneOfItIsNearTheSecondStreamsClock) {
  // An IMU and a lidar on clocks 100 s apart (each on its own, neither stepping): nothing is dropped.
  for (int i = 0; i < 30; ++i) add(0, 100.0 + 0.005 * i);
  add(1, 0.2);
  EXPECT_TRUE(steps.empty());
  EXPECT_EQ(internal(0).size(), 30u);
  EXPECT_EQ(internal(1).size(), 1u);
  // Alone for longer than `forward` of its own data, the oldest go on as they are.
  ClockSteps<Sample> alone{{kImu, kLidar}, Duration::seconds(5), Duration::seconds(2)};
  size_t passed = 0;
  auto restamp = [](Sample& s, Time internal) { s.stamp = internal; };
  for (int i = 0; i < 1500; ++i) {
    alone.add(0, Sample{}, Time::from_seconds(0.005 * i), restamp, [&](Sample) { ++passed; },
              [](const ClockSteps<Sample>::Step&) {});
  }
  EXPECT_EQ(passed, 500u);
  EXPECT_EQ(alone.held(), 1000u);
  alone.flush(restamp, [&](Sample) { ++passed; }, [](const ClockSteps<Sample>::Step&) {});
  EXPECT_EQ(passed, 1500u);
}

TEST_F(ClockStepsTest, ASecondImuPublisherThatGoesOnAfterTheDataEndedIsDroppedNotTakenForAClockStep) {
  // The data ends at 5 s; a publisher on the IMU's topic with its own clock goes on alone for 5 s at 20 Hz.
  // Taken for a step of the IMU's clock, its samples would carry the IMU's timeline 5 s past the last scan:
  // a lidar stop that never was.
  run(0, 5);
  for (int i = 0; i < 100; ++i) add(0, -1000.0 + 0.05 * i);
  clock.flush([](Sample& s, Time internal) { s.stamp = internal; }, [this](Sample s) { out.push_back(s); },
              [this](const ClockSteps<Sample>::Step& s) { steps.push_back(s); });
  size_t dropped = 0;
  for (const auto& s : steps) {
    EXPECT_EQ(s.kind, Kind::kStray);
    dropped += s.dropped;
  }
  EXPECT_EQ(dropped, 100u);
  EXPECT_EQ(internal(0).size(), 1000u);
  EXPECT_EQ(internal(0).back(), 4.995);
  EXPECT_EQ(clock.held(), 0u);
}

TEST_F(ClockStepsTest, AStepOfTheImuClockAloneWaitsForTheLidarToGoOnPastIt) {
  // The IMU's clock steps back 100 s at 400 Hz (the lidar on another clock, not stepping): the stepped samples
  // wait until a scan stamped past the step shows the data going on (up to 200 ms, 80 samples), then are a
  // clock step; none is lost.
  ClockSteps<Sample> fast{{Duration::microseconds(2500), kLidar}, Duration::seconds(5), Duration::seconds(2)};
  std::vector<Sample> got;
  std::vector<ClockSteps<Sample>::Step> seen;
  auto feed = [&](size_t stream, double t) {
    fast.add(stream, Sample{stream, Time::from_seconds(t)}, Time::from_seconds(t),
             [](Sample& s, Time internal) { s.stamp = internal; }, [&](Sample s) { got.push_back(s); },
             [&](const ClockSteps<Sample>::Step& s) { seen.push_back(s); });
  };
  for (long k = 0; k < 4000; ++k) {  // 10 s; a scan stamped at its sweep's start arrives after the sweep
    const double t = static_cast<double>(k) / 400.0;
    feed(0, t >= 5.0 ? t - 100.0 : t);
    if (k % 40 == 39 && k > 40) feed(1, t - 0.0975);
  }
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].kind, Kind::kClock);
  EXPECT_EQ(seen[0].stream, 0u);
  size_t imu = 0;
  double largest = 0, last = -1;
  for (const Sample& s : got) {
    if (s.stream != 0) continue;
    ++imu;
    if (last >= 0) largest = std::max(largest, s.stamp.seconds() - last);
    last = s.stamp.seconds();
  }
  EXPECT_EQ(imu, 4000u);
  EXPECT_NEAR(largest, 0.0025, 1e-9);
  EXPECT_EQ(fast.held(), 0u);
}

TEST_F(ClockStepsTest, TwoWildStampsInARowAreDroppedAndAThirdClockIsNotConfirmedByThem) {
  run(0, 5);
  add(0, 5.0);
  add(0, 50000.0);  // a wild stamp forward, then one back: neither on the stream's clock nor on each other's
  add(0, -300.0);
  add(0, 5.005);
  add(1, 5.0);      // a lidar scan stamped far back alone, between scans on the lidar's clock
  add(1, -40.0);
  add(1, 5.1);
  ASSERT_EQ(steps.size(), 3u);
  for (const auto& s : steps) EXPECT_EQ(s.kind, Kind::kStray);
  EXPECT_EQ(steps[2].stream, 1u);
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
  EXPECT_NEAR(largest_step(1), 0.1, 1e-9);
  // Samples that stay on a new clock are a step: confirmed after ClockSteps::kConfirm of them.
  steps.clear();
  run(5.01, 5.5, -100.0, 1, true, false);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].kind, Kind::kClock);
  EXPECT_NEAR(largest_step(0), 0.005, 1e-9);
}

TEST_F(ClockStepsTest, HeldScansAreBoundedAndFlushedAtTheEnd) {
  ClockSteps<Sample> small{{kImu, kLidar}, Duration::seconds(5), Duration::seconds(2), 4};
  size_t passed = 0;
  auto restamp = [](Sample& s, Time internal) { s.stamp = internal; };
  auto pass = [&](Sample) { ++passed; };
  auto report = [](const ClockSteps<Sample>::Step&) {};
  small.add(0, Sample{}, Time::from_seconds(1), restamp, pass, report);
  small.add(1, Sample{}, Time::from_seconds(1), restamp, pass, report);
  for (int k = 0; k < 4; ++k) small.add(1, Sample{}, Time::from_seconds(20 + k * 0.1), restamp, pass, report);
  EXPECT_EQ(small.held(), 4u);
  small.add(1, Sample{}, Time::from_seconds(20.4), restamp, pass, report);  // a fifth: they go on as a gap
  EXPECT_EQ(small.held(), 0u);
  EXPECT_EQ(passed, 7u);
  small.add(1, Sample{}, Time::from_seconds(40), restamp, pass, report);
  EXPECT_EQ(small.held(), 1u);
  small.flush(restamp, pass, report);
  EXPECT_EQ(small.held(), 0u);
  EXPECT_EQ(passed, 8u);
}

// PublicationOrder (odometry/node/src/publication_order.hpp): one turn's samples, taken reader by reader,
// go into ClockSteps in the order they were published.

/// 12 s of both streams with every stamp from 5 s on shifted by `jump`, published at their data time, taken in
/// turns of `turn` s the way slict_odometry takes its readers (every scan of the turn, then every IMU sample),
/// into ClockSteps directly or through PublicationOrder; `timed`: the samples carry their source timestamps.
std::vector<ClockSteps<Sample>::Step> steps_of_backlog(double turn, double jump, bool ordered, bool timed = true) {
  ClockSteps<Sample> clock{{kImu, kLidar}, Duration::seconds(5), Duration::seconds(2)};
  PublicationOrder<Sample> order(2);
  std::vector<ClockSteps<Sample>::Step> steps;
  auto into_clock = [&](Sample s, Time stamp) {
    clock.add(s.stream, s, stamp, [](Sample& x, Time internal) { x.stamp = internal; }, [](Sample) {},
              [&](const ClockSteps<Sample>::Step& x) { steps.push_back(x); });
  };
  auto take = [&](size_t stream, long k) {  // sample k (a 5 ms tick) of `stream`
    const double t = static_cast<double>(k) / 200.0;
    const Time stamp = Time::from_seconds(t + (t >= 5 ? jump : 0.0));
    const int64_t published = timed ? Time::from_seconds(t).ns() : -1;
    if (ordered) {
      order.add(stream, Sample{stream, stamp}, stamp, published);
    } else {
      into_clock(Sample{stream, stamp}, stamp);
    }
  };
  const long per_turn = std::lround(turn * 200);
  for (long first = 0; first < 12 * 200; first += per_turn) {
    const long last = std::min<long>(12 * 200, first + per_turn);
    for (long k = first; k < last; ++k) {
      if (k % 20 == 0) take(1, k);
    }
    for (long k = first; k < last; ++k) take(0, k);
    order.release(into_clock);
  }
  return steps;
}

TEST(PublicationOrder, ABacklogTakenReaderByReaderStillShowsAClockStepOfEveryStreamAsOne) {
  for (const double jump : {10.0, -10.0}) {
    for (const double turn : {0.05, 1.0, 6.0, 12.0}) {
      SCOPED_TRACE("turn " + std::to_string(turn) + " s, jump " + std::to_string(jump) + " s");
      const auto steps = steps_of_backlog(turn, jump, true);
      ASSERT_EQ(steps.size(), 2u);
      EXPECT_EQ(steps[0].stream, 0u);  // the IMU's sample after the step was published first
      for (const auto& s : steps) {
        EXPECT_EQ(s.kind, Kind::kClock);
        EXPECT_NEAR(s.offset.seconds(), jump, 1e-9);
      }
    }
  }
  // What reader order alone made of it once a turn held more than the 5 s forward threshold: no clock step
  // (the lidar's first turn, alone, is judged by the IMU's first stamp: its scans past the step are strays).
  const auto unordered = steps_of_backlog(6.0, 10.0, false);
  ASSERT_FALSE(unordered.empty());
  EXPECT_EQ(unordered[0].kind, Kind::kStray);
  EXPECT_EQ(unordered[0].stream, 1u);
  // Without source timestamps the reader order stays (a short turn: still one clock step per stream).
  const auto untimed = steps_of_backlog(0.05, 10.0, true, false);
  ASSERT_EQ(untimed.size(), 2u);
  EXPECT_EQ(untimed[0].kind, Kind::kClock);
}

TEST(PublicationOrder, EachStreamKeepsItsOwnOrderAndTheStreamsMergeBySourceTime) {
  PublicationOrder<Sample> order(3);
  // Stream 2's publisher clock steps back within the turn: its samples keep their order all the same.
  order.add(2, Sample{2, Time::from_seconds(1)}, Time::from_seconds(1), 300);
  order.add(2, Sample{2, Time::from_seconds(2)}, Time::from_seconds(2), 100);
  order.add(1, Sample{1, Time::from_seconds(3)}, Time::from_seconds(3), 200);
  order.add(0, Sample{0, Time::from_seconds(4)}, Time::from_seconds(4), 200);
  order.add(0, Sample{0, Time::from_seconds(5)}, Time::from_seconds(5), 400);
  EXPECT_EQ(order.size(), 5u);
  std::vector<double> got;
  order.release([&](Sample s, Time stamp) {
    EXPECT_EQ(s.stamp, stamp);
    got.push_back(stamp.seconds());
  });
  // 0@200 and 1@200 tie: the lower stream first; 2's first (300) holds its second (100) behind it.
  EXPECT_EQ(got, (std::vector<double>{4, 3, 1, 2, 5}));
  EXPECT_EQ(order.size(), 0u);
  // A sample without a source timestamp: the readers' order, the lidars' streams first, each in its order.
  order.add(1, Sample{1, Time::from_seconds(1)}, Time::from_seconds(1), 5);
  order.add(0, Sample{0, Time::from_seconds(2)}, Time::from_seconds(2), -1);
  order.add(2, Sample{2, Time::from_seconds(4)}, Time::from_seconds(4), 0);
  order.add(1, Sample{1, Time::from_seconds(3)}, Time::from_seconds(3), 1);
  got.clear();
  order.release([&](Sample, Time stamp) { got.push_back(stamp.seconds()); });
  EXPECT_EQ(got, (std::vector<double>{1, 3, 4, 2}));
}

}  // namespace
}  // namespace slict::odometry::detail
