// Writes a fixture MCAP with @mcap/core, bodies serialised by @foxglove/rosmsg2-serialization.
// usage: node make_mcap.js OUT none|lz4|zstd [--no-summary] [--topic-order] [--no-chunks]
//   --no-summary   no statistics, chunk indexes, summary offsets or repeated schemas/channels
//   --topic-order  all /imu messages first, then all /points: chunks overlap in time
//   --no-chunks    messages straight in the data section (the compression is then unused)
"use strict";
const fs = require("fs");
const { McapWriter } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4js = require("lz4js");
const fx = require("./fixture_values.js");

class FileWritable {
  constructor(path) { this.fd = fs.openSync(path, "w"); this.pos = 0n; }
  async write(buffer) { fs.writeSync(this.fd, buffer); this.pos += BigInt(buffer.byteLength); }
  position() { return this.pos; }
  close() { fs.closeSync(this.fd); }
}

async function main() {
  const [out, compression, ...flags] = process.argv.slice(2);
  const noSummary = flags.includes("--no-summary");
  await zstd.isLoaded;
  const compressChunk = {
    none: undefined,
    lz4: (data) => ({ compression: "lz4", compressedData: Uint8Array.from(lz4js.compress(data)) }),
    zstd: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
  }[compression];
  if (!(compression in { none: 1, lz4: 1, zstd: 1 })) throw new Error("compression: none, lz4 or zstd");
  const writable = new FileWritable(out);
  const writer = new McapWriter({
    writable, chunkSize: 4096, compressChunk, useChunks: !flags.includes("--no-chunks"),
    useStatistics: !noSummary, useSummaryOffsets: !noSummary, useChunkIndex: !noSummary,
    repeatSchemas: !noSummary, repeatChannels: !noSummary,
  });
  await writer.start({ profile: "ros2", library: "slict test fixture (@mcap/core)" });
  const channels = {};
  for (const [topic, type, def] of [["/imu", "sensor_msgs/msg/Imu", fx.IMU_DEF],
                                    ["/points", "sensor_msgs/msg/PointCloud2", fx.CLOUD_DEF]]) {
    const schemaId = await writer.registerSchema({ name: type, encoding: "ros2msg",
                                                   data: new TextEncoder().encode(def) });
    const channelId = await writer.registerChannel({ topic, schemaId, messageEncoding: "cdr", metadata: new Map() });
    channels[topic] = { id: channelId, writer: new MessageWriter(parse(def, { ros2: true })), sequence: 0 };
  }
  let messages = fx.allMessages();
  if (flags.includes("--topic-order")) {
    messages = messages.filter((m) => m.topic === "/imu").concat(messages.filter((m) => m.topic !== "/imu"));
  }
  for (const m of messages) {
    const c = channels[m.topic];
    await writer.addMessage({ channelId: c.id, sequence: c.sequence++, logTime: m.logTime, publishTime: m.logTime,
                              data: c.writer.writeMessage(m.message) });
  }
  await writer.end();
  writable.close();
}

main().catch((e) => { console.error(e); process.exit(1); });
