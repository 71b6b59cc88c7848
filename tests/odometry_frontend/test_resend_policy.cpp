// The odometry's re-sends of keyframes that wait for acknowledgements (odometry/node/src/resend_policy.hpp):
// at once when the writer matched a new reader (a server restarted) or a server acknowledged a later keyframe
// (this one's copy is gone), else after resend_interval of the server's silence, doubling per silent re-send up to 32
// intervals, and never for silence while no server it waits for was heard from.
#include <gtest/gtest.h>

#include "resend_policy.hpp"

namespace slict::odometry::detail {
namespace {

using std::chrono::seconds;
const SteadyTime t0{};
constexpr auto kInterval = std::chrono::nanoseconds(seconds(2));
constexpr uint8_t kHeard = 0xff;  // every server has acknowledged something

Publications sent_at(SteadyTime t, uint8_t owed = 1) {
  Publications p;
  p.first_sent = p.sent = t;
  p.owed = owed;
  return p;
}

TEST(ResendPolicy, SilenceDoublesTheWaitUpToThirtyTwoIntervals) {
  AckOrder order;
  Publications p = sent_at(t0);
  EXPECT_EQ(resend_due(p, order, t0 + seconds(1), kInterval, false, kHeard), Resend::kNo);
  // A dead server: the re-sends come 2, 4, 8, 16, 32, 64, 64 ... s apart.
  SteadyTime t = t0;
  std::vector<int64_t> gaps;
  for (int k = 0; k < 8; ++k) {
    SteadyTime next = t;
    while (resend_due(p, order, next, kInterval, false, kHeard) == Resend::kNo) next += seconds(1);
    EXPECT_EQ(resend_due(p, order, next, kInterval, false, kHeard), Resend::kSilence);
    gaps.push_back(std::chrono::duration_cast<seconds>(next - t).count());
    p.sent = t = next;
    ++p.silent_resends;
  }
  EXPECT_EQ(gaps, (std::vector<int64_t>{2, 4, 8, 16, 32, 64, 64, 64}));
}

TEST(ResendPolicy, AKeyframeSentBeforeOneTheServerAcknowledgedIsLostAndGoesAtOnce) {
  AckOrder order;
  const Publications early = sent_at(t0), later = sent_at(t0 + seconds(1));
  Publications in_flight = sent_at(t0 + seconds(1));
  in_flight.sent = t0 + seconds(3);  // re-sent after `later` was first sent
  order.acknowledged(0, later);
  EXPECT_EQ(resend_due(early, order, t0 + seconds(1), kInterval, false, kHeard), Resend::kLost);
  EXPECT_EQ(resend_due(in_flight, order, t0 + seconds(3), kInterval, false, kHeard), Resend::kNo);  // may still arrive
  // Only the servers it waits for: an acknowledgement by the loop server (bit 1) says nothing of a keyframe
  // that waits for the map server alone.
  AckOrder loop_only;
  loop_only.acknowledged(1, later);
  EXPECT_EQ(resend_due(early, loop_only, t0 + seconds(1), kInterval, false, kHeard), Resend::kNo);
  EXPECT_EQ(resend_due(sent_at(t0, 0b11), loop_only, t0 + seconds(1), kInterval, false, kHeard), Resend::kLost);
}

TEST(ResendPolicy, ANewReaderGetsEveryWaitingKeyframeAtOnceWhateverItsBackoff) {
  // A loop server restarted: it acknowledges none of the keyframes after a gap until the gap is filled, so no
  // later acknowledgement shows the gap lost. The match itself sends it, just sent or long backed off.
  AckOrder order;
  Publications just_sent = sent_at(t0 + seconds(100));
  Publications backed_off = sent_at(t0);
  backed_off.silent_resends = kMaxBackoff;
  backed_off.sent = t0 + seconds(90);
  EXPECT_EQ(resend_due(just_sent, order, t0 + seconds(100), kInterval, false, kHeard), Resend::kNo);
  EXPECT_EQ(resend_due(backed_off, order, t0 + seconds(100), kInterval, false, kHeard), Resend::kNo);
  EXPECT_EQ(resend_due(just_sent, order, t0 + seconds(100), kInterval, true, kHeard), Resend::kNewReader);
  EXPECT_EQ(resend_due(backed_off, order, t0 + seconds(100), kInterval, true, kHeard), Resend::kNewReader);
}

TEST(ResendPolicy, NothingGoesForSilenceWhileNoServerItWaitsForWasHeardFrom) {
  AckOrder order;
  const Publications for_map = sent_at(t0, 0b01);
  EXPECT_EQ(resend_due(for_map, order, t0 + seconds(1000), kInterval, false, 0), Resend::kNo);
  EXPECT_EQ(resend_due(for_map, order, t0 + seconds(1000), kInterval, false, 0b10), Resend::kNo);  // loop server only
  EXPECT_EQ(resend_due(for_map, order, t0 + seconds(1000), kInterval, false, 0b01), Resend::kSilence);
  // A server that starts later is a new reader: it gets the keyframe at once.
  EXPECT_EQ(resend_due(for_map, order, t0 + seconds(1000), kInterval, true, 0), Resend::kNewReader);
  // heard(): the servers heard_from() names.
  EXPECT_EQ(order.heard(), 0);
  order.heard_from(0, t0);
  order.heard_from(2, t0);
  EXPECT_EQ(order.heard(), 0b101);
}

TEST(ResendPolicy, AServerThatIsBehindButAcknowledgingGetsNoCopies) {
  // Keyframes every 0.1 s; the server acknowledges each 10 s after it was made, in order. None is lost, and
  // what it has not reached waits in its reader: nothing is re-sent (silence counted per keyframe, from its
  // own publication, sent each of them twice, after 2 and 2 + 4 s).
  AckOrder order;
  std::vector<Publications> sent;
  int lost = 0, silent = 0;
  constexpr int kBehind = 100, kKeyframes = 600;
  for (int k = 0; k < kKeyframes; ++k) {
    const SteadyTime now = t0 + std::chrono::milliseconds(100 * k);
    sent.push_back(sent_at(now));
    if (k >= kBehind) {
      order.acknowledged(0, sent[static_cast<size_t>(k - kBehind)]);
      order.heard_from(0, now);
    }
    const uint8_t heard = k >= kBehind ? 0b01 : 0;
    for (size_t i = k >= kBehind ? static_cast<size_t>(k - kBehind + 1) : 0; i < sent.size(); ++i) {
      const Resend why = resend_due(sent[i], order, now, kInterval, false, heard);
      if (why == Resend::kNo) continue;
      (why == Resend::kLost ? lost : silent) += 1;
      sent[i].sent = now;
      ++sent[i].silent_resends;
    }
  }
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(silent, 0);
}

TEST(ResendPolicy, SilenceCountsFromTheServersLastAcknowledgementWhenThatIsLater) {
  AckOrder order;
  const Publications p = sent_at(t0);
  order.heard_from(0, t0 + seconds(5));  // it acknowledged another keyframe at 5 s, then nothing
  EXPECT_EQ(resend_due(p, order, t0 + seconds(6), kInterval, false, 0b01), Resend::kNo);
  EXPECT_EQ(resend_due(p, order, t0 + seconds(7), kInterval, false, 0b01), Resend::kSilence);
  // A keyframe published after the last acknowledgement: from its publication.
  const Publications q = sent_at(t0 + seconds(8));
  EXPECT_EQ(resend_due(q, order, t0 + seconds(9), kInterval, false, 0b01), Resend::kNo);
  EXPECT_EQ(resend_due(q, order, t0 + seconds(10), kInterval, false, 0b01), Resend::kSilence);
  // Owed to two servers: the one silent the longest decides. The loop server (bit 1) acknowledges on; the map
  // server (bit 0) last did at 5 s.
  order.heard_from(1, t0 + seconds(20));
  const Publications both = sent_at(t0, 0b11);
  EXPECT_EQ(resend_due(both, order, t0 + seconds(7), kInterval, false, 0b11), Resend::kSilence);
  EXPECT_EQ(resend_due(sent_at(t0, 0b10), order, t0 + seconds(21), kInterval, false, 0b11), Resend::kNo);
  EXPECT_EQ(resend_due(sent_at(t0, 0b10), order, t0 + seconds(22), kInterval, false, 0b11), Resend::kSilence);
}

TEST(ResendPolicy, AServerThatStallsGetsTheWaitingKeyframesAnIntervalAfterItsLastAcknowledgement) {
  // Acknowledging in order, 10 s behind, then stalled at 30 s (SIGSTOP, a hung disk): the keyframes it had not
  // reached go again at 32 s, then with the backoff, 4 s later.
  AckOrder order;
  std::vector<Publications> sent;
  std::vector<int64_t> resent_at_ms;
  for (int k = 0; k < 400; ++k) {
    const SteadyTime now = t0 + std::chrono::milliseconds(100 * k);
    sent.push_back(sent_at(now));
    if (k >= 100 && k <= 300) {
      order.acknowledged(0, sent[static_cast<size_t>(k - 100)]);
      order.heard_from(0, now);
    }
    for (auto i = static_cast<size_t>(std::min(k, 300) - 100 + 1); i < sent.size(); ++i) {
      if (resend_due(sent[i], order, now, kInterval, false, 0b01) != Resend::kSilence) continue;
      if (i == 201) resent_at_ms.push_back(std::chrono::duration_cast<std::chrono::milliseconds>(now - t0).count());
      sent[i].sent = now;
      ++sent[i].silent_resends;
    }
  }
  EXPECT_EQ(resent_at_ms, (std::vector<int64_t>{32000, 36000}));
}

}  // namespace
}  // namespace slict::odometry::detail
