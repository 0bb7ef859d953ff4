// Shared by the browser tests and the latency bench: starts the real `hddas serve` on a free
// port, launches the system Chromium headless through playwright-core, stops both.

import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, existsSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

process.env.PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD = '1';
const { chromium } = await import('playwright-core');

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const ARTIFACTS = join(ROOT, 'tests', 'e2e', 'artifacts');
const CHROMIUM = process.env.HDDAS_CHROMIUM ?? '/usr/bin/chromium';
const SERVER = process.env.HDDAS_BIN ?? join(ROOT, 'target', 'debug', 'hddas');

/**
 * Starts the server with `--port 0` and reads the bound address from its first line.
 * @returns {Promise<{url:string, stop:() => Promise<void>}>}
 */
export async function startServer() {
  if (!existsSync(SERVER)) throw new Error(`${SERVER} not found: run 'cargo build -p hddas' first`);
  const child = spawn(SERVER, ['serve', '--port', '0'], { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  let err = '';
  child.stderr.on('data', (d) => (err += d));
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`server did not report its address in 30 s\n${out}\n${err}`)), 30_000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /http:\/\/[^\s/]+\//.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve(m[0]);
      }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`server exited with ${code}\n${out}\n${err}`));
    });
  });
  const stop = () =>
    new Promise((resolve) => {
      if (child.exitCode !== null) return resolve();
      child.once('exit', () => resolve());
      child.kill('SIGINT');
      setTimeout(() => child.exitCode === null && child.kill('SIGKILL'), 5000).unref();
    });
  return { url, stop };
}

/** Headless Chromium with a fresh profile; never downloads a browser. */
export async function launchBrowser() {
  const profile = mkdtempSync(join(tmpdir(), 'hddas-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1440, height: 900 },
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
    ],
  });
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}

/** Opens a page and collects its console errors and uncaught exceptions. */
export async function openPage(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  await page.goto(url);
  return { page, errors };
}

/** Waits until the page has completed `count` runs in total and none is in flight. */
export async function waitForRuns(page, count, timeoutMs = 120_000) {
  await page.waitForFunction(
    (n) => window.__hddas && window.__hddas.runsCompleted >= n && !window.__hddas.busy,
    count,
    { timeout: timeoutMs, polling: 50 },
  );
}

/** The indices table as {name: exact JSON number text}. */
export async function readIndices(page) {
  return page.$$eval('#indices td[data-testid^="index-"]', (tds) =>
    Object.fromEntries(tds.map((td) => [td.dataset.testid.slice('index-'.length), td.dataset.value])),
  );
}

export function ensureArtifacts() {
  mkdirSync(ARTIFACTS, { recursive: true });
  return ARTIFACTS;
}
