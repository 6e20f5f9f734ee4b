// The live page: the patient's arm over Server-Sent Events (the session cookie rides along; no token
// in the address). The browser reconnects by itself after a drop and sends the id of the last state
// it got (Last-Event-ID): the portal sends what was missed. "Patient offline" when the states stop.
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
  $('r-track').textContent = s.track === 'lagged' ? `lagged (${s.lag.toFixed(2)} s behind, smoothed)` : 'causal (as measured)';
  const delay = nowMs() - s.t;
  stats.latencies.push(delay);
  if (stats.latencies.length > 5000) stats.latencies.shift();
  stats.drawn++;
  stats.lastDrawn = { seq: s.seq, flexion: s.flexion, t: s.t, flags: s.flags };
  if (stats.drawn % 25 === 0) {
    const sorted = [...stats.latencies].sort((a, b) => a - b);
    $('r-delay').textContent = `${sorted[Math.floor(sorted.length / 2)].toFixed(0)} ms`;
  }
  if (uncertain) banner('Live \u2013 uncertain: two arm poses fit what the camera sees; the arm is greyed out', 'uncertain');
  else if (stats.online) banner('Live', 'online');
}

function onState(ev) {
  const s = JSON.parse(ev.data);
  stats.received++;
  stats.lastEventAt = Date.now();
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
  if (!st.online) {
    const since = st.offline_since_ms ? new Date(st.offline_since_ms).toISOString().slice(11, 19) + ' UTC' : '';
    banner(st.session ? `Patient offline${since ? ' since ' + since : ''}` : 'Patient offline: no session running', 'offline');
  }
  const rows = $('qos-rows');
  rows.replaceChildren();
  const add = (name, rate, deadline, alive, status) => {
    const tr = document.createElement('tr');
    const th = document.createElement('th');
    th.scope = 'row';
    th.textContent = name;
    tr.append(th, cell(rate, 'n'), cell(deadline, 'n'), cell(alive, alive === 'alive' ? 'ok' : 'warn'), cell(status));
    rows.append(tr);
  };
  for (const k of ['causal', 'lagged']) {
    const t = st[k];
    if (!t.present) continue;
    add(`arm state (${k}${st.shown === k ? ', shown' : ''})`, `${t.rate_hz.toFixed(0)} of ${t.expected_hz.toFixed(0)} Hz`,
      String(t.deadline_missed), t.alive ? 'alive' : 'lost', t.age_s >= 0 ? `last ${t.age_s.toFixed(1)} s ago` : '');
  }
  for (const n of st.nodes) {
    add(`${n.node}: ${n.topic}`, `${n.rate_hz.toFixed(0)} of ${n.expected_hz.toFixed(0)} Hz`, String(n.deadline_missed),
      n.alive ? 'alive' : 'lost', n.status);
  }
  if (!rows.children.length) add('no stream yet', '', '', '', '');
  $('link-state').textContent = st.link ? `${st.link.status || (st.link.alive ? 'connected' : 'offline')}` : 'no link report (local bus)';
}

function connect() {
  const es = new EventSource(data.events);
  es.addEventListener('open', () => {
    stats.opens++;
    if (stats.online !== false) banner('Live', 'online');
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
    banner('Connection to the portal lost: reconnecting\u2026', 'offline');
  });
  return es;
}

connect();
setInterval(() => {
  if (!ended && stats.lastEventAt && Date.now() - stats.lastEventAt > 3000)
    banner(`No news from the portal for ${((Date.now() - stats.lastEventAt) / 1000).toFixed(0)} s: reconnecting\u2026`, 'offline');
}, 1000);
document.body.dataset.ready = '1';
