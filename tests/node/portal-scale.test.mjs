// The portal at hospital scale in a real browser: 50 patients and 10,000 sessions in the index (the
// patients and patient pages load in about a second or less), and a 30-minute session whose replay
// seeks anywhere in a fraction of a second. Figures are printed; the benchmark holds the targets
// (<= 1 s, <= 300 ms), the test a bound a loaded machine keeps.
import { after, before, describe, it } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { addUser, browser, percentile, run, screenshot, signIn, sleep, startPortal, tempDir, removeDir } from './portal-lib.mjs';

const PASSWORD = 'violet tram ladder';
let dir, portal, b, page;

const median = (v) => percentile(v, 0.5);

async function loadMs(url) {
  const times = [];
  for (let i = 0; i < 3; i++) {
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForSelector('body[data-ready="1"], #patients');
    times.push(await page.evaluate(() => performance.getEntriesByType('navigation')[0].duration));
  }
  return median(times);
}

before(async () => {
  dir = tempDir('portal-scale');
  const state = path.join(dir, 'state');
  const db = path.join(dir, 'sessions.db');
  run('armtrack-portal-fixture', ['index', '--index', path.join(state, 'index.db'), '--patients', '50', '--sessions', '10000',
    '--account', 'ward', '--password', PASSWORD]);
  run('armtrack-portal-fixture', ['store', '--db', db, '--patients', 'LONG1', '--sessions', '1', '--duration', '5', '--long', '1800']);
  addUser(state, 'nurse', PASSWORD, ['LONG1']);
  portal = await startPortal({ db, state, args: ['--no-live', '--no-smooth', '--sync-interval', '1'] });
  b = await browser();
  page = await b.context.newPage();
});

after(async () => {
  if (b) await b.close();
  if (portal) await portal.stop();
  removeDir(dir);
});

describe('the portal at scale', () => {
  it('loads the patients page of 50 patients and 10,000 sessions quickly', async () => {
    await signIn(page, portal.url, 'ward', PASSWORD);
    const ms = await loadMs(`${portal.url}/patients`);
    assert.equal(await page.locator('#patients tbody tr').count(), 50);
    console.log(`# scale: patients page (50 patients, 10,000 sessions) loads in ${ms.toFixed(0)} ms (target <= 1000)`);
    assert.ok(ms <= 2500, `${ms} ms`);
    await screenshot(page, 'scale-patients');
  });

  it("loads a patient's page of 200 sessions quickly", async () => {
    const ms = await loadMs(`${portal.url}/patients/PAT007`);
    assert.equal(await page.locator('#sessions tbody tr').count(), 200);
    console.log(`# scale: patient page (200 sessions) loads in ${ms.toFixed(0)} ms (target <= 1000)`);
    assert.ok(ms <= 2500, `${ms} ms`);
    await screenshot(page, 'scale-patient');
  });

  it('seeks anywhere in a 30-minute replay quickly', async () => {
    await page.context().clearCookies();
    await signIn(page, portal.url, 'nurse', PASSWORD);
    let href = null;
    for (let i = 0; i < 120 && !href; i++) {
      await page.goto(`${portal.url}/patients/LONG1`);
      href = await page.evaluate(() => [...document.querySelectorAll('#sessions tbody tr')]
        .filter((tr) => /30 min/.test(tr.textContent)).map((tr) => tr.querySelector('a').getAttribute('href'))[0] || null);
      if (!href) await sleep(1000);
    }
    assert.ok(href, 'the 30-minute session is in the index');
    await page.goto(`${portal.url}${href}`);
    await page.waitForSelector('body[data-ready="1"]');
    const duration = await page.evaluate(() => window.armtrackReplay.duration);
    assert.ok(duration > 1790, `duration ${duration}`);
    const seeks = [];
    for (const at of [1500, 37, 1799, 900.5, 12, 1234.56, 600, 1650, 300, 1100]) {
      await page.evaluate(() => { window.armtrackReplay.lastSeekMs = null; });
      await page.$eval('#seek', (s, v) => { s.value = String(v); s.dispatchEvent(new Event('input')); }, at);
      await page.waitForFunction(() => window.armtrackReplay.lastSeekMs !== null, null, { timeout: 10000 });
      const shown = await page.$eval('#time', (o) => Number(o.dataset.t));
      assert.ok(Math.abs(shown - at) < 0.02, `asked ${at}, shown ${shown}`);
      seeks.push(await page.evaluate(() => window.armtrackReplay.lastSeekMs));
    }
    console.log(`# scale: replay seek in a 30-minute session: median ${median(seeks).toFixed(0)} ms, max ${Math.max(...seeks).toFixed(0)} ms (target <= 300)`);
    assert.ok(Math.max(...seeks) <= 1500, seeks.join(', '));
    await screenshot(page, 'scale-long-session');
    assert.deepEqual(b.errors, []);
  });
});
