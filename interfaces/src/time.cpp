#include "slict/interfaces/time.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace slict {

Duration Duration::seconds(double s) { return Duration(static_cast<int64_t>(std::llround(s * 1e9))); }

Time Time::from_seconds(double s) {
  // Split to keep the nanoseconds of a Unix time (~1.7e9 s) as exact as the double allows.
  const double whole = std::floor(s);
  const auto frac_ns = static_cast<int64_t>(std::llround((s - whole) * 1e9));
  return Time(static_cast<int64_t>(whole) * 1000000000 + frac_ns);
}

std::string Time::to_string() const {
  // The magnitude as unsigned: -INT64_MIN is no int64.
  const uint64_t mag = ns_ < 0 ? uint64_t{0} - static_cast<uint64_t>(ns_) : static_cast<uint64_t>(ns_);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", ns_ < 0 ? "-" : "", static_cast<unsigned long long>(mag / 1000000000),
                static_cast<unsigned long long>(mag % 1000000000));
  return buf;
}

double process_cpu_seconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace slict
