#include "slict/dds/qos.hpp"

namespace slict::dds {

const char* to_string(QosProfile profile) {
  switch (profile) {
    case QosProfile::kSensorData: return "sensor_data";
    case QosProfile::kKeyframes: return "keyframes";
    case QosProfile::kCorrections: return "corrections";
    case QosProfile::kOdometry: return "odometry";
    case QosProfile::kPlayback: return "playback";
    case QosProfile::kMapSnapshot: return "map_snapshot";
    case QosProfile::kServices: return "services";
  }
  return "unknown";
}

dds_qos_t* make_qos(QosProfile profile) {
  dds_qos_t* qos = dds_create_qos();
  // A reliable writer whose reader lags waits this long for room before a write fails (and is retried
  // by the caller); a reader that died stops counting once its participant's lease runs out.
  const dds_duration_t max_blocking = DDS_SECS(1);
  switch (profile) {
    case QosProfile::kSensorData:
      dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 5);
      break;
    case QosProfile::kKeyframes:
    case QosProfile::kPlayback:
    case QosProfile::kServices:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, max_blocking);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
      break;
    case QosProfile::kCorrections:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, max_blocking);
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 16);
      break;
    case QosProfile::kOdometry:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, max_blocking);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
      break;
    case QosProfile::kMapSnapshot:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, max_blocking);
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
  return qos;
}

}  // namespace slict::dds
