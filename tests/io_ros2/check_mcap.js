// Checks an MCAP that slict wrote: @mcap/core reads it through its indexes (summary, chunk indexes,
// statistics, summary and data section CRCs) and as a stream; @foxglove/rosmsg2-serialization decodes every body, which must equal
// the fixture values. Prints what is wrong and exits 1 on any mismatch.
// usage: node check_mcap.js FILE none|lz4|zstd
"use strict";
const fs = require("fs");
const assert = require("assert");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");
const fx = require("./fixture_values.js");

const decompressHandlers = {
  lz4: (buffer, size) => lz4(buffer, Number(size)),
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
};

function plain(value) {
  // Typed arrays and nested objects compared by value.
  if (ArrayBuffer.isView(value)) return Array.from(value);
  if (Array.isArray(value)) return value.map(plain);
  if (value && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  return value;
}

async function main() {
  const [file, compression] = process.argv.slice(2);
  await zstd.isLoaded;
  await lz4.isLoaded;
  const bytes = fs.readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  assert.strictEqual(reader.header.profile, "ros2", "profile");
  assert.ok(reader.chunkIndexes.length > 1, "several chunk indexes");
  for (const c of reader.chunkIndexes) {
    assert.strictEqual(c.compression, compression === "none" ? "" : compression, "chunk compression");
    assert.ok(c.messageIndexOffsets.size > 0, "message index offsets");
  }
  assert.ok(reader.statistics, "statistics");
  assert.strictEqual(reader.statistics.messageCount, BigInt(fx.IMU_COUNT + fx.CLOUD_COUNT), "statistics count");
  assert.ok(reader.summaryOffsetsByOpcode.size >= 3, "summary offsets");
  assert.ok(reader.dataSectionCrc, "DataEnd carries a data section CRC");
  assert.strictEqual(crc32(bytes.subarray(0, Number(reader.dataEndOffset))), reader.dataSectionCrc, "data section CRC");

  const decoders = new Map();
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    assert.strictEqual(schema.encoding, "ros2msg", "schema encoding");
    assert.strictEqual(channel.messageEncoding, "cdr", "message encoding");
    decoders.set(id, { topic: channel.topic, type: schema.name,
                       reader: new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })) });
  }
  const expected = fx.allMessages();
  let n = 0;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const want = expected[n];
    assert.ok(want, "more messages than written");
    const d = decoders.get(m.channelId);
    assert.strictEqual(d.topic, want.topic, `message ${n} topic`);
    assert.strictEqual(d.type, want.type, `message ${n} type`);
    assert.strictEqual(m.logTime, want.logTime, `message ${n} log time`);
    assert.deepStrictEqual(plain(d.reader.readMessage(m.data)), plain(want.message), `message ${n} body`);
    ++n;
  }
  assert.strictEqual(n, expected.length, "message count");

  // The stream reader checks the data section CRC and every chunk CRC on the way.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let streamed = 0;
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Message") ++streamed;
  }
  assert.ok(stream.done(), "stream reader reached the closing magic");
  assert.strictEqual(streamed, expected.length, "streamed message count");
  console.log(`check_mcap: ${file}: ${n} messages, ${reader.chunkIndexes.length} chunks, ok`);
}

main().catch((e) => { console.error(`check_mcap: ${process.argv[2]}: ${e.message}`); process.exit(1); });
