// Reads an MCAP that slict_record wrote with independent tools: @mcap/core through its indexes (summary,
// statistics, CRCs checked) and @foxglove/rosmsg2-serialization decoding every message with the schema's
// own ros2msg text, which therefore has to describe the recorded CDR field for field. Prints, per channel in
// topic order, "topic type count" and one line per message (a few decoded values); exits 1 on any error.
// usage: node check_record.js FILE
"use strict";
const fs = require("fs");
const assert = require("assert");
const { McapIndexedReader } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const summaries = {
  "nav_msgs/msg/Odometry": (m) => `odometry ${m.header.frame_id} ${m.child_frame_id} ` +
    `${m.pose.pose.position.x} ${m.pose.pose.position.y} ${m.pose.pose.position.z} ${m.pose.pose.orientation.w}`,
  "tf2_msgs/msg/TFMessage": (m) => `tf ${m.transforms.length} ${m.transforms[0].header.frame_id} ` +
    `${m.transforms[0].child_frame_id} ${m.transforms[0].transform.translation.x}`,
  "nav_msgs/msg/Path": (m) => `path ${m.header.frame_id} ${m.poses.length} ` +
    `${m.poses.length ? m.poses[m.poses.length - 1].pose.position.x : "-"}`,
  "slict_msgs/msg/Keyframe": (m) => `keyframe ${m.robot_id} ${m.keyframe_id} ${m.frame.epoch} ` +
    `${m.pose.position.x} ${m.cloud_encoding} ${m.cloud.width} ${m.cloud.fields.map((f) => f.name).join(",")}`,
  "slict_msgs/msg/Correction": (m) => `correction ${m.robot_id} ${m.correction_id} ${m.frame.epoch} ` +
    `${m.t_world_epoch.position.y} ${m.poses.map((p) => `${p.keyframe_id}:${p.pose.position.x}`).join(",")}`,
  "sensor_msgs/msg/PointCloud2": (m) => `cloud ${m.header.frame_id} ${m.width} ${m.point_step} ${m.data.length} ` +
    `${m.data[m.data.length - 1]}`,
  "sensor_msgs/msg/Imu": (m) => `imu ${m.header.frame_id} ${m.header.stamp.sec} ${m.angular_velocity.x} ` +
    `${m.linear_acceleration.z}`,
};

async function main() {
  const file = process.argv[2];
  const bytes = fs.readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  assert.strictEqual(reader.header.profile, "ros2", "profile");
  assert.ok(reader.statistics, "statistics");
  if (reader.dataSectionCrc) {
    assert.strictEqual(crc32(bytes.subarray(0, Number(reader.dataEndOffset))), reader.dataSectionCrc, "data CRC");
  }
  const channels = new Map();
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    assert.strictEqual(schema.encoding, "ros2msg", `${channel.topic}: schema encoding`);
    assert.strictEqual(channel.messageEncoding, "cdr", `${channel.topic}: message encoding`);
    const summary = summaries[schema.name];
    assert.ok(summary, `${channel.topic}: unexpected schema ${schema.name}`);
    const definition = parse(new TextDecoder().decode(schema.data), { ros2: true });
    channels.set(id, { topic: channel.topic, type: schema.name, decoder: new MessageReader(definition), summary,
                       lines: [] });
  }
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const c = channels.get(m.channelId);
    c.lines.push(c.summary(c.decoder.readMessage(m.data)));
  }
  const sorted = [...channels.values()].sort((a, b) => (a.topic < b.topic ? -1 : a.topic > b.topic ? 1 : 0));
  for (const c of sorted) {
    const counted = reader.statistics.channelMessageCounts.get([...channels].find(([, v]) => v === c)[0]) ?? 0n;
    assert.strictEqual(Number(counted), c.lines.length, `${c.topic}: statistics count`);
    console.log(`${c.topic} ${c.type} ${c.lines.length}`);
    for (const l of c.lines) console.log(`  ${l}`);
  }
}

main().catch((e) => { console.error(`check_record: ${process.argv[2]}: ${e.message}`); process.exit(1); });
