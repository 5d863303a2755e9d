// Reads a run's flight.mcap with the ecosystem's own readers and checks it against the recorder's
// CSVs of the same run:
//   - @mcap/core's McapIndexedReader (footer -> summary -> chunk and message indexes; CRCs checked),
//     zstd chunks through fzstd;
//   - profile ros2, every channel cdr + ros2msg with the ROS 2 type name of its topic, and rosbag2's
//     offered_qos_profiles;
//   - every message decodes with its channel's schema (@foxglove/rosmsg + rosmsg2-serialization)
//     with no byte left over, and per channel the count equals the CSV's rows and the Statistics;
//   - decoded values equal the CSV's, row by row (odometry every column; the others their key
//     columns), to the CSV's 6 significant digits.
//
//   node mcap_check.mjs RUN_DIR [--namespace uav1] [--layout docs/foxglove-layout.json]
//       --layout: also every topic and message path the Foxglove layout plots resolves in the file
//   node mcap_check.mjs RUN_DIR --broken MODE   writes a broken copy of flight.mcap (test-only; see
//       BROKEN below), checks it, and exits 0 only if the check FAILS with the expected reason.
// Exit 0 = all checks hold, 1 = a check failed (each printed), 2 = bad usage.
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { McapIndexedReader, McapStreamReader, McapWriter } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import { TOPICS, decoderFor, eulerZyx, stampNs, readCsv, closeToCsv } from "./mcap_ros2.mjs";

// The relay state names from their one definition, the IDL constants RelayStatus_Constants::STATE_*
// (as test/tools/wire_names.py reads them for Python), index = value.
const RELAY_STATES = (() => {
  const idl = fs.readFileSync(new URL("../../idl/edgefly/msg/RelayStatus.idl", import.meta.url), "utf8");
  const names = [];
  for (const [, name, value] of idl.matchAll(/const\s+octet\s+STATE_([A-Z_]+)\s*=\s*(\d+)\s*;/g)) names[Number(value)] = name;
  if (names.length === 0 || names.includes(undefined)) throw new Error("RelayStatus.idl: no STATE_* constants 0..n");
  return names;
})();

function fileReadable(file) {
  const fd = fs.openSync(file, "r");
  const size = BigInt(fs.fstatSync(fd).size);
  return {
    size: async () => size,
    read: async (offset, length) => {
      const buf = Buffer.alloc(Number(length));
      const n = fs.readSync(fd, buf, 0, Number(length), Number(offset));
      if (n !== Number(length)) throw new Error(`short read at ${offset}: ${n} of ${length} bytes`);
      return new Uint8Array(buf.buffer, buf.byteOffset, n);
    },
    close: () => fs.closeSync(fd),
  };
}

const decompressHandlers = { zstd: (data, size) => zstdDecompress(data, new Uint8Array(Number(size))) };

// Per-topic comparison of a decoded message with its CSV row (header -> column index in `col`).
// Returns "" when equal, else what differs. `key` matches rows to messages where order may differ.
const COMPARE = {
  odometry: {
    key: (m) => String(stampNs(m.header.stamp)),
    csvKey: (r, c) => r[c.stamp_ns],
    fields: (m) => {
      const p = m.pose.pose.position, v = m.twist.twist.linear;
      const [roll, pitch, yaw] = eulerZyx(m.pose.pose.orientation);
      return { x_m: p.x, y_m: p.y, z_m: p.z, vx_mps: v.x, vy_mps: v.y, vz_mps: v.z, roll_rad: roll, pitch_rad: pitch, yaw_rad: yaw };
    },
  },
  reference: {
    key: (m) => String(stampNs(m.header.stamp) + stampNs(m.points[0].time_from_start)),
    csvKey: (r, c) => r[c.stamp_ns],
    fields: (m) => {
      const t = m.points[0].transforms[0].translation, v = m.points[0].velocities[0].linear;
      return { x_m: t.x, y_m: t.y, z_m: t.z, vx_mps: v.x, vy_mps: v.y, vz_mps: v.z, points: m.points.length };
    },
  },
  "mpc/command": {
    key: (m) => `${m.controller_id}/${m.seq}`,
    csvKey: (r, c) => `${r[c.controller]}/${r[c.seq]}`,
    fields: (m) => ({
      status: m.status, iterations: m.iterations, cost: m.cost, plan_steps: m.plan.length,
      thrust0_mps2: m.plan.length ? m.plan[0].thrust_mps2 : NaN, roll0_rad: m.plan.length ? m.plan[0].roll_rad : NaN,
      delay_comp_s: m.delay_compensation_s,
    }),
  },
  "mpc/diagnostics": {
    key: (m) => `${m.controller_id}/${m.seq}/${stampNs(m.header.stamp)}`,
    csvKey: null,  // several diagnostics may share a seq: compared in order
    fields: (m) => ({ controller: m.controller_id, backend: m.backend, seq: m.seq, status: m.status,
                      iterations: m.iterations, solve_time_us: m.solve_time_us, solver_failures: m.solver_failures }),
  },
  "relay/loop_timing": {
    key: (m) => `${m.controller_id}/${m.seq}`,
    csvKey: (r, c) => `${r[c.controller]}/${r[c.seq]}`,
    fields: (m) => ({ t_ttre_ms: m.t_ttre_ms, t_exec_ms: m.t_exec_ms, t_tter_ms: m.t_tter_ms, rtt_ms: m.rtt_ms,
                      solve_ms: m.solve_ms, offset_exact: m.offset_exact ? 1 : 0 }),
  },
  "relay/status": {
    key: null,
    csvKey: null,  // compared in order
    fields: (m) => ({ state: RELAY_STATES[m.state] ?? "UNKNOWN", active_controller: m.active_controller,
                      accepted: m.accepted, rejected_stale: m.rejected_stale, controller_switches: m.controller_switches }),
  },
  setpoint: {
    key: (m) => String(stampNs(m.header.stamp)),
    csvKey: (r, c) => r[c.stamp_ns],
    fields: (m) => ({ x_m: m.pose.position.x, y_m: m.pose.position.y, z_m: m.pose.position.z }),
  },
  "command/roll_pitch_yawrate_thrust": {
    key: null,
    csvKey: null,
    fields: (m) => ({ roll_rad: m.roll, pitch_rad: m.pitch, yaw_rate_rad_s: m.yaw_rate, thrust_n: m.thrust.z }),
  },
};

function differs(fields, row, col) {
  for (const [name, value] of Object.entries(fields)) {
    if (!(name in col)) return `CSV has no column ${name}`;
    const text = row[col[name]];
    const ok = typeof value === "string" ? value === text
      : typeof value === "bigint" ? value === BigInt(text)
      : closeToCsv(value, text);
    if (!ok) return `${name}: decoded ${value}, CSV ${text}`;
  }
  return "";
}

export async function checkRun(runDir, ns, file = path.join(runDir, "flight.mcap"), layoutFile = null) {
  const failures = [];
  const fail = (what) => failures.push(what);
  const readable = fileReadable(file);
  let reader;
  try {
    reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  } catch (e) {
    readable.close();
    return { failures: [`McapIndexedReader cannot open ${file}: ${e.message}`], rows: [] };
  }
  if (reader.header.profile !== "ros2") fail(`header profile '${reader.header.profile}', expected ros2`);
  const byTopic = new Map();
  for (const ch of reader.channelsById.values()) {
    const schema = reader.schemasById.get(ch.schemaId);
    const rel = ch.topic.startsWith(`/${ns}/`) ? ch.topic.slice(ns.length + 2) : null;
    const want = rel ? TOPICS[rel] : undefined;
    if (!want) { fail(`channel ${ch.topic}: not a topic of vehicle ${ns}`); continue; }
    if (ch.messageEncoding !== "cdr") fail(`${ch.topic}: message encoding '${ch.messageEncoding}', expected cdr`);
    if (!schema) { fail(`${ch.topic}: no schema`); continue; }
    if (schema.encoding !== "ros2msg") fail(`${ch.topic}: schema encoding '${schema.encoding}', expected ros2msg`);
    if (schema.name !== want.type) fail(`${ch.topic}: schema name '${schema.name}', expected ${want.type}`);
    const qos = ch.metadata.get("offered_qos_profiles") ?? "";
    if (!/^- history: \d+\n/.test(qos)) fail(`${ch.topic}: no rosbag2 offered_qos_profiles in the channel metadata`);
    // What the publishers offer (rmw enums: reliability 1 reliable / 2 best effort, durability 1
    // transient local / 2 volatile): the relay's status is latched, odometry is best effort.
    const want_qos = { "relay/status": [1, 1], odometry: [2, 2], "relay/loop_timing": [1, 2] }[rel];
    const got_qos = [/reliability: (\d)/.exec(qos)?.[1], /durability: (\d)/.exec(qos)?.[1]].map(Number);
    if (want_qos && (got_qos[0] !== want_qos[0] || got_qos[1] !== want_qos[1]))
      fail(`${ch.topic}: offered QoS reliability/durability ${got_qos.join("/")}, expected ${want_qos.join("/")}`);
    let decoder;
    try {
      decoder = decoderFor(schema.name, new TextDecoder().decode(schema.data));
    } catch (e) {
      fail(`${ch.topic}: schema ${schema.name} does not parse: ${e.message}`);
      continue;
    }
    byTopic.set(ch.id, { rel, topic: ch.topic, type: schema.name, decoder, messages: [], decodeErrors: 0, firstError: "" });
  }
  let count = 0;
  try {
    for await (const msg of reader.readMessages()) {
      ++count;
      const ch = byTopic.get(msg.channelId);
      if (!ch) continue;
      try {
        ch.messages.push(ch.decoder.decode(msg.data));
      } catch (e) {
        if (ch.decodeErrors++ === 0) ch.firstError = e.message;
      }
    }
  } catch (e) {
    fail(`reading messages: ${e.message}`);
  }
  readable.close();
  if (reader.statistics && reader.statistics.messageCount !== BigInt(count))
    fail(`Statistics say ${reader.statistics.messageCount} messages, the index gave ${count}`);
  const rows = [];
  for (const [id, ch] of byTopic) {
    const stat = reader.statistics?.channelMessageCounts.get(id);
    if (stat !== undefined && stat !== BigInt(ch.messages.length + ch.decodeErrors))
      fail(`${ch.topic}: Statistics count ${stat}, read ${ch.messages.length + ch.decodeErrors}`);
    if (ch.decodeErrors) fail(`${ch.topic}: ${ch.decodeErrors} messages do not decode as ${ch.type} (first: ${ch.firstError})`);
    const csvName = TOPICS[ch.rel].csv;
    const row = { topic: ch.topic, type: ch.type, mcap: ch.messages.length, csv: "-", values: "-" };
    rows.push(row);
    if (!csvName) continue;
    const csv = readCsv(path.join(runDir, csvName));
    const col = Object.fromEntries(csv.header.map((h, i) => [h, i]));
    row.csv = csv.rows.length;
    const slack = TOPICS[ch.rel].countSlack ?? 0;
    if (Math.abs(csv.rows.length - ch.messages.length) > slack)
      fail(`${ch.topic}: ${ch.messages.length} messages in flight.mcap, ${csv.rows.length} rows in ${csvName}` +
           (slack ? ` (more than ${slack} apart)` : ""));
    const cmp = COMPARE[ch.rel];
    let compared = 0, firstDiff = "", unmatched = 0;
    if (cmp.csvKey) {
      const csvByKey = new Map(csv.rows.map((r) => [cmp.csvKey(r, col), r]));
      for (const m of ch.messages) {
        const r = csvByKey.get(cmp.key(m));
        if (!r && unmatched < slack) { ++unmatched; continue; }
        const d = r ? differs(cmp.fields(m), r, col) : `no CSV row for ${cmp.key(m)}`;
        if (d && !firstDiff) firstDiff = d;
        compared += d ? 0 : 1;
      }
    } else {
      const n = Math.min(csv.rows.length, ch.messages.length);
      for (let i = 0; i < n; ++i) {
        const d = differs(cmp.fields(ch.messages[i]), csv.rows[i], col);
        if (d && !firstDiff) firstDiff = `row ${i}: ${d}`;
        compared += d ? 0 : 1;
      }
    }
    row.values = `${compared}/${ch.messages.length} equal`;
    if (firstDiff) fail(`${ch.topic}: decoded values differ from ${csvName}: ${firstDiff}`);
  }
  for (const [rel] of Object.entries(TOPICS))
    if (![...byTopic.values()].some((c) => c.rel === rel)) fail(`no channel /${ns}/${rel} in flight.mcap`);
  if (layoutFile) checkLayout(layoutFile, byTopic, fail);
  const odom = [...byTopic.values()].find((c) => c.rel === "odometry");
  if (!odom || odom.messages.length < 100) fail(`odometry: ${odom ? odom.messages.length : 0} messages (a flight has hundreds)`);
  return { failures, rows, chunks: reader.chunkIndexes.length, library: reader.header.library };
}

// The Foxglove layout (docs/foxglove-layout.json) names topics and message paths; each must exist
// in the recording: a topic of a channel, a field path that resolves in its first decoded message.
function checkLayout(file, byTopic, fail) {
  const layout = JSON.parse(fs.readFileSync(file, "utf8"));
  const topics = new Map([...byTopic.values()].map((c) => [c.topic, c]));
  const paths = [];
  for (const [id, cfg] of Object.entries(layout.configById ?? {})) {
    for (const p of cfg.paths ?? []) paths.push([id, p.value]);
    if (cfg.topicPath) paths.push([id, cfg.topicPath]);
    for (const t of Object.keys(cfg.topics ?? {})) paths.push([id, t]);
  }
  for (const node of Object.values(layout.userNodes ?? {})) {
    const m = /export const inputs = (\[[^\]]*\])/.exec(node.sourceCode);
    if (!m) { fail(`layout: user script ${node.name} declares no inputs`); continue; }
    for (const t of JSON.parse(m[1].replace(/'/g, '"'))) paths.push([`script ${node.name}`, t]);
  }
  if (paths.length < 10) fail(`layout: only ${paths.length} topic paths found in ${file}`);
  for (const [where, p] of paths) {
    if (p.startsWith("/studio_script/")) continue;  // a user script's output
    const topic = [...topics.keys()].filter((t) => p === t || p.startsWith(`${t}.`)).sort((a, b) => b.length - a.length)[0];
    if (!topic) { fail(`layout ${where}: ${p} names no recorded topic`); continue; }
    const ch = topics.get(topic);
    if (!ch.messages.length) { fail(`layout ${where}: ${topic} has no messages to resolve ${p} in`); continue; }
    let v = ch.messages[0];
    for (const key of p.slice(topic.length + 1).split(".").filter((k) => k)) v = v?.[key];
    if (v === undefined) fail(`layout ${where}: ${p} does not resolve in a ${ch.type} message`);
  }
}

// ---- test-only broken copies: each must make checkRun fail, for the reason named ----------------
async function rewrite(src, dst, edit) {
  // Re-writes every record through @mcap/core's own writer, applying edit({schema|channel}).
  const readable = fileReadable(src);
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const chunks = [];
  let pos = 0n;
  const writer = new McapWriter({ writable: { write: async (b) => { chunks.push(Buffer.from(b)); pos += BigInt(b.byteLength); }, position: () => pos } });
  await writer.start(reader.header);
  const schemaIds = new Map(), channelIds = new Map();
  for (const s of reader.schemasById.values()) {
    const e = edit({ schema: { ...s } }).schema;
    schemaIds.set(s.id, await writer.registerSchema({ name: e.name, encoding: e.encoding, data: e.data }));
  }
  for (const c of reader.channelsById.values()) {
    const e = edit({ channel: { ...c } }).channel;
    channelIds.set(c.id, await writer.registerChannel({ topic: e.topic, messageEncoding: e.messageEncoding,
                                                        schemaId: schemaIds.get(c.schemaId), metadata: e.metadata }));
  }
  for await (const m of reader.readMessages()) await writer.addMessage({ ...m, channelId: channelIds.get(m.channelId) });
  await writer.end();
  readable.close();
  fs.writeFileSync(dst, Buffer.concat(chunks));
}

const odomTopic = (ns) => `/${ns}/odometry`;
const BROKEN = {
  // Cut at two thirds, inside a chunk: no footer, no summary (a recorder killed mid-write).
  truncated: { expect: /McapIndexedReader cannot open/, make: async (src, dst) => {
    const b = fs.readFileSync(src);
    fs.writeFileSync(dst, b.subarray(0, Math.floor((b.length * 2) / 3)));
  } },
  // One bit flipped in the middle of the first chunk's compressed records.
  chunk: { expect: /reading messages: .*(CRC|zstd|decompress|invalid|offset)/i, make: async (src, dst) => {
    const readable = fileReadable(src);
    const r = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    readable.close();
    const ci = r.chunkIndexes[0];
    const b = fs.readFileSync(src);
    b[Number(ci.chunkStartOffset + ci.chunkLength / 2n)] ^= 0x10;
    fs.writeFileSync(dst, b);
  } },
  // The odometry schema named as another type.
  "schema-name": { expect: /odometry: schema name 'nav_msgs\/msg\/Odometryy'/, make: (src, dst, ns) =>
    rewrite(src, dst, (r) => { if (r.schema?.name === "nav_msgs/msg/Odometry") r.schema.name = "nav_msgs/msg/Odometryy"; return r; }) },
  // The odometry schema with a field of the wrong width (float32 x instead of float64).
  "schema-field": { expect: /odometry: (\d+ messages do not decode|decoded values differ)/, make: (src, dst) =>
    rewrite(src, dst, (r) => {
      if (r.schema?.name === "nav_msgs/msg/Odometry") {
        const text = new TextDecoder().decode(r.schema.data);
        const at = text.indexOf("\nfloat64 x", text.indexOf("MSG: geometry_msgs/Point\n"));
        if (at < 0) throw new Error("schema-field: no geometry_msgs/msg/Point definition in the odometry schema");
        r.schema.data = new TextEncoder().encode(`${text.slice(0, at)}\nfloat32 x${text.slice(at + 10)}`);
      }
      return r;
    }) },
  // The odometry channel claiming JSON messages.
  encoding: { expect: /odometry: message encoding 'json'/, make: (src, dst, ns) =>
    rewrite(src, dst, (r) => { if (r.channel?.topic === odomTopic(ns)) r.channel.messageEncoding = "json"; return r; }) },
};

async function main() {
  const args = process.argv.slice(2);
  let ns = "uav1", broken = null, layout = null;
  const pos = [];
  for (let i = 0; i < args.length; ++i) {
    if (args[i] === "--namespace") ns = args[++i];
    else if (args[i] === "--broken") broken = args[++i];
    else if (args[i] === "--layout") layout = args[++i];
    else pos.push(args[i]);
  }
  if (pos.length !== 1 || (broken && !BROKEN[broken])) {
    console.error(`usage: node mcap_check.mjs RUN_DIR [--namespace NS] [--layout docs/foxglove-layout.json] [--broken ${Object.keys(BROKEN).join("|")}]`);
    process.exit(2);
  }
  const runDir = pos[0];
  if (broken) {
    const dst = path.join(os.tmpdir(), `edgefly-broken-${broken}-${process.pid}.mcap`);
    await BROKEN[broken].make(path.join(runDir, "flight.mcap"), dst, ns);
    const res = await checkRun(runDir, ns, dst);
    let recovered = "";
    if (broken === "truncated") {
      // What a streaming reader still gets out of the cut file: every whole chunk's messages.
      const sr = new McapStreamReader({ decompressHandlers });
      sr.append(fs.readFileSync(dst));
      let n = 0, err = "";
      try {
        for (let rec; (rec = sr.nextRecord()); ) if (rec.type === "Message") ++n;
      } catch (e) { err = ` (it stops with: ${e.message})`; }
      const readable = fileReadable(path.join(runDir, "flight.mcap"));
      const whole = (await McapIndexedReader.Initialize({ readable, decompressHandlers })).statistics.messageCount;
      readable.close();
      recovered = `; McapStreamReader still reads ${n} of the ${whole} messages (the chunks before the cut), ` +
                  `done()=${sr.done()}${err}`;
    }
    fs.rmSync(dst, { force: true });
    const hit = res.failures.find((f) => BROKEN[broken].expect.test(f));
    console.log(`  ${hit ? "ok  " : "FAIL"} broken copy '${broken}' ${hit ? "rejected" : "NOT rejected as expected"}: ${hit ?? (res.failures.join(" | ") || "no failure")}${recovered}`);
    process.exit(hit ? 0 : 1);
  }
  const res = await checkRun(runDir, ns, path.join(runDir, "flight.mcap"), layout);
  for (const r of res.rows)
    console.log(`  ${r.topic.padEnd(42)} ${r.type.padEnd(46)} mcap ${String(r.mcap).padStart(6)}  csv ${String(r.csv).padStart(6)}  values ${r.values}`);
  for (const f of res.failures) console.log(`  FAIL ${f}`);
  console.log(`  ${res.failures.length ? "FAIL" : "ok  "} flight.mcap (${res.library ?? "?"}, ${res.chunks ?? 0} chunks) read by @mcap/core ` +
              `McapIndexedReader and decoded by @foxglove/rosmsg2-serialization: ${res.failures.length} problem(s)`);
  process.exit(res.failures.length ? 1 : 0);
}

main().catch((e) => { console.error(`mcap_check: ${e.stack ?? e}`); process.exit(1); });
