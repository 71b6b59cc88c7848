#include "slict/sim/lidar.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "slict/sim/random.hpp"

namespace slict::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::vector<Beam> spinning_beams(const SimLidarOptions& o) {
  const int64_t period_ns = o.sweep_period().ns();
  const double sign = o.spin_direction == SpinDirection::kCounterClockwise ? 1.0 : -1.0;
  std::vector<double> sin_el(static_cast<size_t>(o.rings)), cos_el(static_cast<size_t>(o.rings));
  for (int r = 0; r < o.rings; ++r) {
    const double f = o.rings > 1 ? static_cast<double>(r) / (o.rings - 1) : 0.5;
    const double el = (o.vertical_fov_min_deg + f * (o.vertical_fov_max_deg - o.vertical_fov_min_deg)) * kDeg;
    sin_el[static_cast<size_t>(r)] = std::sin(el);
    cos_el[static_cast<size_t>(r)] = std::cos(el);
  }
  std::vector<Beam> beams;
  beams.reserve(o.beams_per_sweep());
  for (int c = 0; c < o.columns; ++c) {
    const double az = sign * kTwoPi * c / o.columns;
    const int64_t dt = static_cast<int64_t>(c) * period_ns / o.columns;
    for (int r = 0; r < o.rings; ++r) {
      const size_t ri = static_cast<size_t>(r);
      beams.push_back({dt, Eigen::Vector3d(cos_el[ri] * std::cos(az), cos_el[ri] * std::sin(az), sin_el[ri]),
                       static_cast<uint16_t>(r)});
    }
  }
  return beams;
}

/// Two prisms turning at f_a and -f_b deflect the beam by a(t) = (fov / 4) (e^{i 2 pi f_a t} + e^{-i 2 pi f_b t}),
/// |a| <= fov / 2 (a rosette); the beam leaves at angle |a| from the x axis towards arg(a).
std::vector<Beam> rosette_beams(const SimLidarOptions& o, int64_t index) {
  const int64_t period_ns = o.sweep_period().ns();
  const size_t n = o.beams_per_sweep();
  const double quarter = 0.25 * o.rosette_fov_deg * kDeg;
  std::vector<Beam> beams(n);
  for (size_t j = 0; j < n; ++j) {
    const int64_t dt = static_cast<int64_t>(j) * period_ns / static_cast<int64_t>(n);
    const double t = 1e-9 * static_cast<double>(index * period_ns + dt);
    const auto line = static_cast<int>(j % static_cast<size_t>(o.lines));
    const double pa = kTwoPi * o.prism_hz_a * t, pb = kTwoPi * o.prism_hz_b * t;
    const double turn = kTwoPi * line / o.lines;
    const double ax = quarter * (std::cos(pa) + std::cos(pb)), ay = quarter * (std::sin(pa) - std::sin(pb));
    const double theta = std::hypot(ax, ay), phi = std::atan2(ay, ax) + turn;
    beams[j] = {dt, Eigen::Vector3d(std::cos(theta), std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi)),
                static_cast<uint16_t>(line)};
  }
  return beams;
}

/// The per-point time field each driver layout writes (cloud_decode.hpp).
std::string time_field_of(PointLayout layout) {
  static const std::string names[] = {"t", "time", "offset_time", "timestamp", "none"};
  return names[static_cast<size_t>(layout)];
}

enum class Outcome : uint8_t { kPoint, kNoReturn, kOutOfRange, kDropped };

struct Slot {
  Outcome outcome = Outcome::kNoReturn;
  Point point;
};

/// One return: the beam cast from T_world_lidar, then dropout, range noise and range limits (draw
/// `draw` of the lidar's streams).
Slot cast_beam(const World& world, const SimLidarOptions& o, const Pose& T_world_lidar, const Beam& b, uint64_t seed,
               uint64_t draw) {
  Slot slot;
  Ray ray;
  ray.origin = T_world_lidar.p;
  ray.direction = T_world_lidar.q * b.direction;
  ray.t_min = 1e-3;  // nearer than min_range still occludes; dropped below
  ray.t_max = o.max_range + 6.0 * o.range_noise;
  const std::optional<Hit> hit = world.cast(ray);
  if (!hit) return slot;  // kNoReturn
  if (uniform01(seed, Stream::kLidarDropout, draw) < o.dropout) {
    slot.outcome = Outcome::kDropped;
    return slot;
  }
  const double range = hit->t + o.range_noise * gaussian(seed, Stream::kLidarRange, draw);
  if (range < o.min_range || range > o.max_range) {
    slot.outcome = Outcome::kOutOfRange;
    return slot;
  }
  const Eigen::Vector3d p = range * b.direction;
  // Intensity: reflectivity scaled by the incidence, 0..255.
  const double cos_incidence = std::abs(hit->normal.dot(ray.direction));
  slot.outcome = Outcome::kPoint;
  slot.point.x = static_cast<float>(p.x());
  slot.point.y = static_cast<float>(p.y());
  slot.point.z = static_cast<float>(p.z());
  slot.point.intensity =
      static_cast<float>(std::clamp(255.0 * static_cast<double>(hit->reflectivity) * (0.25 + 0.75 * cos_incidence), 0.0, 255.0));
  slot.point.dt_ns = static_cast<int32_t>(b.dt_ns);
  slot.point.ring = b.ring;
  return slot;
}

}  // namespace

void SimLidarOptions::describe(FieldVisitor& v) {
  v.field("topic", topic, "PointCloud2 topic");
  v.field("frame_id", frame_id, "header.frame_id of the clouds");
  v.choice_enum("model", model, {"spinning", "rosette"}, "spinning N-ring, or Livox-like rosette");
  v.transform("body", "lidar", T_body_lidar, "extrinsic: p_body = T_body_lidar p_lidar");
  v.field("time_offset", time_offset, Range::closed(-1.0, 1.0),
          "s; the lidar clock reads true time - time_offset (the calibration carries it)");
  v.field("rate_hz", rate_hz, Range::closed(1.0, 100.0), "sweeps per second");
  v.field("phase", phase, Range::closed(0.0, 1.0), "s from the sequence start to the first sweep");
  v.field("rings", rings, Range::closed(1, 256), "spinning: lasers");
  v.field("columns", columns, Range::closed(16, 8192), "spinning: firings per revolution");
  v.field("vertical_fov_min_deg", vertical_fov_min_deg, Range::closed(-90.0, 90.0), "spinning: lowest ring");
  v.field("vertical_fov_max_deg", vertical_fov_max_deg, Range::closed(-90.0, 90.0), "spinning: highest ring");
  v.choice_enum("spin_direction", spin_direction, {"ccw", "cw"}, "spinning: rotation seen from above (lidar z up)");
  v.field("rosette_fov_deg", rosette_fov_deg, Range::closed(1.0, 170.0), "rosette: diameter of the field of view");
  v.field("point_rate", point_rate, Range::closed(100.0, 5e6), "rosette: returns per second");
  v.field("lines", lines, Range::closed(1, 16), "rosette: lasers");
  v.field("prism_hz_a", prism_hz_a, Range::closed(1.0, 1000.0), "rosette: first prism, turns per second");
  v.field("prism_hz_b", prism_hz_b, Range::closed(1.0, 1000.0), "rosette: second prism (counter-rotating)");
  v.field("min_range", min_range, Range::non_negative(), "m");
  v.field("max_range", max_range, Range::positive(), "m");
  v.field("range_noise", range_noise, Range::closed(0.0, 1.0), "m, standard deviation along the beam");
  v.field("dropout", dropout, Range::closed(0.0, 1.0), "probability a return is lost");
  v.choice_enum("layout", layout, {"ouster", "velodyne", "livox", "hesai", "no_time"},
                "PointCloud2 fields: ouster (t uint32 ns), velodyne (time float32 s), livox (offset_time uint32 "
                "ns), hesai (timestamp float64 absolute s), no_time");
  v.choice_enum("stamp_position", stamp_position, {"start", "end"}, "header stamp at the sweep start or end");
}

Status SimLidarOptions::validate() const {
  if (min_range >= max_range) return make_error(ErrorCode::kInvalidArgument, "min_range must be below max_range");
  if (vertical_fov_min_deg > vertical_fov_max_deg) {
    return make_error(ErrorCode::kInvalidArgument, "vertical_fov_min_deg must not exceed vertical_fov_max_deg");
  }
  if (topic.empty()) return make_error(ErrorCode::kInvalidArgument, "topic: must not be empty");
  if (beams_per_sweep() > 4000000) return make_error(ErrorCode::kInvalidArgument, "more than 4 million beams per sweep");
  return ok_status();
}

bool SimLidarOptions::times_from_sweep_start() const {
  const bool unsigned_time = layout == PointLayout::kOuster || layout == PointLayout::kLivox;
  return unsigned_time && stamp_position == StampPosition::kEnd;
}

Duration SimLidarOptions::sweep_period() const { return Duration::seconds(1.0 / rate_hz); }

size_t SimLidarOptions::beams_per_sweep() const {
  if (model == LidarModel::kSpinning) return static_cast<size_t>(rings) * static_cast<size_t>(columns);
  return static_cast<size_t>(std::max(1.0, std::round(point_rate / rate_hz)));
}

LidarOptions SimLidarOptions::calibration() const {
  LidarOptions c;
  c.topic = topic;
  c.kind = model == LidarModel::kSpinning ? LidarKind::kSpinning : LidarKind::kSolidState;
  c.T_body_lidar = T_body_lidar;
  c.time_offset = time_offset;
  c.stamp_position = stamp_position;
  c.time_reference = times_from_sweep_start() ? PointTimeReference::kSweepStart : PointTimeReference::kRelative;
  c.time_field = time_field_of(layout);
  switch (layout) {
    case PointLayout::kOuster:
    case PointLayout::kLivox: c.time_unit = PointTimeUnit::kNanoseconds; break;
    case PointLayout::kVelodyne: c.time_unit = PointTimeUnit::kSeconds; break;
    case PointLayout::kHesai:
      c.time_unit = PointTimeUnit::kSeconds;
      c.time_reference = PointTimeReference::kAbsolute;
      break;
    case PointLayout::kNoTime:
      c.missing_time = model == LidarModel::kSpinning ? MissingPointTime::kAzimuth : MissingPointTime::kInstantaneous;
      break;
  }
  c.spin_direction = spin_direction;
  c.sweep_period = sweep_period();
  c.min_range = min_range;
  c.max_range = max_range;
  c.rings = model == LidarModel::kSpinning ? rings : lines;
  return c;
}

std::vector<Beam> sweep_beams(const SimLidarOptions& options, int64_t index) {
  return options.model == LidarModel::kSpinning ? spinning_beams(options) : rosette_beams(options, index);
}

Time sweep_start(const SimLidarOptions& options, Time sequence_start, int64_t index) {
  return sequence_start + options.phase + options.sweep_period() * index;
}

SimSweep simulate_sweep(const World& world, const Trajectory& trajectory, const SimLidarOptions& options,
                        uint8_t lidar_id, Time sequence_start, int64_t index, uint64_t seed) {
  const std::vector<Beam> beams = sweep_beams(options, index);
  SimSweep sweep;
  sweep.index = index;
  sweep.start_true = sweep_start(options, sequence_start, index);
  sweep.beams = beams.size();
  sweep.cloud.stamp = sweep.start_true - options.time_offset;
  sweep.cloud.frame_id = options.frame_id;
  const uint64_t lidar_seed = mix64(seed ^ (0x1000193ULL * (static_cast<uint64_t>(lidar_id) + 1)));
  const uint64_t first_draw = static_cast<uint64_t>(index) * static_cast<uint64_t>(beams.size());
  const double t0 = trajectory.seconds_since_origin(sweep.start_true);
  std::vector<Slot> slots(beams.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, beams.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
    Pose T_world_lidar;
    for (size_t i = r.begin(); i < r.end(); ++i) {
      // Beams of one spinning column share their instant: one pose evaluation per column.
      if (i == r.begin() || beams[i].dt_ns != beams[i - 1].dt_ns) {
        T_world_lidar =
            trajectory.pose_seconds(t0 + 1e-9 * static_cast<double>(beams[i].dt_ns)) * options.T_body_lidar;
      }
      slots[i] = cast_beam(world, options, T_world_lidar, beams[i], lidar_seed, first_draw + i);
      slots[i].point.lidar_id = lidar_id;
    }
  });
  sweep.cloud.points.reserve(slots.size());
  for (const Slot& s : slots) {
    switch (s.outcome) {
      case Outcome::kPoint: sweep.cloud.points.push_back(s.point); break;
      case Outcome::kNoReturn: ++sweep.no_return; break;
      case Outcome::kOutOfRange: ++sweep.out_of_range; break;
      case Outcome::kDropped: ++sweep.dropped; break;
    }
  }
  return sweep;
}

}  // namespace slict::sim
