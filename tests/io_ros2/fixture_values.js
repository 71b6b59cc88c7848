// The synthetic messages every ROS 2 bag test uses, written here independently of slict:
// fixture_values.hpp holds the same formulas on the C++ side. All values are exact in float32/float64.
"use strict";

const BASE_NS = 1700000000123456789n;
const IMU_COUNT = 200;
const CLOUD_COUNT = 20;
const POINT_STEP = 18;

// ros2msg texts (the .msg, then each dependency after a line of 80 '=' and "MSG: <type>").
const SEP = "\n" + "=".repeat(80) + "\n";
const HEADER_DEFS =
  SEP + "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" +
  SEP + "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
const IMU_DEF =
  "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n" +
  "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n" +
  "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance" + HEADER_DEFS +
  SEP + "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w" +
  SEP + "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z";
const CLOUD_DEF =
  "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n" +
  "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense" + HEADER_DEFS +
  SEP + "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\n" +
  "uint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\n" +
  "uint8 datatype\nuint32 count";

function stamp(ns) {
  return { sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) };
}

function imuLogTime(i) { return BASE_NS + BigInt(i) * 5000000n; }
function cloudLogTime(j) { return BASE_NS + BigInt(j) * 50000000n + 2500000n; }

function imuMessage(i) {
  const range = (f) => Array.from({ length: 9 }, (_, k) => f(k));
  return {
    header: { stamp: stamp(imuLogTime(i) - 1000n), frame_id: "imu_link" },
    orientation: { x: 0.125, y: -0.25, z: 0.5 + i / 1024, w: 0.75 },
    orientation_covariance: range((k) => k / 64 + i),
    angular_velocity: { x: i / 128, y: -i / 64, z: 0.5 },
    angular_velocity_covariance: range((k) => -k),
    linear_acceleration: { x: 0.125, y: 0.25, z: 9.75 + i / 1024 },
    linear_acceleration_covariance: range((k) => k * k * 0.5),
  };
}

function cloudWidth(j) { return 16 + j; }

function cloudData(j) {
  const width = cloudWidth(j);
  const data = new Uint8Array(width * POINT_STEP);
  const view = new DataView(data.buffer);
  for (let k = 0; k < width; ++k) {
    const at = k * POINT_STEP;
    view.setFloat32(at + 0, j + 0.25 * k, true);
    view.setFloat32(at + 4, -k, true);
    view.setFloat32(at + 8, 0.5 * j, true);
    view.setFloat32(at + 12, k % 7, true);
    view.setUint16(at + 16, k % 16, true);
  }
  return data;
}

function cloudMessage(j) {
  const width = cloudWidth(j);
  return {
    header: { stamp: stamp(cloudLogTime(j) - 7n), frame_id: "velodyne" },
    height: 1,
    width,
    fields: [
      { name: "x", offset: 0, datatype: 7, count: 1 },
      { name: "y", offset: 4, datatype: 7, count: 1 },
      { name: "z", offset: 8, datatype: 7, count: 1 },
      { name: "intensity", offset: 12, datatype: 7, count: 1 },
      { name: "ring", offset: 16, datatype: 4, count: 1 },
    ],
    is_bigendian: false,
    point_step: POINT_STEP,
    row_step: width * POINT_STEP,
    data: cloudData(j),
    is_dense: true,
  };
}

// Every message of a fixture bag: { topic, type, logTime, message }, in log-time order.
function allMessages() {
  const out = [];
  for (let i = 0; i < IMU_COUNT; ++i) {
    out.push({ topic: "/imu", type: "sensor_msgs/msg/Imu", logTime: imuLogTime(i), index: i, message: imuMessage(i) });
  }
  for (let j = 0; j < CLOUD_COUNT; ++j) {
    out.push({ topic: "/points", type: "sensor_msgs/msg/PointCloud2", logTime: cloudLogTime(j), index: j,
               message: cloudMessage(j) });
  }
  out.sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  return out;
}

module.exports = {
  BASE_NS, IMU_COUNT, CLOUD_COUNT, IMU_DEF, CLOUD_DEF, imuMessage, cloudMessage, imuLogTime, cloudLogTime,
  allMessages,
};
