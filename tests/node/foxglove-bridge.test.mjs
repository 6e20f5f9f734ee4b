// `armtrack foxglove-bridge` checked by the reference client: @foxglove/ws-protocol's FoxgloveClient
// over the `ws` package connects during a demo session (`armtrack demo` from build/bin, on the DDS
// domain of CYCLONEDDS_URI), subscribes to the patient's ArmState and must receive >= 95 % of what the
// fusion node published (the recorder's rows, read with the sqlite3 shell), in order, values equal.
// The same run checks the demo's --summary-json and `monitor --json` (nlohmann-json) parse.
import { test } from "node:test";
import assert from "node:assert/strict";
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const bin = process.env.ARMTRACK_BIN_DIR ?? path.resolve("build/bin");
const sql = (db, q) => JSON.parse(execFileSync("sqlite3", ["-json", db, q], { encoding: "utf8", maxBuffer: 1 << 28 }) || "[]");

function start(tool, args, t) {
  const p = spawn(path.join(bin, tool), args, { stdio: ["ignore", "pipe", "pipe"] });
  let out = "", err = "";
  p.stdout.on("data", (d) => (out += d));
  p.stderr.on("data", (d) => (err += d));
  const done = new Promise((resolve) => p.on("exit", (code) => resolve(code)));
  t.after(() => p.exitCode === null && p.kill("SIGINT"));
  return { p, done, out: () => out, err: () => err };
}

async function until(what, check, ms) {
  const t0 = Date.now();
  while (!check()) {
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

test("FoxgloveClient receives the demo's ArmState through the bridge", { timeout: 240_000 }, async (t) => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "armtrack-bridge-"));
  t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
  const patient = `BRG${process.pid}`;
  const bridge = start("armtrack-foxglove-bridge", ["--patients", `${patient},OTHER`, "--port", "0"], t);
  await until("the bridge to listen", () => /listening on ws:\/\/127\.0\.0\.1:(\d+)/.test(bridge.out()), 20_000);
  const port = Number(bridge.out().match(/ws:\/\/127\.0\.0\.1:(\d+)/)[1]);
  assert.match(bridge.out(), /loopback only/);

  const client = new FoxgloveClient({ ws: new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  t.after(() => client.close());
  let info = null, channels = [];
  const statuses = [], got = [];
  client.on("serverInfo", (i) => (info = i));
  client.on("status", (s) => statuses.push(s));
  client.on("advertise", (c) => (channels = channels.concat(c)));
  await until("serverInfo and advertise", () => info && channels.length > 0, 10_000);
  assert.equal(info.name, "armtrack");
  const topics = channels.map((c) => c.topic).sort();
  for (const p of [patient, "OTHER"])
    for (const s of ["arm_state", "arm_state_lagged", "detection", "imu", "node_health", "session_info"])
      assert.ok(topics.includes(`patient.${p}/armtrack/${s}`), `${p} ${s} advertised`);
  const arm = channels.find((c) => c.topic === `patient.${patient}/armtrack/arm_state`);
  assert.equal(arm.encoding, "json");
  assert.equal(arm.schemaEncoding, "jsonschema");
  const schema = JSON.parse(arm.schema);
  assert.equal(schema.properties.p_wrist_W.properties.x.type, "number");
  const sub = client.subscribe(arm.id);
  const imuSub = client.subscribe(channels.find((c) => c.topic === `patient.${patient}/armtrack/imu`).id);
  const decoder = new TextDecoder();
  let imuCount = 0;
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    if (subscriptionId === imuSub) return void ++imuCount;
    if (subscriptionId !== sub) return;
    const text = decoder.decode(data);
    got.push({ received: timestamp, text, m: JSON.parse(text) });
  });
  // A bad request is answered with a status, and the connection stays.
  client.subscribe(99999);
  await until("a status for the unknown channel", () => statuses.some((s) => /no channel 99999/.test(s.message)), 5_000);

  // The demo: simulated sensors, fusion, recorder, into our own store; the monitor beside it.
  const db = path.join(dir, "s.db"), summary = path.join(dir, "summary.json");
  const demo = start("armtrack-demo", ["--duration", "12", "--patient", patient, "--no-video", "--db", db,
    "--out", path.join(dir, "session"), "--summary-json", summary], t);
  await until("the first ArmState", () => got.length > 0, 120_000);
  const monitor = start("armtrack-monitor", ["--patient", patient, "--duration", "3", "--interval", "1", "--json"], t);
  assert.equal(await monitor.done, 0, monitor.err());
  assert.equal(await demo.done, 0, demo.err() + demo.out());
  await new Promise((r) => setTimeout(r, 500));

  // monitor --json: one JSON object a period, our patient's arm_state writer at about 100 Hz.
  const reports = monitor.out().trim().split("\n").map((l) => JSON.parse(l));
  assert.ok(reports.length >= 2, monitor.out());
  const w = reports.at(-1).writers.find((x) => x.topic === "arm_state" && x.patient === patient);
  assert.ok(w && w.rate_hz > 50, JSON.stringify(reports.at(-1)));
  // --summary-json: nlohmann's document with the keys the README names.
  const s = JSON.parse(fs.readFileSync(summary, "utf8"));
  for (const k of ["session_id", "wrist_rmse_cm", "arm_states", "latency_p99_us", "deadline_missed"]) assert.ok(k in s, k);

  // What the fusion node published = what the recorder stored (live track).
  const rows = sql(db, `SELECT seq, cast(t_meas_ns as text) t, wx, wy, wz, ex, flexion_deg FROM arm_states a JOIN arm_tracks k
    ON a.track = k.id WHERE k.name = 'live' ORDER BY t_meas_ns`);
  assert.ok(rows.length > 500, `${rows.length} arm states recorded`);
  const share = got.length / rows.length;
  console.log(`bridge: ${got.length} of ${rows.length} ArmState (${(100 * share).toFixed(1)} %), ${imuCount} IMU`);
  assert.ok(share >= 0.95, `received ${got.length} of ${rows.length}`);
  const bySeq = new Map(rows.map((r) => [r.seq, r]));
  let matched = 0;
  for (let i = 0; i < got.length; ++i) {
    const { m, text, received } = got[i];
    if (i > 0) assert.ok(m.sequence_number > got[i - 1].m.sequence_number, `in order at ${i}`);
    assert.equal(m.patient_id, patient);
    assert.equal(text.match(/"t_meas_ns":(\d+)/)[1], String(BigInt(m.stamp.sec) * 1_000_000_000n + BigInt(m.stamp.nsec)));
    assert.ok(received >= BigInt(text.match(/"t_meas_ns":(\d+)/)[1]), "received after measured");
    const r = bySeq.get(m.sequence_number);
    if (!r) continue;
    ++matched;
    assert.equal(text.match(/"t_meas_ns":(\d+)/)[1], r.t);
    for (const [a, b] of [[m.p_wrist_W.x, r.wx], [m.p_wrist_W.y, r.wy], [m.p_wrist_W.z, r.wz], [m.p_elbow_W.x, r.ex], [m.elbow_flexion_deg, r.flexion_deg]])
      // The store keeps estimates at float32 precision (README, "Where sessions go"): the stored value
      // is the published one rounded to 24 significant bits, within half a float32 step of it.
      assert.ok(Math.abs(a - b) <= 2 ** -24 * Math.abs(b) && Math.fround(a) === Math.fround(b),
        `seq ${m.sequence_number}: ${a} vs ${b}`);
  }
  assert.ok(matched >= 0.95 * rows.length, `${matched} matched`);
  assert.ok(imuCount >= 0.95 * rows.length, `${imuCount} IMU samples`);
});

test("the bridge refuses a client without the foxglove subprotocol, in words", { timeout: 30_000 }, async (t) => {
  const bridge = start("armtrack-foxglove-bridge", ["--patients", "X", "--port", "0"], t);
  await until("the bridge to listen", () => /ws:\/\/127\.0\.0\.1:(\d+)/.test(bridge.out()), 20_000);
  const port = Number(bridge.out().match(/ws:\/\/127\.0\.0\.1:(\d+)/)[1]);
  const ws = new WebSocket(`ws://127.0.0.1:${port}`);
  const why = await new Promise((resolve) => {
    ws.on("unexpected-response", (req, res) => {
      let body = "";
      res.on("data", (d) => (body += d));
      res.on("end", () => resolve(`${res.statusCode} ${body}`));
    });
    ws.on("open", () => resolve("opened"));
    ws.on("error", () => {});
  });
  assert.match(why, /^400 .*foxglove\.websocket\.v1/);
  const bad = spawn(path.join(bin, "armtrack-foxglove-bridge"), ["--patients", "not a code!"], { stdio: "pipe" });
  let err = "";
  bad.stderr.on("data", (d) => (err += d));
  assert.equal(await new Promise((r) => bad.on("exit", r)), 2);
  assert.match(err, /is not a patient code/);
});
