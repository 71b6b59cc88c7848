#include "faults.hpp"

#include <cmath>
#include <sstream>

namespace slict::play {

namespace {

Status bad(const std::string& spec, const std::string& why) {
  return make_error(ErrorCode::kInvalidArgument, "--fault '" + spec + "': " + why);
}

/// The numbers after the kind, "a:b" -> {a, b}; nothing when one does not parse or is not finite.
std::optional<std::vector<double>> numbers(const std::string& rest, size_t n) {
  std::vector<double> out;
  std::istringstream in(rest);
  std::string part;
  while (std::getline(in, part, ':')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      return std::nullopt;
    }
    if (used != part.size() || !std::isfinite(v)) return std::nullopt;
    out.push_back(v);
  }
  if (out.size() != n) return std::nullopt;
  return out;
}

bool in_window(const std::vector<FaultPlan::Window>& ws, double t) {
  for (const auto& w : ws) {
    if (t >= w.from && t < w.to) return true;
  }
  return false;
}

void shift(PlayMessage& m, Duration d) {
  if (auto* imu = std::get_if<msgs::ImuMsg>(&m.msg)) imu->header.stamp = imu->header.stamp + d;
  if (auto* cloud = std::get_if<msgs::PointCloud2Msg>(&m.msg)) cloud->header.stamp = cloud->header.stamp + d;
}

}  // namespace

bool FaultPlan::empty() const {
  return lidar_stops.empty() && imu_gaps.empty() && jumps.empty() && duplicate_every[0] == 0 &&
         duplicate_every[1] == 0 && swap_every[0] == 0 && swap_every[1] == 0;
}

Status add_fault(const std::string& spec, FaultPlan& plan) {
  const size_t colon = spec.find(':');
  if (colon == std::string::npos) return bad(spec, "expected KIND:VALUES");
  const std::string kind = spec.substr(0, colon), rest = spec.substr(colon + 1);
  if (kind == "lidar-stop" || kind == "imu-gap" || kind == "clock-jump") {
    const auto v = numbers(rest, 2);
    if (!v) return bad(spec, "expected two numbers after '" + kind + ":'");
    if (kind == "lidar-stop") {
      if (!((*v)[1] > (*v)[0])) return bad(spec, "TO must be after FROM");
      plan.lidar_stops.push_back({(*v)[0], (*v)[1]});
    } else if (kind == "imu-gap") {
      if (!((*v)[1] > 0)) return bad(spec, "SECONDS must be positive");
      plan.imu_gaps.push_back({(*v)[0], (*v)[0] + (*v)[1]});
    } else {
      if ((*v)[1] == 0 || std::abs((*v)[1]) > 1e6) return bad(spec, "SECONDS must be non-zero and at most 1e6 in size");
      plan.jumps.push_back({(*v)[0], (*v)[1]});
    }
    return ok_status();
  }
  const bool dup = kind == "duplicate-imu" || kind == "duplicate-cloud";
  const bool swap = kind == "swap-imu" || kind == "swap-cloud";
  if (!dup && !swap) {
    return bad(spec, "unknown fault '" + kind +
                         "' (lidar-stop, imu-gap, clock-jump, duplicate-imu, duplicate-cloud, swap-imu, swap-cloud)");
  }
  const auto v = numbers(rest, 1);
  if (!v || (*v)[0] < 1 || (*v)[0] > 1e9 || std::floor((*v)[0]) != (*v)[0]) return bad(spec, "N must be a whole number >= 1");
  const size_t k = kind.ends_with("cloud") ? 1 : 0;
  (dup ? plan.duplicate_every : plan.swap_every)[k] = static_cast<uint32_t>((*v)[0]);
  return ok_status();
}

std::string FaultCounts::to_string() const {
  std::ostringstream o;
  o << "faults injected:";
  for (size_t k : {size_t{1}, size_t{0}}) {
    o << (k == 1 ? " clouds " : "; imu ") << withheld[k] << " withheld, " << shifted[k] << " shifted, " << duplicated[k]
      << " duplicated, " << swapped[k] << " swapped";
  }
  return o.str();
}

Status FaultInjector::send_counted(size_t kind, const PlayMessage& m, const Send& send) {
  ++sent_[kind];
  SLICT_RETURN_IF_ERROR(send(m));
  const uint32_t every = plan_.duplicate_every[kind];
  if (every != 0 && sent_[kind] % every == 0) {
    ++counts_.duplicated[kind];
    SLICT_RETURN_IF_ERROR(send(m));
  }
  return ok_status();
}

Status FaultInjector::push(double data_s, PlayMessage m, const Send& send) {
  const size_t kind = m.msg.index();
  if (in_window(kind == 1 ? plan_.lidar_stops : plan_.imu_gaps, data_s)) {
    ++counts_.withheld[kind];
    return ok_status();
  }
  double offset = 0;
  for (const auto& j : plan_.jumps) {
    if (data_s >= j.at) offset += j.seconds;
  }
  if (offset != 0) {
    shift(m, Duration::seconds(offset));
    ++counts_.shifted[kind];
  }
  ++seen_[kind];
  const uint32_t every = plan_.swap_every[kind];
  if (held_[kind]) {
    SLICT_RETURN_IF_ERROR(send_counted(kind, m, send));
    const PlayMessage held = std::move(*held_[kind]);
    held_[kind].reset();
    ++counts_.swapped[kind];
    return send_counted(kind, held, send);
  }
  if (every != 0 && seen_[kind] % every == 0) {
    held_[kind] = std::move(m);
    return ok_status();
  }
  return send_counted(kind, m, send);
}

Status FaultInjector::flush(const Send& send) {
  for (size_t kind : {size_t{0}, size_t{1}}) {
    if (!held_[kind]) continue;
    const PlayMessage held = std::move(*held_[kind]);
    held_[kind].reset();
    SLICT_RETURN_IF_ERROR(send_counted(kind, held, send));  // nothing came after it: sent in place, not swapped
  }
  return ok_status();
}

}  // namespace slict::play
