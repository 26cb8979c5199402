// Reads every data/lab/*.mcap with @mcap/core, the MCAP library of
// Foxglove's app, the way a player does: the indexed reader (summary, chunk
// and message indexes, CRCs) and the streaming reader, and decodes every
// message by its channel's declared encoding.  Fails, naming the file and
// message, when a standard reader would not get the series our reader gets:
// a message that is not the schema's JSON, times off the sampling grid, log
// times that are not the first sample's time, channels of unequal length.
//
// usage: node check-recordings.mjs DIR
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";

const dir = process.argv[2];
if (!dir) {
  console.error("usage: node check-recordings.mjs DIR");
  process.exit(2);
}
const decompressHandlers = { zstd: (data, size) => decompress(data, new Uint8Array(Number(size))) };
let failures = 0;
const fail = (file, what) => {
  console.error(`FAIL ${file}: ${what}`);
  failures++;
};

for (const name of readdirSync(dir).filter((f) => f.endsWith(".mcap")).sort()) {
  const file = join(dir, name);
  try {
    await check(name, file);
  } catch (e) {
    fail(file, `the reader threw: ${e.message}`);
  }
}
if (failures > 0) {
  console.error(`${failures} failure(s)`);
  process.exit(1);
}

async function check(name, file) {
  const bytes = readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  let rate;
  for await (const m of reader.readMetadata({ name: "test" })) rate = Number(m.metadata.get("sample_rate_hz"));
  if (!(rate > 0)) {
    fail(file, "no `test` metadata with a positive sample_rate_hz");
    return;
  }
  for (const ch of reader.channelsById.values()) {
    const schema = reader.schemasById.get(ch.schemaId);
    if (ch.messageEncoding !== "json" || schema?.encoding !== "jsonschema") {
      fail(file, `${ch.topic}: message encoding ${ch.messageEncoding}, schema encoding ${schema?.encoding}`);
    }
    const props = JSON.parse(new TextDecoder().decode(schema.data)).properties ?? {};
    if (props.t_s?.type !== "array" || props.value?.type !== "array") fail(file, `${ch.topic}: schema lacks the t_s and value arrays`);
  }
  const samples = new Map();
  let messages = 0;
  for await (const msg of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(msg.channelId).topic;
    let body;
    try {
      body = JSON.parse(new TextDecoder().decode(msg.data));
    } catch (e) {
      fail(file, `${topic}, message ${messages}: not JSON (${e.message})`);
      break;
    }
    const { t_s, value } = body;
    if (!Array.isArray(t_s) || !Array.isArray(value) || t_s.length !== value.length || t_s.length === 0) {
      fail(file, `${topic}, message ${messages}: t_s and value are not two arrays of one non-zero length`);
      break;
    }
    const n = samples.get(topic) ?? 0;
    const logTimeS = Number(msg.logTime) * 1e-9;
    if (Math.abs(logTimeS - t_s[0]) > 0.5 / rate) fail(file, `${topic}, message ${messages}: log time ${logTimeS} s, first sample at ${t_s[0]} s`);
    t_s.forEach((t, i) => {
      if (Math.abs(t - (n + i) / rate) > 0.5 / rate) fail(file, `${topic}: sample ${n + i} at ${t} s is off the ${rate} Hz grid`);
    });
    if (!value.every(Number.isFinite)) fail(file, `${topic}, message ${messages}: a sample is not a number`);
    samples.set(topic, n + t_s.length);
    messages++;
  }
  if (reader.statistics && Number(reader.statistics.messageCount) !== messages) {
    fail(file, `statistics count ${reader.statistics.messageCount} messages, the indexed reader gave ${messages}`);
  }
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let streamed = 0;
  for (let rec; (rec = stream.nextRecord()); ) if (rec.type === "Message") streamed++;
  if (!stream.done()) fail(file, "the streaming reader did not reach the footer");
  if (streamed !== messages) fail(file, `streaming reader: ${streamed} messages, indexed reader: ${messages}`);
  const counts = [...new Set(samples.values())];
  if (counts.length !== 1) fail(file, `channels of unequal length: ${[...samples].map(([t, c]) => `${t} ${c}`).join(", ")}`);
  console.log(`${name}: ${samples.size} channels x ${counts[0]} samples at ${rate} Hz in ${messages} messages (${(bytes.length / 1e6).toFixed(2)} MB)`);
}
