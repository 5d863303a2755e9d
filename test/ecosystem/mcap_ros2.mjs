// Shared by the ecosystem tests (mcap_check.mjs, foxglove_check.mjs): what a ROS 2 user expects of
// edgefly's topics, and the ecosystem's own decoder for them (@foxglove/rosmsg parses the ros2msg
// schema text, @foxglove/rosmsg2-serialization decodes CDR with it). Nothing here comes from
// edgefly's C++: the types below are what ROS 2 calls these messages.
import { createRequire } from "node:module";
import fs from "node:fs";

const require = createRequire(import.meta.url);
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

/** ROS 2 topic (relative to the vehicle namespace) -> ROS 2 type name, and the CSV the recorder writes. */
export const TOPICS = {
  odometry: { type: "nav_msgs/msg/Odometry", csv: "odometry.csv" },
  reference: { type: "trajectory_msgs/msg/MultiDOFJointTrajectory", csv: "reference.csv" },
  "mpc/command": { type: "edgefly/msg/MpcCommand", csv: "command.csv" },
  "mpc/diagnostics": { type: "edgefly/msg/MpcDiagnostics", csv: "mpc_diagnostics.csv" },
  "relay/loop_timing": { type: "edgefly/msg/LoopTiming", csv: "loop_timing.csv" },
  "relay/status": { type: "edgefly/msg/RelayStatus", csv: "relay_status.csv" },
  "command/roll_pitch_yawrate_thrust": { type: "mav_msgs/msg/RollPitchYawrateThrust", csv: "attitude_command.csv" },
  // No CSV of its own: published in the same tick as the reference, whose first sample it is, so it
  // is checked against reference.csv (its reader matches a moment apart: a few samples either end).
  setpoint: { type: "geometry_msgs/msg/PoseStamped", csv: "reference.csv", countSlack: 3 },
};

/** A decoder for one channel's ros2msg schema; throws if the text does not parse. */
export function decoderFor(schemaName, schemaText) {
  const defs = parse(schemaText, { ros2: true });
  const reader = new MessageReader(defs);
  return {
    /** Decodes one CDR message; throws on short data, or on bytes left over beyond the RTPS padding
     *  (a DDS payload is padded to a multiple of 4 bytes; more left over = schema and layout disagree). */
    decode(bytes) {
      const msg = reader.readMessage(bytes);
      const left = bytes.byteLength - reader.lastReadByteLength();
      if (reader.lastReadHadTrailingBytes() && !(left < 4 && bytes.byteLength % 4 === 0))
        throw new Error(`${schemaName}: ${left} bytes left after decoding ${bytes.byteLength}`);
      return msg;
    },
  };
}

/** ZYX Euler angles of a unit quaternion (roll, pitch, yaw), as the recorder writes them. */
export function eulerZyx(q) {
  const n = Math.hypot(q.x, q.y, q.z, q.w);
  const x = q.x / n, y = q.y / n, z = q.z / n, w = q.w / n;
  const r21 = 2 * (y * z + w * x), r22 = 1 - 2 * (x * x + y * y), r20 = 2 * (x * z - w * y);
  const r10 = 2 * (x * y + w * z), r00 = 1 - 2 * (y * y + z * z);
  return [Math.atan2(r21, r22), Math.asin(Math.min(1, Math.max(-1, -r20))), Math.atan2(r10, r00)];
}

export const stampNs = (t) => BigInt(t.sec) * 1000000000n + BigInt(t.nanosec);

/** A recorder CSV as header names and rows of strings. */
export function readCsv(path) {
  const lines = fs.readFileSync(path, "utf8").split("\n").filter((l) => l.length > 0);
  const header = lines[0].split(",");
  return { header, rows: lines.slice(1).map((l) => l.split(",")) };
}

/** CSV number (the recorder prints 6 significant digits; nan/inf as C++ streams them). */
export function csvNumber(s) {
  if (/^-?nan$/i.test(s)) return NaN;
  if (/^inf$/i.test(s)) return Infinity;
  if (/^-inf$/i.test(s)) return -Infinity;
  return Number(s);
}

/** Equal to the CSV's precision: 6 significant digits (relative 5e-6, plus a tiny absolute floor). */
export function closeToCsv(value, text) {
  const c = csvNumber(text);
  const v = Number(value);
  if (Number.isNaN(c) || Number.isNaN(v)) return Number.isNaN(c) && Number.isNaN(v);
  if (!Number.isFinite(c) || !Number.isFinite(v)) return c === v;
  return Math.abs(v - c) <= 5.1e-6 * Math.max(Math.abs(v), Math.abs(c)) + 1e-300;
}
