// An independent reader of mcakit recordings: @mcap/core's McapIndexedReader over
// @mcap/nodejs's FileHandleReadable, zstd and lz4 from Foxglove's wasm decoders.
//   node check_mcap.mjs FILE EXPECT.json
// EXPECT.json: {"compression": "zstd", "counts": {topic: n}, "schemas": {topic: schema name},
//   "values": {topic: [[sequence, {element: value}], ...]}, "metadata": [name, ...], "tolerance": 1e-9}
// Prints what it checked; exit 0 when everything matches, 1 otherwise.
import { open } from "node:fs/promises";
import { readFileSync } from "node:fs";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import * as zstd from "@foxglove/wasm-zstd";
import lz4 from "@foxglove/wasm-lz4";

const [file, expectFile] = process.argv.slice(2);
if (!file || !expectFile) {
  console.error("usage: node check_mcap.mjs FILE EXPECT.json");
  process.exit(2);
}
const expect = JSON.parse(readFileSync(expectFile, "utf8"));
const problems = [];
const check = (ok, what) => { if (!ok) problems.push(what); };

await zstd.isLoaded;
await lz4.isLoaded;
const handle = await open(file, "r");
const reader = await McapIndexedReader.Initialize({
  readable: new FileHandleReadable(handle),
  decompressHandlers: {
    zstd: (buf, size) => zstd.decompress(buf, Number(size)),
    lz4: (buf, size) => lz4(buf, Number(size)),
  },
});

const topicOf = new Map();
for (const [id, ch] of reader.channelsById) topicOf.set(id, ch.topic);
const idOf = new Map([...topicOf].map(([id, t]) => [t, id]));
check(reader.statistics !== undefined, "no Statistics record");
for (const ci of reader.chunkIndexes)
  check(ci.compression === (expect.compression === "none" ? "" : expect.compression),
        `chunk at ${ci.chunkStartOffset} uses '${ci.compression}', expected '${expect.compression}'`);
check(reader.chunkIndexes.length > 0, "no chunks");

const counts = new Map();
const wanted = new Map();  // topic -> Map(seq -> expected values)
for (const [topic, list] of Object.entries(expect.values ?? {}))
  wanted.set(topic, new Map(list.map(([seq, v]) => [seq, v])));
let lastTime = new Map();
let decoded = 0;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = topicOf.get(m.channelId);
  counts.set(topic, (counts.get(topic) ?? 0) + 1);
  const prev = lastTime.get(topic);
  check(prev === undefined || m.logTime >= prev, `${topic}: log time goes back at sequence ${m.sequence}`);
  lastTime.set(topic, m.logTime);
  const w = wanted.get(topic)?.get(m.sequence);
  if (w !== undefined) {
    const v = JSON.parse(new TextDecoder().decode(m.data));
    for (const [k, x] of Object.entries(w)) {
      const tol = (expect.tolerance ?? 0) * Math.max(1, Math.abs(x));
      check(typeof v[k] === "number" && Math.abs(v[k] - x) <= tol,
            `${topic} #${m.sequence} ${k}: file has ${v[k]}, the part printed ${x}`);
    }
    ++decoded;
  }
}
for (const [topic, n] of Object.entries(expect.counts ?? {})) {
  check(idOf.has(topic), `no channel ${topic}`);
  check(counts.get(topic) === n, `${topic}: ${counts.get(topic)} messages read, expected ${n}`);
  const st = reader.statistics?.channelMessageCounts.get(idOf.get(topic));
  check(st === BigInt(n), `${topic}: statistics count ${st}, expected ${n}`);
}
for (const [topic, name] of Object.entries(expect.schemas ?? {})) {
  const ch = reader.channelsById.get(idOf.get(topic));
  const s = ch && reader.schemasById.get(ch.schemaId);
  check(s?.name === name, `${topic}: schema '${s?.name}', expected '${name}'`);
  check(s?.encoding === "jsonschema" && ch.messageEncoding === "json", `${topic}: not json/jsonschema`);
  if (s) JSON.parse(new TextDecoder().decode(s.data));  // a schema must be valid JSON
}
const wantedCount = [...wanted.values()].reduce((a, m) => a + m.size, 0);
check(decoded === wantedCount, `decoded ${decoded} of the ${wantedCount} expected messages`);
const names = [];
for await (const md of reader.readMetadata()) names.push(md.name);
for (const n of expect.metadata ?? []) check(names.includes(n), `no metadata record '${n}' (have ${names.join(", ")})`);
await handle.close();

if (problems.length) {
  for (const p of problems) console.error("node reader: " + p);
  process.exit(1);
}
const total = [...counts.values()].reduce((a, b) => a + b, 0);
console.log(`node reader: OK: ${reader.channelsById.size} channels, ${total} messages, ${reader.chunkIndexes.length} chunks, ${decoded} messages compared`);
