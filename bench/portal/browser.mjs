// The portal benchmark's browser figures (called by armtrack-bench-portal, or on its own):
// publication on DDS -> drawn in the page, the angle shown, resumption after drops, page loads with
// 50 patients and 10,000 sessions, replay seeks in a 30-minute session, axe-core on every page.
// Prints one line per figure with "met" or "MISSED".
import path from 'node:path';
import { addUser, browser, percentile, run, seriousViolations, signIn, sleep, startFixture, startPortal, tempDir, removeDir } from '../../tests/node/portal-lib.mjs';

const PASSWORD = 'violet tram ladder';
const pct = percentile;
const line = (ok, text) => console.log(`  ${text.padEnd(70)} ${ok ? 'met' : 'MISSED'}`);

const dir = tempDir('bench-portal-browser');
const state = path.join(dir, 'state');
const db = path.join(dir, 'sessions.db');
run('armtrack-portal-fixture', ['index', '--index', path.join(state, 'index.db'), '--patients', '50', '--sessions', '10000',
  '--account', 'ward', '--password', PASSWORD]);
run('armtrack-portal-fixture', ['store', '--db', db, '--patients', 'LIVE1', '--sessions', '1', '--duration', '5', '--long', '1800']);
addUser(state, 'nurse', PASSWORD, ['LIVE1']);
const portal = await startPortal({ db, state, args: ['--no-smooth', '--live-stream-max', '5', '--sync-interval', '1'] });
const pub = startFixture(['publish', '--patient', 'LIVE1', '--rate', '100', '--duration', '40', '--link-status', 'connected']);
const b = await browser();
const page = await b.context.newPage();
let a11y = [];
try {
  // Live: 15 s of drawing, with the server ending each stream every 5 s (the page resumes).
  await signIn(page, portal.url, 'nurse', PASSWORD);
  await page.goto(`${portal.url}/patients/LIVE1/live`);
  await page.waitForFunction(() => window.armtrackLive && window.armtrackLive.drawn > 20, null, { timeout: 20000 });
  let angleOk = true;
  for (let i = 0; i < 100; i++) {
    const { seq, text } = await page.evaluate(() => ({ seq: window.armtrackLive.lastDrawn.seq, text: document.getElementById('r-flexion').textContent }));
    const published = 30 + 0.1 * (seq % 900) + 0.04;
    angleOk = angleOk && Math.abs(parseFloat(text) - published) <= 0.05 + 1e-9;
    await sleep(150);
  }
  await page.evaluate(() => { window.armtrackLive.latencies.length = 0; });
  await sleep(10000);
  const s = await page.evaluate(() => ({ lat: window.armtrackLive.latencies, gaps: window.armtrackLive.gaps,
    missed: window.armtrackLive.missedByServer, resume: window.armtrackLive.resumeMs }));
  console.log(`live: ${(s.lat.length / 10).toFixed(0)} frames drawn a second (the page draws the newest state each frame; target >= 25)`);
  line(s.lat.length / 10 >= 25, 'live arm view at >= 25 Hz');
  console.log(`live, DDS publication -> drawn in the page (${s.lat.length} frames): p50 ${pct(s.lat, 0.5).toFixed(1)} ms, p99 ${pct(s.lat, 0.99).toFixed(1)} ms`);
  line(pct(s.lat, 0.5) <= 20 && pct(s.lat, 0.99) <= 100, 'live p50 <= 20 ms, p99 <= 100 ms');
  line(angleOk, 'the angle on screen equals the published one to 0.1 deg (100 checks)');
  console.log(`live, streams dropped by the server every 5 s: resumed after ${s.resume.map((m) => m.toFixed(0)).join(', ')} ms; ${s.gaps} sequence numbers missing`);
  line(s.resume.length >= 2 && Math.max(...s.resume) <= 2000 && s.gaps === 0 && s.missed === 0, 'resumes within 2 s with no missing sequence number');
  a11y.push(...(await seriousViolations(page)).map((v) => `live: ${v}`));

  // Replay seeks in the 30-minute session.
  let href = null;
  for (let i = 0; i < 120 && !href; i++) {
    await page.goto(`${portal.url}/patients/LIVE1`);
    href = await page.evaluate(() => [...document.querySelectorAll('#sessions tbody tr')]
      .filter((tr) => /30 min/.test(tr.textContent)).map((tr) => tr.querySelector('a').getAttribute('href'))[0] || null);
    if (!href) await sleep(1000);
  }
  a11y.push(...(await seriousViolations(page)).map((v) => `patient: ${v}`));
  await page.goto(`${portal.url}${href}`);
  await page.waitForSelector('body[data-ready="1"]');
  const seeks = [];
  for (let i = 0; i < 20; i++) {
    const at = (i * 97.3) % 1799;
    await page.evaluate(() => { window.armtrackReplay.lastSeekMs = null; });
    await page.$eval('#seek', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input')); }, at);
    await page.waitForFunction(() => window.armtrackReplay.lastSeekMs !== null, null, { timeout: 10000 });
    seeks.push(await page.evaluate(() => window.armtrackReplay.lastSeekMs));
  }
  console.log(`replay seek anywhere in a 30-minute session (20 seeks): p50 ${pct(seeks, 0.5).toFixed(0)} ms, max ${Math.max(...seeks).toFixed(0)} ms`);
  line(Math.max(...seeks) <= 300, 'replay seek <= 300 ms');
  a11y.push(...(await seriousViolations(page)).map((v) => `session: ${v}`));
  await page.goto(`${portal.url}/live`);
  a11y.push(...(await seriousViolations(page)).map((v) => `live list: ${v}`));
  await page.goto(`${portal.url}/account`);
  a11y.push(...(await seriousViolations(page)).map((v) => `account: ${v}`));

  // 50 patients and 10,000 sessions.
  await page.context().clearCookies();
  await page.goto(`${portal.url}/login`);
  a11y.push(...(await seriousViolations(page)).map((v) => `login: ${v}`));
  await signIn(page, portal.url, 'ward', PASSWORD);
  const loads = {};
  for (const [name, url] of [['patients', '/patients'], ['patient', '/patients/PAT013']]) {
    const t = [];
    for (let i = 0; i < 5; i++) {
      await page.goto(`${portal.url}${url}`, { waitUntil: 'load' });
      t.push(await page.evaluate(() => performance.getEntriesByType('navigation')[0].duration));
    }
    loads[name] = pct(t, 0.5);
    a11y.push(...(await seriousViolations(page)).map((v) => `${name} (scale): ${v}`));
  }
  console.log(`50 patients, 10,000 sessions: patients page ${loads.patients.toFixed(0)} ms, patient page (200 sessions) ${loads.patient.toFixed(0)} ms (median of 5 loads)`);
  line(loads.patients <= 1000 && loads.patient <= 1000, 'patients and patient pages load <= 1 s');
  console.log(`axe-core on 9 pages: ${a11y.length} serious or critical violations${a11y.length ? ': ' + a11y.join('; ') : ''}`);
  line(a11y.length === 0, 'no serious or critical accessibility violation');
} finally {
  pub.stop();
  await b.close();
  await portal.stop();
  removeDir(dir);
}
