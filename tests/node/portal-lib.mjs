// Shared by the portal's browser tests (tests/node/portal*.test.mjs) and its benchmark: start the
// portal and its test data from build/bin, drive Debian's chromium with playwright-core (never a
// downloaded browser), sign in, check accessibility with axe-core, take screenshots.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { setTimeout as sleep } from 'node:timers/promises';
import { chromium } from 'playwright-core';
import { AxeBuilder } from '@axe-core/playwright';

export const SOURCE = process.env.ARMTRACK_SOURCE_DIR || path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
export const BIN = process.env.ARMTRACK_BIN_DIR || path.join(SOURCE, 'build', 'bin');
export const OUT = path.join(SOURCE, 'build', 'test-output', 'portal');
if (!process.env.CYCLONEDDS_URI) process.env.CYCLONEDDS_URI = `file://${SOURCE}/config/cyclonedds-loopback.xml`;
fs.mkdirSync(OUT, { recursive: true });

export function tempDir(name) {
  return fs.mkdtempSync(path.join(os.tmpdir(), `armtrack-${name}-`));
}

export function removeDir(dir) {
  if (dir) fs.rmSync(dir, { recursive: true, force: true });
}

/// Runs build/bin/NAME with args (and stdin text); throws with its output when it fails.
export function run(name, args, input) {
  const r = spawnSync(path.join(BIN, name), args, { input, encoding: 'utf8', timeout: 300000 });
  if (r.status !== 0) throw new Error(`${name} ${args.join(' ')} failed (${r.status}): ${r.stdout}${r.stderr}`);
  return r.stdout;
}

export function addUser(state, name, password, patients = [], role = 'clinician') {
  run('armtrack-portal', ['user', 'add', name, '--role', role, '--password-stdin', '--state-dir', state], `${password}\n`);
  for (const p of patients) run('armtrack-portal', ['user', 'assign', name, p, '--state-dir', state]);
}

/// Starts `armtrack portal` on a free port; resolves when it listens.
export async function startPortal({ db, state, args = [] }) {
  const portFile = path.join(state, 'port');
  fs.rmSync(portFile, { force: true });
  const log = fs.openSync(path.join(state, 'portal.log'), 'a');
  const proc = spawn(path.join(BIN, 'armtrack-portal'), ['--db', db, '--state-dir', state, '--port', '0', '--port-file', portFile, ...args],
    { stdio: ['ignore', log, log] });
  for (let i = 0; i < 200 && !fs.existsSync(portFile); i++) await sleep(50);
  if (!fs.existsSync(portFile)) throw new Error(`the portal did not start: ${fs.readFileSync(path.join(state, 'portal.log'), 'utf8')}`);
  await sleep(50);
  const url = `https://127.0.0.1:${fs.readFileSync(portFile, 'utf8').trim()}`;
  return {
    url, proc,
    stop: async () => {
      if (proc.exitCode !== null) return;
      proc.kill('SIGINT');
      for (let i = 0; i < 100 && proc.exitCode === null; i++) await sleep(50);
      if (proc.exitCode === null) proc.kill('SIGKILL');
    },
  };
}

/// Starts a fixture process (e.g. the DDS publisher) in the background.
export function startFixture(args) {
  const proc = spawn(path.join(BIN, 'armtrack-portal-fixture'), args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  proc.stdout.on('data', (d) => { out += d; });
  proc.stderr.on('data', (d) => { out += d; });
  return { proc, output: () => out, done: new Promise((res) => proc.on('exit', res)), stop: () => proc.exitCode === null && proc.kill('SIGINT') };
}

/// Debian's chromium, headless, a fresh profile, the test CA's certificate accepted.
export async function browser() {
  const dir = tempDir('chromium');
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: '/usr/bin/chromium', headless: true, ignoreHTTPSErrors: true, viewport: { width: 1280, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const errors = [];
  context.on('page', (p) => p.on('pageerror', (e) => errors.push(String(e))));
  return { context, errors, close: async () => { await context.close(); fs.rmSync(dir, { recursive: true, force: true }); } };
}

export async function signIn(page, url, name, password) {
  await page.goto(`${url}/login`);
  await page.fill('#name', name);
  await page.fill('#password', password);
  await Promise.all([page.waitForNavigation(), page.click('main button[type=submit]')]);
}

/// axe-core on the page: the serious and critical violations (none expected).
export async function seriousViolations(page) {
  const r = await new AxeBuilder({ page }).analyze();
  return r.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.id} (${v.impact}): ${v.help} at ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join('; ')}`);
}

export async function screenshot(page, name) {
  const file = path.join(OUT, `${name}.png`);
  await page.screenshot({ path: file, fullPage: true });
  return file;
}

/// The p-quantile (0..1) of a list of numbers, by rank.
export function percentile(values, p) {
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(p * s.length))];
}

export { sleep };
