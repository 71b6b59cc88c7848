#pragma once
// Time stamps and durations as integer nanoseconds (ARCHITECTURE.md "Contracts": never a bare
// double across an API). Conversions to seconds exist for arithmetic inside algorithms only.
#include <compare>
#include <cstdint>
#include <string>

namespace slict {

/// A signed span of time in nanoseconds.
class Duration {
 public:
  constexpr Duration() = default;
  static constexpr Duration nanoseconds(int64_t ns) { return Duration(ns); }
  static constexpr Duration microseconds(int64_t us) { return Duration(us * 1000); }
  static constexpr Duration milliseconds(int64_t ms) { return Duration(ms * 1000000); }
  /// Rounds to the nearest nanosecond.
  static Duration seconds(double s);

  constexpr int64_t ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) / 1e9; }

  constexpr Duration operator+(Duration o) const { return Duration(ns_ + o.ns_); }
  constexpr Duration operator-(Duration o) const { return Duration(ns_ - o.ns_); }
  constexpr Duration operator-() const { return Duration(-ns_); }
  constexpr Duration& operator+=(Duration o) { ns_ += o.ns_; return *this; }
  constexpr Duration& operator-=(Duration o) { ns_ -= o.ns_; return *this; }
  constexpr Duration operator*(int64_t k) const { return Duration(ns_ * k); }
  constexpr Duration operator/(int64_t k) const { return Duration(ns_ / k); }
  constexpr auto operator<=>(const Duration&) const = default;

 private:
  constexpr explicit Duration(int64_t ns) : ns_(ns) {}
  int64_t ns_ = 0;
};

/// A point in time: nanoseconds since the Unix epoch (or since a dataset's own origin).
class Time {
 public:
  constexpr Time() = default;
  static constexpr Time from_ns(int64_t ns) { return Time(ns); }
  /// From ROS-style (sec, nsec) parts.
  static constexpr Time from_sec_nsec(int64_t sec, int64_t nsec) { return Time(sec * 1000000000 + nsec); }
  /// Rounds to the nearest nanosecond. Only for reading text formats (TUM, KITTI timestamps).
  static Time from_seconds(double s);

  constexpr int64_t ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) / 1e9; }
  /// Floor division into whole seconds and nanoseconds in [0, 1e9), without overflow over the whole range.
  constexpr int64_t sec_part() const { return ns_ / 1000000000 - (ns_ % 1000000000 < 0 ? 1 : 0); }
  constexpr int64_t nsec_part() const {
    const int64_t r = ns_ % 1000000000;
    return r < 0 ? r + 1000000000 : r;
  }

  constexpr Time operator+(Duration d) const { return Time(ns_ + d.ns()); }
  constexpr Time operator-(Duration d) const { return Time(ns_ - d.ns()); }
  constexpr Duration operator-(Time o) const { return Duration::nanoseconds(ns_ - o.ns_); }
  constexpr Time& operator+=(Duration d) { ns_ += d.ns(); return *this; }
  constexpr auto operator<=>(const Time&) const = default;

  /// "1317042272.349659964": seconds with all nine decimals, exact.
  std::string to_string() const;

 private:
  constexpr explicit Time(int64_t ns) : ns_(ns) {}
  int64_t ns_ = 0;
};

/// CPU time of every thread of this process so far, in seconds (0 if the clock is unavailable): the
/// load-independent cost of a stage when differences are taken.
double process_cpu_seconds();

}  // namespace slict
