import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import fs from "node:fs/promises";
const fh = await fs.open(process.argv[2]);
const readable = { size: async () => BigInt((await fh.stat()).size), read: async (off, len) => { const b = Buffer.alloc(Number(len)); await fh.read(b, 0, Number(len), Number(off)); return b; } };
const decompressHandlers = await loadDecompressHandlers();
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
console.log(reader.statistics);
for (const [id, ch] of reader.channelsById) console.log(id, ch.topic, ch.messageEncoding, reader.schemasById.get(ch.schemaId).name);
let n = 0; const t0 = Date.now();
for await (const m of reader.readMessages({ topics: ["armtrack/arm_state/live"] })) { n++; }
console.log("live", n, Date.now() - t0, "ms", reader.chunkIndexes.length, "chunks");
