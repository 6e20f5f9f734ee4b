// The live page in a real browser: arm states published on DDS (the fixture publisher, as the
// fusion node or the hospital's link process would), drawn in the page over Server-Sent Events.
// The angle shown equals the published one to 0.1 degree; after the stream drops the page resumes
// with no missing sequence number, also when the stream went silent without an error (the page
// reopens it); "uncertain" for ambiguous states; "patient offline" when the
// states stop; the lagged track shown when it is published; the home link's state.
import { after, before, describe, it } from 'node:test';
import assert from 'node:assert/strict';
import net from 'node:net';
import path from 'node:path';
import { addUser, browser, percentile, run, screenshot, seriousViolations, signIn, sleep, startFixture, startPortal, tempDir, removeDir } from './portal-lib.mjs';

const PASSWORD = 'violet tram ladder';
const expected = (seq) => 30 + 0.1 * (seq % 900) + 0.04;  // the fixture publisher's flexion
let dir, portal, b, page, causal, lagged;

/// A TCP proxy to 127.0.0.1:target. freeze(): open connections stop forwarding (nothing is closed)
/// and new ones are accepted and held; thaw(): held ones are closed and new ones forwarded again.
async function silentProxy(target) {
  let frozen = false;
  const open = new Set(), held = new Set();
  const server = net.createServer((client) => {
    client.on('error', () => {});
    if (frozen) { held.add(client); return; }
    const up = net.connect(Number(target), '127.0.0.1');
    up.on('error', () => client.destroy());
    client.on('close', () => up.destroy());
    up.on('close', () => client.destroy());
    client.pipe(up);
    up.pipe(client);
    open.add({ client, up });
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return {
    port: server.address().port,
    freeze() {
      frozen = true;
      for (const { client, up } of open) { client.unpipe(up); up.unpipe(client); client.pause(); up.pause(); }
    },
    thaw() {
      frozen = false;
      for (const c of held) c.destroy();
      held.clear();
    },
    close() {
      for (const { client, up } of open) { client.destroy(); up.destroy(); }
      for (const c of held) c.destroy();
      server.close();
    },
  };
}


before(async () => {
  dir = tempDir('portal-live');
  const state = path.join(dir, 'state');
  const db = path.join(dir, 'sessions.db');
  run('armtrack-portal-fixture', ['store', '--db', db, '--patients', 'LIVE1', '--sessions', '1', '--duration', '5']);
  addUser(state, 'nurse', PASSWORD, ['LIVE1', 'LIVE2']);
  // Event streams last 4 s here, so that the browser's reconnection and resumption are exercised.
  portal = await startPortal({ db, state, args: ['--no-smooth', '--live-stream-max', '4'] });
  causal = startFixture(['publish', '--patient', 'LIVE1', '--rate', '100', '--duration', '36', '--ambiguous-after', '24',
    '--link-status', 'connected']);
  lagged = startFixture(['publish', '--patient', 'LIVE2', '--rate', '100', '--duration', '90', '--lagged',
    '--link-status', 'catching up: 1200 samples outstanding']);
  b = await browser();
  page = await b.context.newPage();
  await signIn(page, portal.url, 'nurse', PASSWORD);
});

after(async () => {
  causal?.stop();
  lagged?.stop();
  if (b) await b.close();
  if (portal) await portal.stop();
  removeDir(dir);
});

describe('the live page in a browser', () => {
  it('draws the published angle to 0.1 degree, quickly', async () => {
    await page.goto(`${portal.url}/patients/LIVE1/live`);
    await page.waitForFunction(() => window.armtrackLive && window.armtrackLive.drawn > 50, null, { timeout: 20000 });
    for (let i = 0; i < 20; i++) {
      const { seq, text } = await page.evaluate(() => ({ seq: window.armtrackLive.lastDrawn.seq, text: document.getElementById('r-flexion').textContent }));
      const shown = parseFloat(text);
      assert.ok(Math.abs(shown - expected(seq)) <= 0.05 + 1e-9, `seq ${seq}: shown ${text}, published ${expected(seq)}`);
      assert.equal(text, `${expected(seq).toFixed(1)}\u00b0`);
      await sleep(50);
    }
    const lat = await page.evaluate(() => window.armtrackLive.latencies);
    const p50 = percentile(lat, 0.5), p99 = percentile(lat, 0.99);
    console.log(`# live: publication -> drawn, ${lat.length} frames: p50 ${p50.toFixed(1)} ms, p99 ${p99.toFixed(1)} ms (loaded machine)`);
    assert.ok(p50 < 250, `p50 ${p50} ms`);
    assert.match(await page.textContent('#link-state'), /connected/);
    assert.match(await page.textContent('#qos-rows'), /as measured \(causal track\), shown/);
    assert.match(await page.textContent('#live-state'), /^Live \u2013 last arm update [01] s ago$/);
    assert.match(await page.textContent('#r-age'), /^[01] s ago$/);
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'live');
  });

  it('resumes after a dropped stream within 2 s with no missing sequence number', async () => {
    const before = await page.evaluate(() => ({ opens: window.armtrackLive.opens, gaps: window.armtrackLive.gaps }));
    await page.waitForFunction((n) => window.armtrackLive.opens >= n + 2, before.opens, { timeout: 15000 });  // two drops by the server
    // And the network: the browser goes offline for a second. Chromium may or may not drop a loopback
    // stream for it; either way the states must come again, none missing.
    await b.context.setOffline(true);
    await sleep(1000);
    await b.context.setOffline(false);
    const received = await page.evaluate(() => window.armtrackLive.received);
    await page.waitForFunction((n) => window.armtrackLive.received > n + 25, received, { timeout: 5000 });
    const s = await page.evaluate(() => ({ gaps: window.armtrackLive.gaps, missed: window.armtrackLive.missedByServer,
      resume: window.armtrackLive.resumeMs, reconnects: window.armtrackLive.reconnects }));
    console.log(`# live: ${s.reconnects} reconnections, resumed after ${s.resume.map((m) => m.toFixed(0)).join(', ')} ms, ${s.gaps} sequence numbers missing`);
    assert.ok(s.reconnects >= 2, `reconnections: ${s.reconnects}`);
    assert.equal(s.gaps, before.gaps);
    assert.equal(s.missed, 0);
    assert.ok(s.resume.length >= 2 && s.resume.every((m) => m <= 2000), `resumed after ${s.resume.join(', ')} ms`);
  });

  it('says "uncertain" when two arm poses fit', async () => {
    await page.waitForFunction(() => document.getElementById('r-flexion').textContent === 'uncertain', null, { timeout: 15000 });
    assert.match(await page.textContent('#live-state'), /uncertain/);
    assert.match(await page.textContent('#r-mode'), /uncertain/);
    await screenshot(page, 'live-uncertain');
  });

  it('says "patient offline" when the states stop', async () => {
    await causal.done;
    await page.waitForFunction(() => /Patient offline/.test(document.getElementById('live-state').textContent), null, { timeout: 10000 });
    await page.waitForFunction(() => /stopped/.test(document.getElementById('qos-rows').textContent), null, { timeout: 5000 });
    // The arm left on screen is said to be old, with the time it was received, and its age grows.
    const banner = await page.textContent('#live-state');
    assert.match(banner, /^Patient offline since \d\d:\d\d:\d\d UTC: no arm data is arriving\. The arm shows the last position received \(\d+ s ago\)\.$/);
    assert.equal(await page.$eval('#r-age', (e) => e.classList.contains('uncertain')), true);
    const age0 = parseInt(await page.textContent('#r-age'), 10);
    await sleep(2100);
    assert.ok(parseInt(await page.textContent('#r-age'), 10) >= age0 + 2, await page.textContent('#r-age'));
    await screenshot(page, 'live-offline');
  });

  it('reopens a stream that went silent without an error, and says the connection is lost meanwhile', async () => {
    // A proxy between the browser and the portal that, when frozen, forwards nothing and closes
    // nothing (a NAT or a proxy that dropped the connection silently) and holds new connections.
    const proxy = await silentProxy(new URL(portal.url).port);
    const p2 = await b.context.newPage();
    try {
      await p2.goto(`https://127.0.0.1:${proxy.port}/patients/LIVE2/live`);
      await p2.waitForFunction(() => window.armtrackLive && window.armtrackLive.drawn > 20, null, { timeout: 20000 });
      const before = await p2.evaluate(() => ({ gaps: window.armtrackLive.gaps, received: window.armtrackLive.received }));
      proxy.freeze();
      await p2.waitForFunction(() => /^Connection to the portal lost: reconnecting/.test(document.getElementById('live-state').textContent),
        null, { timeout: 10000 });
      await p2.waitForFunction(() => (window.armtrackLive.reopens || 0) >= 1, null, { timeout: 10000 });
      assert.match(await p2.textContent('#live-state'), /The arm shows the last position received, at \d\d:\d\d:\d\d UTC \(\d+ s ago\)\.$/);
      assert.match(await p2.getAttribute('#qos', 'class'), /\bstale\b/, 'the connection table is not marked as an old report');
      await screenshot(p2, 'live-connection-lost');
      proxy.thaw();
      const received = await p2.evaluate(() => window.armtrackLive.received);
      await p2.waitForFunction((n) => window.armtrackLive.received > n + 25, received, { timeout: 15000 });
      await p2.waitForFunction(() => /^Live/.test(document.getElementById('live-state').textContent), null, { timeout: 5000 });
      assert.doesNotMatch(await p2.getAttribute('#qos', 'class'), /\bstale\b/);
      const s = await p2.evaluate(() => ({ gaps: window.armtrackLive.gaps, missed: window.armtrackLive.missedByServer,
        reopens: window.armtrackLive.reopens, resume: window.armtrackLive.resumeMs }));
      console.log(`# live: a silent stream reopened ${s.reopens} time(s); ${s.gaps - before.gaps} sequence numbers missing`);
      assert.equal(s.gaps, before.gaps, 'sequence numbers missing after the reopened stream');
      assert.equal(s.missed, 0);
    } finally {
      await p2.close();
      proxy.close();
    }
  });

  it('shows the lagged track when it is published, and the link catching up', async () => {
    await page.goto(`${portal.url}/patients/LIVE2/live`);
    await page.waitForFunction(() => window.armtrackLive && window.armtrackLive.drawn > 20, null, { timeout: 20000 });
    assert.match(await page.textContent('#r-track'), /lagged/);
    await page.waitForFunction(() => /catching up/.test(document.getElementById('link-state').textContent), null, { timeout: 5000 });
    assert.match(await page.textContent('#qos-rows'), /smoothed \(lagged track\), shown/);
    // A link that is not plainly connected is said in the banner, not only in the table.
    assert.match(await page.textContent('#live-state'), /^Live, but the link from the patient's home says "catching up: 1200 samples outstanding": what you see may be late or incomplete\.$/);
    await screenshot(page, 'live-lagged');
  });

  it('lists the sessions running now with their QoS state', async () => {
    await page.goto(`${portal.url}/live`);
    const rows = await page.$$eval('#live tbody tr', (trs) => trs.map((tr) => tr.textContent));
    assert.ok(rows.some((r) => r.includes('LIVE2') && r.includes('online') && r.includes('smoothed')), rows.join('\n'));
    assert.ok(rows.some((r) => r.includes('LIVE1') && r.includes('patient offline')), rows.join('\n'));
    assert.deepEqual(await seriousViolations(page), []);
    await screenshot(page, 'live-list');
    assert.deepEqual(b.errors, []);
  });
});
