// The read-back of quadforce's MCAP export with an independent reader, npm's @mcap/core.
//   NODE_PATH=BUILD/tests/mcap-node/node_modules node read_mcap.cjs FILE.mcap trajectory.csv
// Reads every record with McapStreamReader (which checks the magic, each record's opcode and
// length, and that the file ends with the Footer and magic), recomputes the data-section and
// summary CRCs (@mcap/core checks only chunk and attachment CRCs), reads the summary with
// McapIndexedReader (footer, summary offsets, statistics), parses every JSON message, checks
// the Foxglove fields of each schema, and compares /signals and /tf with trajectory.csv value
// for value. Prints a line per check; exits non-zero on the first failure.
"use strict";
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");

function fail(msg) {
  console.error(`read_mcap: FAIL: ${msg}`);
  process.exit(1);
}
function check(cond, msg) {
  if (!cond) fail(msg);
}

async function main() {
  const [file, csvPath] = process.argv.slice(2);
  check(file && csvPath, "usage: read_mcap.cjs FILE.mcap trajectory.csv");
  const bytes = new Uint8Array(fs.readFileSync(file));

  // Every record, in order, with the reader's own validation.
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(bytes);
  const records = [];
  for (let r; (r = reader.nextRecord()) !== undefined; ) records.push(r);
  check(reader.done(), `the stream reader is not done after ${records.length} records`);
  const kinds = {};
  for (const r of records) kinds[r.type] = (kinds[r.type] ?? 0) + 1;
  console.log(`records: ${records.length} ${JSON.stringify(kinds)}`);
  check(records[0].type === "Header", "the first record is not a Header");
  check(records[records.length - 1].type === "Footer", "the last record is not a Footer");
  check(kinds.DataEnd === 1, "expected one DataEnd");
  check(kinds.Statistics === 1, "expected one Statistics record");

  // The CRCs, recomputed over the bytes the specification names.
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const footerStart = bytes.length - 8 - (1 + 8 + 8 + 8 + 4);
  check(bytes[footerStart] === 0x02, "no Footer opcode 29 bytes before the closing magic");
  const summaryStart = Number(view.getBigUint64(footerStart + 9, true));
  const summaryOffsetStart = Number(view.getBigUint64(footerStart + 17, true));
  const summaryCrc = view.getUint32(footerStart + 25, true);
  // DataEnd is the 13-byte record (opcode 0x0f, length 4, crc) just before the summary.
  const dataEndStart = summaryStart - 13;
  check(bytes[dataEndStart] === 0x0f, "no DataEnd record just before the summary section");
  const dataCrc = view.getUint32(dataEndStart + 9, true);
  const dataCrcComputed = crc32(bytes.subarray(0, dataEndStart));
  check(dataCrc !== 0 && dataCrc === dataCrcComputed,
        `data section CRC ${dataCrc} != computed ${dataCrcComputed}`);
  const summaryCrcComputed = crc32(bytes.subarray(summaryStart, footerStart + 25));
  check(summaryCrc !== 0 && summaryCrc === summaryCrcComputed,
        `summary CRC ${summaryCrc} != computed ${summaryCrcComputed}`);
  console.log(`crc: data section 0x${dataCrc.toString(16)} ok, summary 0x${summaryCrc.toString(16)} ok`);

  // The summary through the indexed reader.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable });
  check(indexed.statistics !== undefined, "the indexed reader found no Statistics");
  check(Number(indexed.footer.summaryOffsetStart) === summaryOffsetStart, "summary offset start");
  check(indexed.summaryOffsetsByOpcode.size === 3,
        `expected summary offsets for Schema, Channel and Statistics, got ${indexed.summaryOffsetsByOpcode.size}`);
  const topics = new Map();
  for (const [id, ch] of indexed.channelsById) {
    const schema = indexed.schemasById.get(ch.schemaId);
    check(schema !== undefined, `channel ${ch.topic} names schema ${ch.schemaId}, not in the summary`);
    check(schema.encoding === "jsonschema" && ch.messageEncoding === "json", `${ch.topic}: encodings`);
    JSON.parse(new TextDecoder().decode(schema.data));  // the schema document is JSON
    topics.set(id, { topic: ch.topic, schema: schema.name, count: 0, seq: 0, lastNs: -1n, msgs: [] });
  }
  console.log(`channels: ${[...topics.values()].map((t) => `${t.topic} (${t.schema})`).join(", ")}`);

  // Every message: known channel, consecutive sequence, non-decreasing time, JSON that parses.
  const decoder = new TextDecoder();
  let messages = 0;
  for (const r of records) {
    if (r.type !== "Message") continue;
    const t = topics.get(r.channelId);
    check(t !== undefined, `a message on unknown channel ${r.channelId}`);
    check(r.sequence === t.seq, `${t.topic}: sequence ${r.sequence}, expected ${t.seq}`);
    check(r.logTime >= t.lastNs && r.publishTime === r.logTime, `${t.topic}: times out of order`);
    t.seq += 1;
    t.lastNs = r.logTime;
    t.count += 1;
    t.msgs.push({ ns: r.logTime, m: JSON.parse(decoder.decode(r.data)) });
    messages += 1;
  }
  const stats = indexed.statistics;
  check(Number(stats.messageCount) === messages, `Statistics: ${stats.messageCount} messages, read ${messages}`);
  for (const [id, t] of topics) {
    check(Number(stats.channelMessageCounts.get(id)) === t.count, `Statistics: ${t.topic} count`);
  }
  console.log(`messages: ${messages}; ${[...topics.values()].map((t) => `${t.topic} ${t.count}`).join(", ")}`);

  // The trajectory they come from.
  const lines = fs.readFileSync(csvPath, "utf8").trim().split("\n");
  const header = lines[0].split(",");
  const rows = lines.slice(1).map((l) => l.split(",").map(Number));
  const col = (name) => {
    const i = header.indexOf(name);
    check(i >= 0, `trajectory.csv has no column ${name}`);
    return i;
  };
  const byTopic = (name) => [...topics.values()].find((t) => t.topic === name) ?? fail(`no ${name}`);
  const tf = byTopic("/tf"), sig = byTopic("/signals"), veh = byTopic("/vehicle"), scene = byTopic("/scene");
  check(tf.schema === "foxglove.FrameTransform" && veh.schema === "foxglove.SceneUpdate" &&
        scene.schema === "foxglove.SceneUpdate", "schema names");
  check(tf.count === rows.length && sig.count === rows.length,
        `/tf ${tf.count} and /signals ${sig.count} messages, trajectory.csv ${rows.length} rows`);
  const signalNames = ["t", "z", "z_ref", "f_contact", "f_desired", "yaw", "yaw_ref", "F_F", "F_B", "F_R", "F_L"];
  let maxYawErr = 0;
  for (let i = 0; i < rows.length; ++i) {
    const s = sig.msgs[i].m;
    for (const n of signalNames) {
      check(s[n] === rows[i][col(n)], `/signals row ${i + 1}: ${n} ${s[n]} != csv ${rows[i][col(n)]}`);
    }
    const f = tf.msgs[i].m;
    check(f.parent_frame_id === "world" && f.child_frame_id === "base_link", "/tf frames");
    const ns = BigInt(f.timestamp.sec) * 1000000000n + BigInt(f.timestamp.nsec);
    check(ns === tf.msgs[i].ns, `/tf row ${i + 1}: header time != log time`);
    check(Math.abs(Number(ns) * 1e-9 - rows[i][col("t")]) <= 1e-9, `/tf row ${i + 1}: time`);
    for (const [k, c] of [["x", "x"], ["y", "y"], ["z", "z"]]) {
      check(f.translation[k] === rows[i][col(c)], `/tf row ${i + 1}: translation.${k}`);
    }
    const q = f.rotation;
    const norm = Math.hypot(q.x, q.y, q.z, q.w);
    check(Math.abs(norm - 1) < 1e-12, `/tf row ${i + 1}: |q| = ${norm}`);
    // Yaw of a Z-Y-X rotation from the quaternion, against the (unwrapped) yaw column.
    const yaw = Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
    let d = yaw - rows[i][col("yaw")];
    d = Math.atan2(Math.sin(d), Math.cos(d));
    maxYawErr = Math.max(maxYawErr, Math.abs(d));
  }
  check(maxYawErr < 1e-9, `/tf yaw differs from the yaw column by ${maxYawErr} rad`);
  console.log(`/signals equal to trajectory.csv in all ${rows.length} rows; /tf position equal, yaw within ${maxYawErr.toExponential(2)} rad`);

  let forceArrows = 0;
  for (const { m } of scene.msgs) {
    check(Array.isArray(m.entities) && Array.isArray(m.deletions), "/scene: SceneUpdate fields");
    for (const e of m.entities) {
      check(e.frame_id === "world" && typeof e.id === "string", "/scene: entity frame and id");
      forceArrows += e.arrows.length;
    }
  }
  for (const { m } of veh.msgs) {
    check(m.entities.length === 1 && m.entities[0].frame_id === "base_link", "/vehicle entity");
    check(m.entities[0].cylinders.length === 4, "/vehicle: four rotors");
  }
  const contactRows = rows.filter((r) => r[col("f_contact")] > 0).length;
  console.log(`/scene: ${scene.count} updates, ${forceArrows} with a contact force arrow (${contactRows} of ${rows.length} samples in contact)`);
  check(contactRows === 0 || forceArrows > 0, "contact in the trajectory but no force arrow in /scene");
  console.log("read_mcap: OK");
}

main().catch((e) => fail(e.stack ?? String(e)));
