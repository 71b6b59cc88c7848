// Reads the MCAP that `slict_offline --mcap` wrote with independent tools (@mcap/core through its indexes,
// CRCs checked; @foxglove/rosmsg2-serialization decoding every message with the schema's own ros2msg text)
// and checks it against the run's other outputs in DIR: topics and schemas; odometry and /tf poses equal
// odometry.tum; one deskewed scan per odometry message; keyframes equal keyframes.tum; the path equals
// trajectory.tum; one loop edge per accepted loop of report.json, between keyframes of keyframes.tum; the
// map cloud holds map_surfels.ply's surfels, row for row. Prints "ok" and the counts; exits 1 on any error.
// usage: node check_offline_mcap.js FILE.mcap DIR
"use strict";
const fs = require("fs");
const path = require("path");
const assert = require("assert");
const { McapIndexedReader } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const kTopics = {
  "/slict/odometry": "nav_msgs/msg/Odometry",
  "/tf": "tf2_msgs/msg/TFMessage",
  "/tf_static": "tf2_msgs/msg/TFMessage",
  "/slict/scan": "sensor_msgs/msg/PointCloud2",
  "/slict/keyframes": "slict_msgs/msg/Keyframe",
  "/slict/path": "nav_msgs/msg/Path",
  "/slict/loop_edges": "nav_msgs/msg/Path",
  "/slict/map": "sensor_msgs/msg/PointCloud2",
};

const ns = (stamp) => BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nanosec);

/// TUM lines as {t (ns, BigInt), v: [x y z qx qy qz qw]}.
function readTum(file) {
  return fs.readFileSync(file, "utf8").split("\n").filter((l) => l.trim()).map((l) => {
    const f = l.trim().split(/\s+/);
    const [s, frac = ""] = f[0].split(".");
    return { t: BigInt(s) * 1000000000n + BigInt((frac + "000000000").slice(0, 9)), v: f.slice(1).map(Number) };
  });
}

function near(a, b, tol, what) {
  assert.ok(Math.abs(a - b) <= tol, `${what}: ${a} != ${b}`);
}

function samePose(pose, line, what) {
  const p = pose.position, q = pose.orientation;
  [p.x, p.y, p.z, q.x, q.y, q.z, q.w].forEach((v, i) => near(v, line.v[i], 1e-9, `${what} [${i}]`));
}

/// A binary little-endian PLY: its vertex properties and rows.
function readPly(file) {
  const bytes = fs.readFileSync(file);
  const end = bytes.indexOf("end_header\n") + "end_header\n".length;
  const header = bytes.subarray(0, end).toString("latin1").split("\n");
  assert.ok(header.includes("format binary_little_endian 1.0"), `${file}: not binary little endian`);
  const count = Number(header.find((l) => l.startsWith("element vertex ")).split(" ")[2]);
  const sizes = { float: 4, float32: 4, double: 8, float64: 8, uchar: 1, uint8: 1, uint: 4, uint32: 4, int: 4 };
  const props = header.filter((l) => l.startsWith("property ")).map((l) => ({ type: l.split(" ")[1], name: l.split(" ")[2] }));
  const step = props.reduce((s, p) => s + sizes[p.type], 0);
  const view = new DataView(bytes.buffer, bytes.byteOffset + end, count * step);
  const rows = [];
  for (let i = 0; i < count; ++i) {
    const row = {};
    let at = i * step;
    for (const p of props) {
      const t = p.type;
      row[p.name] = t.startsWith("float") && sizes[t] === 4 ? view.getFloat32(at, true)
        : sizes[t] === 8 ? view.getFloat64(at, true) : sizes[t] === 1 ? view.getUint8(at) : view.getUint32(at, true);
      at += sizes[t];
    }
    rows.push(row);
  }
  return rows;
}

/// The cloud's rows as objects of its fields (float32, uint32, uint8, int32, uint16).
function cloudRows(m) {
  const view = new DataView(m.data.buffer, m.data.byteOffset, m.data.byteLength);
  const get = { 7: (o) => view.getFloat32(o, true), 6: (o) => view.getUint32(o, true), 2: (o) => view.getUint8(o),
                5: (o) => view.getInt32(o, true), 4: (o) => view.getUint16(o, true) };
  const rows = [];
  for (let i = 0; i < m.width; ++i) {
    const row = {};
    for (const f of m.fields) row[f.name] = get[f.datatype](i * m.point_step + f.offset);
    rows.push(row);
  }
  return rows;
}

async function main() {
  const [file, dir] = process.argv.slice(2);
  const bytes = fs.readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  assert.strictEqual(reader.header.profile, "ros2", "profile");
  const byTopic = {};
  const channels = new Map();
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    assert.strictEqual(schema.encoding, "ros2msg", `${channel.topic}: schema encoding`);
    assert.strictEqual(channel.messageEncoding, "cdr", `${channel.topic}: message encoding`);
    assert.strictEqual(schema.name, kTopics[channel.topic], `${channel.topic}: schema`);
    const definition = parse(new TextDecoder().decode(schema.data), { ros2: true });
    channels.set(id, { topic: channel.topic, decoder: new MessageReader(definition) });
    byTopic[channel.topic] = [];
  }
  assert.deepStrictEqual(Object.keys(byTopic).sort(), Object.keys(kTopics).sort(), "topics");
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const c = channels.get(m.channelId);
    const msg = c.decoder.readMessage(m.data);
    byTopic[c.topic].push({ logTime: m.logTime, msg });
  }

  const odometry = readTum(path.join(dir, "odometry.tum"));
  const odom = byTopic["/slict/odometry"];
  assert.strictEqual(odom.length, odometry.length, "odometry messages = odometry.tum lines");
  odom.forEach(({ logTime, msg }, i) => {
    assert.strictEqual(ns(msg.header.stamp), odometry[i].t, `odometry ${i}: stamp`);
    assert.strictEqual(logTime, odometry[i].t, `odometry ${i}: log time`);
    assert.strictEqual(msg.header.frame_id, "odom");
    assert.strictEqual(msg.child_frame_id, "body");
    samePose(msg.pose.pose, odometry[i], `odometry ${i}`);
  });
  const tf = byTopic["/tf"];
  assert.strictEqual(tf.length, odometry.length, "tf messages");
  tf.forEach(({ msg }, i) => {
    const t = msg.transforms[0];
    assert.strictEqual(t.header.frame_id + ">" + t.child_frame_id, "odom>body");
    const pose = { position: t.transform.translation, orientation: t.transform.rotation };
    samePose(pose, odometry[i], `tf ${i}`);
  });
  const statics = byTopic["/tf_static"];
  assert.strictEqual(statics.length, 1, "tf_static messages");
  assert.strictEqual(statics[0].msg.transforms[0].header.frame_id + ">" + statics[0].msg.transforms[0].child_frame_id, "map>odom");

  const scans = byTopic["/slict/scan"];
  assert.strictEqual(scans.length, odometry.length, "one deskewed scan per odometry message");
  let points = 0;
  scans.forEach(({ msg }, i) => {
    assert.strictEqual(ns(msg.header.stamp), odometry[i].t, `scan ${i}: stamp`);
    assert.strictEqual(msg.header.frame_id, "body");
    assert.deepStrictEqual(msg.fields.map((f) => f.name), ["x", "y", "z", "intensity", "t", "ring"]);
    assert.ok(msg.width > 100, `scan ${i}: ${msg.width} points`);
    assert.strictEqual(msg.data.length, msg.width * msg.point_step, `scan ${i}: data size`);
    const rows = cloudRows(msg);
    assert.ok(rows.every((r) => r.t <= 0), `scan ${i}: point times after the scan's end`);
    assert.ok(rows.every((r) => Number.isFinite(r.x) && Math.hypot(r.x, r.y, r.z) < 500), `scan ${i}: coordinates`);
    points += msg.width;
  });

  const keyframes = readTum(path.join(dir, "keyframes.tum"));
  const kf = byTopic["/slict/keyframes"];
  assert.strictEqual(kf.length, keyframes.length, "keyframes = keyframes.tum lines");
  kf.forEach(({ msg }, i) => {
    assert.strictEqual(ns(msg.header.stamp), keyframes[i].t, `keyframe ${i}: stamp`);
    samePose(msg.pose, keyframes[i], `keyframe ${i}`);
    assert.ok(msg.cloud.width > 0, `keyframe ${i}: empty cloud`);
  });

  const trajectory = readTum(path.join(dir, "trajectory.tum"));
  const pathMsgs = byTopic["/slict/path"];
  assert.strictEqual(pathMsgs.length, 1, "one path");
  const poses = pathMsgs[0].msg.poses;
  assert.strictEqual(poses.length, trajectory.length, "path poses = trajectory.tum lines");
  poses.forEach((p, i) => {
    assert.strictEqual(ns(p.header.stamp), trajectory[i].t, `path ${i}: stamp`);
    samePose(p.pose, trajectory[i], `path ${i}`);
  });

  const report = JSON.parse(fs.readFileSync(path.join(dir, "report.json"), "utf8"));
  const edges = byTopic["/slict/loop_edges"];
  assert.strictEqual(edges.length, report.loop_closure.accepted, "loop edges = accepted loops");
  assert.strictEqual(edges.length, report.loop_closure.loops.length, "loop edges = report loops");
  const kfByStamp = new Map(keyframes.map((k) => [k.t, k]));
  edges.forEach(({ msg }, i) => {
    const loop = report.loop_closure.loops[i];
    assert.strictEqual(msg.poses.length, 2, `edge ${i}: two poses`);
    assert.strictEqual(ns(msg.poses[0].header.stamp), BigInt(loop.match_stamp_ns), `edge ${i}: match stamp`);
    assert.strictEqual(ns(msg.poses[1].header.stamp), BigInt(loop.stamp_ns), `edge ${i}: query stamp`);
    msg.poses.forEach((p, k) => samePose(p.pose, kfByStamp.get(ns(p.header.stamp)), `edge ${i} pose ${k}`));
  });

  const maps = byTopic["/slict/map"];
  assert.strictEqual(maps.length, 1, "one map");
  const map = maps[0].msg;
  assert.strictEqual(map.header.frame_id, "map");
  assert.deepStrictEqual(map.fields.map((f) => f.name),
    ["x", "y", "z", "normal_x", "normal_y", "normal_z", "planarity", "count", "depth"]);
  const ply = readPly(path.join(dir, "map_surfels.ply"));
  assert.strictEqual(map.width, ply.length, "map surfels = map_surfels.ply vertices");
  cloudRows(map).forEach((r, i) => {
    for (const k of ["x", "y", "z", "normal_x", "normal_y", "normal_z", "planarity", "count", "depth"]) {
      assert.strictEqual(r[k], ply[i][k], `map row ${i} ${k}`);
    }
    near(Math.hypot(r.normal_x, r.normal_y, r.normal_z), 1, 1e-5, `map row ${i}: normal length`);
  });
  console.log(`ok: ${odom.length} odometry, ${scans.length} scans (${points} points), ${kf.length} keyframes, ` +
              `${poses.length} path poses, ${edges.length} loop edges, ${map.width} surfels`);
}

main().catch((e) => { console.error(`check_offline_mcap: ${e.message}`); process.exit(1); });
