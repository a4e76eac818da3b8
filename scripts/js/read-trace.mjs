// Reads a wsan trace with the official TypeScript MCAP reader: the message count from the
// summary section, then every message on the topics asked for, decoded from JSON.
//
//   node scripts/js/read-trace.mjs TRACE.mcap [TOPIC...]
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";

const [path, ...topics] = process.argv.slice(2);
if (!path) {
  console.error("usage: node scripts/js/read-trace.mjs TRACE.mcap [TOPIC...]");
  process.exit(2);
}
const file = await open(path);
const reader = await McapIndexedReader.Initialize({
  readable: new FileHandleReadable(file),
  decompressHandlers: await loadDecompressHandlers(),
});
console.log(`${path}: ${reader.statistics?.messageCount} messages`);
const decoder = new TextDecoder();
for await (const m of reader.readMessages({ topics: topics.length ? topics : undefined })) {
  const topic = reader.channelsById.get(m.channelId).topic;
  // log_time is the virtual time in ns plus 1.
  console.log(topic, String(m.logTime - 1n), JSON.stringify(JSON.parse(decoder.decode(m.data))));
}
await file.close();
