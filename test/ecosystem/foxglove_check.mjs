// Connects to a running edgefly-foxglove-bridge with the ecosystem's own client (@foxglove/ws-protocol's
// FoxgloveClient over the `ws` WebSocket: Node 20 has no global WebSocket) during a flight and checks:
//   - serverInfo, then an advertise whose channels carry cdr + ros2msg and the ROS 2 type names;
//   - subscribe to odometry and the MPC command: frames arrive for our subscription ids only, decode
//     with the advertised schema (@foxglove/rosmsg + rosmsg2-serialization, no byte left over), and
//     the values are sane (finite, unit quaternion, stamps near the receive time, seq increasing,
//     plan thrust near hover);
//   - a subscribe to a channel that does not exist is refused with a status (beside the working one);
//   - after unsubscribing the command, its frames stop while odometry keeps coming (positive control).
//
//   node foxglove_check.mjs --url ws://127.0.0.1:8765 [--namespace uav1] [--seconds 5] [--wait-s 60]
//   ... --broken MODE   runs the same check through a test-only proxy that breaks the stream
//       (see BROKEN) and exits 0 only if the check FAILS with the expected reason.
// Exit 0 = all checks hold, 1 = a check failed (each printed), 2 = bad usage.
import { createRequire } from "node:module";
import { TOPICS, decoderFor, stampNs } from "./mcap_ros2.mjs";

const require = createRequire(import.meta.url);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { WebSocket, WebSocketServer } = require("ws");

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Opens a FoxgloveClient on a new socket right away (the server sends serverInfo and advertise as
// soon as the handshake completes, possibly in the same TCP segment). The bridge may still be
// starting: a connection that closes before opening is retried until the deadline.
function open(url, deadlineMs) {
  return new Promise((resolve, reject) => {
    const attempt = () => {
      const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
      const client = new FoxgloveClient({ ws });
      const state = { serverInfo: null, channels: null, statuses: [], errors: [], onMessage: null };
      let opened = false, lastError = "";
      client.on("serverInfo", (i) => { state.serverInfo = i; });
      client.on("advertise", (c) => { state.channels = [...(state.channels ?? []), ...c]; });
      client.on("status", (st) => state.statuses.push(st));
      client.on("message", (m) => state.onMessage?.(m));
      client.on("error", (e) => { if (opened) state.errors.push(e.message); else lastError = e.message; });
      client.on("open", () => { opened = true; resolve({ ws, client, state }); });
      client.on("close", () => {
        if (opened) return;
        if (Date.now() > deadlineMs) reject(new Error(`cannot connect to ${url}: ${lastError || "closed"}`));
        else setTimeout(attempt, 250);
      });
    };
    attempt();
  });
}

export async function checkBridge({ url, ns, seconds, waitS }) {
  const failures = [];
  const fail = (what) => { if (!failures.includes(what)) failures.push(what); };
  const deadline = Date.now() + waitS * 1000;
  const { ws, client, state } = await open(url, deadline);
  if (ws.protocol !== FoxgloveClient.SUPPORTED_SUBPROTOCOL) fail(`negotiated subprotocol '${ws.protocol}'`);
  const statuses = state.statuses, errors = state.errors;
  const settle = Date.now() + 5000;
  while ((!state.serverInfo || !state.channels) && Date.now() < settle) await sleep(20);
  const serverInfo = state.serverInfo, channels = state.channels;
  if (!serverInfo) { fail("no serverInfo"); ws.close(); return { failures, counts: {} }; }
  if (!serverInfo.supportedEncodings?.includes("cdr")) fail(`serverInfo.supportedEncodings ${JSON.stringify(serverInfo.supportedEncodings)}`);
  if (!channels) { fail("no advertise"); ws.close(); return { failures, counts: {} }; }

  const byTopic = new Map(channels.map((c) => [c.topic, c]));
  const decoders = new Map();
  for (const [rel, want] of Object.entries(TOPICS)) {
    const c = byTopic.get(`/${ns}/${rel}`);
    if (!c) { fail(`channel /${ns}/${rel} not advertised`); continue; }
    if (c.encoding !== "cdr") fail(`${c.topic}: encoding '${c.encoding}', expected cdr`);
    if (c.schemaEncoding !== "ros2msg") fail(`${c.topic}: schemaEncoding '${c.schemaEncoding}', expected ros2msg`);
    if (c.schemaName !== want.type) fail(`${c.topic}: schema name '${c.schemaName}', expected ${want.type}`);
    try {
      decoders.set(c.id, decoderFor(c.schemaName, c.schema));
    } catch (e) {
      fail(`${c.topic}: schema does not parse: ${e.message}`);
    }
  }
  const odom = byTopic.get(`/${ns}/odometry`), cmd = byTopic.get(`/${ns}/mpc/command`);
  if (!odom || !cmd) { ws.close(); return { failures, counts: {} }; }

  const subOdom = client.subscribe(odom.id);
  const subCmd = client.subscribe(cmd.id);
  const missing = Math.max(...channels.map((c) => c.id)) + 100;
  client.subscribe(missing);  // refused with a status; the two above keep working
  const bySub = new Map([[subOdom, { ch: odom, name: "odometry" }], [subCmd, { ch: cmd, name: "mpc/command" }]]);
  const counts = { odometry: 0, "mpc/command": 0, afterUnsubscribe: 0, odomAfterUnsubscribe: 0 };
  let unsubscribedAt = 0, lastOdomStamp = -1n, lastSeq = new Map(), firstDecodeError = "";
  let decodeErrors = 0, foreign = 0;
  let frames = 0;
  state.onMessage = ({ subscriptionId, timestamp, data }) => {
    ++frames;
    const s = bySub.get(subscriptionId);
    if (!s) { ++foreign; return; }
    const now = Date.now();
    if (unsubscribedAt && now > unsubscribedAt + 300) {
      if (s.name === "mpc/command") ++counts.afterUnsubscribe;
      else ++counts.odomAfterUnsubscribe;
    }
    let m;
    try {
      m = decoders.get(s.ch.id).decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } catch (e) {
      if (decodeErrors++ === 0) firstDecodeError = `${s.ch.topic}: ${e.message}`;
      return;
    }
    ++counts[s.name];
    const recvNs = BigInt(timestamp);
    if (s.name === "odometry") {
      const p = m.pose.pose.position, q = m.pose.pose.orientation, st = stampNs(m.header.stamp);
      const qn = Math.hypot(q.x, q.y, q.z, q.w);
      if (![p.x, p.y, p.z].every(Number.isFinite) || Math.hypot(p.x, p.y, p.z) > 100) fail(`odometry position not sane: ${JSON.stringify(p)}`);
      if (Math.abs(qn - 1) > 1e-6) fail(`odometry quaternion norm ${qn}`);
      if (m.header.frame_id !== "world") fail(`odometry frame_id '${m.header.frame_id}'`);
      const age = Number(recvNs - st) / 1e6;
      if (age < -1000 || age > 5000) fail(`odometry stamp ${age.toFixed(1)} ms from the bridge's receive time`);
      if (st <= lastOdomStamp) fail("odometry stamps not increasing");
      lastOdomStamp = st;
    } else {
      const prev = lastSeq.get(m.controller_id);
      if (!m.controller_id) fail("command without controller_id");
      if (prev !== undefined && m.seq <= prev) fail(`command seq ${m.seq} after ${prev}`);
      lastSeq.set(m.controller_id, m.seq);
      if (!(m.dt_s > 0) || m.plan.length < 1 || m.plan.length > 400) fail(`command plan: ${m.plan.length} steps, dt ${m.dt_s}`);
      const t = m.plan[0]?.thrust_mps2;
      if (!(t > 2 && t < 30)) fail(`command thrust ${t} m/s^2 (hover is 9.81)`);
      if (![0, 1, 2].includes(m.status)) fail(`command status ${m.status}`);
    }
  };
  // Wait for the flight's data, then watch for `seconds`; then unsubscribe the command and watch 1.5 s.
  while (frames === 0 && Date.now() < deadline) await sleep(50);
  const t0 = Date.now();
  const before = { ...counts };
  await sleep(seconds * 1000);
  const rate = {
    odometry: (counts.odometry - before.odometry) / seconds,
    "mpc/command": (counts["mpc/command"] - before["mpc/command"]) / seconds,
  };
  client.unsubscribe(subCmd);
  unsubscribedAt = Date.now();
  await sleep(1500);
  ws.close();
  if (decodeErrors) fail(`${decodeErrors} frames do not decode (first: ${firstDecodeError})`);
  if (foreign) fail(`${foreign} frames for subscription ids this client never used`);
  if (counts.odometry === 0) fail(`no odometry within ${waitS} s`);
  if (counts["mpc/command"] === 0) fail("no MPC command");
  if (rate.odometry < 20) fail(`odometry at ${rate.odometry.toFixed(1)} Hz over ${seconds} s (published at 100 Hz)`);
  if (rate["mpc/command"] < 20) fail(`MPC command at ${rate["mpc/command"].toFixed(1)} Hz over ${seconds} s (100 Hz)`);
  if (counts.afterUnsubscribe > 0) fail(`${counts.afterUnsubscribe} command frames after unsubscribing`);
  if (counts.odomAfterUnsubscribe === 0) fail("no odometry after unsubscribing the command (positive control)");
  if (!statuses.some((s) => String(s.message).includes(`channel ${missing} is not advertised`)))
    fail(`no status refusing the subscription to channel ${missing}`);
  for (const e of errors) fail(`client error: ${e}`);
  return { failures, counts, rate, watchedS: (Date.now() - t0) / 1000, channels: channels.length };
}

// ---- test-only broken streams: a proxy between the client and the bridge alters what passes ----
const BROKEN = {
  "schema-name": { expect: /odometry: schema name 'nav_msgs\/msg\/Odometryy'/, text: (m, ns) => {
    if (m.op === "advertise") for (const c of m.channels) if (c.topic === `/${ns}/odometry`) c.schemaName += "y";
    return m;
  } },
  encoding: { expect: /odometry: encoding 'json'/, text: (m, ns) => {
    if (m.op === "advertise") for (const c of m.channels) if (c.topic === `/${ns}/odometry`) c.encoding = "json";
    return m;
  } },
  // Every binary frame loses its last 8 bytes (a float64 of the message).
  truncated: { expect: /frames do not decode/, binary: (b) => b.subarray(0, b.length - 8) },
  // The subscription id in each frame off by 1000: frames the client cannot place.
  "subscription-id": { expect: /frames for subscription ids this client never used/, binary: (b) => {
    const c = Buffer.from(b);
    c.writeUInt32LE(c.readUInt32LE(1) + 1000, 1);
    return c;
  } },
};

function startProxy(upstreamUrl, mode, ns) {
  return new Promise((resolve) => {
    const server = new WebSocketServer({ host: "127.0.0.1", port: 0, handleProtocols: (p) => [...p][0] });
    server.on("connection", (down, req) => {
      const up = new WebSocket(upstreamUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
      const pending = [];
      up.on("open", () => { for (const m of pending) up.send(m); pending.length = 0; });
      down.on("message", (d, isBinary) => (up.readyState === WebSocket.OPEN ? up.send(d, { binary: isBinary }) : pending.push(d.toString())));
      up.on("message", (d, isBinary) => {
        if (isBinary) down.send(BROKEN[mode].binary ? BROKEN[mode].binary(d) : d, { binary: true });
        else down.send(JSON.stringify(BROKEN[mode].text ? BROKEN[mode].text(JSON.parse(d.toString()), ns) : JSON.parse(d.toString())));
      });
      const close = () => { up.close(); down.close(); };
      up.on("close", close);
      down.on("close", close);
      up.on("error", close);
    });
    server.on("listening", () => resolve(server));
  });
}

async function main() {
  const args = process.argv.slice(2);
  const opt = { url: "ws://127.0.0.1:8765", ns: "uav1", seconds: 5, waitS: 60 };
  let broken = null;
  for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    if (a === "--url") opt.url = args[++i];
    else if (a === "--namespace") opt.ns = args[++i];
    else if (a === "--seconds") opt.seconds = Number(args[++i]);
    else if (a === "--wait-s") opt.waitS = Number(args[++i]);
    else if (a === "--broken") broken = args[++i];
    else { console.error(`usage: node foxglove_check.mjs --url ws://HOST:PORT [--namespace NS] [--seconds S] [--wait-s S] [--broken ${Object.keys(BROKEN).join("|")}]`); process.exit(2); }
  }
  if (broken && !BROKEN[broken]) { console.error(`--broken: one of ${Object.keys(BROKEN).join(", ")}`); process.exit(2); }
  if (broken) {
    const proxy = await startProxy(opt.url, broken, opt.ns);
    const res = await checkBridge({ ...opt, url: `ws://127.0.0.1:${proxy.address().port}` });
    proxy.close();
    const hit = res.failures.find((f) => BROKEN[broken].expect.test(f));
    console.log(`  ${hit ? "ok  " : "FAIL"} broken stream '${broken}' ${hit ? "rejected" : "NOT rejected as expected"}: ${hit ?? (res.failures.join(" | ") || "no failure")}`);
    process.exit(hit ? 0 : 1);
  }
  const res = await checkBridge(opt);
  for (const f of res.failures) console.log(`  FAIL ${f}`);
  if (res.rate)
    console.log(`  ${res.channels} channels advertised; over ${opt.seconds} s: odometry ${res.rate.odometry.toFixed(1)} Hz, ` +
                `MPC command ${res.rate["mpc/command"].toFixed(1)} Hz (decoded: ${res.counts.odometry} odometry, ` +
                `${res.counts["mpc/command"]} commands; ${res.counts.afterUnsubscribe} commands after unsubscribing, ` +
                `${res.counts.odomAfterUnsubscribe} odometry)`);
  console.log(`  ${res.failures.length ? "FAIL" : "ok  "} live stream read by @foxglove/ws-protocol FoxgloveClient and decoded by ` +
              `@foxglove/rosmsg2-serialization: ${res.failures.length} problem(s)`);
  process.exit(res.failures.length ? 1 : 0);
}

main().catch((e) => { console.error(`foxglove_check: ${e.stack ?? e}`); process.exit(1); });
