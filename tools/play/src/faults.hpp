#pragma once
// slict_play --fault SPEC: sensor faults injected on purpose while playing, so that a user (and tests/dds)
// can watch the odometry count and report each one. Times are seconds of data after the first message.
//   lidar-stop:FROM:TO       no cloud whose time is in [FROM, TO) is sent (the lidar stops, then resumes)
//   imu-gap:FROM:SECONDS     no IMU sample in [FROM, FROM + SECONDS) is sent
//   clock-jump:AT:SECONDS    from AT on, every header stamp (clouds and IMU) is moved by SECONDS (either sign;
//                            several jumps add up)
//   duplicate-imu:N, duplicate-cloud:N   every N-th message of that kind is sent twice
//   swap-imu:N, swap-cloud:N             every N-th message of that kind is held back and sent after the next
//                                        one of its kind (out of order)
// Faults apply in that order: a withheld message is neither shifted, duplicated nor swapped.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::play {

struct FaultPlan {
  struct Window {
    double from = 0, to = 0;  // s of data time, [from, to)
  };
  struct Jump {
    double at = 0;            // s of data time
    double seconds = 0;       // added to every stamp from `at` on
  };
  std::vector<Window> lidar_stops, imu_gaps;
  std::vector<Jump> jumps;
  uint32_t duplicate_every[2] = {0, 0};  // [kind]: 0 the IMU, 1 clouds; 0 = off
  uint32_t swap_every[2] = {0, 0};
  bool empty() const;
};

/// Adds one --fault SPEC to `plan`; an unknown kind or a bad number is an error naming the spec.
Status add_fault(const std::string& spec, FaultPlan& plan);

/// What was injected, per kind (0 the IMU, 1 clouds).
struct FaultCounts {
  uint64_t withheld[2] = {0, 0}, shifted[2] = {0, 0}, duplicated[2] = {0, 0}, swapped[2] = {0, 0};
  /// "faults injected: clouds 20 withheld, 0 shifted, 5 duplicated, 3 swapped; imu ..."
  std::string to_string() const;
};

struct PlayMessage {
  std::string topic;
  std::variant<msgs::ImuMsg, msgs::PointCloud2Msg> msg;  // index = kind
};

/// Applies a plan to messages in recording order.
class FaultInjector {
 public:
  using Send = std::function<Status(const PlayMessage&)>;
  explicit FaultInjector(FaultPlan plan) : plan_(std::move(plan)) {}
  /// One message at `data_s` seconds after the first: sent zero, one or two times through `send`, now or
  /// (swapped) after the next of its kind.
  Status push(double data_s, PlayMessage m, const Send& send);
  /// Sends what a swap still holds (end of the recording).
  Status flush(const Send& send);
  const FaultCounts& counts() const { return counts_; }

 private:
  Status send_counted(size_t kind, const PlayMessage& m, const Send& send);
  FaultPlan plan_;
  FaultCounts counts_;
  uint64_t seen_[2] = {0, 0}, sent_[2] = {0, 0};
  std::optional<PlayMessage> held_[2];
};

}  // namespace slict::play
