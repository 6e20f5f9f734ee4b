// The session page: the 3D replay of the arm from the session's track (the smoothed one when it
// exists), in 10-second chunks fetched as needed, so that a seek anywhere in a long session loads
// only the chunk it lands in; and the plot of the joint angles over the session.
import { ArmView, showAngles } from '/assets/js/arm3d.js';
import { lineChart, readData } from '/assets/js/charts.js';

const data = readData('session-data');
const CHUNK = 10;     // seconds per replay request
const STRIDE = 16;    // float32 values per state (see the server's replay_chunk)
const chunks = new Map();  // index -> Float32Array | Promise
const $ = (id) => document.getElementById(id);
const view = new ArmView($('arm-view'), data.forward, data.shoulder);
const state = { t: 0, playing: false, speed: 1, last: null, seekStart: null, shownT: null };
window.armtrackReplay = { lastSeekMs: null, seeks: [], shownT: null, duration: data.duration };

function load(i) {
  if (chunks.has(i)) return chunks.get(i);
  const p = fetch(`${data.replay}?from=${i * CHUNK}&to=${(i + 1) * CHUNK}`, { credentials: 'same-origin' })
    .then((r) => { if (!r.ok) throw new Error(`replay data: HTTP ${r.status}`); return r.arrayBuffer(); })
    .then((b) => { const a = new Float32Array(b); chunks.set(i, a); return a; })
    .catch((e) => { chunks.delete(i); $('replay-status').textContent = `Could not load the replay (${e.message}).`; });
  chunks.set(i, p);
  return p;
}

// The state at or just before time t in a chunk (binary search on its times).
function frameAt(a, t) {
  const n = a.length / STRIDE;
  if (n === 0) return null;
  let lo = 0, hi = n - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (a[mid * STRIDE] <= t) lo = mid; else hi = mid - 1;
  }
  const o = lo * STRIDE;
  return { t: a[o], s: [a[o + 1], a[o + 2], a[o + 3]], e: [a[o + 4], a[o + 5], a[o + 6]], w: [a[o + 7], a[o + 8], a[o + 9]],
    flexion: a[o + 10], elevation: a[o + 11], plane: a[o + 12], rotation: a[o + 13], flags: a[o + 14] };
}

function showTime(t) {
  const out = $('time');
  out.textContent = `${t.toFixed(1)} s / ${data.duration.toFixed(1)} s`;
  out.dataset.t = String(t);
  $('seek').value = String(t);
}

function draw() {
  const i = Math.floor(state.t / CHUNK);
  const a = chunks.get(i);
  if (!(a instanceof Float32Array)) { load(i); return false; }
  const f = frameAt(a, state.t);
  if (!f) return true;
  const uncertain = showAngles(f);
  view.show(f, uncertain);
  showTime(state.t);
  state.shownT = state.t;
  window.armtrackReplay.shownT = state.t;
  if (state.seekStart !== null) {
    const ms = performance.now() - state.seekStart;
    window.armtrackReplay.lastSeekMs = ms;
    window.armtrackReplay.seeks.push(ms);
    state.seekStart = null;
  }
  if (state.t + 2 > (i + 1) * CHUNK) load(i + 1);  // the next chunk, before it is needed
  return true;
}

function frame(now) {
  if (state.playing) {
    if (state.last !== null) {
      const ready = chunks.get(Math.floor(state.t / CHUNK)) instanceof Float32Array;
      if (ready) state.t = Math.min(data.duration, state.t + ((now - state.last) / 1000) * state.speed);
    }
    state.last = now;
    if (state.t >= data.duration) setPlaying(false);
  }
  draw();
  requestAnimationFrame(frame);
}

function setPlaying(on) {
  state.playing = on;
  state.last = null;
  $('play').textContent = on ? 'Pause' : 'Play';
  $('play').setAttribute('aria-pressed', on ? 'true' : 'false');
}

$('play').addEventListener('click', () => {
  if (!state.playing && state.t >= data.duration) state.t = 0;
  setPlaying(!state.playing);
});
$('seek').addEventListener('input', (e) => {
  state.t = Number(e.target.value);
  state.seekStart = performance.now();
  load(Math.floor(state.t / CHUNK));
});
$('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value); });

if (data.duration > 0) {
  load(0).then(() => { draw(); document.body.dataset.ready = '1'; });
  requestAnimationFrame(frame);
} else {
  $('replay-status').textContent = 'This session has no arm positions to replay.';
  document.body.dataset.ready = '1';
}

const s = data.series;
if (s && s.t.length > 0) {
  lineChart($('chart-angles'), s.t, [
    { label: 'elbow flexion', values: s.flexion },
    { label: 'shoulder elevation', values: s.elevation },
    { label: 'plane of elevation', values: s.plane },
    { label: 'shoulder rotation', values: s.rotation },
  ], { yLabel: 'degrees' });
}
