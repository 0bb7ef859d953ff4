// Shared by the browser tests and the latency bench: starts the real `hddas serve` on a free
// port, launches the system Chromium headless through playwright-core, stops both.

import { before, after } from 'node:test';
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
 * @param {{bin?: string, cwd?: string, args?: string[]}} [options] another program (default: the
 *   debug `hddas`), its working directory and its arguments (default `serve --port 0`)
 * @returns {Promise<{url:string, stop:() => Promise<void>}>}
 */
export async function startServer({ bin = SERVER, cwd = ROOT, args = ['serve', '--port', '0'] } = {}) {
  if (!existsSync(bin)) throw new Error(`${bin} not found: run 'cargo build -p hddas' first`);
  const child = spawn(bin, args, { cwd, stdio: ['ignore', 'pipe', 'pipe'] });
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

/**
 * The server and the browser a test file shares: registers node:test `before` and `after`
 * hooks that start them and stop them. `url` and `context` are there once `before` has run.
 * @param {{bin?: string, cwd?: string, args?: string[]}} [options] as for `startServer`
 */
export function useServerAndBrowser(options) {
  /** @type {{url: string, stop: () => Promise<void>} | null} */
  let server = null;
  /** @type {{context: import('playwright-core').BrowserContext, close: () => Promise<void>} | null} */
  let browser = null;
  before(async () => {
    server = await startServer(options);
    browser = await launchBrowser();
  });
  after(async () => {
    await browser?.close();
    await server?.stop();
  });
  return {
    get url() {
      if (!server) throw new Error('the server starts in before()');
      return server.url;
    },
    get context() {
      if (!browser) throw new Error('the browser starts in before()');
      return browser.context;
    },
  };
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
      // A test often opens a second page (a copied link, a checker): the first, now behind it,
      // would get no animation frames, and every action on it waited for one (2 s a click).
      '--disable-backgrounding-occluded-windows',
      '--disable-renderer-backgrounding',
      '--disable-background-timer-throttling',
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

/**
 * Waits until the page has completed `count` runs in total, none is in flight and the plots
 * show the last one (`busy` covers all three).
 */
export async function waitForRuns(page, count, timeoutMs = 120_000) {
  await page.waitForFunction(
    (n) => window.__hddas && window.__hddas.runsCompleted >= n && !window.__hddas.busy,
    count,
    { timeout: timeoutMs, polling: 50 },
  );
}

/**
 * Waits until the last completed run's spec satisfies `predicate` (a JS expression over
 * `spec`) and the page is idle. The expression is evaluated here, in Node, not in the page:
 * the page's Content-Security-Policy forbids `new Function` there.
 */
export async function waitForSpec(page, predicate, timeoutMs = 120_000) {
  const holds = new Function('spec', `return (${predicate})`);
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const now = await page.evaluate(() => {
      const h = window.__hddas;
      return h ? { spec: h.lastSpec() ?? null, busy: h.busy } : null;
    });
    if (now && now.spec && !now.busy && holds(now.spec)) return;
    if (Date.now() > deadline) throw new Error(`no idle run with a spec where ${predicate} in ${timeoutMs} ms`);
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
}

/** The run-spec version the server at `url` writes into its links (its schema's `x-version`). */
export async function currentSpecVersion(url) {
  return (await (await fetch(new URL('api/schema', url))).json())['x-version'];
}

/**
 * Opens the page on damping `a`, pins that run as A, then types damping `b` into its box: the
 * A/B comparison several tests start from. `indicesA` is the indices table of run A as it was
 * shown before it was pinned.
 * @returns {Promise<{page: import('playwright-core').Page, errors: string[], indicesA: Record<string, string>}>}
 */
export async function openPinnedComparison(context, url, a, b) {
  // Written in the server's current run-spec version, as the page writes its links.
  const version = (await (await fetch(new URL('api/schema', url))).json())['x-version'];
  const opened = await openPage(context, `${url}?v=${version}&damping_ns_per_m=${a}`);
  await waitForSpec(opened.page, `spec.damping_ns_per_m === ${a}`);
  const indicesA = await readIndices(opened.page);
  await opened.page.getByTestId('pin').click();
  const box = opened.page.getByTestId('num-damping_ns_per_m');
  await box.fill(String(b));
  await box.press('Enter');
  await waitForSpec(opened.page, `spec.damping_ns_per_m === ${b}`);
  return { ...opened, indicesA };
}

/** The hello message as a fresh websocket to the page's server gets it (not the page's copy). */
export async function readHello(page) {
  return page.evaluate(
    () =>
      new Promise((resolve, reject) => {
        const ws = new WebSocket(new URL('ws', location.href).href.replace(/^http/, 'ws'));
        ws.onmessage = (ev) => {
          ws.close();
          resolve(JSON.parse(ev.data));
        };
        ws.onerror = () => reject(new Error('websocket to the server failed'));
      }),
  );
}

/**
 * A column of the indices table as {name: exact JSON number text}: `index` (this run) or
 * `pinned` (run A).
 */
export async function readIndices(page, column = 'index') {
  return page.$$eval(
    `#indices td[data-testid^="${column}-"]`,
    (tds, prefix) => Object.fromEntries(tds.map((td) => [td.dataset.testid.slice(prefix.length), td.dataset.value])),
    `${column}-`,
  );
}

export function ensureArtifacts() {
  mkdirSync(ARTIFACTS, { recursive: true });
  return ARTIFACTS;
}
