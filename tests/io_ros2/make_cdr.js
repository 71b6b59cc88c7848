// Writes the fixture messages as CDR bodies from @foxglove/rosmsg2-serialization into one file of
// records {uint8 topic (0 = /imu, 1 = /points), uint64 log_time, uint32 size, bytes} (little-endian),
// which the .db3 tests load into sqlite3.
// usage: node make_cdr.js OUT
"use strict";
const fs = require("fs");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");
const fx = require("./fixture_values.js");

const writers = {
  "/imu": new MessageWriter(parse(fx.IMU_DEF, { ros2: true })),
  "/points": new MessageWriter(parse(fx.CLOUD_DEF, { ros2: true })),
};
const parts = [];
for (const m of fx.allMessages()) {
  const body = writers[m.topic].writeMessage(m.message);
  const head = Buffer.alloc(13);
  head.writeUInt8(m.topic === "/imu" ? 0 : 1, 0);
  head.writeBigUInt64LE(m.logTime, 1);
  head.writeUInt32LE(body.byteLength, 9);
  parts.push(head, Buffer.from(body));
}
fs.writeFileSync(process.argv[2], Buffer.concat(parts));
