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
  char buf[40];
  const int64_t sec = sec_part();
  const int64_t nsec = nsec_part();
  if (sec < 0 && nsec > 0) {
    // -0.5 s is sec -1 + 0.5e9 ns: print as a negative decimal.
    const int64_t neg = -ns_;
    std::snprintf(buf, sizeof(buf), "-%lld.%09lld", static_cast<long long>(neg / 1000000000),
                  static_cast<long long>(neg % 1000000000));
  } else {
    std::snprintf(buf, sizeof(buf), "%lld.%09lld", static_cast<long long>(sec), static_cast<long long>(nsec));
  }
  return buf;
}

double process_cpu_seconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace slict
