// Read an MCAP file with the independent TypeScript reader (@mcap/core's McapIndexedReader) and
// print one JSON object: header, per-topic message counts (counted by reading every message, and
// as the summary's statistics state them), schema names and encodings, metadata and attachments.
//
//   node tests/record/node/read_mcap.mjs NODE_DIR FILE.mcap
//
// NODE_DIR is the directory whose node_modules holds @mcap/core, @mcap/nodejs and
// @foxglove/wasm-zstd (tests/test_mcap_node.py installs them into a cache directory).
import { open } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

const [nodeDir, file] = process.argv.slice(2);
if (!nodeDir || !file) {
  console.error("usage: node read_mcap.mjs NODE_DIR FILE.mcap");
  process.exit(2);
}
// resolve the packages from NODE_DIR, not from this script's directory
const require = createRequire(path.join(path.resolve(nodeDir), "package.json"));
const { McapIndexedReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const zstd = require("@foxglove/wasm-zstd");

await zstd.isLoaded;
const decompressHandlers = {
  zstd: (buffer, decompressedSize) => new Uint8Array(zstd.decompress(buffer, Number(decompressedSize))),
};

const handle = await open(file, "r");
try {
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers,
  });
  const topics = {};
  for (const channel of reader.channelsById.values()) {
    const schema = reader.schemasById.get(channel.schemaId);
    topics[channel.topic] = {
      channel_id: channel.id,
      message_encoding: channel.messageEncoding,
      schema_name: schema ? schema.name : "",
      schema_encoding: schema ? schema.encoding : "",
      count: 0,
      statistics_count: Number(reader.statistics?.channelMessageCounts.get(channel.id) ?? 0n),
      first_log_time_ns: null,
      last_log_time_ns: null,
    };
  }
  const byId = new Map([...reader.channelsById.values()].map((c) => [c.id, topics[c.topic]]));
  let total = 0;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const t = byId.get(message.channelId);
    t.count += 1;
    const ns = message.logTime.toString();
    if (t.first_log_time_ns === null) t.first_log_time_ns = ns;
    t.last_log_time_ns = ns;
    total += 1;
  }
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push(m.name);
  const attachments = [];
  for await (const a of reader.readAttachments()) attachments.push({ name: a.name, media_type: a.mediaType, size: a.data.byteLength });
  const compression = [...new Set(reader.chunkIndexes.map((c) => c.compression))];
  console.log(
    JSON.stringify({
      file,
      profile: reader.header.profile,
      library: reader.header.library,
      chunks: reader.chunkIndexes.length,
      compression,
      message_count: total,
      statistics_message_count: Number(reader.statistics?.messageCount ?? 0n),
      topics,
      metadata,
      attachments,
    }),
  );
} finally {
  await handle.close();
}
