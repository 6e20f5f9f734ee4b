// `armtrack sessions export --format mcap` checked by the reference implementations: @mcap/core's
// indexed reader (with @mcap/support's zstd) reads the file as a viewer over range requests would,
// and @foxglove/omgidl-serialization (what Foxglove/Lichtblick decode omgidl + CDR with) decodes the
// messages; the store's rows come from the sqlite3 shell, not from armtrack.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const bin = process.env.ARMTRACK_BIN_DIR ?? path.resolve("build/bin");
const run = (tool, args) => execFileSync(path.join(bin, tool), args, { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
const sql = (db, query) => JSON.parse(execFileSync("sqlite3", ["-json", db, query], { encoding: "utf8", maxBuffer: 1 << 28 }) || "[]");

/// A file as @mcap/core's IReadable: every read is a range read (what a viewer does over HTTP).
function rangeReadable(file) {
  const fd = fs.openSync(file, "r");
  let reads = 0;
  return {
    fd,
    reads: () => reads,
    size: async () => BigInt(fs.fstatSync(fd).size),
    read: async (offset, length) => {
      ++reads;
      const b = Buffer.alloc(Number(length));
      fs.readSync(fd, b, 0, Number(length), Number(offset));
      return new Uint8Array(b.buffer, b.byteOffset, b.length);
    },
  };
}

test("an exported session reads in @mcap/core as the store holds it", async (t) => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "armtrack-mcap-"));
  t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
  const db = path.join(dir, "s.db"), sim = path.join(dir, "sim"), file = path.join(dir, "s.mcap");
  run("armtrack-sim", ["--pattern", "reach", "--duration", "20", "-o", sim]);
  run("armtrack-fuse", [sim]);
  run("armtrack-sessions", ["import", sim, "--db", db, "--patient", "P42"]);
  run("armtrack-sessions", ["refuse", "1", "--method", "ekf", "--db", db]);
  const said = run("armtrack-sessions", ["export", "1", "--format", "mcap", "-o", file, "--db", db]);
  assert.match(said, /as mcap to/);

  const readable = rangeReadable(file);
  t.after(() => fs.closeSync(readable.fd));
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
  assert.ok(reader.chunkIndexes.length >= 2, "chunked");
  assert.ok(reader.chunkIndexes.every((c) => c.compression === "zstd" && c.messageIndexOffsets.size > 0), "zstd chunks with message indexes");
  assert.ok(reader.statistics, "statistics in the summary");

  const tracks = sql(db, "SELECT id, name FROM arm_tracks WHERE session = 1 ORDER BY id");
  assert.deepEqual(tracks.map((r) => r.name), ["live", "refusion-1"]);
  // Topic -> [schema, COUNT query, first/last measurement time query].
  const expected = {
    "armtrack/imu": ["ImuSample", "SELECT count(*) n, cast(min(t_meas_ns) as text) a, cast(max(t_meas_ns) as text) b FROM imu_samples WHERE session = 1"],
    "armtrack/detection": ["Detection", "SELECT count(*) n, cast(min(t_exposure_ns) as text) a, cast(max(t_exposure_ns) as text) b FROM detections WHERE session = 1"],
    "armtrack/node_health": ["NodeHealth", "SELECT count(*) n, cast(min(t_ns) as text) a, cast(max(t_ns) as text) b FROM node_health WHERE session = 1"],
    "armtrack/session_info": ["SessionInfo", null],
  };
  for (const tr of tracks) {
    const q = `SELECT count(*) n, cast(min(t_meas_ns) as text) a, cast(max(t_meas_ns) as text) b FROM arm_states WHERE track = ${tr.id}`;
    expected[`armtrack/arm_state/${tr.name}`] = ["ArmState", q];
    expected[`armtrack/joint_angles/${tr.name}`] = ["JointAngles", q];
  }
  const channels = [...reader.channelsById.values()];
  assert.deepEqual(channels.map((c) => c.topic).sort(), Object.keys(expected).sort());
  for (const ch of channels) {
    const [type, query] = expected[ch.topic];
    const schema = reader.schemasById.get(ch.schemaId);
    assert.equal(schema.name, `armtrack::msg::${type}`, ch.topic);
    assert.equal(schema.encoding, "omgidl");
    assert.equal(ch.messageEncoding, "cdr");
    const count = Number(reader.statistics.channelMessageCounts.get(ch.id) ?? 0n);
    let n = 0, first = null, last = null;
    for await (const m of reader.readMessages({ topics: [ch.topic] })) {
      ++n;
      first ??= m.logTime;
      last = m.logTime;
    }
    assert.equal(n, count, `${ch.topic}: messages read vs statistics`);
    if (!query) {
      assert.equal(n, 2, "session info at the start and at the end");
      continue;
    }
    const [row] = sql(db, query);
    assert.equal(n, row.n, `${ch.topic}: messages vs the store's rows`);
    if (n > 0) {
      assert.equal(first, BigInt(row.a), `${ch.topic}: first log time = first measurement time`);
      assert.equal(last, BigInt(row.b), `${ch.topic}: last log time`);
    }
  }

  // A decoded ArmState equals the store's row, through Foxglove's own omgidl + CDR decoder.
  const live = channels.find((c) => c.topic === "armtrack/arm_state/live");
  const idl = new TextDecoder().decode(reader.schemasById.get(live.schemaId).data);
  const decode = new MessageReader("armtrack::msg::ArmState", parseIDL(idl));
  const rows = sql(db, `SELECT cast(t_meas_ns as text) t, cast(t_recv_ns as text) r, seq, wx, wy, wz, ex, ey, ez, vx, c0, c4, c8, ce0, ce8,
    flexion_deg, elevation_deg, plane_deg, rotation_deg, method, flags FROM arm_states WHERE track = ${tracks[0].id} ORDER BY t_meas_ns`);
  let i = 0;
  for await (const m of reader.readMessages({ topics: [live.topic] })) {
    const a = decode.readMessage(m.data), r = rows[i++];
    if (i % 97 !== 1 && i !== rows.length) continue;  // every 97th and the last, each in full
    assert.equal(m.logTime, BigInt(r.t));
    assert.equal(m.publishTime, BigInt(r.r), "publish time = the recorder's receipt time");
    assert.equal(BigInt(a.t_meas_ns), BigInt(r.t));
    assert.equal(Number(a.sequence_number), r.seq);
    assert.equal(a.patient_id, "P42");
    const near = (x, y, what) => assert.ok(Math.abs(x - y) <= 1e-9, `${what}: ${x} vs ${y} (row ${i})`);
    near(a.p_wrist_W.x, r.wx, "wrist x"); near(a.p_wrist_W.y, r.wy, "wrist y"); near(a.p_wrist_W.z, r.wz, "wrist z");
    near(a.p_elbow_W.x, r.ex, "elbow x"); near(a.p_elbow_W.y, r.ey, "elbow y"); near(a.p_elbow_W.z, r.ez, "elbow z");
    near(a.v_wrist_W.x, r.vx, "wrist velocity x");
    near(a.cov_wrist_W[0], r.c0, "cov 0"); near(a.cov_wrist_W[4], r.c4, "cov 4"); near(a.cov_wrist_W[8], r.c8, "cov 8");
    near(a.elbow_flexion_deg, r.flexion_deg, "flexion"); near(a.shoulder_elevation_deg, r.elevation_deg, "elevation");
    near(a.shoulder_plane_deg, r.plane_deg, "plane"); near(a.shoulder_rotation_deg, r.rotation_deg, "rotation");
    assert.equal(a.method, r.method);
    assert.equal(a.flags, r.flags);
    assert.equal(a.track, 0, "the live track is TRACK_CAUSAL");
    near(a.cov_elbow_W[0], r.ce0, "elbow cov 0"); near(a.cov_elbow_W[8], r.ce8, "elbow cov 8");
  }
  assert.equal(i, rows.length);
  // A time window reads only the chunks that hold it (what range requests buy).
  const before = readable.reads();
  const t0 = reader.statistics.messageStartTime + 5_000_000_000n;
  let inWindow = 0;
  for await (const m of reader.readMessages({ topics: [live.topic], startTime: t0, endTime: t0 + 1_000_000_000n })) ++inWindow;
  assert.ok(inWindow >= 95 && inWindow <= 101, `1 s at 100 Hz: ${inWindow}`);
  assert.ok(readable.reads() - before <= 3, `reads for 1 s of one topic: ${readable.reads() - before}`);

  // And back into a store: the same rows.
  const back = path.join(dir, "back.db");
  assert.match(run("armtrack-sessions", ["import", file, "--db", back]), /imported .* as session 1/);
  const every = {
    imu_samples: "SELECT * FROM imu_samples ORDER BY t_meas_ns, rowid",
    detections: "SELECT * FROM detections ORDER BY t_exposure_ns, rowid",
    node_health: "SELECT * FROM node_health ORDER BY t_ns, rowid",
    arm_states: "SELECT a.*, t.name, t.method, t.settings FROM arm_states a JOIN arm_tracks t ON a.track = t.id ORDER BY t.name, a.t_meas_ns",
    sessions: "SELECT patient_id, session_id, t_start_ns, t_end_ns, status, pattern, camera_params, t_last_sample_ns FROM sessions",
  };
  for (const [table, q] of Object.entries(every)) assert.deepEqual(sql(back, q), sql(db, q), `${table}: identical rows`);
});
