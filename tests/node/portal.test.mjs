// The clinician portal in a real browser (Debian's chromium, playwright-core): sign in, the
// patients list, an unassigned patient, a patient's progress, a session's report with its 3D replay
// and downloads, the account page, the admin's accounts page; axe-core on every page; screenshots in build/test-output/portal.
import { after, before, describe, it } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { McapIndexedReader } from '@mcap/core';
import { loadDecompressHandlers } from '@mcap/support';
import { addUser, browser, run, screenshot, seriousViolations, signIn, sleep, startPortal, tempDir, removeDir } from './portal-lib.mjs';

const PASSWORD = 'violet tram ladder';
let dir, state, db, portal, b, page, simSession;

before(async () => {
  dir = tempDir('portal-test');
  state = path.join(dir, 'state');
  db = path.join(dir, 'sessions.db');
  run('armtrack-portal-fixture', ['store', '--db', db, '--patients', 'P001,P002,P003', '--sessions', '6', '--duration', '20', '--days-apart', '3']);
  // One real session (simulated sensors, fused): its figures and replay come from the smoother.
  run('armtrack', ['sim', '--pattern', 'circle', '--duration', '12', '-o', path.join(dir, 'sim')]);
  run('armtrack', ['sessions', 'import', path.join(dir, 'sim'), '--patient', 'P001', '--pattern', 'circle', '--db', db]);
  addUser(state, 'nurse', PASSWORD, ['P001', 'P002']);
  addUser(state, 'head', PASSWORD, [], 'admin');
  portal = await startPortal({ db, state, args: ['--no-live', '--sync-interval', '1'] });
  b = await browser();
  page = await b.context.newPage();
});

after(async () => {
  if (b) await b.close();
  if (portal) await portal.stop();
  removeDir(dir);
});

describe('the portal in a browser', () => {
  it('asks to sign in, with an accessible form', async () => {
    await page.goto(`${portal.url}/patients`);
    assert.match(await page.textContent('main'), /Please sign in/);
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'login');
  });

  it('refuses a wrong password in plain words', async () => {
    await signIn(page, portal.url, 'nurse', 'not the password at all');
    assert.match(await page.textContent('[role=alert]'), /do not match/);
  });

  it('lists the assigned patients only', async () => {
    await signIn(page, portal.url, 'nurse', PASSWORD);
    assert.equal(new URL(page.url()).pathname, '/patients');
    // The sync fills the index from the store within a few seconds of the start.
    for (let i = 0; i < 60; i++) {
      const rows = await page.$$eval('#patients tbody th', (ths) => ths.map((t) => t.textContent));
      if (rows.length === 2 && !(await page.textContent('#patients')).includes('no session yet')) break;
      await sleep(500);
      await page.reload();
    }
    const rows = await page.$$eval('#patients tbody th', (ths) => ths.map((t) => t.textContent));
    assert.deepEqual(rows, ['P001', 'P002']);
    assert.ok(!(await page.textContent('main')).includes('P003'));
    const week = await page.$$eval('#patients tbody tr', (trs) => trs.map((tr) => tr.children[2].textContent));
    assert.ok(week.every((w) => /^\d+ /.test(w)), week.join(','));
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'patients');
  });

  it('answers an unassigned patient exactly like a missing one', async () => {
    const other = await page.goto(`${portal.url}/patients/P003`);
    const otherText = await page.textContent('body');
    const missing = await page.goto(`${portal.url}/patients/NOBODY`);
    assert.equal(other.status(), 404);
    assert.equal(missing.status(), 404);
    assert.equal(otherText, await page.textContent('body'));
    await page.goto(`${portal.url}/patients/P003`);
    await screenshot(page, 'unassigned-patient');
  });

  it("shows a patient's progress, notes and settings", async () => {
    await page.goto(`${portal.url}/patients/P001`);
    await page.waitForSelector('body[data-ready="1"]');
    assert.equal(await page.textContent('#session-count'), '7');
    assert.equal(await page.locator('#chart-rom canvas').count(), 1);
    assert.equal(await page.locator('#sessions tbody tr').count(), 7);
    await page.fill('#note', 'Reaches higher than last week; keep the 5 sessions.');
    await Promise.all([page.waitForNavigation(), page.click('text=Add note')]);
    assert.match(await page.textContent('#notes'), /Reaches higher than last week/);
    await page.fill('#sessions_per_week', '5');
    await Promise.all([page.waitForNavigation(), page.click('text=Save')]);
    assert.equal(await page.inputValue('#sessions_per_week'), '5');
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'patient');
  });

  it('replays a session in 3D from the smoothed track: play, pause, seek, speed', async () => {
    await page.goto(`${portal.url}/patients/P001`);
    // The simulated session is the newest; wait until the sync has smoothed it.
    let sub = '';
    for (let i = 0; i < 90 && !sub.includes('smoothed'); i++) {
      await page.goto(`${portal.url}/patients/P001`);
      simSession = await page.$eval('#sessions tbody tr th a', (a) => a.getAttribute('href'));
      await page.goto(`${portal.url}${simSession}`);
      sub = await page.textContent('.sub');
      if (!sub.includes('smoothed')) await sleep(1000);
    }
    assert.match(sub, /smoothed/);
    await page.waitForSelector('body[data-ready="1"]');
    const time = () => page.$eval('#time', (o) => Number(o.dataset.t));
    assert.equal(await time(), 0);
    assert.match(await page.textContent('#r-flexion'), /^-?\d+\.\d°$/);
    await page.click('#play');
    await sleep(1000);
    await page.click('#play');
    const t1 = await time();
    assert.ok(t1 > 0.3 && t1 < 3, `played 1 s at 1x: at ${t1}`);
    await sleep(300);
    assert.equal(await time(), t1, 'paused');
    await page.$eval('#seek', (s) => { s.value = '9.5'; s.dispatchEvent(new Event('input')); });
    await page.waitForFunction(() => window.armtrackReplay.lastSeekMs !== null);
    assert.ok(Math.abs((await time()) - 9.5) < 0.02);
    assert.match(await page.textContent('#time'), /^9\.5 s \/ 12\.\d s$/);
    const seekMs = await page.evaluate(() => window.armtrackReplay.lastSeekMs);
    assert.ok(seekMs < 1000, `seek took ${seekMs} ms`);
    await page.$eval('#seek', (s) => { s.value = '2'; s.dispatchEvent(new Event('input')); });
    await page.selectOption('#speed', '2');
    await page.click('#play');
    await sleep(1000);
    await page.click('#play');
    const t2 = await time();
    assert.ok(t2 - 2 > 1.2 && t2 - 2 < 4, `played 1 s at 2x: from 2 to ${t2}`);
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'session');
  });

  it('downloads every export format, with range requests', async () => {
    const links = await page.$$eval('ul.downloads a', (as) => as.map((a) => a.getAttribute('href')));
    assert.ok(links.length >= 6, links.join(' '));
    for (const href of links) {
      const r = await page.evaluate(async (u) => {
        const whole = await fetch(u);
        const part = await fetch(u, { headers: { Range: 'bytes=0-15' } });
        return { status: whole.status, ranges: whole.headers.get('accept-ranges'), partial: part.status,
          range: part.headers.get('content-range'), bytes: (await part.arrayBuffer()).byteLength };
      }, href);
      assert.equal(r.status, 200, href);
      if (href.endsWith('report.html')) continue;
      assert.equal(r.ranges, 'bytes', href);
      assert.equal(r.partial, 206, href);
      assert.equal(r.bytes, 16, href);
      assert.match(r.range, /^bytes 0-15\/\d+$/);
    }
  });

  it('serves the MCAP so that a viewer reads it by range requests, as Lichtblick opens a URL', async () => {
    const href = await page.$$eval('ul.downloads a', (as) => as.map((a) => a.getAttribute('href')).find((h) => h.endsWith('/mcap')));
    assert.ok(href, 'an MCAP download once the store exports MCAP');
    const url = `${portal.url}${href}`;
    const size = Number((await page.request.head(url)).headers()['content-length']);
    let reads = 0;
    const readable = {
      size: async () => BigInt(size),
      read: async (offset, length) => {
        reads++;
        const r = await page.request.get(url, { headers: { Range: `bytes=${offset}-${offset + length - 1n}` } });
        assert.equal(r.status(), 206);
        return new Uint8Array(await r.body());
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
    const topics = [...reader.channelsById.values()].map((c) => c.topic);
    assert.ok(topics.includes('armtrack/imu'), topics.join(' '));
    let states = 0;
    for await (const m of reader.readMessages({ topics: ['armtrack/arm_state/smoothed'] })) states += m.data.byteLength > 0;
    assert.ok(states > 1000, `${states} smoothed arm states`);
    console.log(`# mcap: ${size} bytes read in ${reads} range requests, ${states} smoothed arm states`);
  });

  it('shows the account page and signs out', async () => {
    await page.goto(`${portal.url}/account`);
    assert.match(await page.textContent('main'), /Signed in as nurse/);
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'account');
    await Promise.all([page.waitForNavigation(), page.click('text=Sign out')]);
    assert.match(await page.textContent('main'), /You are signed out/);
    const r = await page.goto(`${portal.url}/patients/P001`);
    assert.equal(r.status(), 401);
  });

  it('lets an admin assign a patient and disable an account, on the accounts page', async () => {
    await signIn(page, portal.url, 'head', PASSWORD);
    await page.goto(`${portal.url}/admin/accounts`);
    const row = (name) => page.textContent(`main tr:has(th:text-is("${name}"))`);
    assert.match(await row('nurse'), /clinician\s*active.*P001.*P002/s);
    assert.doesNotMatch(await row('nurse'), /P003/);
    await page.fill('#a-account', 'nurse');
    await page.fill('#a-patient', 'P003');
    await Promise.all([page.waitForNavigation(), page.click('main form.settings button[type=submit]')]);
    assert.match(await row('nurse'), /P003/);
    await Promise.all([page.waitForNavigation(), page.click('main tr:has(th:text-is("nurse")) button:text-is("Disable")')]);
    assert.match(await row('nurse'), /disabled/);
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'admin');
    await Promise.all([page.waitForNavigation(), page.click('main tr:has(th:text-is("nurse")) button:text-is("Enable")')]);
    assert.match(await row('nurse'), /active/);
    // An admin sees no patient data unless assigned: P001 is the nurse's, not the admin's.
    const r = await page.goto(`${portal.url}/patients/P001`);
    assert.equal(r.status(), 404);
    assert.deepEqual(b.errors, []);
  });
});
