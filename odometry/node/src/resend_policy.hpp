#pragma once
// When the odometry publishes a keyframe that waits for acknowledgements again (delivery.keep_until_acknowledged).
// DDS delivers a reliable writer's samples in order to a reader that stays matched, so a re-send helps only a
// server that lost what it was sent: one that restarted, or that was away long enough to be unmatched. A server
// that is alive but slow (busy applying a correction, committing to its store) gets nothing from re-sends but
// more of the same work, and every copy waits in its reader's history: re-sending all that waits every
// resend_interval to a server 60 s behind sent each keyframe 30 times, and the servers' memory went from
// 0.4 to 6 GB in ten minutes (BENCHMARK.md "Soak"). So:
// - Lost: a server acknowledged a keyframe whose first publication came after this one's last; in order, this
//   one would have come first, so that copy is gone. It is sent again at once.
// - A new reader: the keyframe writer matched a reader it had not (a server restarted, or back after it was
//   unmatched). A volatile reader gets nothing published before it matched, so every waiting keyframe goes to
//   it at once and its backoff starts again. Waiting for "lost" is not enough: a loop server takes a robot's
//   keyframes in id order and acknowledges none of the ones after a gap until the gap is filled, so the odometry
//   would see no later acknowledgement and re-send the gap only after its backed-off silence (up to 32
//   intervals), by which time the loop server's delivery.gap_wait had given the gap up.
// - Silence: a server it waits for that has acknowledged anything (`heard`) has acknowledged nothing of this
//   robot for resend_interval, counted from this keyframe's last publication or the server's last
//   acknowledgement, whichever is later. A server that goes on acknowledging is working through what it was
//   sent, in order: what it has not reached waits in its reader, and a copy would only queue behind it (the
//   soak's map server, 150 keyframes behind at 10x while applying corrections, got a copy of nearly every
//   keyframe when silence was counted per keyframe). One that stopped (stalled, dead before its lease ran
//   out, or done with all but a keyframe it dropped at the end of a run) gets the copy. Each such re-send
//   doubles the wait before the next (up to kMaxBackoff doublings), so a dead server costs a few copies, not
//   one per interval; a server that comes back acknowledges the newer keyframes, which makes the older ones
//   lost. Nothing is re-sent for silence while no server it waits for was ever heard from (none runs): other
//   readers of the topic, a recorder, would get copies for nothing; a server that starts later is a new
//   reader.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>

namespace slict::odometry::detail {

using SteadyTime = std::chrono::steady_clock::time_point;

/// Doublings of the wait of a keyframe re-sent for silence: resend_interval x 32 at most.
inline constexpr int kMaxBackoff = 5;

/// One waiting keyframe's publications.
struct Publications {
  SteadyTime first_sent, sent;  // its first and its latest publication
  int silent_resends = 0;       // re-sends for silence since the last one for loss
  uint8_t owed = 0;             // bits of the acknowledgers still to acknowledge it
};

/// Per acknowledger (a bit of `owed`): the latest first publication of a keyframe it acknowledged, and when
/// it last acknowledged anything of this robot.
class AckOrder {
 public:
  void acknowledged(int acknowledger, const Publications& p) {
    SteadyTime& t = newest_[static_cast<size_t>(acknowledger)];
    t = std::max(t, p.first_sent);
  }
  /// Any acknowledgement of this robot's keyframes at `now`, a copy's or a forgotten keyframe's too.
  void heard_from(int acknowledger, SteadyTime now) {
    SteadyTime& t = last_heard_[static_cast<size_t>(acknowledger)];
    t = std::max(t, now);
    heard_ = static_cast<uint8_t>(heard_ | (1u << acknowledger));
  }
  /// The acknowledgers (bits, as Publications::owed) heard_from() so far.
  uint8_t heard() const { return heard_; }
  /// The latest of p's last publication and the last acknowledgement of a server p waits for among `heard`:
  /// silence is counted from it. nullopt: no such server.
  std::optional<SteadyTime> silent_since(const Publications& p, uint8_t heard) const {
    std::optional<SteadyTime> since;
    for (size_t b = 0; b < last_heard_.size(); ++b) {
      if (((p.owed & heard) >> b & 1u) == 0) continue;
      const SteadyTime t = std::max(p.sent, last_heard_[b]);
      since = since ? std::min(*since, t) : t;  // the server silent the longest
    }
    return since;
  }
  /// A server that `p` waits for acknowledged a keyframe first published after p's latest publication.
  bool lost(const Publications& p) const {
    for (size_t b = 0; b < newest_.size(); ++b) {
      if ((p.owed >> b) & 1u && newest_[b] > p.sent) return true;
    }
    return false;
  }

 private:
  std::array<SteadyTime, 8> newest_{};
  std::array<SteadyTime, 8> last_heard_{};
  uint8_t heard_ = 0;
};

enum class Resend { kNo, kNewReader, kLost, kSilence };

/// Whether `p` is published again now; `new_reader`: the writer matched a reader since the last look;
/// `heard`: the acknowledgers (bits, as Publications::owed) that acknowledged anything so far.
inline Resend resend_due(const Publications& p, const AckOrder& order, SteadyTime now,
                         std::chrono::nanoseconds interval, bool new_reader, uint8_t heard) {
  if (new_reader) return Resend::kNewReader;
  if (order.lost(p)) return Resend::kLost;
  const std::optional<SteadyTime> since = order.silent_since(p, heard);
  if (!since) return Resend::kNo;
  const auto wait = interval * (int64_t{1} << std::min(p.silent_resends, kMaxBackoff));
  return now - *since >= wait ? Resend::kSilence : Resend::kNo;
}

}  // namespace slict::odometry::detail
