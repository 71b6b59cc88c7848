// FrontEndOptions (front_end_options.hpp).
#include "slict/odometry/front_end_options.hpp"

namespace slict::odometry {

void FrontEndOptions::describe(FieldVisitor& v) {
  v.field("max_latency", max_latency, Range::closed(0.0, 10.0),
          "seconds the primary lidar may run ahead of a bundle before it is emitted without the streams that "
          "have not covered it");
  v.field("scan_gap_tolerance", scan_gap_tolerance, Range::closed(0.0, 1.0),
          "seconds; holes this small between a lidar's consecutive scans still count as covered");
  v.field("max_lead", max_lead, Range::closed(1e-3, 3600.0),
          "seconds; a message this far ahead of every stream is early (dropped unless the next one confirms it)");
  v.field("buffer_duration", buffer_duration, Range::closed(1e-2, 3600.0),
          "seconds of data kept per stream before unused data is dropped");
}

Status FrontEndOptions::validate() const {
  SyncOptions sync;
  sync.max_latency = max_latency;
  sync.scan_gap_tolerance = scan_gap_tolerance;
  sync.max_lead = max_lead;
  sync.buffer_duration = buffer_duration;
  return sync.validate();
}

SyncOptions FrontEndOptions::sync_options(const SensorOptions& sensors, bool apply_time_offsets) const {
  SyncOptions sync = sync_options_from_sensors(sensors, apply_time_offsets);
  sync.max_latency = max_latency;
  sync.scan_gap_tolerance = scan_gap_tolerance;
  sync.max_lead = max_lead;
  sync.buffer_duration = buffer_duration;
  return sync;
}

}  // namespace slict::odometry
