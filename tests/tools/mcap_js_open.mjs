// Opens an MCAP file the way Foxglove and Lichtblick do: with @mcap/core's
// indexed reader (random access through the summary) and its stream reader
// (front to back, for files without a usable summary), chunks decompressed
// by @mcap/support's handlers (the same wasm zstd/lz4 the apps load).
// Prints one JSON object: what each reader saw.
// Usage: node mcap_js_open.mjs FILE.mcap   (NODE_PATH: where the packages are)
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH || process.cwd(), "x.js"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");

const file = process.argv[2];
const decompressHandlers = await loadDecompressHandlers();
const fh = await open(file, "r");
const readable = {
  size: async () => BigInt((await fh.stat()).size),
  read: async (offset, size) => {
    const buf = new Uint8Array(Number(size));
    const { bytesRead } = await fh.read(buf, 0, Number(size), Number(offset));
    return buf.subarray(0, bytesRead);
  },
};

const out = { indexed: null, stream: null };
const dec = new TextDecoder();

function jsonOk(data) {
  try { JSON.parse(dec.decode(data)); return true; } catch { return false; }
}

// Indexed: what the apps do for a local file. A file with no summary (cut
// short) is refused; the apps then fall back to streaming it.
async function readIndexed() {
  const r = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const channels = {};
  for (const [id, ch] of r.channelsById) {
    const s = r.schemasById.get(ch.schemaId);
    channels[ch.topic] = { id, messageEncoding: ch.messageEncoding, schemaName: s?.name,
      schemaEncoding: s?.encoding, schemaIsJson: s ? jsonOk(s.data) : false, count: 0,
      badJson: 0, firstLogTime: null, lastLogTime: null };
  }
  const byId = new Map([...r.channelsById].map(([id, ch]) => [id, channels[ch.topic]]));
  let last = -1n, ordered = true;
  for await (const m of r.readMessages({ validateCrcs: true })) {
    const c = byId.get(m.channelId);
    c.count++;
    if (!jsonOk(m.data)) c.badJson++;
    if (c.firstLogTime === null) c.firstLogTime = Number(m.logTime);
    c.lastLogTime = Number(m.logTime);
    if (m.logTime < last) ordered = false;
    last = m.logTime;
  }
  const attachments = [];
  for await (const a of r.readAttachments({ validateCrcs: true })) attachments.push(a.name);
  const metadata = {};
  for await (const m of r.readMetadata()) metadata[m.name] = Object.fromEntries(m.metadata);
  out.indexed = { profile: r.header.profile, library: r.header.library, channels, ordered,
    chunks: r.chunkIndexes.length,
    compression: [...new Set(r.chunkIndexes.map((c) => c.compression))],
    statistics: r.statistics ? { messageCount: Number(r.statistics.messageCount),
      channelCount: r.statistics.channelCount } : null,
    attachments, metadata };
}
try {
  await readIndexed();
} catch (e) {
  out.indexed = { error: String(e.message || e) };
}
await fh.close();

// Streamed: every record front to back, CRCs checked.
{
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(new Uint8Array(await readFile(file)));
  const counts = {};
  let rec, messages = 0, footer = false;
  for (;;) {
    try {
      rec = reader.nextRecord();
    } catch (e) {
      out.streamError = String(e.message || e);
      break;
    }
    if (!rec) break;
    counts[rec.type] = (counts[rec.type] || 0) + 1;
    if (rec.type === "Message") messages++;
    if (rec.type === "Footer") footer = true;
  }
  out.stream = { messages, footer, done: reader.done(), records: counts };
}
process.stdout.write(JSON.stringify(out) + "\n");
