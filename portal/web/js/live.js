// The live page: the patient's arm over Server-Sent Events (the session cookie rides along; no token
// in the address). The browser reconnects by itself after a drop and sends the id of the last state
// it got (Last-Event-ID): the portal sends what was missed. "Patient offline" when the states stop.
// What the clinician sees must never look fresher than it is: one function (judge) decides the
// banner from the connection, the age of the newest arm state, the patient's state and the home
// link, and the arm is greyed out whenever it is not current.
import { ArmView, showAngles } from '/assets/js/arm3d.js';
import { readData } from '/assets/js/charts.js';

const data = readData('live-data');
const $ = (id) => document.getElementById(id);
const view = new ArmView($('arm-view'), data.forward);
const stats = { received: 0, drawn: 0, gaps: 0, missedByServer: 0, reconnects: 0, opens: 0, lastSeq: null,
  latencies: [], lastDrawn: null, lastEventAt: 0, online: null, lastDropAt: null, resumeMs: [] };
window.armtrackLive = stats;
let pending = null;
let ended = false;
let connected = false;   // the event stream is open
let droppedAt = 0;       // Date.now() when it dropped (a planned reconnection takes ~0.5 s)
let lastState = null;    // newest arm state drawn (null before the first)
let lastStateAt = 0;     // Date.now() when it arrived
let status = null;       // newest status report from the portal
let greyed = false;      // the arm is drawn greyed out (not current, or uncertain)
const STALE_MS = 1000;   // no arm state this long: the arm shown is not current

function banner(text, kind) {
  const b = $('live-state');
  b.textContent = text;
  b.className = `banner ${kind}`;
}

function nowMs() { return performance.timeOrigin + performance.now(); }

function drawPending() {
  if (!pending) return;
  const s = pending;
  pending = null;
  const uncertain = showAngles(s);
  view.show(s, uncertain);
  greyed = uncertain;
  lastState = s;
  $('r-track').textContent = s.track === 'lagged' ? `smoothed, ${s.lag.toFixed(2)} s behind (lagged track)` : 'as measured (causal track)';
  const delay = nowMs() - s.t;
  stats.latencies.push(delay);
  if (stats.latencies.length > 5000) stats.latencies.shift();
  stats.drawn++;
  stats.lastDrawn = { seq: s.seq, flexion: s.flexion, t: s.t, flags: s.flags };
  if (stats.drawn % 25 === 0) {
    const sorted = [...stats.latencies].sort((a, b) => a - b);
    $('r-delay').textContent = `${sorted[Math.floor(sorted.length / 2)].toFixed(0)} ms`;
  }
  judge();
}

const clock = (ms) => new Date(ms).toISOString().slice(11, 19) + ' UTC';
const ago = (ms) => (ms < 60000 ? `${(ms / 1000).toFixed(0)} s` : `${Math.floor(ms / 60000)} min`);

/// The home link's trouble in plain words, or '' when it is fine (or there is no link: local bus).
function linkTrouble() {
  const l = status && status.link;
  if (!l) return '';
  if (!l.alive || l.age_s > 5) return `no news from the patient's home link for ${ago(Math.max(l.age_s, 0) * 1000)}`;
  // The hospital's link monitor says "connected; ...", "catching up: ...", "offline since ...", and
  // appends "; home node NAME silent" when one of the home's nodes stopped reporting.
  if (l.status && (!/^connected/i.test(l.status) || /silent/i.test(l.status))) return `the link from the patient's home says "${l.status}"`;
  return '';
}

/// Decides the banner and whether the arm shown is current; called on every state, report and tick.
function judge() {
  if (ended) return;
  const now = Date.now();
  const age = lastStateAt ? now - lastStateAt : Infinity;
  const stale = age > STALE_MS || (status !== null && !status.online);
  const since = lastState ? ` The arm shows the last position received, at ${clock(lastStateAt)} (${ago(age)} ago).` : '';
  $('r-age').textContent = lastState ? `${ago(age)} ago` : 'none yet';
  $('r-age').classList.toggle('uncertain', stale);
  const grey = stale || (lastState !== null && (lastState.flags & 32) !== 0);
  if (lastState && grey !== greyed) {  // redrawn only when it changes: a frame costs on a slow machine
    view.show(lastState, grey);
    greyed = grey;
  }
  const link = linkTrouble();
  // While the portal's own connection is down the table is the last report, not the present.
  $('qos').classList.toggle('stale', !connected && now - droppedAt > STALE_MS);
  if (!connected && now - droppedAt > STALE_MS) return banner(`Connection to the portal lost: reconnecting\u2026${since}`, 'offline');
  if (status && !status.online) {
    const off = status.offline_since_ms ? ` since ${clock(status.offline_since_ms)}` : '';
    const last = lastState ? ` The arm shows the last position received (${ago(age)} ago).` : '';
    return banner(status.session ? `Patient offline${off}: no arm data is arriving.${last}${link ? ` Also ${link}.` : ''}`
      : 'Patient offline: no session running', 'offline');
  }
  if (!lastState) return banner('Connected: waiting for the first arm data\u2026', 'uncertain');
  if (stale) return banner(`No arm data for ${ago(age)}.${since}${link ? ` Cause: ${link}.` : ''}`, 'offline');
  if (link) return banner(`Live, but ${link}: what you see may be late or incomplete.`, 'uncertain');
  if ((lastState.flags & 32) !== 0) return banner('Live \u2013 uncertain: two arm poses fit what the camera sees; the arm is greyed out', 'uncertain');
  return banner(`Live \u2013 last arm update ${ago(age)} ago`, 'online');
}

function onState(ev) {
  if (ev.lastEventId) lastEventId = ev.lastEventId;
  const s = JSON.parse(ev.data);
  stats.received++;
  stats.lastEventAt = lastStateAt = Date.now();
  connected = true;
  if (stats.lastSeq !== null && s.seq > stats.lastSeq + 1) stats.gaps += s.seq - stats.lastSeq - 1;
  if (stats.lastSeq === null || s.seq > stats.lastSeq) stats.lastSeq = s.seq;
  if (stats.lastDropAt !== null) {
    stats.resumeMs.push(Date.now() - stats.lastDropAt);
    stats.lastDropAt = null;
  }
  if (!pending) requestAnimationFrame(drawPending);
  pending = s;
}

function cell(text, cls) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  return td;
}

function onStatus(ev) {
  const st = JSON.parse(ev.data);
  stats.lastEventAt = Date.now();
  stats.online = st.online;
  status = st;
  connected = true;
  const rows = $('qos-rows');
  rows.replaceChildren();
  const add = (name, rate, deadline, alive, status) => {
    const tr = document.createElement('tr');
    const th = document.createElement('th');
    th.scope = 'row';
    th.textContent = name;
    tr.append(th, cell(rate, 'n'), cell(deadline, 'n'), cell(alive, alive === 'sending' ? 'ok' : 'warn'), cell(status));
    rows.append(tr);
  };
  for (const k of ['causal', 'lagged']) {
    const t = st[k];
    if (!t.present) continue;
    const what = k === 'lagged' ? 'Arm position, smoothed (lagged track)' : 'Arm position, as measured (causal track)';
    add(`${what}${st.shown === k ? ', shown' : ''}`, `${t.rate_hz.toFixed(0)} of ${t.expected_hz.toFixed(0)}`,
      String(t.deadline_missed), t.alive ? 'sending' : 'stopped', t.age_s >= 0 ? `last ${t.age_s.toFixed(1)} s ago` : '');
  }
  for (const n of st.nodes) {
    add(n.node === 'link' ? `Link from the home (${n.topic})` : `${n.node}: ${n.topic}`,
      `${n.rate_hz.toFixed(0)} of ${n.expected_hz.toFixed(0)}`, String(n.deadline_missed), n.alive ? 'sending' : 'stopped', n.status);
  }
  if (!rows.children.length) add('no data yet', '', '', '', '');
  const trouble = linkTrouble();
  $('link-state').textContent = st.link ? (trouble || st.link.status || 'connected') : 'no link report (this portal reads the home\'s own bus)';
  $('link-state').className = trouble ? 'warn' : '';
  judge();
}

let source = null;
let lastEventId = '';

function connect() {
  // A reopened stream resumes after the last state drawn (the browser's own reconnection sends
  // Last-Event-ID itself; a new EventSource cannot, so the cursor goes in the query).
  const url = lastEventId ? `${data.events}?last=${encodeURIComponent(lastEventId)}` : data.events;
  const es = new EventSource(url);
  source = es;
  es.addEventListener('open', () => {
    stats.opens++;
    connected = true;
    judge();
  });
  es.addEventListener('message', onState);
  es.addEventListener('status', onStatus);
  es.addEventListener('reset', () => { stats.lastSeq = null; });
  es.addEventListener('gap', (ev) => { stats.missedByServer += JSON.parse(ev.data).missed; });
  es.addEventListener('end', (ev) => {
    ended = true;
    es.close();
    banner(`Live view ended: ${JSON.parse(ev.data).why}. Reload the page to sign in again.`, 'offline');
  });
  es.addEventListener('error', () => {
    if (ended) return;
    stats.reconnects++;
    if (stats.lastDropAt === null) stats.lastDropAt = Date.now();
    if (connected) droppedAt = Date.now();
    connected = false;
    judge();
  });
  return es;
}

connect();
setInterval(() => {
  // The portal reports at least once a second: three seconds of silence is a dead connection, even
  // when the browser saw no error (a NAT or proxy that dropped it silently). Say so and open a new
  // stream, every 3 s until one answers.
  const silentFor = stats.lastEventAt ? Date.now() - stats.lastEventAt : 0;
  if (!ended && stats.lastEventAt && silentFor > 3000) {
    if (connected) {
      connected = false;
      droppedAt = stats.lastEventAt;
      if (stats.lastDropAt === null) stats.lastDropAt = stats.lastEventAt;
    }
    if (!stats.reopenedAt || Date.now() - stats.reopenedAt > 3000) {
      stats.reopenedAt = Date.now();
      stats.reopens = (stats.reopens || 0) + 1;
      source.close();
      connect();
    }
  }
  judge();
}, 250);
document.body.dataset.ready = '1';
