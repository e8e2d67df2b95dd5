// Reads an MCAP file with @mcap/core (npm; tools/setup installs it into
// tools/web/node_modules) and checks it against the run directory it came
// from. Usage:
//   node read_mcap.mjs indexed FILE RUN_DIR   every channel, schema and count as the
//        summary states; /plant/log's messages equal log.csv's rows (every number, exactly)
//   node read_mcap.mjs count FILE             the indexed reader's message count (summary)
//   node read_mcap.mjs stream FILE            a (possibly cut) file read as a stream:
//        prints the messages before the cut and whether the footer was reached
// Prints one JSON line; exit 1 on a failed check.
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "../../tools/web/package.json"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { decompress: zstd } = require("fzstd");
const lz4 = require("lz4js");
const decompressHandlers = {
  zstd: (buf, size) => zstd(buf, new Uint8Array(Number(size))),
  lz4: (buf, size) => new Uint8Array(lz4.decompress(buf, Number(size))),
};

function fail(what) {
  console.error(`FAIL: ${what}`);
  process.exit(1);
}

async function openIndexed(file) {
  const fh = await open(file, "r");
  const size = BigInt((await fh.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const b = new Uint8Array(Number(length));
      await fh.read(b, 0, Number(length), Number(offset));
      return b;
    },
  };
  return McapIndexedReader.Initialize({ readable, decompressHandlers });
}

async function count(file) {
  const reader = await openIndexed(file);
  let messages = 0;
  for await (const m of reader.readMessages()) messages += m ? 1 : 0;
  console.log(JSON.stringify({ messages, statistics: Number(reader.statistics.messageCount),
    chunks: reader.chunkIndexes.length }));
}

async function indexed(file, runDir) {
  const reader = await openIndexed(file);
  const counts = {};
  const plant = [];
  const decoder = new TextDecoder();
  let last = -1n;
  let crcBad = 0;
  for await (const m of reader.readMessages()) {
    const topic = reader.channelsById.get(m.channelId).topic;
    counts[topic] = (counts[topic] ?? 0) + 1;
    if (topic.startsWith("/can/") && topic !== "/can/frames") {
      if (JSON.parse(decoder.decode(m.data)).e2e_crc_ok !== true) crcBad++;
    }
    if (topic === "/plant/log") {
      if (m.logTime < last) fail("/plant/log out of time order");
      last = m.logTime;
      plant.push(JSON.parse(decoder.decode(m.data)));
    }
  }
  const stats = reader.statistics;
  for (const [id, n] of stats.channelMessageCounts) {
    const topic = reader.channelsById.get(id).topic;
    if (BigInt(counts[topic] ?? 0) !== n) fail(`${topic}: ${counts[topic]} read, statistics say ${n}`);
  }
  for (const ch of reader.channelsById.values()) {
    if (ch.schemaId !== 0 && !reader.schemasById.has(ch.schemaId)) fail(`${ch.topic}: no schema`);
  }
  const csv = (await readFile(path.join(runDir, "log.csv"), "utf8")).trim().split("\n");
  const columns = csv[0].split(",");
  if (csv.length - 1 !== plant.length) fail(`log.csv has ${csv.length - 1} rows, /plant/log ${plant.length}`);
  for (let i = 1; i < csv.length; ++i) {
    const cells = csv[i].split(",");
    columns.forEach((c, j) => {
      const want = Number(cells[j]);
      const got = plant[i - 1][c];
      const same = Number.isNaN(want) ? got === null : got === want;
      if (!same) fail(`log.csv row ${i} ${c}: ${cells[j]} vs ${got}`);
    });
  }
  console.log(JSON.stringify({
    counts, messages: Number(stats.messageCount), chunks: reader.chunkIndexes.length,
    schemas: reader.schemasById.size, metadata: reader.metadataIndexes.map((m) => m.name),
    compression: reader.chunkIndexes[0]?.compression ?? null, rows_equal: plant.length,
    decoded_crc_bad: crcBad,
  }));
}

async function stream(file) {
  const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  reader.append(new Uint8Array(await readFile(file)));
  let messages = 0, footer = false, lastTime = null;
  for (let rec; (rec = reader.nextRecord()); ) {
    if (rec.type === "Message") { messages++; lastTime = Number(rec.logTime); }
    if (rec.type === "Footer") footer = true;
  }
  console.log(JSON.stringify({ messages, footer, done: reader.done(), last_log_time_ns: lastTime }));
}

const [mode, file, runDir] = process.argv.slice(2);
if (mode === "indexed") await indexed(file, runDir);
else if (mode === "stream") await stream(file);
else if (mode === "count") await count(file);
else fail("usage: read_mcap.mjs indexed FILE RUN_DIR | stream FILE");
